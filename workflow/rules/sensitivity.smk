# The sensitivity of the paper's two findings to its silent choices (crush.sensitivity):
# every variant of config section `sensitivity` runs the threshold's collisions (b, speeds,
# samples of that section, particles of N) and the shear (shear_N, its rates, to
# strain_end) with its keys changed, on the same seeds as the default; the particles are
# made once per packing (rest length). Outputs under results/sensitivity/; the table and
# its figure. Target `sensitivity`, not in `all`.


use rule grain as sens_grain with:
    output:
        particle="results/sensitivity/grains/{rest}/N{N}/seed{seed}.nc",
    log:
        "results/logs/sensitivity/grains/{rest}_N{N}_seed{seed}.log",
    benchmark:
        "results/benchmarks/sensitivity/grains/{rest}_N{N}_seed{seed}.tsv"
    params:
        config=lambda w: {"packing": {**grain_packing(w), "rest_length": w.rest}},


use rule collide as sens_collide with:
    input:
        unpack(sens_collide_inputs),
    output:
        run="results/sensitivity/{variant}/collision/V{V}_b{b}_s{sample}.nc",
        end="results/sensitivity/{variant}/collision/ends/V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/sensitivity/{variant}/collide/V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/sensitivity/{variant}/collide/V{V}_b{b}_s{sample}.tsv"
    resources:
        mem_mb=lambda w: 1000 + math.ceil(2 * SENSITIVITY["N"] / 10),
        runtime=sens_collide_runtime,
    params:
        physics=lambda w: VARIANT[w.variant]["physics"],
        packing=lambda w: {**VARIANT[w.variant]["packing"], "N": SENSITIVITY["N"]},
        collision=lambda w: {
            k: v
            for k, v in VARIANT[w.variant]["collision"].items()
            if k not in ("V", "b", "checkpoint_minutes")
        },
        run=run_params_no_snapshots,


use rule shear_setup as sens_shear_setup with:
    input:
        particles=sens_shear_setup_inputs,
    output:
        setup="results/sensitivity/{variant}/shear/setup/N{N}_s{sample}.nc",
    log:
        "results/logs/sensitivity/{variant}/shear/setup/N{N}_s{sample}.log",
    benchmark:
        "results/benchmarks/sensitivity/{variant}/shear/setup/N{N}_s{sample}.tsv"
    params:
        physics=lambda w: VARIANT[w.variant]["physics"],
        shear=lambda w: keys_used_by(VARIANT[w.variant], "shear", "shear_setup"),
        seeds=lambda w: grain_seeds(w.sample),


use rule shear_run as sens_shear_run with:
    input:
        setup=rules.sens_shear_setup.output.setup,
        volume_runs=[],
    output:
        run="results/sensitivity/{variant}/shear/runs/N{N}/rate{rate}_s{sample}.nc",
        end="results/sensitivity/{variant}/shear/ends/N{N}/rate{rate}_s{sample}.ckpt",
    log:
        "results/logs/sensitivity/{variant}/shear/runs/N{N}_rate{rate}_s{sample}.log",
    benchmark:
        "results/benchmarks/sensitivity/{variant}/shear/runs/N{N}_rate{rate}_s{sample}.tsv"
    resources:
        mem_mb=shear_mem_mb,
        runtime=sens_shear_runtime,
    params:
        physics=lambda w: VARIANT[w.variant]["physics"],
        run=sens_shear_params,


rule sensitivity_table:
    input:
        unpack(sensitivity_inputs),
    output:
        table="results/tables/sensitivity.csv",
        html=report(
            "results/tables/sensitivity.html",
            labels={"table": "sensitivity to the silent choices"},
            caption="../report/sensitivity_table.rst",
            category="Tables",
        ),
        units="results/tables/sensitivity.units.csv",
    log:
        "results/logs/sensitivity_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        variants=SENSITIVITY["variants"],
        u=lambda w: {name: VARIANT[name]["packing"]["u"] for name in VARIANT},
    script:
        "../scripts/sensitivity_table.py"


rule fig_sensitivity:
    input:
        table=rules.sensitivity_table.output.table,
    output:
        png=report(
            "results/figures/sensitivity.png",
            caption="../report/fig_sensitivity.rst",
            category="Figures",
            labels={"figure": "Sensitivity to the silent choices"},
        ),
        pdf="results/figures/sensitivity.pdf",
    log:
        "results/logs/fig_sensitivity.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule sensitivity:
    input:
        rules.sensitivity_table.output,
        rules.fig_sensitivity.output,

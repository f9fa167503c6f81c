# The threshold against the particle size N: b = threshold_n.b collisions on the collision
# grid's speeds for every N of threshold_n.N (packing.N's runs come from the grid), their
# particles made by the factory in one job each; the threshold per N and fig_vc_n.


use rule grain as grain_n with:
    output:
        particle="results/threshold_n/grains/N{N}/seed{seed}.nc",
    log:
        "results/logs/threshold_n/grains/N{N}_seed{seed}.log",
    benchmark:
        "results/benchmarks/threshold_n/grains/N{N}_seed{seed}.tsv"


use rule collide as collide_n with:
    input:
        unpack(collide_n_inputs),
    output:
        run="results/threshold_n/N{N}/V{V}_b{b}_s{sample}.nc",
        end="results/threshold_n/N{N}/ends/V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/threshold_n/collide/N{N}_V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/threshold_n/collide/N{N}_V{V}_b{b}_s{sample}.tsv"
    resources:
        mem_mb=lambda w: 1000 + math.ceil(2 * int(w.N) / 10),
        runtime=collide_n_runtime,
    params:
        physics=PHYSICS,
        packing=grain_packing,
        collision=COLLISION_RUN_KEYS,
        run=run_params_no_snapshots,


rule threshold_n_table:
    input:
        table=rules.collision_table.output.table,
        runs=threshold_n_runs(),
    output:
        table="results/tables/threshold_n.csv",
        html=report(
            "results/tables/threshold_n.html",
            labels={"table": "threshold against N"},
            caption="../report/threshold_n_table.rst",
            category="Tables",
        ),
        units="results/tables/threshold_n.units.csv",
        runs="results/tables/threshold_n_runs.csv",
        runs_units="results/tables/threshold_n_runs.units.csv",
    log:
        "results/logs/threshold_n_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        u=PACKING["u"],
        b=THRESHOLD_N["b"],
    script:
        "../scripts/threshold_n_table.py"


rule fig_vc_n:
    input:
        table=rules.threshold_n_table.output.runs,
        thresholds=rules.threshold_n_table.output.table,
    output:
        png=report(
            "results/figures/fig_vc_n.png",
            caption="../report/fig_vc_n.rst",
            category="Figures",
            labels={"figure": "V_c(N)"},
        ),
        pdf="results/figures/fig_vc_n.pdf",
    log:
        "results/logs/fig_vc_n.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"

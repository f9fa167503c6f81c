# The breakage criterion read both ways: the collision grid again with physics.spring_only
# negated (eq. 1 on the spring forces alone against the total forces, or the reverse),
# outputs under results/ablation/, and the threshold of both readings side by side. Its
# own target `ablation`; in `all` when criterion_ablation is true.


use rule collide as collide_other_reading with:
    output:
        run="results/ablation/collision/V{V}_b{b}_s{sample}.nc",
        end="results/ablation/collision/ends/V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/ablation/collide/V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/ablation/collide/V{V}_b{b}_s{sample}.tsv"
    params:
        physics=OTHER_READING,
        packing=PACKING,
        collision=COLLISION_RUN_KEYS,
        run=run_params_no_snapshots,


rule criterion_table:
    input:
        runs=collision_runs(COLLISION["V"], COLLISION["b"]),
        other=collision_runs(
            COLLISION["V"], COLLISION["b"], rules.collide_other_reading.output.run
        ),
    output:
        table="results/tables/criterion.csv",
        html=report(
            "results/tables/criterion.html",
            labels={"table": "threshold under both readings of eq. 1"},
            caption="../report/criterion_table.rst",
            category="Tables",
        ),
        units="results/tables/criterion.units.csv",
        runs="results/tables/criterion_runs.csv",
        runs_units="results/tables/criterion_runs.units.csv",
    log:
        "results/logs/criterion_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        u=PACKING["u"],
        spring_only=PHYSICS["spring_only"],
    script:
        "../scripts/criterion_table.py"


rule fig3_criterion:
    input:
        table=rules.criterion_table.output.runs,
        thresholds=rules.criterion_table.output.table,
    output:
        png=report(
            "results/figures/fig3_criterion.png",
            caption="../report/fig3_criterion.rst",
            category="Figures",
            labels={"figure": "Fig. 3, both readings of eq. 1"},
        ),
        pdf="results/figures/fig3_criterion.pdf",
    log:
        "results/logs/fig3_criterion.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule ablation:
    input:
        rules.criterion_table.output,
        rules.fig3_criterion.output,

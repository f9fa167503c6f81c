# Tables: one row per collision run, and the breakage threshold per impact parameter.


rule collision_table:
    input:
        runs=collision_runs(COLLISION["V"], COLLISION["b"]),
    output:
        table="results/tables/collisions.csv",
        html=report(
            "results/tables/collisions.html",
            labels={"table": "collisions, a row per run"},
            caption="../report/collisions.rst",
            category="Tables",
        ),
        units="results/tables/collisions.units.csv",
    log:
        "results/logs/collision_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    script:
        "../scripts/table.py"


rule threshold_table:
    input:
        table=rules.collision_table.output.table,
        runs=collision_runs(COLLISION["V"], COLLISION["b"]),
    output:
        table="results/tables/threshold.csv",
        html=report(
            "results/tables/threshold.html",
            labels={"table": "threshold per b"},
            caption="../report/threshold_table.rst",
            category="Tables",
        ),
        units="results/tables/threshold.units.csv",
    log:
        "results/logs/threshold_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        u=PACKING["u"],
    script:
        "../scripts/threshold_table.py"

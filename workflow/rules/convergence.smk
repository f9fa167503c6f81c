# The time-step convergence of the collision results: convergence.b collisions of particles
# of convergence.N discs (the factory's, shared with threshold_n) at each speed and time
# step, the same samples at every dt; the table compares each dt with the smallest.


use rule collide as collide_dt with:
    input:
        unpack(collide_n_inputs),
    output:
        run="results/convergence/N{N}/dt{dt}/V{V}_b{b}_s{sample}.nc",
        end="results/convergence/N{N}/dt{dt}/ends/V{V}_b{b}_s{sample}.ckpt",
    log:
        "results/logs/convergence/N{N}_dt{dt}_V{V}_b{b}_s{sample}.log",
    benchmark:
        "results/benchmarks/convergence/N{N}_dt{dt}_V{V}_b{b}_s{sample}.tsv"
    resources:
        mem_mb=lambda w: 1000 + math.ceil(2 * int(w.N) / 10),
        runtime=convergence_runtime,
    params:
        physics=PHYSICS,
        packing=grain_packing,
        collision=convergence_collision,
        run=run_params_no_snapshots,


rule convergence_table:
    input:
        runs=convergence_runs(),
    output:
        table="results/tables/convergence.csv",
        html=report(
            "results/tables/convergence.html",
            labels={"table": "time-step study"},
            caption="../report/convergence_table.rst",
            category="Tables",
        ),
        units="results/tables/convergence.units.csv",
        thresholds="results/tables/convergence_threshold.csv",
        thresholds_units="results/tables/convergence_threshold.units.csv",
    log:
        "results/logs/convergence_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        u=PACKING["u"],
    script:
        "../scripts/convergence_table.py"


rule convergence:
    input:
        rules.convergence_table.output,

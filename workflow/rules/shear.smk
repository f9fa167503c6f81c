# Many crushable particles under shear (paper section 3.2): the particles (the factory in
# one job per seed), one setup per (N, sample) pressed to shear.pressure and at rest, one
# Lees-Edwards run per (N, control, rate, sample) at fixed volume or at fixed normal
# stress, and the table of runs; where pressure-controlled runs hold the P_yy of
# volume-controlled ones, the volume-controlled runs' first strain as jobs of their own
# (heads). A run checkpoints to results/checkpoints/<its output's path>.ckpt (not an
# output) and resumes from there when it is started again after an interruption. The shear
# chain has priority over the collisions: its runs are the longest jobs, and started first
# they overlap with the many short collisions instead of running alone at the end.


rule grain:
    output:
        particle="results/shear/grains/N{N}/seed{seed}.nc",
    log:
        "results/logs/shear/grains/N{N}_seed{seed}.log",
    benchmark:
        "results/benchmarks/shear/grains/N{N}_seed{seed}.tsv"
    priority: 1
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=engine_mem_mb(),
        runtime=lambda w, attempt: attempt * (STARTUP_MIN + math.ceil(int(w.N) / 100)),
    params:
        config=lambda w: {"packing": grain_packing(w)},
    script:
        "../scripts/grain.py"


rule shear_setup:
    input:
        particles=shear_setup_inputs,
    output:
        setup="results/shear/setup/N{N}_s{sample}.nc",
    log:
        "results/logs/shear/setup/N{N}_s{sample}.log",
    benchmark:
        "results/benchmarks/shear/setup/N{N}_s{sample}.tsv"
    priority: 1
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=shear_mem_mb,
        runtime=lambda w, attempt: attempt
        * (STARTUP_MIN + math.ceil(SHEAR["M"] * int(w.N) / 500)),
    params:
        physics=PHYSICS,
        shear=keys_used_by(config, "shear", "shear_setup"),
        seeds=lambda w: grain_seeds(w.sample),
    script:
        "../scripts/shear_setup.py"


# the first strain of a volume-controlled run, to HEAD_STRAIN, where pressure-controlled
# runs hold its P_yy: they start from the heads and run beside the rest of their partners,
# which extend the heads' end states (the bits of one run made at once)
rule shear_head:
    input:
        setup=rules.shear_setup.output.setup,
    output:
        run="results/shear/heads/N{N}/rate{rate}_s{sample}.nc",
        end="results/shear/heads/N{N}/rate{rate}_s{sample}.ckpt",
    log:
        "results/logs/shear/heads/N{N}_rate{rate}_s{sample}.log",
    benchmark:
        "results/benchmarks/shear/heads/N{N}_rate{rate}_s{sample}.tsv"
    priority: 2
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=shear_mem_mb,
        runtime=shear_head_runtime,
    params:
        physics=PHYSICS,
        run=shear_head_params,
    script:
        "../scripts/shear_run.py"


rule shear_run:
    input:
        unpack(shear_run_head),
        setup=rules.shear_setup.output.setup,
        volume_runs=matched_volume_runs,
    output:
        run="results/shear/runs/N{N}/{control}/rate{rate}_s{sample}.nc",
        end="results/shear/ends/N{N}/{control}/rate{rate}_s{sample}.ckpt",
    log:
        "results/logs/shear/runs/N{N}_{control}_rate{rate}_s{sample}.log",
    benchmark:
        "results/benchmarks/shear/runs/N{N}_{control}_rate{rate}_s{sample}.tsv"
    priority: 1
    conda:
        "../envs/crush.yaml"
    threads: 1
    resources:
        mem_mb=shear_mem_mb,
        runtime=shear_run_runtime,
    params:
        physics=PHYSICS,
        run=shear_run_params,
    script:
        "../scripts/shear_run.py"


# the shear runs of Fig. 6 and the Fig. 5 run, one row each
rule shear_table:
    input:
        runs=sorted(set(shear_runs(SHEAR["N"], SHEAR["rates_log10"])) | {fig5_run()}),
    output:
        table="results/tables/shear.csv",
        html=report(
            "results/tables/shear.html",
            labels={"table": "shear runs, a row per run"},
            caption="../report/shear_table.rst",
            category="Tables",
        ),
        units="results/tables/shear.units.csv",
    log:
        "results/logs/shear_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    script:
        "../scripts/table.py"


# Fig. 6's finding with its error: the flatness and rate dependence of the shear stress per
# (N, control, rate), over the samples (runs to at least MIN_FLATNESS_STRAIN)
rule shear_flatness:
    input:
        runs=shear_runs(SHEAR["N"], SHEAR["rates_log10"]),
    output:
        table="results/tables/shear_flatness.csv",
        html=report(
            "results/tables/shear_flatness.html",
            labels={"table": "flatness of the shear stress (Fig. 6)"},
            caption="../report/shear_flatness.rst",
            category="Tables",
        ),
        units="results/tables/shear_flatness.units.csv",
    log:
        "results/logs/shear_flatness.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        windows=REGIME["flatness_windows"],
    script:
        "../scripts/table.py"

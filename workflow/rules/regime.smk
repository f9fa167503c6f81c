# Shear at a set normal stress (crush.regime): every run of a grid of config section
# `regime` holds the same P_yy at every rate, from the shear setup of its N and sample;
# the table (windows of strain, flatness after the transient, the rate spread at equal
# pressure, the inertial and load numbers) and its figures: Fig. 6 at one pressure and
# the regime map. Target `regime`, in `all` where regime.in_all.


use rule shear_run as regime_run with:
    input:
        setup=rules.shear_setup.output.setup,
        volume_runs=[],
    output:
        run="results/regime/runs/N{N}/P{P}/rate{rate}_s{sample}.nc",
        end="results/regime/ends/N{N}/P{P}/rate{rate}_s{sample}.ckpt",
    log:
        "results/logs/regime/runs/N{N}_P{P}_rate{rate}_s{sample}.log",
    benchmark:
        "results/benchmarks/regime/runs/N{N}_P{P}_rate{rate}_s{sample}.tsv"
    resources:
        mem_mb=shear_mem_mb,
        runtime=regime_runtime,
    params:
        physics=PHYSICS,
        run=regime_run_params,


rule regime_table:
    input:
        runs=regime_run_files(),
    output:
        table="results/tables/regime.csv",
        units="results/tables/regime.units.csv",
        cells="results/tables/regime_cells.csv",
        cells_units="results/tables/regime_cells.units.csv",
        html=report(
            "results/tables/regime.html",
            labels={"table": "shear at a set normal stress, a row per (N, P, rate)"},
            caption="../report/regime_table.rst",
            category="Tables",
        ),
    log:
        "results/logs/regime_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        windows=REGIME["flatness_windows"],
        F0_n=PHYSICS["F0_n"],
    script:
        "../scripts/regime_table.py"


rule fig6_regime:
    input:
        runs=regime_run_files(),
    output:
        png=report(
            "results/figures/fig6_regime.png",
            caption="../report/fig6_regime.rst",
            category="Figures",
            labels={"figure": "Fig. 6 at a set normal stress"},
        ),
        pdf="results/figures/fig6_regime.pdf",
    log:
        "results/logs/fig6_regime.log",
    conda:
        "../envs/crush.yaml"
    params:
        smooth_strain=FIG6["smooth_strain"],
        F0_n=PHYSICS["F0_n"],
    script:
        "../scripts/figure.py"


rule regime_map:
    input:
        cells=rules.regime_table.output.cells,
    output:
        png=report(
            "results/figures/regime_map.png",
            caption="../report/regime_map.rst",
            category="Figures",
            labels={"figure": "the regime map"},
        ),
        pdf="results/figures/regime_map.pdf",
    log:
        "results/logs/regime_map.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule regime:
    input:
        rules.regime_table.output,
        rules.fig6_regime.output,
        rules.regime_map.output,

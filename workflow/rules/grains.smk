# Inside the grains: the catalogue of breaks of every collision and shear run reduced to a
# table (modes, bursts), the precursors of a grain's failure, and their figures.


rule break_table:
    input:
        collisions=collision_runs(COLLISION["V"], COLLISION["b"]),
        shear=shear_runs(SHEAR["N"], SHEAR["rates_log10"]),
    output:
        table="results/tables/breaks.csv",
        html=report(
            "results/tables/breaks.html",
            labels={"table": "breaks: modes and bursts, a row per run"},
            caption="../report/breaks.rst",
            category="Tables",
        ),
        units="results/tables/breaks.units.csv",
    log:
        "results/logs/break_table.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        grains=GRAINS,
    script:
        "../scripts/grains.py"


use rule break_table as precursor_table with:
    output:
        table="results/tables/precursors.csv",
        html=report(
            "results/tables/precursors.html",
            labels={"table": "precursors of a grain's failure"},
            caption="../report/precursors.rst",
            category="Tables",
        ),
        units="results/tables/precursors.units.csv",
    log:
        "results/logs/precursor_table.log",


rule fig_breaks:
    input:
        collisions=collision_runs(COLLISION["V"], COLLISION["b"]),
        shear=shear_runs(SHEAR["N"], SHEAR["rates_log10"]),
    output:
        png=report(
            "results/figures/fig_breaks.png",
            caption="../report/fig_breaks.rst",
            category="Figures",
            labels={"figure": "breaks"},
        ),
        pdf="results/figures/fig_breaks.pdf",
    log:
        "results/logs/fig_breaks.log",
    conda:
        "../envs/crush.yaml"
    params:
        grains=GRAINS,
    script:
        "../scripts/figure.py"


use rule fig_breaks as fig_precursors with:
    input:
        shear=shear_runs(SHEAR["N"], SHEAR["rates_log10"]),
    output:
        png=report(
            "results/figures/fig_precursors.png",
            caption="../report/fig_precursors.rst",
            category="Figures",
            labels={"figure": "precursors"},
        ),
        pdf="results/figures/fig_precursors.pdf",
    log:
        "results/logs/fig_precursors.log",


use rule fig_breaks as fig_grain_stress with:
    input:
        run=shear_runs(
            [as_list(FIG6["N"])[0]],
            [max(SHEAR["rates_log10"])],
            [SHEAR["controls"][0]],
        )[0],
    output:
        png=report(
            "results/figures/fig_grain_stress.png",
            caption="../report/fig_grain_stress.rst",
            category="Figures",
            labels={"figure": "stress in a grain"},
        ),
        pdf="results/figures/fig_grain_stress.pdf",
    log:
        "results/logs/fig_grain_stress.log",

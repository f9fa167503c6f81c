# Figures (png for the report, pdf for print). Each rule is also the target of its figure:
# `snakemake --cores 2 fig3` builds only what Fig. 3 needs.


rule fig1:
    input:
        run=fig1_run(),
    output:
        png=report(
            "results/figures/fig1.png",
            caption="../report/fig1.rst",
            category="Figures",
            labels={"figure": "Fig. 1"},
        ),
        pdf="results/figures/fig1.pdf",
    log:
        "results/logs/fig1.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule fig2:
    input:
        runs=collision_runs(FIG2["V"], as_list(FIG2["b"])),
    output:
        png=report(
            "results/figures/fig2.png",
            caption="../report/fig2.rst",
            category="Figures",
            labels={"figure": "Fig. 2"},
        ),
        pdf="results/figures/fig2.pdf",
    log:
        "results/logs/fig2.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule fig3:
    input:
        table=rules.collision_table.output.table,
        thresholds=rules.threshold_table.output.table,
    output:
        png=report(
            "results/figures/fig3.png",
            caption="../report/fig3.rst",
            category="Figures",
            labels={"figure": "Fig. 3"},
        ),
        pdf="results/figures/fig3.pdf",
    log:
        "results/logs/fig3.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule fig4:
    input:
        table=rules.collision_table.output.table,
    output:
        png=report(
            "results/figures/fig4.png",
            caption="../report/fig4.rst",
            category="Figures",
            labels={"figure": "Fig. 4"},
        ),
        pdf="results/figures/fig4.pdf",
    log:
        "results/logs/fig4.log",
    conda:
        "../envs/crush.yaml"
    params:
        physics=PHYSICS,
    script:
        "../scripts/figure.py"


rule threshold:
    input:
        table=rules.collision_table.output.table,
        thresholds=rules.threshold_table.output.table,
    output:
        png=report(
            "results/figures/threshold.png",
            caption="../report/threshold.rst",
            category="Figures",
            labels={"figure": "threshold"},
        ),
        pdf="results/figures/threshold.pdf",
    log:
        "results/logs/threshold.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule fig5:
    input:
        run=fig5_run(),
    output:
        png=report(
            "results/figures/fig5.png",
            caption="../report/fig5.rst",
            category="Figures",
            labels={"figure": "Fig. 5"},
        ),
        pdf="results/figures/fig5.pdf",
    log:
        "results/logs/fig5.log",
    conda:
        "../envs/crush.yaml"
    params:
        strains=FIG5["strains"],
    script:
        "../scripts/figure.py"


rule fig6:
    input:
        runs=shear_runs(as_list(FIG6["N"]), FIG6["rates_log10"], ["volume"]),
    output:
        png=report(
            "results/figures/fig6.png",
            caption="../report/fig6.rst",
            category="Figures",
            labels={"figure": "Fig. 6"},
        ),
        pdf="results/figures/fig6.pdf",
    log:
        "results/logs/fig6.log",
    conda:
        "../envs/crush.yaml"
    params:
        smooth_strain=FIG6["smooth_strain"],
    script:
        "../scripts/figure.py"


# Fig. 6 for the runs that hold the normal stress instead of the volume
use rule fig6 as fig6_pressure with:
    input:
        runs=shear_runs(as_list(FIG6["N"]), FIG6["rates_log10"], ["pressure"]),
    output:
        png=report(
            "results/figures/fig6_pressure.png",
            caption="../report/fig6.rst",
            category="Figures",
            labels={"figure": "Fig. 6, pressure control"},
        ),
        pdf="results/figures/fig6_pressure.pdf",
    log:
        "results/logs/fig6_pressure.log",


rule fig_fragments:
    input:
        table=rules.collision_table.output.table,
        thresholds=rules.threshold_table.output.table,
        runs=collision_runs(COLLISION["V"], COLLISION["b"]),
    output:
        png=report(
            "results/figures/fig_fragments.png",
            caption="../report/fig_fragments.rst",
            category="Figures",
            labels={"figure": "fragments"},
        ),
        pdf="results/figures/fig_fragments.pdf",
    log:
        "results/logs/fig_fragments.log",
    conda:
        "../envs/crush.yaml"
    script:
        "../scripts/figure.py"


rule fig_energy:
    input:
        table=rules.collision_table.output.table,
    output:
        png=report(
            "results/figures/fig_energy.png",
            caption="../report/fig_energy.rst",
            category="Figures",
            labels={"figure": "energy"},
        ),
        pdf="results/figures/fig_energy.pdf",
    log:
        "results/logs/fig_energy.log",
    conda:
        "../envs/crush.yaml"
    params:
        u=PACKING["u"],
        k_n=PHYSICS["k_n"],
    script:
        "../scripts/figure.py"

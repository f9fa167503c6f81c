# crush: crushable particles, two-body collisions and many-body shear (Ishikawa & Takada,
# sections 3.1 and 3.2).
#   snakemake --cores 2                 everything (config/config.yaml)
#   snakemake --cores 2 fig3            only what Fig. 3 needs (targets: fig1 ... fig6,
#                                       fig6_pressure, threshold, fig_fragments, fig_energy,
#                                       fig_vc_n, ablation, movie_collision, movie_shear,
#                                       convergence, sensitivity, regime, all)
#   snakemake --report results/report.html
# Rules by stage in workflow/rules/; helpers and config validation in common.smk, studies.smk,
# variants.smk and resources.smk.

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/variants.smk"
include: "workflow/rules/resources.smk"
include: "workflow/rules/packing.smk"
include: "workflow/rules/collision.smk"
include: "workflow/rules/shear.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/ablation.smk"
include: "workflow/rules/movies.smk"
include: "workflow/rules/threshold_n.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/export.smk"
include: "workflow/rules/grains.smk"
include: "workflow/rules/regime.smk"


localrules:
    all,
    export_xyz,
    export_vtk,
    collision_table,
    threshold_table,
    shear_table,
    shear_flatness,
    fig1,
    fig2,
    fig3,
    fig4,
    fig5,
    fig6,
    fig6_pressure,
    threshold,
    fig_fragments,
    fig_energy,
    criterion_table,
    fig3_criterion,
    ablation,
    movie_collision,
    movie_shear,
    threshold_n_table,
    fig_vc_n,
    convergence_table,
    convergence,
    sensitivity_table,
    fig_sensitivity,
    sensitivity,
    regime_table,
    fig6_regime,
    regime_map,
    regime,
    break_table,
    precursor_table,
    fig_breaks,
    fig_precursors,
    fig_grain_stress,


rule all:
    default_target: True
    input:
        rules.fig1.output,
        rules.fig2.output,
        rules.fig3.output,
        rules.fig4.output,
        rules.threshold.output,
        rules.collision_table.output,
        rules.threshold_table.output,
        rules.fig5.output,
        rules.fig6.output if "volume" in SHEAR["controls"] else [],
        rules.fig6_pressure.output if "pressure" in SHEAR["controls"] else [],
        rules.shear_table.output,
        rules.shear_flatness.output if FLATNESS_IN_ALL else [],
        rules.fig_fragments.output,
        rules.fig_energy.output,
        rules.break_table.output,
        rules.precursor_table.output,
        rules.fig_breaks.output,
        rules.fig_precursors.output,
        rules.fig_grain_stress.output,
        rules.movie_collision.output if MOVIES["in_all"] else [],
        rules.movie_shear.output if MOVIES["in_all"] else [],
        rules.ablation.input if config["criterion_ablation"] else [],
        rules.fig_vc_n.output if THRESHOLD_N["N"] else [],
        rules.regime.input if REGIME["in_all"] and REGIME["grids"] else [],

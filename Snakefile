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
        all_targets,

# A run's snapshots for particle viewers (crush.export), on demand: any run under results/
# with snapshots, e.g. results/export/collision/V0.032_b0.6_s0.xyz for OVITO (one extended
# XYZ file) or results/export/collision/V0.032_b0.6_s0_vtk/ for ParaView (a .vtu per
# snapshot, bonds as lines).


rule export_xyz:
    input:
        run="results/{run}.nc",
    output:
        xyz="results/export/{run}.xyz",
    log:
        "results/logs/export/{run}_xyz.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        fmt="xyz",
    script:
        "../scripts/export.py"


rule export_vtk:
    input:
        run="results/{run}.nc",
    output:
        vtk=directory("results/export/{run}_vtk"),
    log:
        "results/logs/export/{run}_vtk.log",
    conda:
        "../envs/crush.yaml"
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        fmt="vtk",
    script:
        "../scripts/export.py"

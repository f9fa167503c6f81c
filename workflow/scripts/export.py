"""Rules export_xyz and export_vtk: a run's snapshots as extended XYZ (one file) or VTK
(a .vtu per snapshot in the output folder), crush.export."""

from pathlib import Path

from crush.job_start import start

start(snakemake)

from crush.export import export  # noqa: E402
from crush.io import read_dataset  # noqa: E402

fmt = snakemake.params.fmt
out = snakemake.output.xyz if fmt == "xyz" else Path(snakemake.output.vtk) / "snapshot"
written = export(read_dataset(snakemake.input.run), out, fmt)
print(f"{snakemake.rule}: wrote {', '.join(map(str, written))}")

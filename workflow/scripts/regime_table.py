"""Rule regime_table: the regime study's runs, a row per run (crush.regime.run_table), and
per (N, P, rate) over the samples (crush.regime.cell_table: flatness in each window pair,
the rate spread at equal pressure, the inertial and load numbers), each with its units."""

from crush.job_start import start

start(snakemake)

from crush import regime  # noqa: E402
from crush.io import read_dataset, write_table  # noqa: E402

out, params = snakemake.output, snakemake.params
runs = regime.run_table([read_dataset(path) for path in snakemake.input.runs],
                        params.windows, params.F0_n)
cells = regime.cell_table(runs, len(params.windows))
write_table(runs, out.table, out.units, regime.RUN_UNITS, html=out.html)
write_table(cells, out.cells, out.cells_units, regime.CELL_UNITS)
print(f"{len(runs)} runs in {len(cells)} cells (N, P, rate); columns without units: "
      f"{[c for c in [*runs.columns, *cells.columns] if c not in regime.UNITS] or 'none'}")

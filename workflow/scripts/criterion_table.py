"""Rule criterion_table: the threshold (crush.analysis.threshold) of the collision grid
under both readings of eq. 1, the configured one and the other, one row per (reading, b),
its units, and the runs of both readings in one table (for fig3_criterion)."""

from crush.job_start import start

start(snakemake)

import pandas as pd  # noqa: E402

from crush.analysis import THRESHOLD_UNITS, UNITS, collision_table, reading_name, threshold  # noqa: E402
from crush.io import write_table  # noqa: E402

inp, params = snakemake.input, snakemake.params
tables, thresholds = [], []
for paths, spring_only in ((inp.runs, params.spring_only), (inp.other, not params.spring_only)):
    runs = collision_table(paths).assign(reading=reading_name(spring_only))
    tables.append(runs)
    thresholds.append(threshold(runs, params.u).assign(reading=reading_name(spring_only)))
out = pd.concat(thresholds, ignore_index=True)
out = out[["reading"] + [c for c in out.columns if c != "reading"]]
write_table(out, snakemake.output.table, snakemake.output.units, THRESHOLD_UNITS, "-",
            html=snakemake.output.html)
write_table(pd.concat(tables, ignore_index=True), snakemake.output.runs,
            snakemake.output.runs_units, UNITS, "-")
print(out[["reading", "b", "V_c", "V_c_err", "V_f", "V_c_energy_estimate"]].to_string())

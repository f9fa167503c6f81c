"""Rule threshold_n_table: the threshold against N (crush.analysis.threshold_n) from the
grid's runs at b (N = packing.N) and the threshold_n runs, its units, and the runs."""

from crush.job_start import start

start(snakemake)

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from crush.analysis import THRESHOLD_UNITS, UNITS, collision_table, threshold_n  # noqa: E402
from crush.io import write_table  # noqa: E402

inp, params = snakemake.input, snakemake.params
grid = pd.read_csv(inp.table)
runs = pd.concat([grid[np.isclose(grid["b"], params.b)], collision_table(inp.runs)],
                 ignore_index=True)
out = threshold_n(runs, params.u, params.b)
write_table(out, snakemake.output.table, snakemake.output.units, THRESHOLD_UNITS, "-",
            html=snakemake.output.html)
write_table(runs, snakemake.output.runs, snakemake.output.runs_units, UNITS, "-")
print(out[["N", "V_c", "V_c_err", "break_p", "V_f_text", "max_local_slope",
           "max_local_slope_err", "V_c_energy_estimate"]].to_string())

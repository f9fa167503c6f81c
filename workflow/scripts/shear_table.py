"""Rule shear_table: one row per shear run (crush.analysis.shear_table), and the columns'
units beside it."""

import os
import sys

os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)  # before numba is imported
sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)

import pandas as pd  # noqa: E402

from crush.analysis import SHEAR_UNITS, shear_table  # noqa: E402

table = shear_table(list(snakemake.input.runs))
table.to_csv(snakemake.output.table, index=False)
pd.DataFrame({"column": table.columns,
              "units": [SHEAR_UNITS.get(c, "") for c in table.columns]}).to_csv(
    snakemake.output.units, index=False)
print(f"{len(table)} runs, columns without units: "
      f"{[c for c in table.columns if c not in SHEAR_UNITS] or 'none'}")

"""Rule threshold_table: the breakage threshold V_c per impact parameter beside the energy
estimate (crush.analysis.threshold), and the columns' units beside it."""

from crush.script import start

start(snakemake)

import pandas as pd  # noqa: E402

from crush.analysis import THRESHOLD_UNITS, threshold  # noqa: E402

thresholds = threshold(pd.read_csv(snakemake.input.table), snakemake.params.u)
thresholds.to_csv(snakemake.output.table, index=False)
pd.DataFrame({"column": thresholds.columns,
              "units": [THRESHOLD_UNITS.get(c, "") for c in thresholds.columns]}).to_csv(
    snakemake.output.units, index=False)
print(thresholds.to_string())

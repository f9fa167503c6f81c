"""Rule threshold_table: the breakage threshold V_c and the fragmentation speed V_f per
impact parameter beside the energy estimate (crush.analysis.threshold), the exponent of
the fragment masses above V_f (crush.analysis.add_mass_exponents), and the columns' units
beside it."""

from crush.job_start import start

start(snakemake)

import pandas as pd  # noqa: E402

from crush.analysis import THRESHOLD_UNITS, add_mass_exponents, threshold  # noqa: E402
from crush.io import read_dataset, write_table  # noqa: E402

thresholds = threshold(pd.read_csv(snakemake.input.table), snakemake.params.u)
thresholds = add_mass_exponents(thresholds, [read_dataset(p) for p in snakemake.input.runs])
write_table(thresholds, snakemake.output.table, snakemake.output.units, THRESHOLD_UNITS,
            html=snakemake.output.html)
print(thresholds.to_string())

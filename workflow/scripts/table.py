"""Rules collision_table, shear_table and shear_flatness: one row per run
(crush.analysis.collision_table, shear_table) or per N, control and rate of the shear runs
(crush.sensitivity.flatness_table), and the columns' units beside it."""

from crush.job_start import start

start(snakemake)


from crush import analysis, sensitivity  # noqa: E402
from crush.io import read_dataset, write_table  # noqa: E402


def flatness_table(paths):
    return sensitivity.flatness_table([read_dataset(path) for path in paths],
                                      snakemake.params.windows)


make, units = {"collision_table": (analysis.collision_table, analysis.UNITS),
               "shear_table": (analysis.shear_table, analysis.SHEAR_UNITS),
               "shear_flatness": (flatness_table, sensitivity.FLATNESS_UNITS)}[snakemake.rule]
table = make(list(snakemake.input.runs))
write_table(table, snakemake.output.table, snakemake.output.units, units,
            html=snakemake.output.html)
print(f"{len(table)} rows, columns without units: "
      f"{[c for c in table.columns if c not in units] or 'none'}")

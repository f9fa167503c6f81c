"""Rules collision_table and shear_table: one row per run (crush.analysis.collision_table,
shear_table), and the columns' units beside it."""

from crush.script import start

start(snakemake)


from crush import analysis  # noqa: E402
from crush.io import write_table  # noqa: E402

make, units = {"collision_table": (analysis.collision_table, analysis.UNITS),
               "shear_table": (analysis.shear_table, analysis.SHEAR_UNITS)}[snakemake.rule]
table = make(list(snakemake.input.runs))
write_table(table, snakemake.output.table, snakemake.output.units, units)
print(f"{len(table)} runs, columns without units: "
      f"{[c for c in table.columns if c not in units] or 'none'}")

"""Rule sensitivity_table: one row per variant of the sensitivity study (crush.sensitivity):
the threshold's V_c and sharpness from its collisions, the shear's flatness, rate spread
and slow-rate breakage from its shear runs; the columns' units beside it."""

from crush.job_start import start

start(snakemake)

from crush import sensitivity  # noqa: E402
from crush.analysis import runs_by_rate  # noqa: E402
from crush.io import read_dataset, write_table  # noqa: E402

inp, params = snakemake.input, snakemake.params
rows = []
for k, (name, changes) in enumerate(params.variants.items()):
    collisions = list(inp.get(f"collision_{k}", []))
    by_rate = runs_by_rate(read_dataset(path) for path in inp.get(f"shear_{k}", []))
    print(f"{name}: {len(collisions)} collisions, {sum(map(len, by_rate.values()))} "
          f"shear runs ({sensitivity.describe(changes)})")
    rows.append(sensitivity.variant_row(name, changes, collisions, by_rate, params.u[name]))
table = sensitivity.sensitivity_table(rows)
write_table(table, snakemake.output.table, snakemake.output.units, sensitivity.UNITS, "-",
            html=snakemake.output.html)
print(table.to_string())

"""Rule bond: bonds between every pair with |r_ij| <= (1 + u) d_ij of a relaxed packing
(crush.packing.detect_bonds)."""

from crush.script import start

start(snakemake)

from crush.datasets import bonded_dataset, read_packing  # noqa: E402
from crush.io import read_dataset, write_dataset  # noqa: E402
from crush.packing import detect_bonds  # noqa: E402

config = snakemake.params.config
seed = int(snakemake.wildcards.seed)
u = config["packing"]["u"]
relaxed = read_dataset(snakemake.input.packing)
packing = read_packing(relaxed)

bi, bj, rest = detect_bonds(packing, u)
ds = bonded_dataset(packing, bi, bj, rest, u, float(relaxed["max_overlap"]))
write_dataset(ds, snakemake.output.particle, config, seed,
              f"bond: seed {seed}, bonds where |r_ij| <= (1 + {u:g}) d_ij",
              parents=[snakemake.input.packing])
print(f"N_bond/N = {float(ds.bonds_per_disc):.4f} ({bi.size} bonds, N = {packing.n})")

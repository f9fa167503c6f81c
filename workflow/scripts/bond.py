"""Rule bond: bonds between every pair with |r_ij| <= (1 + u) d_ij of a relaxed packing
(crush.packing.detect_bonds)."""

from crush.job_start import start

start(snakemake)

from crush.datasets import bonded_dataset, read_packing  # noqa: E402
from crush.io import read_dataset, write_dataset  # noqa: E402
from crush.packing import detect_bonds  # noqa: E402

config = snakemake.params.config
seed = int(snakemake.wildcards.seed)
u, rest_length = config["packing"]["u"], config["packing"]["rest_length"]
relaxed = read_dataset(snakemake.input.packing)
packing = read_packing(relaxed)

bi, bj, rest = detect_bonds(packing, u, rest_length)
ds = bonded_dataset(packing, bi, bj, rest, u, float(relaxed["max_overlap"]), rest_length)
write_dataset(ds, snakemake.output.particle, config, seed,
              f"bond: seed {seed}, bonds where |r_ij| <= (1 + {u:g}) d_ij, rest length "
              f"{rest_length}",
              parents=[snakemake.input.packing])
print(f"N_bond/N = {float(ds.bonds_per_disc):.4f} ({bi.size} bonds, N = {packing.n})")

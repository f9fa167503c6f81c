"""Rule grain: one crushable particle of N discs for the shear runs, the whole factory in
one job (crush.packing.bonded_particle: place, relax, bonds; the same functions as the
place/relax/bond rules of the collisions)."""

from crush.job_start import start

start(snakemake)

from crush.datasets import bonded_dataset  # noqa: E402
from crush.io import write_dataset  # noqa: E402
from crush.packing import bonded_particle  # noqa: E402

config = snakemake.params.config
seed = int(snakemake.wildcards.seed)
N, phi, u, rest_length = (config["packing"][k] for k in ("N", "phi", "u", "rest_length"))

packing, (bi, bj, rest), info = bonded_particle(N, seed, phi, u, verbose=True,
                                                rest_length=rest_length)
ds = bonded_dataset(packing, bi, bj, rest, u, info["max_overlap"], rest_length)
write_dataset(ds, snakemake.output.particle, config, seed,
              f"grain: seed {seed}, N = {N}: place, relax (FIRE), bonds where "
              f"|r_ij| <= (1 + {u:g}) d_ij, rest length {rest_length}")
print(f"N = {N}, D = {packing.D:.6g} d, N_bond/N = {float(ds.bonds_per_disc):.4f}, "
      f"largest overlap {info['max_overlap']:.3g} d, {info['wall_time_s']:.1f} s")

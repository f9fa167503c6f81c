"""Rule place: N discs at random in the circle of diameter D (crush.packing.place)."""

from crush.job_start import start

start(snakemake)

from crush.datasets import packing_dataset  # noqa: E402
from crush.io import write_dataset  # noqa: E402
from crush.packing import place  # noqa: E402

config = snakemake.params.config
seed = int(snakemake.wildcards.seed)
N, phi = config["packing"]["N"], config["packing"]["phi"]

placed = place(N, seed, phi)
write_dataset(packing_dataset(placed, "placement"), snakemake.output.packing, config, seed,
              f"place: seed {seed}, {N} discs at random in the circle of diameter D "
              f"(phi = {phi:g})")
print(f"placed N = {placed.n} discs, D = {placed.D:.6g} d, seed {seed}")

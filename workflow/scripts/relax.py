"""Rule relax: inflate and relax a placement inside its wall (crush.packing.relax); a
packing that does not reach the overlap tolerance fails with PackingError."""

from crush.job_start import start

start(snakemake)

from crush.datasets import packing_dataset, read_packing  # noqa: E402
from crush.io import read_dataset, write_dataset  # noqa: E402
from crush.packing import relax  # noqa: E402

seed = int(snakemake.wildcards.seed)
placed = read_packing(read_dataset(snakemake.input.packing))

relaxed, info = relax(placed, verbose=True)
write_dataset(packing_dataset(relaxed, "relaxed packing", info), snakemake.output.packing,
              snakemake.params.config, seed,
              f"relax: seed {seed}, staged inflation, FIRE inside the circular wall",
              parents=[snakemake.input.packing])
print(f"relaxed in {sum(info['fire_steps'])} FIRE steps ({info['wall_time_s']:.1f} s), "
      f"largest overlap {info['max_overlap']:.3g} d")

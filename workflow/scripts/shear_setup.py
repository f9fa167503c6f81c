"""Rule shear_setup: M crushable particles pressed in the periodic box to shear.pressure
and settled until at rest: the setup job (crush.jobs.setup), placement seed the sample."""

from crush.job_start import start

start(snakemake)

from crush import jobs  # noqa: E402
from crush.plan import SETUP_KEYS  # noqa: E402

params = snakemake.params
jobs.setup(snakemake.input.particles, snakemake.output.setup, params.physics,
           {key: params.shear[key] for key in SETUP_KEYS}, int(snakemake.wildcards.sample),
           seeds=params.seeds, step=snakemake.rule)

"""Rule collide (and the rules that use it: collide_n, collide_dt, sens_collide, ...): one
two-body collision job (crush.jobs.collide) of the bonded particles A (seed 2s) and B (seed
2s + 1) at speed V and impact parameter b, checkpointed every collision.checkpoint_minutes
of wall time to results/checkpoints/ (the output's path there); a run started again after
an interruption resumes there and ends bitwise as if it had not stopped. The checkpoint is
removed once the output is written; the state at the end is kept (output end), from which
`crush collide --restart` extends a run cut at its t_max."""

from crush.job_start import start

start(snakemake)

import numba  # noqa: E402

from crush import jobs  # noqa: E402
from crush.io import checkpoint_path  # noqa: E402

params = snakemake.params
print(f"{snakemake.rule}: threads {snakemake.threads}, numba threads {numba.get_num_threads()}")
jobs.collide(
    snakemake.input.a, snakemake.input.b, snakemake.output.run, params.physics,
    params.collision, params.run, end=snakemake.output.end,
    checkpoint=checkpoint_path(snakemake.output.run),
    # not a param: it has no effect on results
    checkpoint_minutes=snakemake.config["collision"]["checkpoint_minutes"],
    packing=params.packing, step=snakemake.rule)

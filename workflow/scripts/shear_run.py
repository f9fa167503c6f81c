"""Rule shear_run: one Lees-Edwards shear run job of a setup at gamma_dot (crush.jobs.shear),
checkpointed every shear.checkpoint_minutes of wall time to results/checkpoints/ (the
output's path there); a run started again after an interruption resumes there and ends
bitwise as if it had not stopped. The checkpoint is removed once the output is written; the
state at the end is kept (output end), from which `crush shear --restart` extends the run to
a larger strain, bitwise as if it had been made to it at once. A pressure-controlled run
with shear.pressure_target volume_runs holds the P_yy of its volume-controlled partners
(input volume_runs; crush.shear.matched_pressure) instead of shear.pressure. Rule shear_head
makes a volume-controlled run's first strain with this script (no input volume_runs, no
input head); a volume-controlled run with input head extends that head's end state, bitwise
the run made at once (crush.plan.head_strain)."""

from crush.job_start import start

start(snakemake, mode="a")

import numba  # noqa: E402

from crush import jobs  # noqa: E402
from crush.io import checkpoint_path  # noqa: E402


def inputs(name):
    """The rule's input files under ``name``, as a list (empty where it has none)."""
    files = snakemake.input.get(name, [])
    return [files] if isinstance(files, str) else list(files)


params = snakemake.params
print(f"{snakemake.rule}: threads {snakemake.threads}, numba threads {numba.get_num_threads()}")
head = inputs("head")  # this run's head: its end state, which the run extends
jobs.shear(
    snakemake.input.setup, snakemake.output.run, params.physics, params.run,
    end=snakemake.output.end, checkpoint=checkpoint_path(snakemake.output.run),
    # not a param: it has no effect on results
    checkpoint_minutes=snakemake.config["shear"]["checkpoint_minutes"],
    restart=head[0] if head else None, volume_runs=inputs("volume_runs"),
    parents=inputs("head_run"), step=snakemake.rule)

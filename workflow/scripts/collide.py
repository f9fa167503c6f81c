"""Rule collide (and the rules that use it: collide_n, collide_dt, sens_collide, ...): one
two-body collision (crush.collision.run_collision) of the bonded particles A (seed 2s) and
B (seed 2s + 1) at speed V and impact parameter b, checkpointed every
collision.checkpoint_minutes of wall time to results/checkpoints/ (the output's path
there); a run started again after an interruption resumes there and ends bitwise as if
it had not stopped. The checkpoint is removed once the output is written; the state at the
end is kept (output end, the checkpoint format), from which `crush collide --restart`
extends a run cut at its t_max."""

import sys

from crush.script import start

start(snakemake)

import numba  # noqa: E402

from crush.collision import extension_key, run_collision, run_times  # noqa: E402
from crush.datasets import read_bonds, read_packing  # noqa: E402
from crush.io import (  # noqa: E402
    checkpoint_key,
    checkpoint_path,
    discard_checkpoint,
    read_dataset,
    run_checkpointed,
    write_checkpoint,
    write_dataset,
)
from crush.params import ContactLaw  # noqa: E402
from crush.progress import Progress  # noqa: E402

params = snakemake.params
coll, run = params.collision, params.run
V, b, s = run["V"], run["b"], run["sample"]
law = ContactLaw(**params.physics)

a, b_ds = read_dataset(snakemake.input.a), read_dataset(snakemake.input.b)
pa, pb = read_packing(a), read_packing(b_ds)
D = 0.5 * (pa.D + pb.D)
t_max, quiet, snapshot_times = run_times(D, V, coll["t_max_D_over_V"], coll["quiet_D_over_V"],
                                         coll["quiet_min"], run["snapshots_d_over_V"])
print(f"collide: N = {pa.n}, V = {V:g}, b = {b:g} D, sample {s} (seeds {run['seed_a']}, "
      f"{run['seed_b']}), D = {D:.4g} d, dt = {coll['dt']:g}, t_max = {t_max:.6g}, "
      f"end window = {quiet:.4g}, snapshots at {snapshot_times}; threads {snakemake.threads}, "
      f"numba threads {numba.get_num_threads()}")

progress = Progress(t_max, coll["dt"], label=f"V={V:g} b={b:g} s={s}", stream=sys.stderr,
                    every_s=30.0, may_end_early=True)  # it ends once settled or separated
checkpoint = checkpoint_path(snakemake.output.run)
minutes = snakemake.config["collision"]["checkpoint_minutes"]  # not a param: no effect on results
ends = []  # the state at the run's end, kept to extend it (crush collide --restart)
ds, resumed = run_checkpointed(
    run_collision, checkpoint,
    checkpoint_key([snakemake.input.a, snakemake.input.b], physics=params.physics,
                   packing=params.packing, collision=coll, run=run),
    60.0 * minutes, pa=pa, bonds_a=read_bonds(a), pb=pb, bonds_b=read_bonds(b_ds), V=V, b=b,
    law=law, dt=coll["dt"], t_max=t_max, sample_dt=coll["sample_dt"],
    snapshot_times=snapshot_times, quiet=quiet, settle_tol=coll["settle_tolerance"],
    gap=coll["gap"], progress=progress, at_end=ends.append)
write_checkpoint(snakemake.output.end, ends[0], extension_key(
    law, V, b, coll["dt"], coll["sample_dt"], quiet, coll["settle_tolerance"], coll["gap"],
    [snakemake.input.a, snakemake.input.b]))
ds.attrs.update(sample=s, seed_a=run["seed_a"], seed_b=run["seed_b"])
config = {"physics": params.physics, "packing": params.packing,
          "collision": {**coll, "V": V, "b": b, "sample": s}}
write_dataset(ds, snakemake.output.run, config, run["seed_a"],
              f"collide: V = {V:g}, b = {b:g} D, sample {s} (A: seed {run['seed_a']}, "
              f"B: seed {run['seed_b']})" + (" (resumed from a checkpoint)" if resumed else ""),
              parents=[snakemake.input.a, snakemake.input.b])
discard_checkpoint(checkpoint)
print(f"broken fraction {float(ds.broken_fraction):.4f}, e = {float(ds.e):.4g}, "
      f"e~ = {float(ds.e_tilde):.4g}, ended: {ds.end_reason.item()} at t = {float(ds.t[-1]):.6g}")

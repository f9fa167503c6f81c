"""Rule shear_run: one Lees-Edwards shear run of a setup at gamma_dot (crush.shear.run_shear),
checkpointed every shear.checkpoint_minutes of wall time to params.checkpoint; a run
started again after an interruption resumes there and ends bitwise as if it had not
stopped. The checkpoint is removed once the output is written."""

import os
import sys

os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)  # before numba is imported
sys.stdout = sys.stderr = open(snakemake.log[0], "a", buffering=1)

import hashlib  # noqa: E402

import numba  # noqa: E402

from crush import shear  # noqa: E402
from crush.datasets import read_shear_setup  # noqa: E402
from crush.io import config_from_attrs, git_commit, read_dataset, write_dataset  # noqa: E402
from crush.params import ContactLaw  # noqa: E402
from crush.progress import Progress  # noqa: E402

params = snakemake.params
run = params.run
rate, sample = run["gamma_dot"], run["sample"]
setup = read_dataset(snakemake.input.setup)
discs, bonds, springs, side = read_shear_setup(setup)

with open(snakemake.input.setup, "rb") as fh:
    setup_hash = hashlib.sha256(fh.read()).hexdigest()
key = {"setup_sha256": setup_hash, "physics": params.physics, "run": run,
       "code": git_commit()}
ckpt = params.checkpoint
os.makedirs(os.path.dirname(ckpt), exist_ok=True)
state, why = shear.read_checkpoint(ckpt, key)
t_end = run["strain_end"] / rate
print(f"shear_run: N = {run['N']}, gamma_dot = 10^{run['rate_log10']:g} = {rate:.6g}, sample "
      f"{sample}, L = {side:.6g} d, dt = {run['dt']:g}, to strain {run['strain_end']:g} "
      f"(t = {t_end:.6g}); threads {snakemake.threads}, numba threads {numba.get_num_threads()}; "
      f"{why}")

minutes = snakemake.config["shear"]["checkpoint_minutes"]  # not a param: no effect on results


def checkpoint(st):
    shear.write_checkpoint(ckpt, st, key)
    print(f"checkpoint at t = {st['sim']['t']:.6g} -> {ckpt}")


progress = Progress(t_end, run["dt"], label=f"rate=1e{run['rate_log10']:g} s={sample}",
                    stream=sys.stderr, every_s=30.0)
ds = shear.run_shear(discs, bonds, side, rate, run["strain_end"],
                     law=ContactLaw(**params.physics), dt=run["dt"],
                     sample_strain=run["sample_strain"],
                     snapshot_strains=run["snapshot_strains"], springs=springs, restart=state,
                     checkpoint=checkpoint, checkpoint_every_s=60.0 * minutes,
                     progress=progress)
for k in ("phi_M", "P_settled", "bonds_initial", "bonds_after_setup"):
    ds[k] = setup[k]
ds.attrs.update(sample=sample, rate_log10=run["rate_log10"])
config = {"physics": params.physics, "packing": {"N": run["N"]},
          "shear": {**config_from_attrs(setup.attrs)["shear"], **run}}  # setup's, then run's
write_dataset(ds, snakemake.output.run, config, sample,
              f"shear_run: gamma_dot = 10^{run['rate_log10']:g}, sample {sample}, to strain "
              f"{run['strain_end']:g}" + (" (resumed from a checkpoint)" if state else ""),
              parents=[snakemake.input.setup])
if os.path.exists(ckpt):
    os.remove(ckpt)
print(f"N_bond {int(ds.n_bond[0])} -> {int(ds.n_bond[-1])}, <k> {float(ds.k_mean[0]):.4g} -> "
      f"{float(ds.k_mean[-1]):.4g}, mean P_xy {float(ds.P_xy[1:].mean()):.4g} k_n")

"""Rule shear_run: one Lees-Edwards shear run of a setup at gamma_dot (crush.shear.run_shear),
checkpointed every shear.checkpoint_minutes of wall time to params.checkpoint; a run
started again after an interruption resumes there and ends bitwise as if it had not
stopped. The checkpoint is removed once the output is written; the state at the end is
kept (output end, the checkpoint format), from which `crush shear --restart` extends the
run to a larger strain, bitwise as if it had been made to it at once. A pressure-controlled run
with shear.pressure_target volume_runs holds the P_yy of its volume-controlled partners
(input volume_runs; crush.shear.matched_pressure) instead of shear.pressure. Rule
shear_head makes a volume-controlled run's first strain with this script (no input
volume_runs, no input head); a volume-controlled run with input head extends that head's
end state, bitwise the run made at once (crush.plan.head_strain)."""

import sys

from crush.script import start

start(snakemake, mode="a")

import numba  # noqa: E402

from crush import shear  # noqa: E402
from crush.barostat import Barostat  # noqa: E402
from crush.datasets import read_shear_particle, read_shear_setup, variable  # noqa: E402
from crush.io import (  # noqa: E402
    checkpoint_key,
    config_from_attrs,
    discard_checkpoint,
    read_checkpoint,
    read_dataset,
    run_checkpointed,
    write_checkpoint,
    write_dataset,
)
from crush.params import ContactLaw  # noqa: E402
from crush.progress import Progress  # noqa: E402


def inputs(name):
    """The rule's input files under ``name``, as a list (empty where it has none)."""
    files = snakemake.input.get(name, [])
    return [files] if isinstance(files, str) else list(files)


params = snakemake.params
run = params.run
rate, sample = run["gamma_dot"], run["sample"]
setup = read_dataset(snakemake.input.setup)
discs, bonds, springs, side = read_shear_setup(setup)
schedule = shear.RateSchedule.for_run(rate, run["dt"], run["ramp_strain"])
t_end = schedule.steps_to(run["strain_end"]) * run["dt"]
start = (f"rate ramped from gamma_dot/{schedule.pieces} over t = "
         f"{schedule.ramp_steps * run['dt']:g}" if schedule.ramped
         else "impulsive start")
print(f"{snakemake.rule}: N = {run['N']}, {run['control']} control, gamma_dot = "
      f"10^{run['rate_log10']:g} = {rate:.6g}, sample {sample}, L = {side:.6g} d, dt = "
      f"{run['dt']:g}, to strain {run['strain_end']:g} (t = {t_end:.6g}), {start}; threads "
      f"{snakemake.threads}, numba threads {numba.get_num_threads()}")

law = ContactLaw(**params.physics)
barostat = None
matched = None  # (P_yy, error) [k_n] of the volume-controlled runs this run is matched to


volume_runs = inputs("volume_runs")
head, head_runs = inputs("head"), inputs("head_run")  # this run's head: its end state, run
if run["control"] == "pressure" and run["pressure_target"] == "volume_runs":
    runs = [read_dataset(path) for path in volume_runs]
    P_yy, P_err = matched = shear.matched_pressure(runs, run["pressure_window"])
    run = {**run, "pressure": P_yy}  # the run's key and its recorded config say so
    print(f"P_yy target: {P_yy:.6g} +- {P_err:.2g} k_n, the mean over the {len(runs)} "
          "volume-controlled runs at this N and rate of their P_yy over strain "
          f"{run['pressure_window'][0]:g}-{run['pressure_window'][1]:g}")
if run["control"] == "pressure":
    # the box height changes no faster than the shear
    barostat = Barostat.for_run(run["pressure"], run["barostat_time"], rate,
                                run["barostat_modulus"], run["dt"])
    print(f"pressure control: P_yy -> {run['pressure']:g} k_n, tau_p = "
          f"{run['barostat_time']:g}, K = {run['barostat_modulus']:g} k_n, box updated every "
          f"{barostat.every} steps")
key = shear.extension_key(law, run["rate_log10"], run["dt"], run["sample_strain"], barostat,
                          run["ramp_strain"])
head_state = None
if head:
    head_state, why = read_checkpoint(head[0], key, set_aside=False)
    if head_state is None:
        raise ValueError(f"shear_run: the head {head[0]} cannot be extended: {why} (its code, "
                         "rate, time step, sampling, control and start must be this run's; "
                         "make the head again: --forcerun shear_head)")
    print(f"extending the head {head[0]} (strain "
          f"{schedule.strain(head_state['sim']['steps']):g}) to strain {run['strain_end']:g}")
minutes = snakemake.config["shear"]["checkpoint_minutes"]  # not a param: no effect on results
progress = Progress(t_end, run["dt"], label=f"rate=1e{run['rate_log10']:g} s={sample}",
                    stream=sys.stderr, every_s=30.0,
                    measure=("strain", "", lambda t: schedule.strain(round(t / run["dt"]))))
ends = []  # the state at the run's end, kept to extend it (crush shear --restart)
ds, resumed = run_checkpointed(
    shear.run_shear, params.checkpoint,
    checkpoint_key([snakemake.input.setup, *head, *volume_runs], physics=params.physics,
                   run=run),
    60.0 * minutes, start=head_state, discs=discs, bonds=bonds, side=side, rate=rate,
    strain_end=run["strain_end"], law=law, dt=run["dt"],
    sample_strain=run["sample_strain"], snapshot_strains=run["snapshot_strains"],
    springs=springs, barostat=barostat, particle=read_shear_particle(setup),
    ramp_strain=run["ramp_strain"], progress=progress, at_end=ends.append)
write_checkpoint(snakemake.output.end, ends[0], key)
shear.carry_setup(ds, setup)
if matched is not None:
    ds["P_target_err"] = variable(
        (), matched[1], "k_n", "error of P_target, the mean P_yy of the volume-controlled "
        f"runs over strain {run['pressure_window'][0]:g}-{run['pressure_window'][1]:g}")
ds.attrs.update(sample=sample, rate_log10=run["rate_log10"])
config = {"physics": params.physics, "packing": {"N": run["N"]},
          "shear": {**config_from_attrs(setup.attrs)["shear"], **run}}  # setup's, then run's
how = ((f" (extended from its head {head[0]})" if head else "")
       + (" (resumed from a checkpoint)" if resumed else ""))
write_dataset(ds, snakemake.output.run, config, sample,
              f"{snakemake.rule}: gamma_dot = 10^{run['rate_log10']:g}, sample {sample}, to "
              f"strain {run['strain_end']:g}{how}",
              parents=[snakemake.input.setup, *head_runs, *volume_runs])
discard_checkpoint(params.checkpoint)
print(f"N_bond {int(ds.n_bond[0])} -> {int(ds.n_bond[-1])}, <k> {float(ds.k_mean[0]):.4g} -> "
      f"{float(ds.k_mean[-1]):.4g}, mean shear stress {float(ds.shear_stress[1:].mean()):.4g} "
      f"k_n, L_y {float(ds.L_y[0]):.5g} -> {float(ds.L_y[-1]):.5g} d")

"""One job per experiment: read the inputs, run with checkpoints, write the output with its
provenance and the end state that extends it. The workflow's scripts (``workflow/scripts/``)
and the command line (``crush collide``, ``crush setup``, ``crush shear``) call these, so a
run made either way with the same inputs and settings is the same run, bit for bit.

A job takes the configuration's sections as the workflow holds them (``physics``, and
``collision`` or the shear run's settings), the input and output paths, and optionally

* ``checkpoint``: a file the run saves its state to every ``checkpoint_minutes`` of wall
  time and resumes from when it is started again (bitwise as if it had not stopped); it is
  removed once the output is written;
* ``restart``: the end state of a shorter run of the same settings (``end`` of an earlier
  job), which the run extends to its own end, bitwise as one run made to it at once;
* ``end``: where to write the run's end state, for a later ``restart``.
"""

import sys
import time

from .io import (
    checkpoint_key,
    discard_checkpoint,
    read_checkpoint,
    read_dataset,
    run_checkpointed,
    write_checkpoint,
    write_dataset,
)
from .params import ContactLaw
from .progress import Progress

#: a job's progress line, at most every this many seconds of wall time
PROGRESS_EVERY_S = 30.0


class RestartError(ValueError):
    """The end state given to extend is not one of this run's."""


def _extended(path, key, must_match):
    """The end state at ``path`` (None without one) of a run of ``key``, or a
    ``RestartError`` naming what must be the run's (``must_match``)."""
    if path is None:
        return None
    state, why = read_checkpoint(path, key, set_aside=False)
    if state is None:
        raise RestartError(f"{path}: {why} ({must_match} must be the run's)")
    return state


def _run(run, args, checkpoint, minutes, key_inputs, key, start):
    """``run(**args)``, checkpointed to ``checkpoint`` (if given) every ``minutes`` and
    resumed there, else from ``start``; ``(dataset, resumed)``."""
    if checkpoint is None:
        return run(**args, restart=start), False
    return run_checkpointed(run, checkpoint, checkpoint_key(key_inputs, **key), 60.0 * minutes,
                            start=start, **args)


def collide(particle_a, particle_b, output, physics, collision, run, *, end=None,
            checkpoint=None, checkpoint_minutes=10.0, restart=None, packing=None,
            step="collide", log=print):
    """One two-body collision (``crush.collision.run_collision``) of the bonded particles in
    the files ``particle_a`` and ``particle_b``, written to ``output``.

    ``physics``: the contact law's keys (config section ``physics``); ``collision``: the
    collision section's run keys (``dt``, ``t_max_D_over_V``, ``sample_dt``,
    ``quiet_D_over_V``, ``quiet_min``, ``settle_tolerance``, ``gap``); ``run``: ``V``
    [d sqrt(k_n/m)], ``b`` [D] and, where known, ``sample``, ``seed_a``, ``seed_b`` and
    ``snapshots_d_over_V`` (times [d/V]). ``packing`` (the section the particles were made
    with), where known, is recorded and keys the checkpoint. ``step`` names the job in the
    output's history. Returns the dataset.
    """
    from .collision import extension_key, run_collision, run_times
    from .datasets import read_bonds, read_packing

    law = ContactLaw(**physics)
    V, b = run["V"], run["b"]
    a, b_ds = read_dataset(particle_a), read_dataset(particle_b)
    pa, pb = read_packing(a), read_packing(b_ds)
    D = 0.5 * (pa.D + pb.D)
    dt = collision["dt"]
    t_max, quiet, snapshot_times = run_times(
        D, V, collision["t_max_D_over_V"], collision["quiet_D_over_V"], collision["quiet_min"],
        run.get("snapshots_d_over_V", ()))
    sample = run.get("sample")
    log(f"{step}: N = {pa.n} + {pb.n} discs, V = {V:g} d sqrt(k_n/m), b = {b:g} D"
        + (f", sample {sample} (seeds {run['seed_a']}, {run['seed_b']})"
           if sample is not None else "")
        + f", D = {D:.4g} d, dt = {dt:g} sqrt(m/k_n), t_max = {t_max:.6g} sqrt(m/k_n), end "
        f"window = {quiet:.4g} sqrt(m/k_n), snapshots at {snapshot_times} sqrt(m/k_n)")
    ext_key = extension_key(law, V, b, dt, collision["sample_dt"], quiet,
                            collision["settle_tolerance"], collision["gap"],
                            [particle_a, particle_b])
    start = _extended(restart, ext_key, "the particles, law, V, b, dt, sampling and end window")
    label = f"V={V:g} b={b:g}" + (f" s={sample}" if sample is not None else "")
    progress = Progress(t_max, dt, label=label, stream=sys.stderr, every_s=PROGRESS_EVERY_S,
                        may_end_early=True)  # it ends once settled or separated
    ends = []
    args = dict(pa=pa, bonds_a=read_bonds(a), pb=pb, bonds_b=read_bonds(b_ds), V=V, b=b,
                law=law, dt=dt, t_max=t_max, sample_dt=collision["sample_dt"],
                snapshot_times=snapshot_times, quiet=quiet,
                settle_tol=collision["settle_tolerance"], gap=collision["gap"],
                progress=progress, at_end=ends.append)
    made = {"physics": physics, **({"packing": packing} if packing is not None else {})}
    key = {**made, "collision": collision, "run": run}
    ds, resumed = _run(run_collision, args, checkpoint, checkpoint_minutes,
                       [particle_a, particle_b], key, start)
    if end is not None:
        write_checkpoint(end, ends[0], ext_key)
    if sample is not None:
        ds.attrs.update(sample=sample, seed_a=run["seed_a"], seed_b=run["seed_b"])
    config = {**made, "collision": {**collision, "V": V, "b": b,
                                    **({"sample": sample} if sample is not None else {})}}
    what = (f"{step}: V = {V:g}, b = {b:g} D"
            + (f", sample {sample} (A: seed {run['seed_a']}, B: seed {run['seed_b']})"
               if sample is not None else f" ({particle_a}, {particle_b})")
            + (f" (extended from {restart})" if restart is not None else "")
            + (" (resumed from a checkpoint)" if resumed else ""))
    write_dataset(ds, output, config, run.get("seed_a"), what,
                  parents=[particle_a, particle_b])
    if checkpoint is not None:
        discard_checkpoint(checkpoint)
    log(f"broken fraction {float(ds.broken_fraction):.4f}, e = {float(ds.e):.4g}, "
        f"e~ = {float(ds.e_tilde):.4g}, ended: {ds.end_reason.item()} at t = "
        f"{float(ds.t[-1]):.6g} sqrt(m/k_n)")
    return ds


def shear(setup_path, output, physics, run, *, end=None, checkpoint=None,
          checkpoint_minutes=10.0, restart=None, volume_runs=(), parents=(), step="shear",
          log=print):
    """One Lees-Edwards shear run (``crush.shear.run_shear``) of the setup in the file
    ``setup_path``, written to ``output``.

    ``physics``: the contact law's keys; ``run``: the run's settings as the workflow holds
    them: ``rate_log10`` (log10 of gamma_dot* [sqrt(k_n/m)]), ``control`` (``volume`` or
    ``pressure``), ``strain_end``, ``dt``, ``sample_strain``, ``snapshot_strains``,
    ``ramp_strain`` and, where known, ``sample`` and ``N``; a pressure-controlled run adds
    ``pressure`` [k_n] (None: the setup's own P_target), ``barostat_time`` and
    ``barostat_modulus``, and ``pressure_target`` = ``volume_runs`` with ``pressure_window``
    to hold the mean P_yy of the volume-controlled runs in the files ``volume_runs`` over
    that strain window (``crush.shear.matched_pressure``). ``restart``: an end state this
    run extends (a volume-controlled run's head); ``parents``: further inputs for the
    history (the head's run file). Returns the dataset.
    """
    from . import shear as sh
    from .barostat import Barostat
    from .datasets import read_shear_particle, read_shear_setup, variable
    from .io import config_from_attrs

    law = ContactLaw(**physics)
    setup = read_dataset(setup_path)
    discs, bonds, springs, side = read_shear_setup(setup)
    rate, dt, sample = 10.0 ** run["rate_log10"], run["dt"], run.get("sample")
    schedule = sh.RateSchedule.for_run(rate, dt, run["ramp_strain"])
    t_end = schedule.steps_to(run["strain_end"]) * dt
    start = (f"rate ramped from gamma_dot/{schedule.pieces} over t = "
             f"{schedule.ramp_steps * dt:g} sqrt(m/k_n)" if schedule.ramped
             else "impulsive start")
    log(f"{step}: {int(discs.body.max()) + 1} particles, {run['control']} control, gamma_dot = "
        f"10^{run['rate_log10']:g} = {rate:.6g} sqrt(k_n/m)"
        + (f", sample {sample}" if sample is not None else "")
        + f", L = {side:.6g} d, dt = {dt:g} sqrt(m/k_n), to strain {run['strain_end']:g} "
        f"(t = {t_end:.6g} sqrt(m/k_n)), {start}")
    matched = None  # (P_yy, error) [k_n] of the volume-controlled runs this run holds
    barostat = None
    if run["control"] == "pressure":
        if run.get("pressure_target") == "volume_runs":
            runs = [read_dataset(path) for path in volume_runs]
            matched = sh.matched_pressure(runs, run["pressure_window"])
            run = {**run, "pressure": matched[0]}  # the run's key and config say so
            log(f"P_yy target: {matched[0]:.6g} +- {matched[1]:.2g} k_n, the mean over the "
                f"{len(runs)} volume-controlled runs at this N and rate of their P_yy over "
                f"strain {run['pressure_window'][0]:g}-{run['pressure_window'][1]:g}")
        elif run.get("pressure") is None:
            run = {**run, "pressure": float(setup.P_target)}
        # the box height changes no faster than the shear
        barostat = Barostat.for_run(run["pressure"], run["barostat_time"], rate,
                                    run["barostat_modulus"], dt)
        log(f"pressure control: P_yy -> {run['pressure']:g} k_n, tau_p = "
            f"{run['barostat_time']:g} sqrt(m/k_n), K = {run['barostat_modulus']:g} k_n, box "
            f"updated every {barostat.every} steps")
    ext_key = sh.extension_key(law, run["rate_log10"], dt, run["sample_strain"], barostat,
                               run["ramp_strain"])
    begin = _extended(restart, ext_key, "the code, law, rate, time step, sampling, control, "
                      "pressure and start")
    if begin is not None:
        log(f"extending {restart} (strain {schedule.strain(begin['sim']['steps']):g}) to "
            f"strain {run['strain_end']:g}")
    label = f"rate=1e{run['rate_log10']:g}" + (f" s={sample}" if sample is not None else "")
    progress = Progress(t_end, dt, label=label, stream=sys.stderr, every_s=PROGRESS_EVERY_S,
                        measure=("strain", "", lambda t: schedule.strain(round(t / dt))))
    ends = []
    args = dict(discs=discs, bonds=bonds, side=side, rate=rate, strain_end=run["strain_end"],
                law=law, dt=dt, sample_strain=run["sample_strain"],
                snapshot_strains=run["snapshot_strains"], springs=springs, barostat=barostat,
                particle=read_shear_particle(setup), ramp_strain=run["ramp_strain"],
                progress=progress, at_end=ends.append)
    inputs = [setup_path, *([restart] if restart is not None else []), *volume_runs]
    ds, resumed = _run(sh.run_shear, args, checkpoint, checkpoint_minutes, inputs,
                       {"physics": physics, "run": run}, begin)
    if end is not None:
        write_checkpoint(end, ends[0], ext_key)
    sh.carry_setup(ds, setup)
    if matched is not None:
        ds["P_target_err"] = variable(
            (), matched[1], "k_n", "error of P_target, the mean P_yy of the volume-controlled "
            f"runs over strain {run['pressure_window'][0]:g}-{run['pressure_window'][1]:g}")
    ds.attrs.update(sample=0 if sample is None else sample, rate_log10=run["rate_log10"])
    config = {"physics": physics, **({"packing": {"N": run["N"]}} if "N" in run else {}),
              "shear": {**config_from_attrs(setup.attrs).get("shear", {}), **run}}
    what = (f"{step}: gamma_dot = 10^{run['rate_log10']:g}, {run['control']} control"
            + (f", sample {sample}" if sample is not None else f" ({setup_path})")
            + f", to strain {run['strain_end']:g}"
            + (f" (extended from {restart})" if restart is not None else "")
            + (" (resumed from a checkpoint)" if resumed else ""))
    write_dataset(ds, output, config, sample, what,
                  parents=[setup_path, *parents, *volume_runs])
    if checkpoint is not None:
        discard_checkpoint(checkpoint)
    log(f"N_bond {int(ds.n_bond[0])} -> {int(ds.n_bond[-1])}, <k> {float(ds.k_mean[0]):.4g} "
        f"-> {float(ds.k_mean[-1]):.4g}, mean shear stress "
        f"{float(ds.shear_stress[1:].mean()):.4g} k_n, P {float(ds.P[1:].mean()):.4g} k_n, "
        f"L_y {float(ds.L_y[0]):.5g} -> {float(ds.L_y[-1]):.5g} d")
    return ds


def setup(particles, output, physics, settings, seed, *, seeds=None, step="setup",
          log=print):
    """The shear setup (``crush.shear.setup``): the bonded particles in the files
    ``particles`` placed at random in a periodic box (placement seed ``seed``) at the
    fraction ``phi_start``, pressed to ``pressure`` [k_n] and settled until at rest, written
    to ``output``. ``settings``: the shear section's ``plan.SETUP_KEYS``; ``seeds``, where
    known, the particles' own seeds (recorded). Returns the dataset."""
    from . import shear as sh
    from .datasets import read_bonds, read_packing, shear_setup_dataset

    grains = []
    for path in particles:
        ds = read_dataset(path)
        grains.append((read_packing(ds), read_bonds(ds)))
    sizes = sorted({p.n for p, _ in grains})
    log(f"{step}: {len(grains)} particles of N = {', '.join(map(str, sizes))}, placement seed "
        f"{seed}, pressed to P = {settings['pressure']:g} k_n from phi_M = "
        f"{settings['phi_start']:g} at {settings['compress_speed']:g} d sqrt(k_n/m), settled "
        f"over windows of {settings['settle_window']:g} sqrt(m/k_n)")
    last = [0.0]

    def progress(phi_M, n_bond, P):
        if time.perf_counter() - last[0] > PROGRESS_EVERY_S:
            last[0] = time.perf_counter()
            log(f"{time.strftime('%H:%M:%S')} compression: phi_M = {phi_M:.4f}, N_bond = "
                f"{n_bond}, P = {P:.3g} k_n")

    discs, bonds, springs, side, info = sh.setup(
        grains, seed=seed, P_target=settings["pressure"], law=ContactLaw(**physics),
        dt=settings["dt"], compress_speed=settings["compress_speed"],
        barostat_time=settings["barostat_time"], barostat_modulus=settings["barostat_modulus"],
        settle_window=settings["settle_window"], settle_tolerance=settings["settle_tolerance"],
        rest_kinetic=settings["rest_kinetic"], settle_max_time=settings["settle_max_time"],
        phi_quench=settings["phi_start"], progress=progress)
    config = {"physics": physics, "packing": {"N": sizes[0] if len(sizes) == 1 else sizes},
              "shear": {"M": len(grains), **settings, "sample": seed,
                        **({"seeds": list(seeds)} if seeds is not None else {})}}
    ds = shear_setup_dataset(discs, bonds, springs, side, info)
    write_dataset(ds, output, config, seed,
                  f"{step}: placement seed {seed}, {len(grains)} particles of N = "
                  f"{', '.join(map(str, sizes))} pressed to P = {settings['pressure']:g} k_n",
                  parents=list(particles))
    log(f"L = {side:.6g} d; random placement quenched at phi_M = {info['phi_M_quenched']:.4f}, "
        f"then {info['compression_time']:.4g} sqrt(m/k_n) of compression and "
        f"{info['settle_time']:.4g} of settling to phi_M = {info['phi_M']:.4f}; bonds "
        f"{info['bonds_initial']} -> {info['bonds_after_setup']}; P = "
        f"{info['P_settled']:.3g} k_n, kinetic energy {info['kinetic_settled']:.3g} k_n d^2; "
        f"largest overlap {info['max_overlap']:.3g} d")
    return ds

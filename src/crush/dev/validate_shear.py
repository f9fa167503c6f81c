"""Validation of simple shear against LAMMPS: mean P_xy of a bond-free packing.

Run as ``python -m crush.dev.validate_shear [options]`` (``--help`` lists them). It

1. builds a dense bidisperse packing (N/2 discs of d = 1 and N/2 of d = 1.4, masses d^2,
   area fraction ``phi``) in a periodic square box: seeded random centres, then staged
   inflation, each stage relaxed by FIRE on the normal springs alone (crush's force
   kernel, periodic box) until the largest overlap is at most 1e-6 d;
2. starts every disc on the streaming profile ``v_x = rate (y - L/2)``, no spin;
   with ``--pressure`` the box height then follows P_yy in both engines (crush's
   barostat; in LAMMPS the same box rate by ``change_box``, ``lammps_ref.run_shear``);
3. shears the same discs with the paper's contact law (``ContactLaw()``: k_n = k_t = 1,
   eta_n = eta_t = 1, mu = 0.3) at the same rate and time step in crush (Lees-Edwards box,
   ``crush.engine.Simulation``) and in LAMMPS (``lammps_ref.run_shear``: triclinic box
   tilted by ``fix deform xy erate rate remap v``);
4. drops the transient (strain below ``--skip-strain``) and compares the means of the
   pressure tensor (kinetic part on the peculiar velocity plus pair virial, over L^2;
   compression positive, so P_xy < 0 and the shear stress is -P_xy) with block-averaged
   standard errors; with several ``--seeds`` (independent packings) the verdict uses the
   seed-to-seed standard errors of the means instead, which do not depend on the
   correlation strain of the stress (at gamma_dot = 1e-3 blocks of a strain-1.2 window
   underestimate the error: the per-seed means scatter by twice their block errors).

Measured (``python -m crush.dev.validate_shear``): N = 1000, phi = 0.83, dt = 0.02, strain
0.3..5, gamma_dot = 1e-2, seed 1: P_xy -6.63e-3 +- 0.6e-4 (crush) against -6.57e-3 +-
1.5e-4 (LAMMPS), P 1.883e-2 +- 1.8e-4 against 1.885e-2 +- 3.7e-4 (0.33 and 0.04 combined
standard errors apart). gamma_dot = 1e-3, strain 0.3..1.5, seeds 1-8 (``--rate 1e-3
--strain 1.5 --seeds 1 2 3 4 5 6 7 8 --lammps-half-dt``): P_xy -2.363e-3 +- 3.3e-5
against -2.437e-3 +- 3.4e-5 (LAMMPS at dt/2: -2.351e-3 +- 2.7e-5), P 8.34e-3 +- 1.3e-4
against 8.53e-3 +- 1.0e-4 (8.34e-3 +- 0.7e-4). Pressure control, P_yy -> 1.5e-2 with
tau_p = 50, K = 1e-2, seeds 1-4 (``--pressure 1.5e-2 --seeds 1 2 3 4``): P_xy -5.451e-3 +-
3.6e-5 against -5.430e-3 +- 4.5e-5, P 1.503e-2 +- 5e-5 against 1.499e-2 +- 4e-5, L_y 37.91
+- 0.03 against 37.98 +- 0.02 d.

Runs the two engines one after the other, never at once.
"""

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np

from ..barostat import Barostat
from ..cli_checks import even_int, finite_float, integer, output_file, plain, thread_count
from ..engine import Discs, Simulation
from ..kernels.geometry import lees_edwards
from ..observables import block_mean, stress_tensor
from ..packing import OVERLAP_TOL, fire_relax, z_order
from ..params import D_SMALL, SIZE_RATIO, ContactLaw, check_time_step, disc_mass
from . import lammps_ref


def box_side(d, phi):
    """Side L [d] of the square box in which discs of diameters d fill area fraction phi."""
    return float(np.sqrt(np.pi / 4.0 * np.sum(np.asarray(d) ** 2) / phi))


def periodic_fire(x, y, rad, L, tol, max_steps, skin=0.3):
    """FIRE relaxation in the periodic square box [0, L)^2 (``packing.fire_relax``)."""
    return fire_relax(x, y, rad, lees_edwards(L, L, 0.0, 0.0), tol, max_steps,
                      skin=skin)


def make_packing(n, phi, seed, stages=(0.7, 0.8, 0.9, 0.95, 1.0), tol=OVERLAP_TOL,
                 max_steps=200_000):
    """Relaxed bond-free bidisperse packing of N discs at area fraction phi in a periodic
    square box. Returns ``(x, y, d, L, info)``; positions in [0, L)^2, Z-ordered."""
    if n % 2 or n < 2:
        raise ValueError(f"N must be even and >= 2, got {n}")
    rng = np.random.default_rng(seed)
    d = np.repeat([D_SMALL, SIZE_RATIO * D_SMALL], n // 2)
    rng.shuffle(d)
    L = box_side(d, phi)
    x, y = L * rng.random(n), L * rng.random(n)
    order = z_order(x, y, cell=SIZE_RATIO * D_SMALL)
    x, y, d = x[order].copy(), y[order].copy(), d[order].copy()
    steps = []
    worst = np.inf
    for k, s in enumerate(stages):
        last = k == len(stages) - 1
        it, worst = periodic_fire(x, y, 0.5 * s * d, L, tol if last else 1e-3, max_steps)
        steps.append(it)
    return x, y, d, L, {"fire_steps": steps, "max_overlap": worst}


def run_crush(x, y, d, L, rate, dt, n_steps, sample_every, law=ContactLaw(), skin=0.3,
              overlap_limit=0.3, barostat=None):
    """Shear in crush from v_x = rate (y - L/2); pressure tensor and box height every
    ``sample_every`` steps (step 0 included). Returns a dict like
    ``lammps_ref.run_shear``'s. ``barostat``: a ``crush.barostat.Barostat`` on P_yy
    (pressure control; None: fixed volume).

    ``overlap_limit`` [d] is only the engine's blow-up guard: at gamma_dot = 1e-2 and
    phi = 0.83 the mean contact overlap is about 0.02 d and the strongest contacts of the
    force chains pass 0.1 d (the engine's default limit)."""
    discs = Discs.make(x, y, d, vx=rate * (np.asarray(y) - 0.5 * L))
    box = lees_edwards(L, L, 0.0, rate * L)
    t0 = time.perf_counter()
    sim = Simulation(discs, law, dt=dt, box=box, skin=skin, overlap_limit=overlap_limit)

    def sample():
        b = sim.box
        return stress_tensor(sim, b[1] * b[2], rate, 0.5 * b[2]), float(b[2])

    rows = [sample()]
    baro_every = n_steps if barostat is None else barostat.every
    while sim.steps < n_steps:
        nxt = min(n_steps, (sim.steps // sample_every + 1) * sample_every,
                  (sim.steps // baro_every + 1) * baro_every)
        sim.run(nxt - sim.steps)
        if sim.steps % sample_every == 0:  # before the box moves, as LAMMPS samples
            rows.append(sample())
        if barostat is not None and sim.steps % baro_every == 0:
            barostat.update(sim, rate)
    seconds = time.perf_counter() - t0
    p = np.array([r[0] for r in rows])
    step = sample_every * np.arange(len(rows))
    return dict(step=step, t=step * dt, p_xx=p[:, 0, 0], p_yy=p[:, 1, 1], p_xy=p[:, 0, 1],
                p=0.5 * (p[:, 0, 0] + p[:, 1, 1]), l_y=np.array([r[1] for r in rows]),
                seconds=seconds, sim=sim)


def run_lammps(x, y, d, L, rate, dt, n_steps, sample_every, law=ContactLaw(), skin=0.3,
               barostat=None):
    """The same shear in LAMMPS (``lammps_ref.run_shear``), with the same barostat's
    target, time and modulus."""
    xy = np.column_stack([x, y])
    v = np.column_stack([rate * (np.asarray(y) - 0.5 * L), np.zeros(len(x))])
    baro = {} if barostat is None else dict(
        pressure=barostat.P_target, barostat_time=barostat.tau,
        barostat_modulus=barostat.modulus, barostat_every=barostat.every)
    return lammps_ref.run_shear(xy, d, disc_mass(d), v, L, rate, dt, n_steps, sample_every,
                                k_n=law.k_n, eta_n=law.eta_n, k_t=law.k_t,
                                eta_t_ratio=law.eta_t / law.eta_n, mu=law.mu, skin=skin,
                                **baro)


def compare(res_a, res_b, rate, skip_strain, n_blocks=10,
            keys=("p_xy", "p", "p_xx", "p_yy")):
    """Block means after the transient, for ``keys`` (P_xy, P, P_xx, P_yy; ``l_y``, the
    box height under pressure control), per engine, and the
    agreement |mean_a - mean_b| / sqrt(err_a^2 + err_b^2) (in combined standard errors).

    Each engine's error is the larger of the ``n_blocks`` and the ``n_blocks // 2``
    block estimates: the pressure's correlation strain is a sizeable fraction of a block,
    and too short blocks underestimate the error."""
    out = {}
    for key in keys:
        stats = []
        for res in (res_a, res_b):
            keep = rate * res["t"] >= skip_strain
            mean, err = block_mean(res[key][keep], n_blocks)
            _, err_half = block_mean(res[key][keep], max(2, n_blocks // 2))
            stats.append((mean, max(err, err_half), err, err_half))
        a, b = stats
        comb = float(np.hypot(a[1], b[1]))
        out[key] = dict(a=a, b=b, diff=a[0] - b[0], comb_err=comb,
                        z=abs(a[0] - b[0]) / comb if comb > 0 else np.inf)
    return out


def divergence_strain(res_a, res_b, rate, rel=0.05):
    """Strain at which the two P_xy series first differ by more than ``rel`` of the
    first's magnitude (the same initial state, so they stay together until the
    trajectories separate chaotically); and the largest relative difference before."""
    pa, pb = res_a["p_xy"], res_b["p_xy"]
    start = 1  # step 0: contacts just opening carry their full dashpot force in LAMMPS
    r = np.abs(pa[start:] - pb[start:]) / np.maximum(np.abs(pa[start:]), 1e-300)
    bad = np.nonzero(r > rel)[0]
    k = bad[0] if bad.size else r.size
    return float(rate * res_a["t"][start + k - 1]) if k else 0.0, float(
        r[:k].max() if k else np.nan)


def _row(label, r):
    return (f"{label:6s} {r['a'][0]:12.4e} +- {r['a'][1]:8.2e} "
            f"{r['b'][0]:12.4e} +- {r['b'][1]:8.2e} {r['diff']:11.3e} {r['z']:9.2f}")


_HEAD = f"{'':6s} {'crush':>24s} {'LAMMPS':>24s} {'diff':>11s} {'/comb.err':>9s}"
_KEYS = (("p_xy", "P_xy"), ("p", "P"), ("p_xx", "P_xx"), ("p_yy", "P_yy"))
_KEY_LY = ("l_y", "L_y")  # the box height [d], under pressure control


#: the means whose agreement is the verdict
VERDICT = ("p_xy", "p")


def ensemble(per_seed, key, which):
    """Mean over seeds of the per-seed means and its standard error (seed-to-seed
    standard deviation / sqrt(n_seeds)): independent packings, so independent errors."""
    a = np.array([r[key][which][0] for r in per_seed])
    return float(a.mean()), float(a.std(ddof=1) / np.sqrt(a.size))


def _ensemble_rows(per_seed, which_a, which_b, keys=_KEYS):
    out = {}
    for key, _ in keys:
        ma, ea = ensemble(per_seed, key, which_a)
        mb, eb = ensemble(per_seed, key, which_b)
        comb = float(np.hypot(ea, eb))
        out[key] = dict(a=(ma, ea), b=(mb, eb), diff=ma - mb, comb_err=comb,
                        z=abs(ma - mb) / comb if comb > 0 else np.inf)
    return out


def npz_path(text):
    """The file ``np.savez`` writes for ``text`` (it appends ``.npz`` where missing)."""
    return text if text.endswith(".npz") else text + ".npz"


def kept_samples(args):
    """Steps of a run with ``args`` (rate, dt, strain, sample_every, skip_strain) and its
    samples that the averages keep (those at strain >= skip_strain, as ``compare``
    selects them; step 0 is a sample). Returns ``(n_steps, kept)``."""
    steps = np.float64(args.strain) / (np.float64(args.rate) * args.dt)
    if not np.isfinite(steps):
        raise ValueError(f"strain / (rate dt) = {steps} steps")
    n_steps = int(round(steps))
    n_steps -= n_steps % args.sample_every
    last = n_steps // args.sample_every  # samples k = 0..last at step k sample_every

    def kept_at(k):
        return args.rate * (k * args.sample_every * args.dt) >= args.skip_strain

    first = min(last + 1, max(0, int(args.skip_strain / (args.rate * args.sample_every
                                                          * args.dt)) - 1))
    while first <= last and not kept_at(first):
        first += 1
    return n_steps, last + 1 - first


def build_parser(prog="python -m crush.dev.validate_shear"):
    positive = finite_float(0.0)
    ap = argparse.ArgumentParser(prog=prog, description=plain(__doc__),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=even_int(2), default=1000,
                    help="number of discs (even: N/2 of each size)")
    ap.add_argument("--phi", type=finite_float(0.0, 1.0), default=0.83,
                    help="area fraction [1], in (0, 1)")
    ap.add_argument("--seeds", type=integer(0), nargs="+", default=[1],
                    help="placement seeds (>= 0); with several, the verdict uses the "
                    "seed-to-seed errors of the means (independent packings)")
    ap.add_argument("--rate", type=positive, default=1e-2,
                    help="shear rate gamma_dot [sqrt(k_n/m)], > 0")
    ap.add_argument("--dt", type=positive, default=0.02,
                    help="time step [sqrt(m/k_n)] (both engines), below the stable limit "
                    "(crush.params.stable_dt_limit)")
    ap.add_argument("--strain", type=positive, default=5.0, help="total strain [1], > 0")
    ap.add_argument("--skip-strain", type=finite_float(0.0, lo_open=False), default=0.3,
                    help="transient strain dropped from the averages [1], >= 0 and below "
                    "--strain")
    ap.add_argument("--sample-every", type=integer(1), default=20,
                    help="steps between samples (>= 1)")
    ap.add_argument("--blocks", type=integer(2), default=10,
                    help="blocks for the standard error (>= 2)")
    ap.add_argument("--tol", type=positive, default=3.0,
                    help="agreement threshold in combined standard errors, > 0")
    ap.add_argument("--threads", type=thread_count, default=1,
                    help="Numba threads for crush, 1 to NUMBA_NUM_THREADS (default 1: serial "
                    "like LAMMPS, and robust on a shared machine)")
    ap.add_argument("--lammps-half-dt", action="store_true",
                    help="also run LAMMPS at dt/2 (its contact onset is first order in dt)")
    ap.add_argument("--pressure", type=positive, metavar="P_T",
                    help="hold P_yy at P_T [k_n], > 0 (crush.barostat; in LAMMPS the same box "
                    "rate applied by change_box) instead of the volume")
    ap.add_argument("--barostat-time", type=positive, default=50.0,
                    help="barostat relaxation time tau_p [sqrt(m/k_n)], > 0")
    ap.add_argument("--barostat-modulus", type=positive, default=1e-2,
                    help="barostat stiffness scale K [k_n], > 0")
    ap.add_argument("--save", metavar="NPZ", type=lambda text: output_file(npz_path(text)),
                    help="write the stress time series here (first seed; .npz appended "
                    "where missing, missing folders created)")
    return ap


def parse_args(argv=None, prog="python -m crush.dev.validate_shear"):
    """The arguments, each range-checked, and those that join others: a stable dt, the
    transient within the run, enough samples for the blocks. A bad one is an argparse
    error (exit status 2) naming it, before anything is computed."""
    ap = build_parser(prog)
    args = ap.parse_args(argv)
    try:
        check_time_step(args.dt, ContactLaw())
    except ValueError as err:
        ap.error(f"argument --dt: {err}")
    if not args.skip_strain < args.strain:
        ap.error(f"argument --skip-strain: must be below --strain = {args.strain:g}, "
                 f"got {args.skip_strain:g}")
    try:
        n_steps, kept = kept_samples(args)
    except ValueError as err:
        ap.error(f"argument --rate: too slow for --dt and --strain: {err}")
    if kept < args.blocks:
        ap.error(f"argument --blocks: {args.blocks} blocks need as many samples at strain >= "
                 f"{args.skip_strain:g}, the run has {kept} ({n_steps} steps, one sample "
                 f"every {args.sample_every}): raise --strain or lower --sample-every")
    return args


def main(argv=None, prog="python -m crush.dev.validate_shear"):
    args = parse_args(argv, prog)
    numba.set_num_threads(args.threads)
    keys = _KEYS + ((_KEY_LY,) if args.pressure is not None else ())

    def barostat():  # a fresh one per run: it caches the run's fragment labels
        if args.pressure is None:
            return None
        return Barostat.for_run(args.pressure, args.barostat_time, args.rate,
                                args.barostat_modulus, args.dt)

    shown = sys.argv[1:] if argv is None else list(argv)
    print(f"command: {prog} " + " ".join(shown))
    n_steps, _ = kept_samples(args)
    strain_end = args.rate * args.dt * n_steps
    law = ContactLaw()
    print(f"parameters: N = {args.n} (N/2 of d = 1 and 1.4, m = d^2, I = m d^2/8), "
          f"phi = {args.phi}, seeds = {args.seeds}, gamma_dot = {args.rate:g}, "
          f"dt = {args.dt:g}, {n_steps} steps (strain {strain_end:g}), "
          f"sample every {args.sample_every} steps, strain < {args.skip_strain:g} dropped, "
          f"{args.blocks} blocks; k_n = {law.k_n:g}, k_t = {law.k_t:g}, "
          f"eta_n = {law.eta_n:g}, eta_t = {law.eta_t:g}, mu = {law.mu:g}, no bonds; "
          f"crush on {numba.get_num_threads()} Numba thread(s), LAMMPS serial")
    if args.pressure is not None:
        print(f"pressure control: P_yy -> {args.pressure:g} k_n, tau_p = "
              f"{args.barostat_time:g}, K = {args.barostat_modulus:g} k_n, the box moved "
              f"every {barostat().every} steps in both engines (LAMMPS by change_box "
              "between runs)")

    per_seed, per_seed_half, per_seed_lm = [], [], []
    ok = True
    for seed in args.seeds:
        print(f"\n--- seed {seed}")
        t0 = time.perf_counter()
        x, y, d, L, info = make_packing(args.n, args.phi, seed)
        print(f"packing: L = {L:.6g} d, area fraction "
              f"{np.pi / 4 * np.sum(d**2) / L**2:.4f}, FIRE steps per inflation stage "
              f"{info['fire_steps']}, largest overlap {info['max_overlap']:.2e} d, "
              f"{time.perf_counter() - t0:.1f} s")
        if not info["max_overlap"] < 1e-3:
            raise SystemExit("packing not relaxed")

        cr = run_crush(x, y, d, L, args.rate, args.dt, n_steps, args.sample_every, law,
                       barostat=barostat())
        print(f"crush:  {cr['seconds']:.1f} s wall "
              f"({args.n * n_steps / cr['seconds']:.3g} particle-steps/s)")
        lm = run_lammps(x, y, d, L, args.rate, args.dt, n_steps, args.sample_every, law,
                        barostat=barostat())
        print(f"LAMMPS: {lm['seconds']:.1f} s wall "
              f"({args.n * n_steps / lm['seconds']:.3g} particle-steps/s)")
        lm2 = None
        if args.lammps_half_dt:
            lm2 = run_lammps(x, y, d, L, args.rate, 0.5 * args.dt, 2 * n_steps,
                             2 * args.sample_every, law, barostat=barostat())
            print(f"LAMMPS at dt/2: {lm2['seconds']:.1f} s wall")

        g_div, r_max = divergence_strain(cr, lm, args.rate)
        print(f"same initial state: P_xy of the two codes within 5 % up to strain "
              f"{g_div:.3g} (largest relative difference before: {r_max:.2e}); then "
              "the trajectories separate (chaos) and only the means can agree")

        res = compare(cr, lm, args.rate, args.skip_strain, args.blocks, [k for k, _ in keys])
        per_seed.append(res)
        print(f"means over strain {args.skip_strain:g}..{strain_end:g} +- standard error "
              f"(larger of the {args.blocks}- and {max(2, args.blocks // 2)}-block "
              "estimates) [k_n]; P = (P_xx + P_yy)/2, compression positive, shear "
              "stress = -P_xy:")
        print(_HEAD)
        for key, label in keys:
            print(_row(label, res[key]))
        mu_a = -res["p_xy"]["a"][0] / res["p"]["a"][0]
        mu_b = -res["p_xy"]["b"][0] / res["p"]["b"][0]
        print(f"macroscopic friction -P_xy/P: crush {mu_a:.4f}, LAMMPS {mu_b:.4f}")
        if lm2 is not None:
            res2 = compare(lm, lm2, args.rate, args.skip_strain, args.blocks)
            per_seed_lm.append(res2)
            per_seed_half.append(compare(cr, lm2, args.rate, args.skip_strain, args.blocks))
            print("LAMMPS dt (first column) against LAMMPS dt/2:")
            for key, label in _KEYS[:2]:
                print(_row(label, res2[key]))
            print("crush dt against LAMMPS dt/2:")
            for key, label in _KEYS[:2]:
                print(_row(label, per_seed_half[-1][key]))
        if len(args.seeds) == 1:
            ok = all(res[key]["z"] < args.tol for key in VERDICT)
        if args.save and seed == args.seeds[0]:
            series = {f"crush_{k}": cr[k] for k in ("t", "p_xy", "p_xx", "p_yy")}
            series.update({f"lammps_{k}": lm[k] for k in ("t", "p_xy", "p_xx", "p_yy")})
            if lm2 is not None:
                series.update({f"lammps_half_dt_{k}": lm2[k]
                               for k in ("t", "p_xy", "p_xx", "p_yy")})
            Path(args.save).parent.mkdir(parents=True, exist_ok=True)
            np.savez(args.save, L=L, rate=args.rate, dt=args.dt, seed=seed, **series)

    if len(args.seeds) > 1:
        ens = _ensemble_rows(per_seed, "a", "b", keys)
        print(f"\n=== {len(args.seeds)} seeds: mean of the per-seed means +- seed-to-seed "
              "standard error [k_n]:")
        print(_HEAD)
        for key, label in keys:
            print(_row(label, ens[key]))
        ok = all(ens[key]["z"] < args.tol for key in VERDICT)
        if per_seed_half:
            ens2 = _ensemble_rows(per_seed_half, "a", "b")
            ens3 = _ensemble_rows(per_seed_lm, "a", "b")
            print("LAMMPS dt (first column) against LAMMPS dt/2:")
            for key, label in _KEYS[:2]:
                print(_row(label, ens3[key]))
            print("crush dt (first column) against LAMMPS dt/2:")
            for key, label in _KEYS[:2]:
                print(_row(label, ens2[key]))
    print(f"\nP_xy and P agree within {args.tol:g} combined standard errors: "
          f"{'YES' if ok else 'NO'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

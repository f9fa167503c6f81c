"""``python -m crush bench``: engine speed on the bonded and the shear workloads, a
per-kernel breakdown against the core's limits, and LAMMPS on the bonded one.

Bonded workload: a crushable particle of N discs from the factory (phi = 0.80, bonds at
(1 + u) d_ij, u = 5e-3), every disc given a random velocity (normal, sigma =
``V_THERMAL``) so that bonds and contacts work, the production time step, ``steps`` steps.
crush runs with each requested thread count; LAMMPS (``pair_style granular`` with
``bond_style bpm/spring`` overlaid, one MPI rank, one thread) runs the same configuration.

Shear workload: M crushable particles of N discs packed at phi_M = ``SHEAR_PHI_M`` in the
Lees-Edwards box (``crush.shear.setup``, the default configuration's compression and
settling) and sheared by ``crush.shear.run_shear`` at the given rate for ``steps`` steps,
observed every ``SHEAR_SAMPLE_STRAIN`` of strain as in a production run (no LAMMPS: its
reference shear has no bonds).

Figures are particle-steps per second (discs x steps / wall time; crush: best of
``REPEATS`` consecutive runs; LAMMPS: one run after a warm-up); the last line is the
crush/LAMMPS ratio. The breakdown (``kernel_breakdown``, one thread) gives ns per disc per
step for each part of a step, next to the times the pair and integration kernels'
bytes and flops (``crush.dev.roofline``) need at this core's measured bandwidth and peak, and
a floor: the same intact bonds and discs in the plainest loops numba compiles
(``floor_breakdown``).
Run it on an otherwise idle machine: with two busy processes on two cores, OpenMP threads
wait on each other and the two-thread figures collapse.
Packings and shear setups are cached in ``--cache`` so a rerun only times; a cached file
is used only if what it holds is what its name says (``cached``), else it is made again.
"""

import copy
import os
import time
from pathlib import Path

import numpy as np
from numba import njit

from ..kernels.forces import U
from ..kernels.integrate import gather_kick_drift
from ..kernels.step import evaluate_forces
from ..params import PRODUCTION_DT

BENCH_PHI = 0.80  #: area fraction of the bench's particles (the factory's default)
BENCH_U = 5e-3  #: bond factor of the bench's particles (the factory's default)
V_THERMAL = 1e-3  #: standard deviation of the initial velocity components [d sqrt(k_n/m)]
REPEATS = 3  #: crush timings: best of this many consecutive runs of ``steps`` steps

# shear workload: the default configuration (config/config.yaml, shear)
SHEAR_PHI_M = 0.82  #: macroscopic area fraction of the particles' circles
SHEAR_SAMPLE_STRAIN = 0.005  #: strain between two observations
SHEAR_COMPRESS_SPEED = 1e-3  #: setup: approach speed of the centres [d sqrt(k_n/m)]
SHEAR_SETTLE_TIME = 200.0  #: setup: run with the box fixed [sqrt(m/k_n)]
SHEAR_SEED_BASE = 1000  #: particle k of the shear workload is packed with seed base + k

BREAKDOWN_THREADS = 1  #: the breakdown's thread count (the roofline limits are one core's)
KERNEL_SECONDS = 0.05  #: breakdown: length of one timed batch of kernel calls [s]


def cached(path, identity):
    """The dataset cached at ``path`` if there is one and it is what ``identity`` says,
    else None. ``identity``: ``{label: (read, wanted)}``, ``read(ds)`` the value the file
    holds. A file that holds something else (copied under another name, or from another
    version of the bench) or cannot be read is reported on stdout, never used."""
    from ..io import read_dataset

    path = Path(path)
    if not path.exists():
        return None
    try:
        ds = read_dataset(path)
        found = {label: read(ds) for label, (read, _) in identity.items()}
    except (OSError, KeyError, ValueError) as err:
        print(f"# cache {path}: unreadable ({err}); made again", flush=True)
        return None
    wrong = [f"{label} = {found[label]} (wanted {wanted})"
             for label, (_, wanted) in identity.items()
             if found[label] is None or not np.isclose(found[label], wanted, rtol=1e-12, atol=0)]
    if wrong:
        print(f"# cache {path} holds another setup: {', '.join(wrong)}; made again", flush=True)
        return None
    return ds


def _attr(key):
    """``read`` for ``cached``: the global attribute ``key`` (None when absent)."""
    return lambda ds: ds.attrs.get(key)


def bench_packing(n, cache, seed=0):
    """The bonded particle of the workload, from the cache (if it holds N discs, this
    seed, phi and u) or made (and cached)."""
    from .. import packing as P
    from ..datasets import bonded_dataset, read_bonds, read_packing
    from ..io import write_dataset

    path = Path(cache) / f"bench_N{n}_seed{seed}.nc"
    ds = cached(path, {"N": (lambda ds: ds.sizes.get("disc"), n),
                       "seed": (_attr("seed"), seed),
                       "phi": (_attr("config.packing.phi"), BENCH_PHI),
                       "u": (lambda ds: float(ds["u"]), BENCH_U)})
    if ds is not None:
        return read_packing(ds), read_bonds(ds)
    t0 = time.perf_counter()
    relaxed, info = P.relax(P.place(n, seed, BENCH_PHI))
    bonds = P.detect_bonds(relaxed, BENCH_U)
    ds = bonded_dataset(relaxed, *bonds, BENCH_U, info["max_overlap"])
    write_dataset(ds, path, {"packing": {"N": n, "phi": BENCH_PHI, "u": BENCH_U}}, seed,
                  "bench packing")
    print(f"# packed N = {n} in {time.perf_counter() - t0:.1f} s "
          f"(N_bond/N = {float(ds.bonds_per_disc):.3f})", flush=True)
    return relaxed, bonds


def _velocities(n, seed=1):
    rng = np.random.default_rng(seed)
    return V_THERMAL * rng.standard_normal((n, 2))


def time_crush(packing, bonds, steps, threads, dt):
    """Particle-steps per second of crush's engine with ``threads`` numba threads.

    Returns ``(rate, sim, builds_per_step)``: the simulation after the timed runs and the
    neighbour-list builds per step counted over them."""
    import numba

    from ..engine import Discs, Simulation

    numba.set_num_threads(threads)
    v = _velocities(packing.n)
    discs = Discs.make(packing.x, packing.y, packing.d, vx=v[:, 0], vy=v[:, 1])
    sim = Simulation(discs, dt=dt, bonds=bonds)
    sim.run(20)  # compiled already; touches the buffers
    builds = sim.pairs.n_builds
    best = np.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        sim.run(steps)
        best = min(best, time.perf_counter() - t0)
    return packing.n * steps / best, sim, (sim.pairs.n_builds - builds) / (REPEATS * steps)


def time_lammps(packing, bonds, steps, dt):
    from ..params import disc_mass
    from .lammps_ref import run_bonded_benchmark

    out = run_bonded_benchmark(np.column_stack([packing.x, packing.y]), packing.d,
                               disc_mass(packing.d), np.column_stack(bonds[:2]),
                               _velocities(packing.n), dt, steps)
    return out["particle_steps_per_s"]


# -- shear workload -------------------------------------------------------------------

def bench_shear_setup(m, n, cache, seed=0):
    """The shear workload's start, ``(discs, bonds, springs, side)``: M particles of N
    discs (seeds ``SHEAR_SEED_BASE + k``) packed by ``crush.shear.setup``, from the cache
    or made (and cached). A cached setup is used if it holds M N discs in M particles
    and its configuration is this one."""
    from .. import shear
    from ..datasets import read_shear_setup, shear_setup_dataset
    from ..io import write_dataset

    path = Path(cache) / f"bench_shear_M{m}_N{n}_phi{SHEAR_PHI_M}_seed{seed}.nc"
    ds = cached(path, {
        "discs": (lambda ds: ds.sizes.get("disc"), m * n),
        "particles": (lambda ds: np.unique(ds["body"].values).size, m),
        "N": (_attr("config.packing.N"), n), "M": (_attr("config.shear.M"), m),
        "seed": (_attr("seed"), seed), "phi_M": (_attr("config.shear.phi_M"), SHEAR_PHI_M),
        "dt": (_attr("config.shear.dt"), PRODUCTION_DT),
        "compress_speed": (_attr("config.shear.compress_speed"), SHEAR_COMPRESS_SPEED),
        "settle_time": (_attr("config.shear.settle_time"), SHEAR_SETTLE_TIME),
        "seed_base": (_attr("config.shear.seed_base"), SHEAR_SEED_BASE)})
    if ds is not None:
        return read_shear_setup(ds)
    particles = [bench_packing(n, cache, SHEAR_SEED_BASE + k) for k in range(m)]
    t0 = time.perf_counter()
    discs, bonds, springs, side, info = shear.setup(
        particles, SHEAR_PHI_M, seed, dt=PRODUCTION_DT, compress_speed=SHEAR_COMPRESS_SPEED,
        settle_time=SHEAR_SETTLE_TIME)
    config = {"packing": {"N": n}, "shear": {
        "M": m, "phi_M": SHEAR_PHI_M, "dt": PRODUCTION_DT, "compress_speed": SHEAR_COMPRESS_SPEED,
        "settle_time": SHEAR_SETTLE_TIME, "seed_base": SHEAR_SEED_BASE}}
    write_dataset(shear_setup_dataset(discs, bonds, springs, side, info), path,
                  config, seed, "bench shear setup")
    print(f"# shear setup M = {m}, N = {n} in {time.perf_counter() - t0:.1f} s "
          f"(bonds {info['bonds_initial']} -> {info['bonds_after_setup']})", flush=True)
    return discs, bonds, springs, side


def shear_sample_every(rate):
    """Steps between two observations of the shear workload at ``rate``."""
    from ..shear import sample_every

    return sample_every(SHEAR_SAMPLE_STRAIN, rate, PRODUCTION_DT)


def time_shear(start, rate, steps, threads):
    """Particle-steps per second of ``crush.shear.run_shear`` from ``start`` (see
    ``bench_shear_setup``) at ``rate`` [sqrt(k_n/m)] for ``steps`` steps with ``threads``
    numba threads; the run's own start (velocities, neighbour list, first forces) and
    observations included, the setup not. Returns ``(rate, steps run)``."""
    import numba

    from ..shear import run_shear

    numba.set_num_threads(threads)
    discs, bonds, springs, side = start

    def run(n_steps):
        return run_shear(discs, bonds, side, rate, n_steps * rate * PRODUCTION_DT, dt=PRODUCTION_DT,
                         sample_strain=SHEAR_SAMPLE_STRAIN, springs=springs)

    run(20)  # compiled already; touches the buffers
    best = np.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        ds = run(steps)
        best = min(best, time.perf_counter() - t0)
    done = int(round(float(ds["t"][-1]) / PRODUCTION_DT))
    return discs.n * done / best, done


def shear_simulation(start, rate, steps):
    """The simulation of a shear run, started as ``run_shear`` starts it (particles on
    the velocity profile, image offset 0) and run ``steps`` steps without observations
    (the observations do not change the state). Returns ``(sim, builds_per_step)``."""
    from ..shear import start_simulation

    discs, bonds, springs, side = start
    sim = start_simulation(discs, bonds, side, rate, dt=PRODUCTION_DT, springs=springs)
    builds = sim.pairs.n_builds
    sim.run(steps)
    return sim, (sim.pairs.n_builds - builds) / max(steps, 1)


# -- breakdown ------------------------------------------------------------------------

@njit(cache=True)
def _repeat_forces(k, t, engine, dt):
    """``k`` force evaluations of ``engine`` (``kernels.state.Engine``) at time ``t``,
    springs not grown, from compiled code (no Python dispatch per call)."""
    for _ in range(k):
        evaluate_forces(t, engine, dt, hist_dt=0.0)


@njit(cache=True)
def _repeat_integration(k, engine, dt):
    """``k`` integration passes (gather, kick, drift) of ``engine`` from compiled code."""
    for _ in range(k):
        gather_kick_drift(engine.discs, engine.pairs, engine.box, dt, drift=True,
                          limits=engine.limits)


def _seconds_per_call(call, seconds=KERNEL_SECONDS, batches=3):
    """Wall time of one ``call(k)`` divided by k [s]: best of ``batches`` batches of about
    ``seconds`` each (the first call compiles and sizes the batch)."""
    t0 = time.perf_counter()
    call(1)
    one = max(time.perf_counter() - t0, 1e-7)
    t0 = time.perf_counter()
    call(1)
    one = min(one, max(time.perf_counter() - t0, 1e-7))
    k = max(1, int(seconds / one))
    best = np.inf
    for _ in range(batches):
        t0 = time.perf_counter()
        call(k)
        best = min(best, (time.perf_counter() - t0) / k)
    return best


def kernel_breakdown(sim, builds_per_step, observe=None, observe_every=1):
    """Cost of each part of a step of ``sim``, measured on a deep copy of it with the
    current numba thread count. Returns ``{part: (ns per disc per step, seconds per call,
    calls per step)}`` for the parts

    * ``pair forces``: one force evaluation, ``kernels.step.evaluate_forces`` (``pair_forces`` and
      the break bookkeeping), with the tangential springs' increment off (``hist_dt`` 0)
      so that repeated calls leave springs and bonds as they are; the arithmetic is that
      of a step;
    * ``integration``: one ``kernels.integrate.gather_kick_drift`` pass with
      the next drift, on zeroed forces so that repeated passes only move the copy at
      constant velocity;
    * ``neighbour list``: one ``PairList.build`` at the current positions times
      ``builds_per_step`` (count it over a timed run with ``sim.pairs.n_builds``);
    * ``observation``: one ``observe(sim)`` divided by ``observe_every`` steps (absent
      when ``observe`` is None).

    The kernels are called repeatedly from a compiled loop, as the engine calls them, on
    the copy's ``Simulation.kernel_state``.
    """
    work = copy.deepcopy(sim)
    s, p, n = work.discs, work.pairs, work.discs.n
    out = {}  # part: (seconds per call, calls per step)
    if observe is not None:
        out["observation"] = (_seconds_per_call(lambda k: [observe(work) for _ in range(k)]),
                              1.0 / observe_every)
    out["neighbour list"] = (
        _seconds_per_call(lambda k: [p.build(s.x, s.y, work.rad) for _ in range(k)]),
        builds_per_step)

    engine = work.kernel_state()
    out["pair forces"] = (
        _seconds_per_call(lambda k: _repeat_forces(k, work.t, engine, work.dt)), 1.0)

    for a in (work.fx, work.fy, work.tq, p.pfx, p.pfy, p.ptq_j):
        a[:] = 0.0
    out["integration"] = (
        _seconds_per_call(lambda k: _repeat_integration(k, engine, work.dt)), 1.0)
    order = ("pair forces", "integration", "neighbour list", "observation")
    return {k: (1e9 * out[k][0] * out[k][1] / n, *out[k]) for k in order if k in out}


# -- floors: the same work in the plainest loops numba compiles ------------------------

@njit(cache=True, fastmath={"contract"})
def _floor_bond_loop(k, x, y, vx, vy, w, rad, bi, bj, L0, xi, fx, fy, tq, law, dt):
    """``k`` passes of the plainest bond loop: the intact bonds (bi[q], bj[q]), bi sorted,
    in structure-of-arrays form, each with ``bond_law``'s springs and dashpots along the
    normal and the tangent (``law``, a ``kernels.state.Law``; no eq. 1 test, no contacts, no
    blocks, no virial or ledger), summed onto both discs."""
    for _ in range(k):
        fx[:] = 0.0
        fy[:] = 0.0
        tq[:] = 0.0
        for q in range(bi.size):
            i = U(bi[q])  # unsigned, as in the engine's loops (kernels.forces.U)
            j = U(bj[q])
            dx = x[i] - x[j]
            dy = y[i] - y[j]
            r = np.sqrt(dx * dx + dy * dy)
            nx = dx / r
            ny = dy / r
            rvx = vx[i] - vx[j]
            rvy = vy[i] - vy[j]
            v_n = rvx * nx + rvy * ny
            v_t = -rvx * ny + rvy * nx - (rad[i] * w[i] + rad[j] * w[j])
            s = xi[q] + v_t * dt
            xi[q] = s
            fn = law.k_n * (L0[q] - r) - law.eta_n_bond * v_n
            ft = -law.k_t * s - law.eta_t_bond * v_t
            f_x = fn * nx - ft * ny
            f_y = fn * ny + ft * nx
            fx[i] += f_x
            fy[i] += f_y
            fx[j] -= f_x
            fy[j] -= f_y
            tq[i] -= rad[i] * ft
            tq[j] -= rad[j] * ft


@njit(cache=True)
def _floor_kick_drift(k, x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, dt):
    """``k`` passes of a plain kick and drift over structure-of-arrays state."""
    for _ in range(k):
        for i in range(x.size):
            vx[i] += dt * inv_m[i] * fx[i]
            vy[i] += dt * inv_m[i] * fy[i]
            w[i] += dt * inv_inertia[i] * tq[i]
            x[i] += dt * vx[i]
            y[i] += dt * vy[i]


def floor_breakdown(sim):
    """ns per disc per step of the plainest loops over ``sim``'s work (one thread, on
    copies): ``{"bond loop": ns, "kick-drift": ns}``, the intact bonds in
    ``_floor_bond_loop`` and every disc in ``_floor_kick_drift``. A floor for the pair
    forces and the integration as numba compiles a loop on this machine, not a roofline:
    the engine does more (contacts, eq. 1, bookkeeping, a deterministic parallel layout)."""
    s, n = sim.discs, sim.discs.n
    bi, bj, L0 = sim.pairs.bonds()
    x, y, vx, vy, w = (np.array(a) for a in (s.x, s.y, s.vx, s.vy, s.w))
    fx, fy, tq, xi = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(bi.size)
    law, dt = sim.kernel_law, sim.dt
    bonds = _seconds_per_call(lambda k: _floor_bond_loop(k, x, y, vx, vy, w, sim.rad, bi, bj,
                                                         L0, xi, fx, fy, tq, law, dt))
    fx[:] = 0.0
    fy[:] = 0.0
    tq[:] = 0.0
    kick = _seconds_per_call(lambda k: _floor_kick_drift(k, x, y, vx, vy, w, fx, fy, tq,
                                                         sim.inv_m, sim.inv_inertia, dt))
    return {"bond loop": 1e9 * bonds / n, "kick-drift": 1e9 * kick / n}


def core_limits():
    """This core's memory bandwidth [B/s] and peak flop rate [flop/s], one thread each
    (``crush.dev.roofline``), and the line that reports them."""
    from .roofline import memory_bandwidth, peak_flops

    bandwidth, nbytes = memory_bandwidth()
    peak = peak_flops()
    line = (f"# this core, 1 thread: memory bandwidth {bandwidth / 1e9:.1f} GB/s (STREAM "
            f"triad over {nbytes / 2**20:.0f} MiB), peak {peak / 1e9:.1f} Gflop/s "
            f"(independent FMA chains)")
    return bandwidth, peak, line


def print_breakdown(title, sim, parts, limits, whole_ns=None):
    """Print ``kernel_breakdown``'s ``parts``, with the roofline bounds of the pair and
    integration kernels at ``limits = (bandwidth [B/s], peak [flop/s])``; ``whole_ns``: a
    whole step in the timed run at the breakdown's thread count [ns/disc], if measured."""
    from .roofline import kernel_traffic, pair_census, working_set_bytes

    c = pair_census(sim)
    print(f"# breakdown, {title}, {BREAKDOWN_THREADS} thread, ns per disc per step "
          f"({c['pairs']:.2f} listed pairs/disc: {c['graph']:.2f} of the bond graph, "
          f"{c['bonded']:.2f} bonded, "
          f"{c['touching']:.2f} touching, {c['near']:.2f} near, {c['far']:.2f} far; "
          f"{c['cross']:.2f} cross-block, {c['receivers']:.2f} receiving; working set "
          f"{working_set_bytes(sim) / 2**20:.2f} MiB, the memory bound is DRAM's)")
    bandwidth, peak = limits
    traffic = kernel_traffic(sim)
    for name, (ns, call_s, per_step) in parts.items():
        line = f"  {name + ':':<16}{ns:8.2f} ns/disc"
        if name in traffic:
            nbytes, flops = traffic[name]
            line += (f" measured; memory bound {1e9 * nbytes / bandwidth:.2f} ns "
                     f"({nbytes:.0f} B at {bandwidth / 1e9:.1f} GB/s), compute bound "
                     f"{1e9 * flops / peak:.2f} ns ({flops:.0f} flop at {peak / 1e9:.1f} "
                     f"Gflop/s)")
        else:
            every = f"every {1 / per_step:.0f} steps" if per_step > 0 else "none in the run"
            line += f" (one call {1e3 * call_s:.3g} ms, {every})"
        print(line)
    total = f"  {'sum of parts:':<16}{sum(v[0] for v in parts.values()):8.2f} ns/disc"
    if whole_ns is not None:
        total += f"; whole step in the timed run {whole_ns:.2f} ns/disc"
    print(total, flush=True)
    floor = floor_breakdown(sim)
    print(f"  {'floor:':<16}{floor['bond loop']:8.2f} ns/disc for its intact bonds in the "
          f"plainest loop (SoA, bond springs and dashpots only), {floor['kick-drift']:.2f} "
          f"ns/disc for a plain kick-drift", flush=True)


def _whole_ns(rates, threads):
    """ns per disc per step of the timed run at the breakdown's thread count, if run."""
    if BREAKDOWN_THREADS in threads:
        return 1e9 / rates[list(threads).index(BREAKDOWN_THREADS)]
    return None


# -- the command ----------------------------------------------------------------------

def run_bonded(args, dt, limits):
    """The bonded table (and breakdowns); returns the last size and its rates."""
    import numba

    print(f"# crush bench: bonded crushable particle, phi = 0.80, u = 5e-3, dt = {dt}, "
          f"{args.steps} steps, initial velocities sigma = {V_THERMAL}")
    cols = [f"crush {t} thr" for t in args.threads] + ([] if args.no_lammps else ["LAMMPS 1 thr"])
    print(f"{'N':>8} {'bonds':>8} " + " ".join(f"{c:>14}" for c in cols) + "   (particle-steps/s)")
    last, runs = None, []
    for n in args.sizes:
        packing, bonds = bench_packing(n, args.cache)
        timed = [time_crush(packing, bonds, args.steps, t, dt) for t in args.threads]
        rates = [r for r, _, _ in timed]
        if not args.no_lammps:
            rates.append(time_lammps(packing, bonds, args.steps, dt))
        print(f"{n:>8} {bonds[0].size:>8} " + " ".join(f"{r:>14.3e}" for r in rates), flush=True)
        runs.append((n, timed[-1][1], timed[-1][2], rates))
        last = (n, rates)
    if args.breakdown:
        numba.set_num_threads(BREAKDOWN_THREADS)
        for n, sim, builds_per_step, rates in runs:
            print_breakdown(f"bonded N = {n}", sim, kernel_breakdown(sim, builds_per_step),
                            limits, _whole_ns(rates, args.threads))
    return last


def run_shear_workload(args, limits):
    """The shear line (and breakdown)."""
    import numba

    from ..shear import observe

    m, n, rate = args.shear_M, args.shear_N, 10.0**args.shear_rate_log10
    every = shear_sample_every(rate)
    start = bench_shear_setup(m, n, args.cache)
    discs = start[0]
    print(f"# crush bench: shear (Lees-Edwards), M = {m} particles of N = {n}, phi_M = "
          f"{SHEAR_PHI_M}, gamma_dot = 10^{args.shear_rate_log10:g}, dt = {PRODUCTION_DT}, "
          f"observed every {SHEAR_SAMPLE_STRAIN} strain ({every} steps), {args.steps} steps")
    timed = [time_shear(start, rate, args.steps, t) for t in args.threads]
    rates = [r for r, _ in timed]
    print(f"shear M = {m}, N = {n}: {discs.n} discs, {start[1][0].size} bonds; " + ", ".join(
        f"crush {t} thr {r:.3e}" for t, r in zip(args.threads, rates)) + " particle-steps/s",
        flush=True)
    if args.breakdown:
        numba.set_num_threads(BREAKDOWN_THREADS)
        sim, builds_per_step = shear_simulation(start, rate, timed[0][1])
        parts = kernel_breakdown(sim, builds_per_step, lambda s: observe(s, rate), every)
        print_breakdown(f"shear M = {m}, N = {n}", sim, parts, limits,
                        _whole_ns(rates, args.threads))
    return rates


def main(args):

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    limits = None
    if args.breakdown:
        bandwidth, peak, line = core_limits()
        limits = (bandwidth, peak)
        print(line, flush=True)
    last = None
    if args.workload in ("bonded", "both"):
        last = run_bonded(args, PRODUCTION_DT, limits)
    if args.workload in ("shear", "both"):
        run_shear_workload(args, limits)
    if last is not None:
        n, rates = last
        nthr = len(args.threads)
        if nthr > 1:
            print(f"# thread scaling at N = {n}: {rates[nthr - 1] / rates[0]:.2f}x "
                  f"({args.threads[-1]} vs {args.threads[0]} threads)")
        if not args.no_lammps:
            ratios = ", ".join(f"{t} thr {rates[k] / rates[-1]:.2f}x"
                               for k, t in enumerate(args.threads))
            print(f"crush/LAMMPS at N = {n}: {ratios}")

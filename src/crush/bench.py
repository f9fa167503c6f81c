"""``python -m crush bench``: engine speed on the bonded workload, LAMMPS in the same run.

Workload: a crushable particle of N discs from the factory (phi = 0.80, bonds at
(1 + u) d_ij, u = 5e-3), every disc given a random velocity (normal, sigma =
``V_THERMAL``) so that bonds and contacts work, the production time step, ``steps`` steps.
crush runs with each requested thread count; LAMMPS (``pair_style granular`` with
``bond_style bpm/spring`` overlaid, one MPI rank, one thread) runs the same configuration.
Figures are particle-steps per second (crush: best of ``REPEATS`` consecutive runs;
LAMMPS: one run after a warm-up); the last line is the crush/LAMMPS ratio. Run it on an
otherwise idle machine: with two busy processes on two cores, OpenMP threads wait on each
other and the two-thread figures collapse.
Packings are cached in ``--cache`` so a rerun only times.
"""

import os
import time
from pathlib import Path

import numpy as np

V_THERMAL = 1e-3  #: standard deviation of the initial velocity components [d sqrt(k_n/m)]
REPEATS = 3  #: crush timings: best of this many consecutive runs of ``steps`` steps


def bench_packing(n, cache, seed=0):
    """The bonded particle of the workload, from the cache or made (and cached)."""
    from . import packing as P
    from .datasets import bonded_dataset, read_bonds, read_packing
    from .io import read_dataset, write_dataset

    path = Path(cache) / f"bench_N{n}_seed{seed}.nc"
    if path.exists():
        ds = read_dataset(path)
        return read_packing(ds), read_bonds(ds)
    t0 = time.perf_counter()
    relaxed, info = P.relax(P.place(n, seed))
    bonds = P.detect_bonds(relaxed)
    ds = bonded_dataset(relaxed, *bonds, 5e-3, info["max_overlap"])
    write_dataset(ds, path, {"packing": {"N": n, "phi": 0.8, "u": 5e-3}}, seed, "bench packing")
    print(f"# packed N = {n} in {time.perf_counter() - t0:.1f} s "
          f"(N_bond/N = {float(ds.bonds_per_disc):.3f})", flush=True)
    return relaxed, bonds


def _velocities(n, seed=1):
    rng = np.random.default_rng(seed)
    return V_THERMAL * rng.standard_normal((n, 2))


def time_crush(packing, bonds, steps, threads, dt):
    """Particle-steps per second of crush's engine with ``threads`` numba threads."""
    import numba

    from .engine import Discs, Simulation

    numba.set_num_threads(threads)
    v = _velocities(packing.n)
    discs = Discs.make(packing.x, packing.y, packing.d, vx=v[:, 0], vy=v[:, 1])
    sim = Simulation(discs, dt=dt, bonds=bonds)
    sim.run(20)  # compiled already; touches the buffers
    best = np.inf
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        sim.run(steps)
        best = min(best, time.perf_counter() - t0)
    return packing.n * steps / best, sim


def time_lammps(packing, bonds, steps, dt):
    from .lammps_ref import run_bonded_benchmark
    from .params import disc_mass

    out = run_bonded_benchmark(np.column_stack([packing.x, packing.y]), packing.d,
                               disc_mass(packing.d), np.column_stack(bonds[:2]),
                               _velocities(packing.n), dt, steps)
    return out["particle_steps_per_s"]


def main(args):
    from .binary import PRODUCTION_DT

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    dt = PRODUCTION_DT
    print(f"# crush bench: bonded crushable particle, phi = 0.80, u = 5e-3, dt = {dt}, "
          f"{args.steps} steps, initial velocities sigma = {V_THERMAL}")
    cols = [f"crush {t} thr" for t in args.threads] + ([] if args.no_lammps else ["LAMMPS 1 thr"])
    print(f"{'N':>8} {'bonds':>8} " + " ".join(f"{c:>14}" for c in cols) + "   (particle-steps/s)")
    last = None
    for n in args.sizes:
        packing, bonds = bench_packing(n, args.cache)
        rates = [time_crush(packing, bonds, args.steps, t, dt)[0] for t in args.threads]
        if not args.no_lammps:
            rates.append(time_lammps(packing, bonds, args.steps, dt))
        print(f"{n:>8} {bonds[0].size:>8} " + " ".join(f"{r:>14.3e}" for r in rates), flush=True)
        last = (n, rates)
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

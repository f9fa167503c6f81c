"""Command line: ``python -m crush {pack,binary,bench} ...``."""

import argparse
import sys

import numpy as np

from .cli_checks import (
    even_int,
    finite_float,
    non_negative_int,
    output_dir,
    output_file,
    positive_int,
    thread_count,
)

#: the factory's area fractions: 0 < phi < PACK_PHI_MAX (``crush.packing.check_n_phi``)
PACK_PHI_MAX = 0.9


def _threads(n):
    if n is not None:
        import numba

        numba.set_num_threads(n)


def cmd_pack(args):
    from . import packing as P
    from .datasets import bonded_dataset
    from .io import write_dataset

    _threads(args.threads)
    relaxed, (bi, bj, rest), info = P.bonded_particle(args.n, args.seed, args.phi, args.u,
                                                      verbose=args.verbose)
    ds = bonded_dataset(relaxed, bi, bj, rest, args.u, info["max_overlap"])
    config = {"packing": {"N": args.n, "phi": args.phi, "u": args.u}}
    write_dataset(ds, args.output, config, args.seed, "pack: place, relax (FIRE), bonds")
    print(f"N            = {relaxed.n}")
    print(f"D            = {relaxed.D:.6g} d")
    print(f"phi          = {relaxed.phi:.6g}")
    print(f"N_bond/N     = {float(ds.bonds_per_disc):.4f}  (rim layer "
          f"{float(ds.bonds_per_disc_outer):.3f}, interior {float(ds.bonds_per_disc_inner):.3f})")
    print(f"max overlap  = {info['max_overlap']:.3g} d")
    print(f"written      : {args.output}")


def _num(value, fmt=".6f"):
    """``value`` formatted, or "n/a" where it has no meaning (NaN)."""
    return "n/a" if not np.isfinite(value) else format(value, fmt)


def cmd_binary(args):
    from . import binary as B
    from .params import ContactLaw

    law = ContactLaw(mu=args.mu)
    d_ij = 0.5 * (args.d1 + args.d2)
    b = args.b if args.angle is None else d_ij * np.sin(np.radians(args.angle))
    start = B.setup(args.d1, args.d2, args.V, b, args.w1, args.w2)
    obs, n_steps = B.collide(start, law, args.dt)
    e_an, t_an = B.analytic_head_on(law, args.d1, args.d2)
    print(f"discs d = {args.d1}, {args.d2} d; V = {args.V} d sqrt(k_n/m); b = {b:.6g} d "
          f"(impact angle {np.degrees(np.arcsin(b / d_ij)):.3g} deg); dt = {args.dt}; "
          f"{n_steps} steps")
    print(f"e_n              = {obs['e_n']:.6f}   (head-on analytic {e_an:.6f})")
    print(f"tangential ratio = {_num(obs['tangential_ratio'])}   "
          f"(v_t before {obs['v_t_before']:.4g}, after {obs['v_t_after']:.4g} d sqrt(k_n/m))")
    print(f"spins after      = {obs['w_after'][0]:.6g}, {obs['w_after'][1]:.6g} sqrt(k_n/m)")
    print(f"contact duration = {obs['contact_duration']:.6f} sqrt(m/k_n)   "
          f"(head-on analytic {t_an:.6f})")
    if args.lammps:
        lmp, _ = B.collide_lammps(start, law, args.dt, n_steps)
        print(f"LAMMPS (same dt) : e_n {lmp['e_n']:.6f}, tangential ratio "
              f"{_num(lmp['tangential_ratio'])}, spins {lmp['w_after'][0]:.6g}, "
              f"{lmp['w_after'][1]:.6g}, duration {lmp['contact_duration']:.6f}")


def check_binary(args):
    """Checks of the binary run that join arguments: impact parameter, time step, speed."""
    from . import binary as B
    from .params import ContactLaw, check_time_step

    law = ContactLaw(mu=args.mu)
    d_ij = 0.5 * (args.d1 + args.d2)
    if args.angle is None and not abs(args.b) < d_ij:
        raise ValueError(f"argument --b: |b| must be below d_ij = (d1 + d2)/2 = {d_ij:g} d, "
                         f"got {args.b:g}")
    try:
        check_time_step(args.dt, law)
    except ValueError as err:
        raise ValueError(f"argument --dt: {err}") from None
    try:
        B.check_speed(args.V, law, args.d1, args.d2, args.dt)
    except ValueError as err:
        raise ValueError(f"argument --V: {err}") from None


def cmd_bench(args):
    from .bench import main as bench_main

    bench_main(args)


def check_bench(args):
    """The thread counts against this process's numba (the default too)."""
    for t in args.threads:
        try:
            thread_count(str(t))
        except argparse.ArgumentTypeError as err:
            raise ValueError(f"argument --threads: {err}") from None


def build_parser():
    from .bench import BENCH_MIN_N
    from .binary import PRODUCTION_DT

    parser = argparse.ArgumentParser(prog="crush", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("pack", help="make a bonded crushable particle (NetCDF)")
    p.add_argument("--n", type=even_int(2), required=True,
                   help="number of constituent discs N (even: N/2 of each size)")
    p.add_argument("--seed", type=non_negative_int, required=True,
                   help="random seed of the placement (>= 0)")
    p.add_argument("--phi", type=finite_float(0.0, PACK_PHI_MAX), default=0.80,
                   help=f"area fraction of the discs in the particle's circle [1], in (0, "
                   f"{PACK_PHI_MAX:g}) (default 0.80)")
    p.add_argument("--u", type=finite_float(0.0), default=5e-3,
                   help="bond factor u [1]: bonds join discs within (1 + u) d_ij, > 0 "
                   "(default 5e-3)")
    p.add_argument("--threads", type=thread_count, default=None,
                   help="numba threads, 1 to NUMBA_NUM_THREADS")
    p.add_argument("--verbose", action="store_true", help="report the relaxation")
    p.add_argument("-o", "--output", type=output_file, required=True,
                   help="output NetCDF file (missing folders are created)")
    p.set_defaults(func=cmd_pack, check=None)

    p = sub.add_parser("binary", help="collide two discs and print the restitution")
    p.add_argument("--d1", type=finite_float(0.0), default=1.0,
                   help="diameter of disc 0 [d], > 0")
    p.add_argument("--d2", type=finite_float(0.0), default=1.0,
                   help="diameter of disc 1 [d], > 0")
    p.add_argument("--V", type=finite_float(0.0), default=0.01,
                   help="relative speed [d sqrt(k_n/m)], > 0 and at most crush.binary.max_speed "
                   "(0.31 for two discs of d = 1 at the production dt)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--b", type=finite_float(), default=0.0,
                   help="impact parameter [d], |b| < (d1 + d2)/2")
    g.add_argument("--angle", type=finite_float(-90.0, 90.0), default=None,
                   help="impact angle [degrees], in (-90, 90)")
    p.add_argument("--w1", type=finite_float(), default=0.0,
                   help="initial spin of disc 0 [sqrt(k_n/m)]")
    p.add_argument("--w2", type=finite_float(), default=0.0,
                   help="initial spin of disc 1 [sqrt(k_n/m)]")
    p.add_argument("--mu", type=finite_float(0.0, lo_open=False), default=0.3,
                   help="friction coefficient [1], >= 0")
    p.add_argument("--dt", type=finite_float(0.0), default=PRODUCTION_DT,
                   help="time step [sqrt(m/k_n)], below the stable limit "
                   "(crush.params.stable_dt_limit)")
    p.add_argument("--lammps", action="store_true", help="also run it in LAMMPS")
    p.set_defaults(func=cmd_binary, check=check_binary)

    p = sub.add_parser("bench", help="engine speed on the bonded and shear workloads, "
                       "per-kernel breakdown, against LAMMPS")
    p.add_argument("--workload", choices=["bonded", "shear", "both"], default="both",
                   help="which workloads to time (default both)")
    p.add_argument("--sizes", type=even_int(BENCH_MIN_N, "the bench's smallest particle"),
                   nargs="+", default=[5000, 20000, 80000],
                   help=f"numbers of discs of the bonded workload (even, >= {BENCH_MIN_N})")
    p.add_argument("--steps", type=positive_int, default=2000,
                   help="time steps per timing (>= 1)")
    p.add_argument("--threads", type=thread_count, nargs="+", default=[1, 2],
                   help="thread counts, each 1 to NUMBA_NUM_THREADS")
    p.add_argument("--no-lammps", action="store_true", help="skip the LAMMPS reference")
    p.add_argument("--breakdown", action=argparse.BooleanOptionalAction, default=True,
                   help="per-kernel ns per disc per step against the core's bandwidth and "
                   "peak (default on)")
    p.add_argument("--shear-M", type=positive_int, default=20,
                   help="shear: crushable particles M (>= 1)")
    p.add_argument("--shear-N", type=even_int(BENCH_MIN_N, "the bench's smallest particle"),
                   default=200, help=f"shear: discs per particle N (even, >= {BENCH_MIN_N})")
    p.add_argument("--shear-rate-log10", type=finite_float(), default=-3.5,
                   help="shear: log10 of the shear rate [sqrt(k_n/m)] (default -3.5)")
    p.add_argument("--cache", type=output_dir, default="results/bench",
                   help="folder for the packings and shear setups (created if missing)")
    p.set_defaults(func=cmd_bench, check=check_bench)
    for command in sub.choices.values():
        command.set_defaults(command_parser=command)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.check is not None:
        try:
            args.check(args)
        except ValueError as err:
            args.command_parser.error(str(err))  # exit status 2, before any computation
    try:
        args.func(args)
    except (ValueError, RuntimeError) as err:
        print(f"crush {args.command}: error: {err}", file=sys.stderr)
        return 2
    return 0

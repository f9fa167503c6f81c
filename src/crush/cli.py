"""Command line: ``python -m crush {pack,binary,bench} ...``."""

import argparse
import sys

import numpy as np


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


def cmd_bench(args):
    from .bench import main as bench_main

    bench_main(args)


def build_parser():
    from .binary import PRODUCTION_DT

    parser = argparse.ArgumentParser(prog="crush", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("pack", help="make a bonded crushable particle (NetCDF)")
    p.add_argument("--n", type=int, required=True, help="number of constituent discs N (even)")
    p.add_argument("--seed", type=int, required=True, help="random seed of the placement")
    p.add_argument("--phi", type=float, default=0.80, help="area fraction (default 0.80)")
    p.add_argument("--u", type=float, default=5e-3, help="bond factor u (default 5e-3)")
    p.add_argument("--threads", type=int, default=None, help="numba threads")
    p.add_argument("--verbose", action="store_true", help="report the relaxation")
    p.add_argument("-o", "--output", required=True, help="output NetCDF file")
    p.set_defaults(func=cmd_pack)

    p = sub.add_parser("binary", help="collide two discs and print the restitution")
    p.add_argument("--d1", type=float, default=1.0, help="diameter of disc 0 [d]")
    p.add_argument("--d2", type=float, default=1.0, help="diameter of disc 1 [d]")
    p.add_argument("--V", type=float, default=0.01, help="relative speed [d sqrt(k_n/m)]")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--b", type=float, default=0.0, help="impact parameter [d]")
    g.add_argument("--angle", type=float, default=None, help="impact angle [degrees]")
    p.add_argument("--w1", type=float, default=0.0, help="initial spin of disc 0 [sqrt(k_n/m)]")
    p.add_argument("--w2", type=float, default=0.0, help="initial spin of disc 1 [sqrt(k_n/m)]")
    p.add_argument("--mu", type=float, default=0.3, help="friction coefficient")
    p.add_argument("--dt", type=float, default=PRODUCTION_DT, help="time step [sqrt(m/k_n)]")
    p.add_argument("--lammps", action="store_true", help="also run it in LAMMPS")
    p.set_defaults(func=cmd_binary)

    p = sub.add_parser("bench", help="engine speed on the bonded and shear workloads, "
                       "per-kernel breakdown, against LAMMPS")
    p.add_argument("--workload", choices=["bonded", "shear", "both"], default="both",
                   help="which workloads to time (default both)")
    p.add_argument("--sizes", type=int, nargs="+", default=[5000, 20000, 80000],
                   help="numbers of discs of the bonded workload")
    p.add_argument("--steps", type=int, default=2000, help="time steps per timing")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts")
    p.add_argument("--no-lammps", action="store_true", help="skip the LAMMPS reference")
    p.add_argument("--breakdown", action=argparse.BooleanOptionalAction, default=True,
                   help="per-kernel ns per disc per step against the core's bandwidth and "
                   "peak (default on)")
    p.add_argument("--shear-M", type=int, default=20, help="shear: crushable particles M")
    p.add_argument("--shear-N", type=int, default=200, help="shear: discs per particle N")
    p.add_argument("--shear-rate-log10", type=float, default=-3.5,
                   help="shear: log10 of the shear rate [sqrt(k_n/m)] (default -3.5)")
    p.add_argument("--cache", default="results/bench",
                   help="folder for the packings and shear setups")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (ValueError, RuntimeError) as err:
        print(f"crush {args.command}: error: {err}", file=sys.stderr)
        return 2
    return 0

"""The crush command line: make a crushable particle, collide two discs or two
particles, shear a setup of many particles, export snapshots for particle viewers, time
the engine, check the sheared stress against LAMMPS, collect a campaign's products, and
write the configuration's page. `crush COMMAND --help` gives each command's arguments
with their units and defaults."""

import argparse
import sys

import numpy as np

from .cli_checks import (
    DefaultsHelp,
    distinct_files,
    even_int,
    finite_float,
    input_file,
    non_negative_int,
    output_dir,
    output_file,
    positive_int,
    thread_count,
)
from .plan import PACK_MIN_N, SETUP_KEYS
from .schema import schema_bounds, schema_default, schema_keys, schema_range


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
    from . import two_discs as B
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
    from . import two_discs as B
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
    from .dev.bench import main as bench_main

    bench_main(args)


def check_bench(args):
    """The thread counts against this process's numba (the default too)."""
    for t in args.threads:
        try:
            thread_count(str(t))
        except argparse.ArgumentTypeError as err:
            raise ValueError(f"argument --threads: {err}") from None


def schema_float(section, key):
    """argparse type of ``section.key`` (of its items, for a list): a finite float within
    the configuration schema's bounds, so that the command line and the workflow accept
    the same values."""
    return finite_float(*schema_range(section, key))


def bounds_text(section, key):
    """The schema's bounds of ``section.key`` in words, for a help text (", > 0")."""
    from .cli_checks import _bounds

    text = _bounds(*schema_range(section, key))
    return f", {text}" if text else ""


def extension_arguments(p, which, study, to):
    """``--restart`` and ``--keep-end`` of a run command: extend ``which`` run (its end
    state in the workflow's results/<study>/ends/..., or written by --keep-end) ``to`` a
    larger end."""
    p.add_argument("--restart", type=input_file, default=None,
                   help=f"extend {which} whose end state this file holds (the workflow's "
                   f"results/{study}/ends/..., or --keep-end) to {to}, bitwise as one run "
                   "made to it at once; the other arguments must be that run's")
    p.add_argument("--keep-end", type=output_file, default=None,
                   help="write the run's end state here (the checkpoint format), to extend "
                   "it later with --restart")
    p.add_argument("--checkpoint", type=output_file, default=None,
                   help="save the run's state here every --checkpoint-minutes of wall time; "
                   "the same command started again resumes from it, bitwise as if it had "
                   "not stopped (removed once the output is written)")
    p.add_argument("--checkpoint-minutes", type=finite_float(0.0), default=10.0,
                   help="wall time between checkpoints [min], > 0")


#: the collision section's keys a run takes (``crush.jobs.collide``), as flags of collide
COLLISION_KEYS = ("dt", "t_max_D_over_V", "sample_dt", "quiet_D_over_V", "quiet_min",
                  "settle_tolerance", "gap")
#: the contact law's keys (config section physics), as flags of collide and shear
PHYSICS_KEYS = ("k_n", "k_t", "eta_n", "eta_t", "mu", "F0_n", "F0_t", "spring_only",
                "bond_dashpots")


#: the setup's flags in words (the schema's shear section has the detail)
SETUP_HELP = {
    "pressure": "pressure the particles are pressed to [k_n]",
    "phi_start": "macroscopic area fraction of the random placement [1]",
    "barostat_time": "barostat relaxation time tau_p [sqrt(m/k_n)]",
    "barostat_modulus": "barostat modulus K [k_n]",
    "settle_window": "window of the settling's mean pressure [sqrt(m/k_n)]",
    "settle_tolerance": "relative tolerance of the settled mean pressure [1]",
    "rest_kinetic": "largest kinetic energy at rest, as a share of P L^2 [1]",
    "settle_max_time": "settling time after which a setup not at rest fails [sqrt(m/k_n)]",
    "dt": "time step [sqrt(m/k_n)]",
    "compress_speed": "speed at which neighbouring centres approach [d sqrt(k_n/m)]",
}


def physics_of(args):
    """The config section ``physics`` of a run command's arguments."""
    return {key: getattr(args, key) for key in PHYSICS_KEYS}


def _job(job, *args, **kw):
    """``job(*args, **kw)``, a refused end state named as the ``--restart`` argument."""
    from .jobs import RestartError

    try:
        return job(*args, **kw)
    except RestartError as err:
        raise ValueError(f"argument --restart: {err}; the command is refused") from None


def cmd_collide(args):
    from . import jobs

    _threads(args.threads)
    run = {"V": args.V, "b": args.b, "snapshots_d_over_V": list(args.snapshots_d_over_V)}
    ds = _job(jobs.collide, args.particle_a, args.particle_b, args.output, physics_of(args),
              {key: getattr(args, key) for key in COLLISION_KEYS}, run, end=args.keep_end,
              checkpoint=args.checkpoint, checkpoint_minutes=args.checkpoint_minutes,
              restart=args.restart, step="crush collide")
    print(f"broken fraction = {float(ds.broken_fraction):.4f}, written: {args.output}")


def cmd_shear(args):
    from . import jobs

    _threads(args.threads)
    run = {"rate_log10": args.rate_log10, "control": args.control, "strain_end": args.strain,
           "dt": args.dt, "sample_strain": args.sample_strain,
           "snapshot_strains": list(args.snapshot_strains), "ramp_strain": args.ramp_strain}
    if args.control == "pressure":
        run.update(pressure=args.pressure, barostat_time=args.barostat_time,
                   barostat_modulus=args.barostat_modulus)
    _job(jobs.shear, args.setup, args.output, physics_of(args), run, end=args.keep_end,
         checkpoint=args.checkpoint, checkpoint_minutes=args.checkpoint_minutes,
         restart=args.restart, step="crush shear")
    print(f"written: {args.output}")


def cmd_setup(args):
    from . import jobs

    _threads(args.threads)
    jobs.setup(args.particles, args.output, physics_of(args),
               {key: getattr(args, key) for key in SETUP_KEYS}, args.seed,
               step="crush setup")
    print(f"written: {args.output}")


def cmd_export(args):
    from .export import export
    from .io import read_dataset

    written = export(read_dataset(args.run), args.output, args.format)
    print(f"{len(written)} file(s): {', '.join(map(str, written))}")


def check_stable_dt(args):
    """The time step against the contact law's stable limit."""
    from .params import ContactLaw, check_time_step

    try:
        check_time_step(args.dt, ContactLaw(**physics_of(args)))
    except ValueError as err:
        raise ValueError(f"argument --dt: {err}") from None


def check_shear(args):
    """The time step, and the arguments that must agree with --strain and --control."""
    check_stable_dt(args)
    if args.snapshot_strains is None:
        args.snapshot_strains = [0.0, args.strain]
    beyond = [g for g in args.snapshot_strains if g > args.strain]
    if beyond:
        raise ValueError(f"argument --snapshot-strains: {beyond} beyond --strain "
                         f"{args.strain:g}")
    if args.sample_strain > args.strain:
        raise ValueError(f"argument --sample-strain: {args.sample_strain:g} is larger than "
                         f"--strain {args.strain:g}")
    if args.pressure is not None and args.control != "pressure":
        raise ValueError("argument --pressure: a target P_yy needs --control pressure (at "
                         "fixed volume nothing holds it)")


def check_collide(args):
    """The time step, and the speed against what the contact law resolves at it."""
    from .params import ContactLaw, particle_max_speed

    check_stable_dt(args)
    limit = particle_max_speed(ContactLaw(**physics_of(args)), args.dt)
    if args.V > limit:
        raise ValueError(f"argument --V: {args.V:g} is beyond {limit:.4g} d sqrt(k_n/m), the "
                         f"fastest collision the contact law resolves at dt = {args.dt:g} "
                         "(crush.params.particle_max_speed)")


#: commands with a parser of their own: name -> (module, help)
#: the arguments that name a file a command reads, and those it writes, with their flags
INPUT_FLAGS = {"particle_a": "A", "particle_b": "B", "setup": "setup", "run": "run",
               "restart": "--restart", "config": "--config", "particles": "particles"}
OUTPUT_FLAGS = {"output": "-o/--output", "keep_end": "--keep-end",
                "checkpoint": "--checkpoint"}

DELEGATED = {
    "validate-shear": ("dev.validate_shear", "sheared stress of unbonded discs against LAMMPS"),
    "reference": ("dev.reference", "add a campaign sitting's products to docs/reference"),
    "config-doc": ("config_doc", "print the configuration keys' page (config/README.md)"),
}


def physics_arguments(p, default):
    """The contact law's flags of a run command (config section ``physics``), with the
    defaults ``default(section, key)`` (the schema's, or those of ``--config``)."""
    g = p.add_argument_group("contact law (config section physics; default: --config's, "
                             "else the paper's)")
    props = schema_keys("physics")
    for key in PHYSICS_KEYS:
        what = props[key]["description"].split(":")[0].split(" (")[0]
        if props[key]["type"] == "boolean":
            g.add_argument("--" + key.replace("_", "-"), dest=key,
                           action=argparse.BooleanOptionalAction,
                           default=default("physics", key), help=what)
        else:
            g.add_argument("--" + key, type=schema_float("physics", key),
                           default=default("physics", key),
                           help=what + bounds_text("physics", key))


def section_arguments(p, section, helps, default):
    """A flag ``--key-name`` per key of config ``section`` in ``helps`` (key -> words), of
    the schema's type and bounds, with the default ``default(section, key)``."""
    for key, what in helps.items():
        p.add_argument("--" + key.replace("_", "-"), dest=key, type=schema_float(section, key),
                       default=default(section, key), help=what + bounds_text(section, key))


def run_arguments(p):
    """A run command's ``--threads`` and ``-o/--output``."""
    p.add_argument("--threads", type=thread_count, default=None,
                   help="numba threads, 1 to NUMBA_NUM_THREADS")
    p.add_argument("-o", "--output", type=output_file, required=True,
                   help="output NetCDF file (missing folders are created)")


def config_argument(p, sections):
    p.add_argument("--config", type=input_file, default=None,
                   help="a configuration file, checked like the workflow's: its "
                   f"{' and '.join(sections)} keys are the defaults of these flags")


def build_parser(config=None):
    """The command line's parser; a run command's defaults are the configuration
    ``config``'s (checked by ``crush.config.check``) where given, else the schema's."""
    from . import __version__
    from .params import PRODUCTION_DT

    RATES = schema_bounds("shear", "rates_log10")  # noqa: N806 (the schema's range)

    def default(section, key):
        return config[section][key] if config is not None else schema_default(section, key)

    parser = argparse.ArgumentParser(prog="crush", description=__doc__)
    parser.add_argument("--version", action="version", version=f"crush {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    formatter = DefaultsHelp

    p = sub.add_parser("pack", help="make a bonded crushable particle (NetCDF)",
                       formatter_class=formatter)
    p.add_argument("--n", type=even_int(PACK_MIN_N, "N/2 discs of each size; the factory "
                                        "relaxes no smaller particle"), required=True,
                   help=f"number of constituent discs N (even: N/2 of each size, >= "
                   f"{PACK_MIN_N})")
    p.add_argument("--seed", type=non_negative_int, required=True,
                   help="random seed of the placement (>= 0)")
    p.add_argument("--phi", type=schema_float("packing", "phi"),
                   default=schema_default("packing", "phi"),
                   help="area fraction of the discs in the particle's circle [1]"
                   + bounds_text("packing", "phi"))
    p.add_argument("--u", type=schema_float("packing", "u"),
                   default=schema_default("packing", "u"),
                   help="bond factor u [1]: bonds join discs within (1 + u) d_ij"
                   + bounds_text("packing", "u"))
    p.add_argument("--threads", type=thread_count, default=None,
                   help="numba threads, 1 to NUMBA_NUM_THREADS")
    p.add_argument("--verbose", action="store_true", help="report the relaxation")
    p.add_argument("-o", "--output", type=output_file, required=True,
                   help="output NetCDF file (missing folders are created)")
    p.set_defaults(func=cmd_pack, check=None)

    p = sub.add_parser("binary", help="collide two discs and print the restitution",
                       formatter_class=formatter)
    p.add_argument("--d1", type=finite_float(0.0), default=1.0,
                   help="diameter of disc 0 [d], > 0")
    p.add_argument("--d2", type=finite_float(0.0), default=1.0,
                   help="diameter of disc 1 [d], > 0")
    p.add_argument("--V", type=finite_float(0.0), default=0.01,
                   help="relative speed [d sqrt(k_n/m)], > 0 and at most crush.params.max_speed "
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
    p.add_argument("--mu", type=schema_float("physics", "mu"),
                   default=schema_default("physics", "mu"),
                   help="friction coefficient [1]" + bounds_text("physics", "mu"))
    p.add_argument("--dt", type=finite_float(0.0), default=PRODUCTION_DT,
                   help="time step [sqrt(m/k_n)], below the stable limit "
                   "(crush.params.stable_dt_limit)")
    p.add_argument("--lammps", action="store_true", help="also run it in LAMMPS")
    p.set_defaults(func=cmd_binary, check=check_binary)

    p = sub.add_parser("bench", help="engine speed on the bonded and shear workloads, "
                       "per-kernel breakdown, against LAMMPS", formatter_class=formatter)
    p.add_argument("--workload", choices=["bonded", "shear", "both"], default="both",
                   help="which workloads to time")
    p.add_argument("--sizes", type=even_int(PACK_MIN_N, "the bench's smallest particle"),
                   nargs="+", default=[5000, 20000, 80000],
                   help=f"numbers of discs of the bonded workload (even, >= {PACK_MIN_N})")
    p.add_argument("--steps", type=positive_int, default=2000,
                   help="time steps per timing (>= 1)")
    p.add_argument("--threads", type=thread_count, nargs="+", default=[1, 2],
                   help="thread counts, each 1 to NUMBA_NUM_THREADS")
    p.add_argument("--no-lammps", action="store_true", help="skip the LAMMPS reference")
    p.add_argument("--breakdown", action=argparse.BooleanOptionalAction, default=True,
                   help="per-kernel ns per disc per step against the core's bandwidth and "
                   "peak")
    p.add_argument("--shear-M", type=positive_int, default=20,
                   help="shear: crushable particles M (>= 1)")
    p.add_argument("--shear-N", type=even_int(PACK_MIN_N, "the bench's smallest particle"),
                   default=200, help=f"shear: discs per particle N (even, >= {PACK_MIN_N})")
    p.add_argument("--shear-rate-log10", type=finite_float(*RATES, False, False), default=-3.5,
                   help=f"shear: log10 of the shear rate [sqrt(k_n/m)], in [{RATES[0]:g}, "
                   f"{RATES[1]:g}]")
    p.add_argument("--cache", type=output_dir, default="results/bench",
                   help="folder for the packings and shear setups (created if missing)")
    p.set_defaults(func=cmd_bench, check=check_bench)

    p = sub.add_parser("collide", help="collide two crushable particles (NetCDF)",
                       formatter_class=formatter)
    p.add_argument("particle_a", metavar="A", type=input_file,
                   help="particle A: a NetCDF file of `crush pack` or of the workflow's "
                   "bond rule")
    p.add_argument("particle_b", metavar="B", type=input_file, help="particle B, likewise")
    p.add_argument("--V", type=finite_float(0.0), required=True,
                   help="relative speed V [d sqrt(k_n/m)], > 0")
    p.add_argument("--b", type=finite_float(0.0, 1.0, lo_open=False), default=0.0,
                   help="impact parameter b [D], in [0, 1)")
    p.add_argument("--dt", type=schema_float("collision", "dt"),
                   default=default("collision", "dt"),
                   help="time step [sqrt(m/k_n)], below the stable limit")
    section_arguments(p, "collision", {
        "t_max_D_over_V": "longest run [D/V]",
        "sample_dt": "sampling interval [sqrt(m/k_n)]",
        "quiet_D_over_V": "end window [D/V]",
        "quiet_min": "shortest end window [sqrt(m/k_n)]",
        "settle_tolerance": "settled: relative speed below this share of V",
        "gap": "initial surface gap [d]"}, default)
    p.add_argument("--snapshots-d-over-V", dest="snapshots_d_over_V", type=finite_float(
        0.0, lo_open=False), nargs="*", default=[], help="snapshot times [d/V], >= 0")
    run_arguments(p)
    extension_arguments(p, "the run cut at its t_max", "collision", "a larger --t-max-D-over-V")
    config_argument(p, ["physics", "collision"])
    physics_arguments(p, default)
    p.set_defaults(func=cmd_collide, check=check_collide)

    p = sub.add_parser("setup", help="press crushable particles into a periodic box, at rest, "
                       "ready to shear (NetCDF)", formatter_class=formatter)
    p.add_argument("particles", nargs="+", type=input_file,
                   help="the bonded particles: NetCDF files of `crush pack` or of the "
                   "workflow's grain rule (the paper's box holds 20)")
    p.add_argument("--seed", type=non_negative_int, default=0,
                   help="seed of the random placement (>= 0)")
    section_arguments(p, "shear", {key: SETUP_HELP[key] for key in SETUP_KEYS}, default)
    run_arguments(p)
    config_argument(p, ["physics", "shear"])
    physics_arguments(p, default)
    p.set_defaults(func=cmd_setup, check=check_stable_dt)

    p = sub.add_parser("shear", help="shear a setup of many particles (NetCDF)",
                       formatter_class=formatter)
    p.add_argument("setup", type=input_file,
                   help="a NetCDF file of the workflow's shear_setup rule")
    p.add_argument("--rate-log10", type=finite_float(*RATES, False, False), required=True,
                   help=f"log10 of the shear rate gamma_dot [sqrt(k_n/m)], in "
                   f"[{RATES[0]:g}, {RATES[1]:g}]")
    p.add_argument("--strain", type=schema_float("shear", "strain_end"),
                   default=default("shear", "strain_end"),
                   help="final strain" + bounds_text("shear", "strain_end"))
    p.add_argument("--control", choices=["volume", "pressure"], default="volume",
                   help="fixed volume, or fixed normal stress P_yy")
    p.add_argument("--pressure", type=schema_float("shear", "pressure"), default=None,
                   help="target P_yy [k_n] under pressure control (default: the setup's)")
    p.add_argument("--dt", type=schema_float("shear", "dt"),
                   default=default("shear", "dt"),
                   help="time step [sqrt(m/k_n)], below the stable limit")
    p.add_argument("--sample-strain", type=schema_float("shear", "sample_strain"),
                   default=default("shear", "sample_strain"),
                   help="strain between samples" + bounds_text("shear", "sample_strain"))
    p.add_argument("--snapshot-strains", type=schema_float("shear", "snapshot_strains"),
                   nargs="*", default=None,
                   help="strains of the snapshots, each within --strain (default: 0 and "
                   "--strain)" + bounds_text("shear", "snapshot_strains"))
    section_arguments(p, "shear", {key: SETUP_HELP[key]
                                   for key in ("barostat_time", "barostat_modulus")}, default)
    run_arguments(p)
    p.add_argument("--ramp-strain", type=schema_float("shear", "ramp_strain"),
                   default=default("shear", "ramp_strain"),
                   help="strain over which the rate ramps up from rest (0: an impulsive "
                   "start)" + bounds_text("shear", "ramp_strain"))
    extension_arguments(p, "the run", "shear", "--strain")
    config_argument(p, ["physics", "shear"])
    physics_arguments(p, default)
    p.set_defaults(func=cmd_shear, check=check_shear)

    p = sub.add_parser("export", help="a run's snapshots for OVITO (extended XYZ) or "
                       "ParaView (VTK)", formatter_class=formatter)
    p.add_argument("run", type=input_file, help="a collision or shear run (NetCDF) with "
                   "snapshots")
    p.add_argument("--format", choices=["xyz", "vtk"], default="xyz",
                   help="xyz: one extended XYZ file, a frame per snapshot; vtk: "
                   "OUTPUT_<k>.vtu per snapshot, bonds as lines")
    p.add_argument("-o", "--output", type=output_file, required=True,
                   help="output file (vtk: the stem of the files)")
    p.set_defaults(func=cmd_export, check=None)

    for name, (_, what) in DELEGATED.items():
        p = sub.add_parser(name, help=what + f" (crush {name} --help)", add_help=False)
        p.add_argument("args", nargs=argparse.REMAINDER)
        p.set_defaults(func=None, check=None)
    for command in sub.choices.values():
        command.set_defaults(command_parser=command)
    return parser


def _named_files(args, flags):
    """``{flag: path}`` of the file arguments ``flags`` names (a list's items numbered)."""
    named = {}
    for name, flag in flags.items():
        value = getattr(args, name, None)
        if isinstance(value, list):
            named.update({f"{flag}[{k}]": path for k, path in enumerate(value)})
        else:
            named[flag] = value
    return named


def _config(argv):
    """The configuration that a run command's ``--config`` names, checked like the
    workflow's (None without one); a bad one ends the command with its message."""
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--config", default=None)
    path = pre.parse_known_args(argv)[0].config
    if path is None:
        return None
    import yaml

    from .config import ConfigError, check

    try:
        with open(path) as fh:
            return check(yaml.safe_load(fh) or {})
    except (OSError, yaml.YAMLError, ConfigError) as err:
        print(f"crush {argv[0] if argv else ''}: error: argument --config: {err}",
              file=sys.stderr)
        raise SystemExit(2) from None


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in DELEGATED:  # its own parser, its own --help
        from importlib import import_module

        module = import_module(f".{DELEGATED[argv[0]][0]}", __package__)
        return module.main(argv[1:], prog=f"crush {argv[0]}") or 0
    args = build_parser(_config(argv)).parse_args(argv)
    try:
        distinct_files(_named_files(args, INPUT_FLAGS), _named_files(args, OUTPUT_FLAGS))
        if args.check is not None:
            args.check(args)
    except ValueError as err:
        args.command_parser.error(str(err))  # exit status 2, before any computation
    try:
        args.func(args)
    except (ValueError, RuntimeError) as err:
        print(f"crush {args.command}: error: {err}", file=sys.stderr)
        return 2
    return 0

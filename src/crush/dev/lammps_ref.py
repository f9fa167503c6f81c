"""LAMMPS as the reference engine, for validation and for speed.

Drives the PyPI ``lammps`` package (its library needs ``libmpi.so.12`` from the
PyPI ``mpich`` wheel) in serial, one MPI rank, no accelerator suffix. Nothing
here adds physics: the contact law is LAMMPS ``pair_style granular`` with

    pair_coeff * * hooke k_n eta_n tangential linear_history k_t eta_t_ratio mu damping velocity

which is the model's contact law (``docs/model.md``) but for the lever arms of the sliding
velocity (LAMMPS uses the full radii; for contacts the difference is O(delta/d)), integrated by
``fix nve/sphere disc`` (moment of inertia m d^2/8) plus ``fix enforce2d``.

Units are the model's: small diameter d = 1, small mass m = 1, k_n = 1; time in
sqrt(m/k_n), speed in d sqrt(k_n/m), force in k_n d. LAMMPS runs in ``units lj``
with these numbers. Spin omega is about +z (counter-clockwise positive).
"""

from __future__ import annotations

import ctypes
import glob
import importlib.metadata
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..barostat import box_strain_rate

LAMMPS_ARGS = ["-log", "none", "-screen", "none", "-nocite"]

_constructor = None


def _find_libmpi() -> list[str]:
    """Candidate paths of libmpi.so.12: the mpich wheel's files, then sys.prefix/lib."""
    found = []
    try:
        dist = importlib.metadata.distribution("mpich")
        for f in dist.files or ():
            if f.name.startswith("libmpi.so.12"):
                found.append(str(Path(dist.locate_file(f)).resolve()))
    except importlib.metadata.PackageNotFoundError:
        pass
    for prefix in dict.fromkeys([sys.prefix, sys.base_prefix]):
        found += sorted(glob.glob(os.path.join(prefix, "lib", "libmpi.so.12*")))
    return [p for p in dict.fromkeys(found) if os.path.isfile(p)]


def load_lammps():
    """Make the LAMMPS Python module usable; return a no-argument constructor.

    ``libmpi.so.12`` (from the mpich wheel) is preloaded with RTLD_GLOBAL so that
    ``liblammps.so`` resolves against it. The constructor returns a fresh
    ``lammps.lammps`` instance with log, screen output and citation notice off.
    Raises RuntimeError when LAMMPS cannot be loaded.
    """
    global _constructor
    if _constructor is not None:
        return _constructor
    # Serial reference: one OpenMP thread (no omp styles are used anyway).
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    errors = []
    candidates = _find_libmpi()
    for path in candidates:
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
            break
        except OSError as exc:
            errors.append(f"{path}: {exc}")
    else:
        try:  # a system MPI on the loader path would also do
            ctypes.CDLL("libmpi.so.12", mode=ctypes.RTLD_GLOBAL)
        except OSError as exc:
            errors.append(f"libmpi.so.12 by name: {exc}")
            raise RuntimeError(
                "cannot load libmpi.so.12 (needed by LAMMPS): install the PyPI 'mpich' "
                f"wheel; tried {candidates or 'no candidate files'}; errors: {errors}"
            ) from exc
    try:
        import lammps

        def make():
            return lammps.lammps(cmdargs=list(LAMMPS_ARGS))

        make().close()  # fail here, not at first use
    except Exception as exc:  # ImportError, OSError from the library, LAMMPS errors
        raise RuntimeError(
            f"cannot start LAMMPS (PyPI package 'lammps'): {type(exc).__name__}: {exc}"
        ) from exc
    _constructor = make
    return make


@contextmanager
def _session():
    """A fresh LAMMPS instance, closed on normal exit.

    After a LAMMPS error the instance is left open: closing it can then abort the whole
    process (seen with a failed bond_style), which would hide the Python exception.
    """
    lmp = load_lammps()()
    yield lmp
    lmp.close()


def _f(a) -> str:
    """A float as an exact, plain LAMMPS number."""
    return repr(float(a))


def _granular_pair_coeff(k_n, eta_n, k_t, eta_t_ratio, mu) -> str:
    return (
        f"pair_coeff * * hooke {_f(k_n)} {_f(eta_n)} "
        f"tangential linear_history {_f(k_t)} {_f(eta_t_ratio)} {_f(mu)} damping velocity"
    )


def _granular_disc_commands(k_n, eta_n, k_t, eta_t_ratio, mu, skin, dt) -> list[str]:
    """The contact law, neighbour list and 2D disc integrator shared by every run:
    ``pair_style granular`` (see ``_granular_pair_coeff``), ``fix nve/sphere disc``
    (I = 0.5 m r^2 = m d^2 / 8), ``fix enforce2d``, time step ``dt``."""
    return [
        "pair_style granular",
        _granular_pair_coeff(k_n, eta_n, k_t, eta_t_ratio, mu),
        f"neighbor {_f(skin)} bin",
        "neigh_modify every 1 delay 0 check yes",
        "fix integrate all nve/sphere disc",
        "fix flat all enforce2d",
        f"timestep {_f(dt)}",
    ]


def _by_id(lmp, name: str, ncol: int | None) -> np.ndarray:
    """Per-atom array `name` as a float64 copy, rows ordered by atom id (serial run)."""
    ids = np.asarray(lmp.numpy.extract_atom("id"))
    nlocal = lmp.extract_global("nlocal")
    a = np.asarray(lmp.numpy.extract_atom(name))[:nlocal]
    a = a[np.argsort(ids[:nlocal])]
    return np.array(a if ncol is None else a[:, :ncol], dtype=np.float64)


def run_binary(d, m, x, v, omega, dt, n_steps, k_n=1.0, eta_n=1.0, k_t=1.0,
               eta_t_ratio=1.0, mu=0.3):
    """Two discs under the granular contact law; return the state after n_steps.

    d, m: (2,) diameters and masses; x, v: (2, 2) positions and velocities;
    omega: (2,) spins about +z; dt: time step. Disc i is LAMMPS atom i+1.
    Open (shrink-wrapped) box, no gravity, no limit_damping.
    Returns dict(x=(2, 2), v=(2, 2), omega=(2,)) as float64 arrays.
    """
    d, m, omega = (np.asarray(a, dtype=float).reshape(2) for a in (d, m, omega))
    x, v = (np.asarray(a, dtype=float).reshape(2, 2) for a in (x, v))
    lo = x.min(axis=0) - 2 * d.max() - 1.0
    hi = x.max(axis=0) + 2 * d.max() + 1.0
    with _session() as lmp:
        lmp.commands_list([
            "units lj",
            "dimension 2",
            "atom_style sphere",
            "atom_modify map array",
            "boundary m m p",
            f"region box block {_f(lo[0])} {_f(hi[0])} {_f(lo[1])} {_f(hi[1])} -0.5 0.5",
            "create_box 1 box",
        ])
        for i in range(2):
            a = i + 1
            lmp.commands_list([
                f"create_atoms 1 single {_f(x[i, 0])} {_f(x[i, 1])} 0.0",
                f"set atom {a} diameter {_f(d[i])}",
                f"set atom {a} mass {_f(m[i])}",  # after diameter: per-atom mass exactly m
                f"set atom {a} vx {_f(v[i, 0])} vy {_f(v[i, 1])} vz 0.0",
                f"set atom {a} omega 0.0 0.0 {_f(omega[i])}",
            ])
        lmp.commands_list(["comm_modify vel yes",
                           *_granular_disc_commands(k_n, eta_n, k_t, eta_t_ratio, mu, 0.5, dt)])
        if not np.allclose(_by_id(lmp, "rmass", None), m, rtol=1e-15, atol=0):
            raise RuntimeError("LAMMPS per-atom masses differ from the requested ones")
        lmp.command(f"run {int(n_steps)}")
        if lmp.get_natoms() != 2:
            raise RuntimeError("LAMMPS lost an atom")
        return dict(x=_by_id(lmp, "x", 2), v=_by_id(lmp, "v", 2),
                    omega=_by_id(lmp, "omega", 3)[:, 2].copy())


def _write_data(path, title, x, d, m, v, lo, hi, bonded, omega=None, bonds=(),
                triclinic=False):
    """LAMMPS data file of discs in the box [lo, hi] (x, y): atoms (``bonded``: atom_style
    bpm/sphere, id mol type diameter density x y z, then the bond header and ``bonds``;
    else atom_style sphere, id type diameter density x y z), velocities and spins
    ``omega`` (zero by default). ``triclinic``: a zero tilt line, so that fix deform may
    tilt the box."""
    n = len(x)
    omega = np.zeros(n) if omega is None else omega
    # sphere and bpm/sphere turn the density column into mass with the 3D volume
    # 4/3 pi r^3 (also in 2D); the callers check the masses read back.
    dens = m / (np.pi / 6.0 * d**3)
    mol = " 1" if bonded else ""
    with open(path, "w") as f:
        f.write(f"{title}\n\n{n} atoms\n1 atom types\n")
        if bonded:
            f.write(f"{len(bonds)} bonds\n1 bond types\n")
        f.write(f"\n{_f(lo[0])} {_f(hi[0])} xlo xhi\n{_f(lo[1])} {_f(hi[1])} ylo yhi\n"
                "-0.5 0.5 zlo zhi\n" + ("0.0 0.0 0.0 xy xz yz\n" if triclinic else ""))
        f.write(f"\nAtoms # {'bpm/sphere' if bonded else 'sphere'}\n\n")
        for i in range(n):
            f.write(f"{i + 1}{mol} 1 {_f(d[i])} {_f(dens[i])} {_f(x[i, 0])} {_f(x[i, 1])} 0.0\n")
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write(f"{i + 1} {_f(v[i, 0])} {_f(v[i, 1])} 0.0 0.0 0.0 {_f(omega[i])}\n")
        if len(bonds):
            f.write("\nBonds\n\n")
            for b, (i, j) in enumerate(bonds):
                f.write(f"{b + 1} 1 {i + 1} {j + 1}\n")


def run_bonded_benchmark(x, d, m, bonds, v, dt, n_steps, k_n=1.0, eta_n=1.0, mu=0.3,
                         F0=5e-3, k_t=None, eta_t_ratio=1.0, breakable=False, skin=0.2,
                         warmup_steps=10):
    """Speed reference: N bonded discs in LAMMPS, serial; time `run n_steps`.

    x: (N, 2) positions, d: (N,) diameters, m: (N,) masses, v: (N, 2) velocities,
    bonds: (n_bonds, 2) 0-based index pairs, rest length = distance at creation.

    Bonds are ``bond_style bpm/spring``: central force F = k (r0 - r) - gamma (r_hat . v_ij)
    along r_hat (positive = repulsive), k in force/distance, gamma in force/velocity; so
    k = k_n and gamma = eta_n give exactly the model's bonded normal force
    k_n (L0 - r) - eta_n v_n. bpm/spring has no tangential bond force. The smoothing
    factor is off (``smooth no``). With ``breakable=False`` (default) bonds never break
    (``break no``). With ``breakable=True`` a bond breaks at |r - r0| / r0 > ecrit with
    ecrit = F0 / (k_n <r0>): the model's pure-tension break for the mean rest length
    (LAMMPS also breaks bonds in compression, and ignores the tangential force).
    ``overlay/pair yes`` with ``special_bonds lj/coul 1 1 1`` (required by the BPM docs for
    overlaid pairs) keeps the granular contact law on every pair, bonded or not.

    Returns dict(seconds, particle_steps_per_s = N n_steps / seconds, n, n_bonds,
    momentum_before, momentum_after (2,), natoms_after, bonds_after).
    """
    x = np.asarray(x, dtype=float).reshape(-1, 2)
    n = len(x)
    d = np.asarray(d, dtype=float).reshape(n)
    m = np.asarray(m, dtype=float).reshape(n)
    v = np.asarray(v, dtype=float).reshape(n, 2)
    bonds = np.asarray(bonds, dtype=np.int64).reshape(-1, 2)
    if k_t is None:
        k_t = k_n
    r0 = np.linalg.norm(x[bonds[:, 0]] - x[bonds[:, 1]], axis=1)
    if breakable:
        ecrit = F0 / (k_n * r0.mean())
        bond_style = "bond_style bpm/spring overlay/pair yes smooth no break yes"
    else:
        ecrit = 1.0  # ignored with break no
        bond_style = "bond_style bpm/spring overlay/pair yes smooth no break no"
    with _session() as lmp:
        with tempfile.TemporaryDirectory() as tmp:
            data = os.path.join(tmp, "bonded.data")
            margin = 2 * d.max() + 1.0
            _write_data(data, "crush bonded benchmark", x, d, m, v, x.min(axis=0) - margin,
                        x.max(axis=0) + margin, bonded=True, bonds=bonds)
            lmp.commands_list([
                "units lj",
                "dimension 2",
                "atom_style bpm/sphere",
                "boundary m m p",
                "special_bonds lj/coul 1 1 1",  # all weights 1: pair forces overlaid
                f"read_data {data}",
            ])
        lmp.commands_list([
            bond_style,  # after the box exists (its history fix needs one)
            f"bond_coeff 1 {_f(k_n)} {_f(ecrit)} {_f(eta_n)}",
            # ghost cutoff covering the longest bond and the largest contact
            "comm_modify vel yes cutoff "
            f"{_f(max(2.0 * d.max(), 1.5 * r0.max(initial=0.0)) + skin)}",
            *_granular_disc_commands(k_n, eta_n, k_t, eta_t_ratio, mu, skin, dt),
        ])
        if not np.allclose(_by_id(lmp, "rmass", None), m, rtol=1e-12, atol=0):
            raise RuntimeError("LAMMPS per-atom masses differ from the requested ones")
        p_before = (m[:, None] * v).sum(axis=0)
        lmp.command(f"run {int(warmup_steps)}")  # setup: neighbour lists, bond reference state
        t0 = time.perf_counter()
        lmp.command(f"run {int(n_steps)} pre no post no")
        seconds = time.perf_counter() - t0
        mm = _by_id(lmp, "rmass", None)
        p_after = (mm[:, None] * _by_id(lmp, "v", 2)).sum(axis=0)
        lmp.command("compute nb all nbond/atom")
        lmp.command("run 0 post no")
        nbond = float(np.asarray(lmp.numpy.extract_compute("nb", 1, 1)).sum()) / 2.0
        return dict(seconds=seconds, particle_steps_per_s=n * int(n_steps) / seconds,
                    n=n, n_bonds=len(bonds), momentum_before=p_before,
                    momentum_after=p_after, natoms_after=int(lmp.get_natoms()),
                    bonds_after=nbond)


def run_shear(x, d, m, v, L, rate, dt, n_steps, sample_every, omega=None, k_n=1.0,
              eta_n=1.0, k_t=1.0, eta_t_ratio=1.0, mu=0.3, skin=0.3, pressure=None,
              barostat_time=None, barostat_modulus=None, barostat_every=1):
    """Simple shear of N unbonded discs in a periodic square box, LAMMPS serial; at fixed
    volume, or with the box height following P_yy (``pressure``).

    x: (N, 2) positions in [0, L)^2, d: (N,) diameters, m: (N,) masses, v: (N, 2)
    velocities (the streaming profile included: the caller passes e.g. v_x = rate (y - L/2)
    plus the peculiar part), omega: (N,) spins about +z (default 0); L: box side [d];
    rate: shear rate gamma_dot [sqrt(k_n/m)]; dt: time step; n_steps steps, the pressure
    tensor sampled every ``sample_every`` steps (step 0 included).

    Box: triclinic, periodic, tilted by ``fix deform 1 xy erate rate remap v flip yes``
    (tilt xy = rate L t, mod L by flips): this is the Lees-Edwards box of
    ``crush.kernels.geometry`` (image above shifted by +rate L t, moving with +rate L; a
    disc crossing y = L has rate L taken off its v_x). ``comm_modify vel yes`` gives the
    ghosts the streaming velocity jump too. Contact law and integrator as ``run_binary``.
    fix deform sets the tilt at the end of each step, so the forces of step n see the tilt
    of step n - 1 (an image-offset lag of rate L dt); crush advances the offset first.

    Pressure tensor [k_n] (force per length, area A = L^2; compression positive, so
    P_xy < 0 for rate > 0, shear stress -P_xy): the virial part is ``compute pressure NULL
    virial`` (sum over pairs r_ij f_ij / A); the kinetic part is sum m u u / A with the
    peculiar velocity u = v - rate (y - L/2) e_x, computed in LAMMPS from per-atom
    variables (the same definition as ``crush.observables.stress_tensor`` with y_mid the
    box's centre, L/2; LAMMPS keeps y in [0, L] under an xy tilt).

    Pressure control (``pressure`` P_t [k_n], ``barostat_time`` tau_p [sqrt(m/k_n)],
    ``barostat_modulus`` K [k_n]): crush's Berendsen box (``crush.barostat``) driven from
    here, since LAMMPS's ``fix press/berendsen`` refuses a triclinic box: the run goes in
    pieces of ``barostat_every`` steps; after each, P_yy (virial plus ``sum m v_y^2``,
    over the area) gives the box strain rate ``crush.barostat.box_strain_rate`` and
    ``change_box all y scale (1 + rate every dt) remap`` scales L_y and every y about the
    box's centre (the tilt, crush's image offset, is kept). Each piece is a new ``run``,
    at whose start ``fix deform`` takes the tilt rate ``rate L_y`` of the current height:
    the velocity jump of crush's box. The kinetic part of the stress is taken relative to
    the profile about the box's centre, ``(ylo + yhi)/2``.
    Returns dict(step, t, p_xx, p_yy, p_xy, p = (p_xx + p_yy)/2, l_y (box height [d]),
    virial (K, 3) xx yy xy, kinetic (K, 3) xx yy xy, seconds (wall time of the run),
    natoms_after, x, v, omega (final, rows by atom id; x wrapped into the tilted box)).
    """
    if pressure is not None and not (pressure > 0 and barostat_time is not None
                                     and barostat_time > 0 and barostat_modulus is not None
                                     and barostat_modulus > 0 and barostat_every >= 1):
        raise ValueError("pressure control needs pressure, barostat_time, barostat_modulus "
                         f"> 0 and barostat_every >= 1, got {pressure}, {barostat_time}, "
                         f"{barostat_modulus}, {barostat_every}")
    x = np.asarray(x, dtype=float).reshape(-1, 2)
    n = len(x)
    d = np.asarray(d, dtype=float).reshape(n)
    m = np.asarray(m, dtype=float).reshape(n)
    v = np.asarray(v, dtype=float).reshape(n, 2)
    omega = np.zeros(n) if omega is None else np.asarray(omega, dtype=float).reshape(n)
    L = float(L)
    if np.any(x < 0) or np.any(x >= L):
        raise ValueError("positions must lie in [0, L)")
    every = int(sample_every)
    n_steps = int(n_steps)
    if every < 1 or n_steps < 0:
        raise ValueError("need sample_every >= 1 and n_steps >= 0")
    with _session() as lmp, tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "shear.data")
        out = os.path.join(tmp, "stress.txt")
        _write_data(data, "crush sheared packing", x, d, m, v, (0.0, 0.0), (L, L),
                    bonded=False, omega=omega, triclinic=True)
        lmp.commands_list([
            "units lj",
            "dimension 2",
            "atom_style sphere",
            "atom_modify map array",
            "boundary p p p",
            f"read_data {data}",
        ])
        if not np.allclose(_by_id(lmp, "rmass", None), m, rtol=1e-12, atol=0):
            raise RuntimeError("LAMMPS per-atom masses differ from the requested ones")
        lmp.commands_list([
            "comm_modify vel yes",
            *_granular_disc_commands(k_n, eta_n, k_t, eta_t_ratio, mu, skin, dt),
            f"fix shear all deform 1 xy erate {_f(rate)} remap v flip yes",
            "compute pv all pressure NULL virial",
            "variable ly equal ly",
            "variable area equal lx*ly",
            f"variable ux atom vx-{_f(rate)}*(y-0.5*(ylo+yhi))",
            "variable kxx atom mass*v_ux*v_ux",
            "variable kyy atom mass*vy*vy",
            "variable kxy atom mass*v_ux*vy",
            "compute kin all reduce sum v_kxx v_kyy v_kxy",
            f"fix stress all ave/time {every} 1 {every} "
            f"c_pv[1] c_pv[2] c_pv[4] c_kin[1] c_kin[2] c_kin[3] v_ly v_area "
            f"file {out} format ' %.17g'",
            "thermo 0",
            # P_yy on the last step of every run (thermo prints it), for the barostat
            "thermo_style custom step c_pv[2] c_kin[2]",
            "variable pyy equal c_pv[2]+c_kin[2]/(lx*ly)",
        ])
        t0 = time.perf_counter()
        if pressure is None:
            lmp.command(f"run {n_steps}")
        else:
            for done in range(0, n_steps, barostat_every):
                piece = min(barostat_every, n_steps - done)
                lmp.command(f"run {piece} post no")
                if piece == barostat_every:
                    p_yy = lmp.extract_variable("pyy")
                    eps = box_strain_rate(p_yy, pressure, barostat_modulus, barostat_time,
                                          rate)
                    lmp.command(f"change_box all y scale {_f(1.0 + eps * piece * dt)} remap")
        seconds = time.perf_counter() - t0
        natoms = int(lmp.get_natoms())
        if natoms != n:
            raise RuntimeError(f"LAMMPS lost atoms: {natoms} of {n} left")
        xf, vf = _by_id(lmp, "x", 2), _by_id(lmp, "v", 2)
        wf = _by_id(lmp, "omega", 3)[:, 2].copy()
        lmp.command("unfix stress")  # flush and close the file
        rows = np.loadtxt(out, comments="#", ndmin=2)
    step = rows[:, 0].astype(np.int64)
    vir = rows[:, 1:4]  # already divided by the area (pressure units)
    kin = rows[:, 4:7] / rows[:, 8:9]
    p_xx, p_yy, p_xy = (vir[:, k] + kin[:, k] for k in range(3))
    return dict(step=step, t=step * float(dt), p_xx=p_xx, p_yy=p_yy, p_xy=p_xy,
                p=0.5 * (p_xx + p_yy), l_y=rows[:, 7], virial=vir, kinetic=kin, seconds=seconds,
                natoms_after=natoms, x=xf, v=vf, omega=wf)

"""Many crushable particles under simple shear with Lees-Edwards boundaries (paper 3.2).

Setup (``setup``): M bonded particles from the factory, each turned by a random angle,
placed at random in a periodic square box at the macroscopic fraction ``phi_quench`` =
0.80 (the particles' circles at random centres, their overlaps removed by a FIRE quench as
soft discs: disordered, where a slow stepwise compression of these equal circles
crystallises them), then compressed with the dynamics running: every few steps the box
shrinks by a small factor and every fragment is moved rigidly with its centre of mass
(``crush.barostat.rescale_box``: the particles are never strained by the box), at a rate
set by the speed at which neighbouring centres approach (``compress_speed``, well below
the breakage threshold V_c ~ 1e-2), until the pressure reaches its target; an isotropic
barostat then holds it while the system settles until at rest (``_settle``), and the
velocities are set to zero. (Or, with ``phi_M``: compressed to that macroscopic fraction
``sum(pi D^2/4) / L^2`` and held for ``settle_time``.) The tangential springs of bonds and
contacts are kept with the state, so that a run starts from the forces the setup ended
with. Bonds can break where particles press on each other; the setup reports how many did.

Run (``run_shear``): the particles start with their centres of mass on the linear profile
``v_x = gamma_dot (y - L/2)`` (each particle moves rigidly: a velocity gradient inside a
particle would load its bonds through the dashpots), or, with a ramp (``RateSchedule``), on
a profile whose rate rises with the box's from gamma_dot/50 to gamma_dot; the image offset
and velocity jump follow Lees & Edwards. The box holds its volume, or (``barostat``) its
height follows the normal stress P_yy. Time series every ``sample_strain`` (``observe``):
strain, the pressure tensor's P_xy, P_yx, P_yy and P = (P_xx + P_yy)/2 (compression positive; under
this shear P_xy < 0), the shear stress tau = -(P_xy + P_yx)/2, mu = tau/P, the inertial
number, the box height, the kinetic energy relative to the profile, N_bond, the mean
fragment sizes (number mean over all fragments and over those of bonded discs,
mass-weighted); snapshots at given strains; the fragment size distribution at the end.
"""


import numpy as np

from .barostat import Barostat, FragmentLabels, accelerate_profile, measured_pressure, rescale_box
from .datasets import shear_dataset, snapshot_state
from .driver import Event, drive
from .engine import Discs, Simulation, overlap_limit
from .kernels.fragments import label_fragments
from .kernels.geometry import LX, LY, lees_edwards
from .observables import (
    bonded_mean_size,
    disc_stresses,
    fragment_stats,
    largest_fragment_groups,
    largest_piece_by_body,
    piece_stresses,
    profile_kinetic_energy,
    sample_mean,
    stress_tensor,
    window_mean,
)
from .packing import PackingError, fire_relax
from .params import ContactLaw
from .plan import strain_window
from .schema import schema_default

#: equal steps in which a ramped start raises the box's shear rate to gamma_dot
RAMP_PIECES = 50

#: rigid shift [d] of a particle relative to its neighbours in one step of the compression
SHIFT_PER_STEP = 2e-4


class SetupError(RuntimeError):
    """The particles could not be placed or compressed as asked."""


def _min_image(d, side):
    """Periodic minimum image along one axis of length ``side`` (no image offset; the
    Lees-Edwards pair geometry is ``kernels.geometry.min_image_array``)."""
    return d - np.round(d / side) * side


def _place_quenched(radii, side, rng, margin=0.05):
    """Circles of ``radii`` [d] (plus ``margin``) at uniformly random centres in a
    periodic square of side ``side`` [d], their overlaps then removed by FIRE as soft
    frictionless discs (a quench: the arrangement stays disordered; a slow stepwise
    compression of equal circles crystallises them). Returns the centres, (M, 2)."""
    unit = 2.0 * float(np.mean(radii))  # FIRE in units of the circles' diameter
    x, y = rng.random(radii.size) * side / unit, rng.random(radii.size) * side / unit
    try:
        fire_relax(x, y, (radii + margin) / unit,
                   lees_edwards(side / unit, side / unit, 0.0, 0.0),
                   tol=1e-3 * margin / unit, max_steps=50_000)
    except PackingError as err:
        raise SetupError(f"the {radii.size} particles' circles do not fit without overlap at "
                         f"this fraction ({err}); lower the starting fraction") from None
    return unit * np.column_stack([x, y])


def body_centres(discs, side):
    """Centre of mass of each crushable particle (by ``discs.body``) in a periodic square
    of side ``side`` [d] with zero image offset, shape (M, 2), in [0, side)."""
    body = discs.body
    first = np.zeros(body.max() + 1, np.int64)
    first[body[::-1]] = np.arange(body.size)[::-1]
    mass = np.bincount(body, weights=discs.m)
    out = np.empty((mass.size, 2))
    for col, coord in enumerate((discs.x, discs.y)):
        ref = coord[first]
        rel = _min_image(coord - ref[body], side)
        out[:, col] = (ref + np.bincount(body, weights=discs.m * rel) / mass) % side
    return out


def assemble(particles, seed, phi_quench=0.8):
    """M particles turned at random and placed without overlap of their circles at the
    macroscopic fraction ``phi_quench`` (``_place_quenched``).

    ``particles``: list of ``(Packing, (bi, bj, L0))``. Returns ``(discs, bonds, side)``.
    """
    rng = np.random.default_rng(seed)
    area = circles_area(particles)
    reach = np.array([np.max(np.hypot(p.x, p.y) + p.d / 2) for p, _ in particles])
    side = float(np.sqrt(area / phi_quench))
    centres = _place_quenched(reach, side, rng)
    xs, ys, ds, body, bi, bj, rest = [], [], [], [], [], [], []
    offset = 0
    for k, ((p, bonds), c) in enumerate(zip(particles, centres)):
        a = rng.random() * 2 * np.pi
        ca, sa = np.cos(a), np.sin(a)
        xs.append((c[0] + ca * p.x - sa * p.y) % side)
        ys.append((c[1] + sa * p.x + ca * p.y) % side)
        ds.append(p.d)
        body.append(np.full(p.n, k, np.int32))
        bi.append(bonds[0] + offset)
        bj.append(bonds[1] + offset)
        rest.append(bonds[2])
        offset += p.n
    discs = Discs.make(np.concatenate(xs), np.concatenate(ys), np.concatenate(ds),
                       body=np.concatenate(body))
    bonds = (np.concatenate(bi), np.concatenate(bj), np.concatenate(rest))
    return discs, bonds, side


def circles_area(particles):
    """sum(pi D^2 / 4) [d^2] of the particles' circles."""
    return float(sum(np.pi * p.D**2 / 4 for p, _ in particles))


def macroscopic_fraction(particles, side):
    """phi_M = sum(pi D^2 / 4) / L^2 of the particles' circles in the box of side L [d]."""
    return circles_area(particles) / side**2


def setup(particles, phi_M=None, seed=0, P_target=None, law=ContactLaw(),
          dt=schema_default("shear", "dt"),
          compress_speed=schema_default("shear", "compress_speed"), settle_time=500.0,
          barostat_time=schema_default("shear", "barostat_time"),
          barostat_modulus=schema_default("shear", "barostat_modulus"),
          settle_window=schema_default("shear", "settle_window"),
          settle_tolerance=schema_default("shear", "settle_tolerance"),
          rest_kinetic=schema_default("shear", "rest_kinetic"),
          settle_max_time=schema_default("shear", "settle_max_time"), phi_quench=0.8,
          progress=None):
    """Build the sheared system at rest (module docstring), either pressed to the
    pressure ``P_target`` [k_n] or compressed to the macroscopic fraction ``phi_M``
    (exactly one of the two).

    ``particles``: list of ``(Packing, (bi, bj, L0))``; ``compress_speed``
    [d sqrt(k_n/m)]: approach speed of neighbouring centres in the compression (its
    strain rate, compress_speed / D, also caps the barostat's).

    Under ``P_target`` the box shrinks until the pressure reaches the target, then an
    isotropic barostat (``crush.barostat``, relaxation time ``barostat_time``
    [sqrt(m/k_n)]) holds it while the system settles, in windows of ``settle_window``
    [sqrt(m/k_n)], until the system is at rest: two windows in a row whose mean pressure
    lies within ``settle_tolerance`` of the target, and a kinetic energy at the end of
    the window below ``rest_kinetic`` times P_target L^2 (the kinetic stress a small
    fraction of the pressure). Not at rest within ``settle_max_time`` is a
    ``SetupError``. Under ``phi_M`` the box is held fixed for ``settle_time`` after the
    compression and what it reaches is reported.

    ``progress(phi_M, n_bond, P)`` is called as the compression goes. Returns ``(discs,
    bonds, springs, side, info)``: positions in [0, side)^2, zero velocities, the intact
    bonds ``(i, j, L0)``, the tangential springs ``(i, j, xi)`` of bonds and contacts,
    ``info`` the bonds before and after, the times spent, the pressure, kinetic energy
    and largest overlap at the end, the fraction reached.
    """
    if (phi_M is None) == (P_target is None):
        raise ValueError("give exactly one of phi_M (a fixed fraction) and P_target "
                         "(a pressure to press the particles to)")
    if phi_M is not None and not 0 < phi_M < 1:
        raise ValueError(f"phi_M must lie in (0, 1), got {phi_M}")
    if P_target is not None and not P_target > 0:
        raise ValueError(f"P_target must be > 0 k_n, got {P_target}")
    if not compress_speed > 0:
        raise ValueError(f"compress_speed must be > 0, got {compress_speed}")
    for name, value in (("settle_window", settle_window), ("settle_max_time", settle_max_time),
                        ("settle_tolerance", settle_tolerance), ("rest_kinetic", rest_kinetic)):
        if not value > 0:
            raise ValueError(f"{name} must be > 0, got {value}")
    discs, bonds, side = assemble(particles, seed,
                                  phi_quench if phi_M is None else min(phi_M, phi_quench))
    D_mean = float(np.mean([p.D for p, _ in particles]))
    strain_rate = compress_speed / D_mean  # 1/L dL/dt [sqrt(k_n/m)]
    every = max(1, int(SHIFT_PER_STEP / (compress_speed * dt)))
    box = lees_edwards(side, side, 0.0, 0.0)
    sim = Simulation(discs, law, dt, box=box, bonds=bonds)
    labels = FragmentLabels()
    n0 = sim.pairs.n_intact()
    phi_quenched = macroscopic_fraction(particles, side)
    target = 0.0 if phi_M is None else float(np.sqrt(circles_area(particles) / phi_M))
    while box[LX] > target:
        new = max(target, box[LX] * (1.0 - strain_rate * every * dt))
        rescale_box(sim, labels(sim), new, new)
        sim.refresh()
        sim.run(every)
        P = measured_pressure(sim, "isotropic")
        if progress is not None:
            progress(macroscopic_fraction(particles, box[LX]), sim.pairs.n_intact(), P)
        if P_target is not None and P >= P_target:
            break
        if macroscopic_fraction(particles, box[LX]) > 1.0:
            raise SetupError(f"the particles were compressed beyond phi_M = 1 without "
                             f"reaching P = {P_target:g} k_n")
    t_compress = sim.t
    if P_target is None:
        sim.run(int(round(settle_time / dt)))
        P_end, trace = measured_pressure(sim, "isotropic"), np.zeros((0, 4))
    else:
        baro = Barostat.for_run(P_target, barostat_time, strain_rate, barostat_modulus, dt,
                                "isotropic")
        side_progress = None if progress is None else (
            lambda L, n_bond, P: progress(macroscopic_fraction(particles, L), n_bond, P))
        P_end, trace = _settle(sim, baro, settle_window, settle_tolerance, rest_kinetic,
                               settle_max_time, t_compress, side_progress)
    side = float(box[LX])
    info = {"bonds_initial": n0, "bonds_after_setup": int(sim.pairs.n_intact()),
            "phi_M_quenched": phi_quenched, "compression_time": t_compress,
            "settle_time": sim.t - t_compress, "P_settled": P_end,
            "P_target": np.nan if P_target is None else float(P_target),
            "settle_trace": trace, "kinetic_settled": discs.kinetic_energy(),
            "max_overlap": sim.max_overlap(), "L": side,
            "phi_M": macroscopic_fraction(particles, side), "D_particle": D_mean,
            "rho_particle": float(np.sum(discs.m)) / circles_area(particles)}
    discs.vx[:] = discs.vy[:] = discs.w[:] = 0.0
    return discs, sim.pairs.bonds(), sim.pairs.springs(), side, info


def _settle(sim, baro, window, tolerance, rest_kinetic, max_time, t0, progress=None):
    """Hold the pressure at its target with the isotropic barostat ``baro`` until at rest
    (``setup``). Returns the last window's mean pressure [k_n] and the trace of the
    windows: time [sqrt(m/k_n)], side L [d], mean pressure [k_n] and kinetic energy
    [k_n d^2] at the end of each, as an array (windows, 4)."""
    P_target = baro.P_target
    updates = max(1, int(round(window / (baro.every * sim.dt))))
    in_tolerance, trace = 0, []
    while True:
        P_mean = float(np.mean([_barostat_step(sim, baro) for _ in range(updates)]))
        area = sim.box[LX] * sim.box[LY]
        close = abs(P_mean - P_target) <= tolerance * P_target
        in_tolerance = in_tolerance + 1 if close else 0
        kinetic = sim.discs.kinetic_energy()
        trace.append((sim.t, sim.box[LX], P_mean, kinetic))
        if progress is not None:
            progress(sim.box[LX], sim.pairs.n_intact(), P_mean)
        if in_tolerance >= 2 and kinetic <= rest_kinetic * P_target * area:
            return P_mean, np.array(trace)
        if sim.t - t0 > max_time:
            raise SetupError(
                f"not at rest after {sim.t - t0:.4g} time units of settling: mean pressure "
                f"{P_mean:.4g} k_n against the target {P_target:.4g} (tolerance "
                f"{tolerance:g}), kinetic energy {kinetic:.3g} k_n d^2 against "
                f"{rest_kinetic * P_target * area:.3g}; raise settle_max_time or lower "
                f"the pressure")


def _barostat_step(sim, baro, rate=0.0):
    """One barostat interval: run ``baro.every`` steps, then move the box; returns the
    pressure it measured [k_n]."""
    sim.run(baro.every)
    return baro.update(sim, rate)


class RateSchedule:
    """The box's shear rate over a run, step by step.

    Impulsive start (``ramp_steps = 0``): the rate is gamma_dot from the first step and the
    particles start on its profile. Ramped start: the rate over step ``n`` (from step n to n
    + 1) rises in ``pieces`` equal steps, gamma_dot (k + 1)/pieces over piece k of ``piece =
    ramp_steps / pieces`` steps, to gamma_dot at step ``ramp_steps``; the particles start on
    the profile of the first piece's rate, and at each step of the rate every fragment gains
    the profile's increment at its centre of mass (``crush.barostat.accelerate_profile``):
    the flow is raised with the box, not left behind it (a box raised alone sets particles
    at rest against images that move at up to gamma_dot L, twenty times the breakage
    threshold at 10^-2.5). The strain is the box's, the sum of rate dt over the steps taken
    [1]; a ramp of ``ramp_steps`` steps leaves the box behind an impulsive start by
    gamma_dot dt (ramp_steps - piece)/2.
    """

    def __init__(self, rate, dt, ramp_steps=0, pieces=RAMP_PIECES):
        if not (rate > 0 and dt > 0):
            raise ValueError(f"shear rate and time step must be > 0, got {rate}, {dt}")
        if ramp_steps < 0 or (ramp_steps > 0 and ramp_steps % pieces):
            raise ValueError(f"a ramp lasts a multiple of its {pieces} pieces in steps, got "
                             f"{ramp_steps}")
        self.rate, self.dt = float(rate), float(dt)
        self.ramp_steps, self.pieces = int(ramp_steps), int(pieces)
        self.piece = self.ramp_steps // self.pieces

    @classmethod
    def for_run(cls, rate, dt, ramp_strain=0.0, pieces=RAMP_PIECES):
        """The schedule of a run at ``rate`` [sqrt(k_n/m)] whose ramp lasts the time
        ``ramp_strain / rate`` (0: impulsive), rounded to whole pieces of at least one
        step."""
        if not ramp_strain >= 0:
            raise ValueError(f"ramp strain must be >= 0, got {ramp_strain}")
        if ramp_strain == 0:
            return cls(rate, dt)
        piece = max(1, int(round(ramp_strain / rate / dt / pieces)))
        return cls(rate, dt, piece * pieces, pieces)

    @property
    def ramped(self):
        return self.ramp_steps > 0

    def rate_at(self, n):
        """Box shear rate over step ``n`` [sqrt(k_n/m)]."""
        if n >= self.ramp_steps:
            return self.rate
        return self.rate * (n // self.piece + 1) / self.pieces

    def next_change(self, n):
        """First step after ``n`` at which the rate changes (None after the ramp)."""
        if n + 1 >= self.ramp_steps:
            return None
        return (n // self.piece + 1) * self.piece

    def strain(self, n):
        """Box strain after ``n`` steps [1]."""
        if n >= self.ramp_steps:
            lag = 0.5 * (self.ramp_steps + self.piece)
            return self.rate * self.dt * (lag + (n - self.ramp_steps))
        k = n // self.piece
        done = self.piece * k * (k + 1) / (2 * self.pieces)
        return self.rate * self.dt * (done + (n - k * self.piece) * (k + 1) / self.pieces)

    def steps_to(self, strain, nearest=False):
        """Steps after which the box has reached ``strain`` [1]: the first (or, with
        ``nearest``, the closest) step count."""
        to_int = np.round if nearest else np.ceil
        x = strain / self.rate / self.dt  # strain in steps at the full rate
        lag = 0.5 * (self.ramp_steps + self.piece)
        if x >= lag:
            n = self.ramp_steps + int(to_int(x - lag))
        else:  # within the ramp: the piece that reaches it
            k = next(k for k in range(self.pieces)
                     if self.piece * (k + 1) * (k + 2) / (2 * self.pieces) >= x)
            done = self.piece * k * (k + 1) / (2 * self.pieces)
            n = k * self.piece + int(to_int((x - done) * self.pieces / (k + 1)))
        if not nearest:  # the first count that reaches it, against rounding in x
            while n > 0 and self.strain(n - 1) >= strain:
                n -= 1
            while self.strain(n) < strain:
                n += 1
        return n


def com_profile_velocities(discs, rate, side):
    """Give every particle (``discs.body``) the velocity of the linear profile
    ``v_x = rate (y - side/2)`` at its centre of mass, no spin: each moves rigidly.

    The image offset must be zero (start of a run). A particle that straddles the sheared
    boundary has its wrapped discs in the image below or above; those carry the velocity
    of that image of the centre (the Lees-Edwards jump), so the particle is rigid across
    the boundary."""
    cy = body_centres(discs, side)[discs.body, 1]
    cy_image = discs.y - _min_image(discs.y - cy, side)  # the centre's image next to the disc
    discs.vx[:] = rate * (cy_image - side / 2)
    discs.vy[:] = 0.0
    discs.w[:] = 0.0


def impact_speed(discs, rate):
    """The speed [d sqrt(k_n/m)] at which neighbouring particles meet in a shear at
    ``rate`` [sqrt(k_n/m)]: ``rate D``, with D [d] the largest particle's area-equivalent
    diameter sqrt(sum d_i^2) over its discs. The profile of the start sets particles whose
    centres lie D apart moving at rate D relative to each other, and the flow keeps
    bringing them together at such speeds; D depends on the discs' sizes and bodies
    only, so a run and its restart have the same."""
    return rate * float(np.sqrt(np.bincount(discs.body, weights=discs.d**2).max()))


def start_simulation(discs, bonds, side, rate, law=ContactLaw(),
                     dt=schema_default("shear", "dt"), springs=None, impact_rate=None):
    """The ``Simulation`` of a shear run at its start: a copy of the setup's ``discs`` on
    the velocity profile (``com_profile_velocities``), its bonds and tangential springs,
    in the Lees-Edwards box of side ``side`` [d] with image offset 0 and jump
    ``rate side``. Its blow-up overlap is that of particles meeting at
    ``impact_speed(discs, impact_rate)`` (``engine.overlap_limit``; ``impact_rate`` the
    run's full rate, ``rate`` if None)."""
    discs = discs.copy()
    com_profile_velocities(discs, rate, side)
    box = lees_edwards(side, side, 0.0, rate * side)
    limit = overlap_limit(impact_speed(discs, rate if impact_rate is None else impact_rate))
    return Simulation(discs, law, dt, box=box, bonds=bonds, springs=springs,
                      overlap_limit=limit)


def ever_bonded(sim):
    """Mask of the discs that had a bond at the start of the run (the bond graph keeps
    every pair ever bonded, broken ones included)."""
    gi, gj = sim.pairs.graph()
    mask = np.zeros(sim.discs.n, bool)
    mask[gi] = mask[gj] = True
    return mask


def observe(sim, rate, particle=None, n_unbonded=0, strain=None):
    """One sample of the shear observables (module docstring) as a dict, at the box's
    shear rate ``rate`` now [sqrt(k_n/m)] and its ``strain`` (``rate t`` unless given: a
    constant rate since the start). ``particle``:
    ``(D, rho)``, the particles' mean diameter [d] and mass per area of their circles
    [m/d^2] for the inertial number (NaN without it); ``n_unbonded``: discs that never
    had a bond (excluded from ``k_bonded``)."""
    s, box = sim.discs, sim.box
    p = stress_tensor(sim, box[LX] * box[LY], rate, box[LY] / 2)
    bi, bj, _ = sim.pairs.bonds()
    labels, sizes = label_fragments(s.n, bi, bj)
    k_mean, k_mass, _ = fragment_stats(labels, s.m)
    P = 0.5 * (p[0, 0] + p[1, 1])
    tau = -0.5 * (p[0, 1] + p[1, 0])
    D, rho = particle if particle is not None else (np.nan, np.nan)
    # the type of tau / P: every sample then has one type per value, and a run's series
    # goes into its state file as one table (a sample at P <= 0 with a Python NaN made it a
    # group per sample, whose writing took minutes on a long run)
    undefined = np.float64(np.nan)
    group = largest_fragment_groups(labels, s.m, s.body)
    _, pieces = piece_stresses(sim, *profile_velocities(s, rate, box[LY] / 2), group,
                               int(s.body.max()) + 1)
    return {"strain": rate * sim.t if strain is None else strain, "t": sim.t,
            "P_xy": p[0, 1], "P_yx": p[1, 0], "shear_stress": tau,
            "P": P, "P_yy": p[1, 1], "mu": tau / P if P > 0 else undefined,
            "inertial": rate * D * np.sqrt(rho / P) if P > 0 else undefined,
            "L_y": float(box[LY]), "kinetic": profile_kinetic_energy(s, rate, box[LY] / 2),
            "n_bond": int(bi.size), "k_mean": k_mean, "k_mass": k_mass,
            "k_bonded": bonded_mean_size(s.n, sizes.size, n_unbonded),
            "piece_fraction": largest_piece_by_body(labels, s.m, s.body), **pieces}


def profile_velocities(discs, rate, y_mid):
    """The discs' velocities [d sqrt(k_n/m)] relative to the streaming profile ``v_x =
    rate (y - y_mid)``: ``(ux, uy)``."""
    return discs.vx - rate * (discs.y - y_mid), discs.vy


def _snapshot(sim, strain, rate):
    bi, bj, _ = sim.pairs.bonds()
    labels, _ = label_fragments(sim.discs.n, bi, bj)
    P_disc, _ = disc_stresses(sim, *profile_velocities(sim.discs, rate, sim.box[LY] / 2))
    return (strain, sim.discs.x.copy(), sim.discs.y.copy(), labels,
            *snapshot_state(sim, bi, bj, P_disc))


def sample_every(sample_strain, rate, dt):
    """Steps between two observations of a run at ``rate`` [sqrt(k_n/m)] observed every
    ``sample_strain`` of strain with time step ``dt`` [sqrt(m/k_n)] (at least 1)."""
    return max(1, int(round(sample_strain / rate / dt)))


#: the setup's scalars a shear run's dataset carries (``carry_setup``)
SETUP_SCALARS = ("phi_M", "P_settled", "kinetic_settled", "settle_time", "bonds_initial",
                 "bonds_after_setup", "D_particle", "rho_particle")


def carry_setup(ds, setup):
    """``ds`` (a run of ``run_shear``) with the scalars of the ``setup`` dataset it started
    from (``SETUP_SCALARS``) and the setup's target pressure as ``P_setup`` [k_n]."""
    for k in SETUP_SCALARS:
        ds[k] = setup[k]
    ds["P_setup"] = setup["P_target"]
    return ds


def extension_key(law, rate_log10, dt, sample_strain, barostat=None, ramp_strain=0.0):
    """What a run's end state is tied to, so that only a run of the same law, rate, time
    step, sampling, control, start and code (``io.code_sha256``) extends it
    (``run_shear``'s ``at_end``; the strain and the snapshots may differ)."""
    from dataclasses import asdict

    from .io import code_sha256

    held = None if barostat is None else {"P_target": float(barostat.P_target),
                                          "tau": float(barostat.tau),
                                          "modulus": float(barostat.modulus),
                                          "every": int(barostat.every)}
    return {"code": code_sha256(), "law": asdict(law), "rate_log10": float(rate_log10),
            "dt": float(dt),
            "sample_strain": float(sample_strain), "barostat": held,
            "ramp_strain": float(ramp_strain)}


#: the most steps a shear run may take: 10^10 steps are months of one core at the engine's
#: speed; a run asking more (a rate of 10^-12 to strain 1: 2.5 x 10^13) is refused before
#: it starts, where a rate of 10^-100 used to loop for ever in ``RateSchedule.steps_to``
MAX_SHEAR_STEPS = 10**10


def check_rate(rate, strain_end, dt):
    """Raise ``ValueError`` unless the shear ``rate`` [sqrt(k_n/m)] is finite and > 0 and
    the run to ``strain_end`` at ``dt`` takes at most ``MAX_SHEAR_STEPS`` steps (the
    command line and the configuration hold the rate to the schema's range of
    ``shear.rates_log10`` as well)."""
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"shear rate must be finite and > 0, got {rate}")
    steps = strain_end / (rate * dt)
    if not steps <= MAX_SHEAR_STEPS:
        raise ValueError(f"shear rate {rate:g} sqrt(k_n/m) to strain {strain_end:g} at "
                         f"dt = {dt:g} takes {steps:.3g} steps, more than {MAX_SHEAR_STEPS:.0e}")


def run_shear(discs, bonds, side, rate, strain_end, law=ContactLaw(),
              dt=schema_default("shear", "dt"),
              sample_strain=schema_default("shear", "sample_strain"), snapshot_strains=(),
              springs=None, barostat=None, particle=None,
              ramp_strain=schema_default("shear", "ramp_strain"), restart=None,
              checkpoint=None, checkpoint_every_s=600.0, progress=None, at_end=None):
    """Shear at ``rate`` [sqrt(k_n/m)] to ``strain_end``; returns an ``xr.Dataset``.

    Volume control without ``barostat``; with one (``crush.barostat.Barostat``, component
    ``"yy"``) the box height follows the normal stress P_yy toward its target, updated
    every ``barostat.every`` steps. ``particle``: ``(D, rho)`` for the inertial number
    (``observe``). ``ramp_strain`` [1]: 0 for an impulsive start, else the rate of the box
    and of the particles' profile rises to ``rate`` over the time ``ramp_strain / rate``
    (``RateSchedule``); strains are the box's.

    ``discs``, ``bonds``, ``springs``, ``side`` [d]: from ``setup`` (velocities are set
    here; the tangential springs carry on, so a run of zero strain starts from the
    setup's stress), or ignored when ``restart`` is given: the state passed to
    ``checkpoint``, from which the run continues bitwise as if it had never stopped.
    ``checkpoint(state)`` is called after the first sample at least
    ``checkpoint_every_s`` seconds of wall time after the last one (0: after every
    sample). ``progress(t, n_bond)``: a ``crush.progress.Progress``. ``at_end(state)``:
    called with the state at the run's end, in the checkpoint's form; given as ``restart``
    to a run with a larger ``strain_end`` (the other arguments the same, snapshot strains
    past the first end added as wished), it extends the run to the bits of one run made to
    that strain at once (a last sample off the sampling grid, taken because the first run
    ended there, is dropped).
    """
    if not strain_end > 0:
        raise ValueError(f"strain_end must be > 0, got {strain_end}")
    check_rate(rate, strain_end, dt)
    if any(not 0 <= g <= strain_end for g in snapshot_strains):
        raise ValueError(f"snapshot strains {list(snapshot_strains)} must lie in "
                         f"[0, strain_end = {strain_end:g}]")
    if barostat is not None and barostat.component != "yy":
        raise ValueError(f"a shear run's barostat controls P_yy, got {barostat.component!r}")
    schedule = RateSchedule.for_run(rate, dt, ramp_strain)
    every = sample_every(sample_strain, rate, dt)
    total = schedule.steps_to(strain_end)
    snap_steps = sorted({min(total, schedule.steps_to(g, nearest=True)) for g in snapshot_strains})
    if restart is None:
        sim = start_simulation(discs, bonds, side, schedule.rate_at(0), law, dt, springs,
                               impact_rate=rate)
        series, snaps, snap_done = [], [], -1
    else:
        if restart["sim"]["steps"] > total:
            raise ValueError(f"the restart state lies at strain "
                             f"{schedule.strain(restart['sim']['steps']):g}, past strain_end "
                             f"= {strain_end:g}")
        discs = restart["discs"].copy()
        sim = Simulation(discs, law, dt, box=restart["sim"]["box"], bonds=restart["bonds"],
                         overlap_limit=overlap_limit(impact_speed(discs, rate)),
                         restart=restart["sim"])
        series, snaps = [dict(row) for row in restart["series"]], list(restart["snaps"])
        snap_done = restart["snap_done"]
        taken = [k for k in snap_steps if k <= snap_done or k < sim.steps]
        if len(taken) != len(snaps):  # those before the state would come at the wrong strain
            at = ", ".join(f"{schedule.strain(k):.3g}" for k in taken)
            raise ValueError(f"snapshot strains {at} lie before the restart state (strain "
                             f"{schedule.strain(sim.steps):g}), which has taken {len(snaps)}: "
                             "the run it continues had other snapshot strains")
        snap_steps = [k for k in snap_steps if k > snap_done]
        if sim.steps % every and sim.steps < total:  # the end sample of a shorter run
            series.pop()
    n_unbonded = int(np.count_nonzero(~ever_bonded(sim)))
    ramp_labels = FragmentLabels()

    def sample():
        n = sim.steps
        return observe(sim, schedule.rate_at(max(n - 1, 0)), particle, n_unbonded,
                       schedule.strain(n))

    def state():
        """What a run continues from: ``restart`` takes it (checkpoints, the end)."""
        return {"sim": sim.checkpoint(), "discs": sim.discs.copy(), "bonds": sim.pairs.bonds(),
                "series": [dict(r) for r in series], "snaps": list(snaps),
                "snap_done": snap_done}

    if restart is None:
        series.append(sample())

    def take_sample():
        series.append(sample())
        return series[-1]["n_bond"]

    def snapshot(step):
        nonlocal snap_done
        snaps.append(_snapshot(sim, schedule.strain(sim.steps),
                               schedule.rate_at(max(sim.steps - 1, 0))))
        snap_done = step

    def update_box(sim):
        """The box height follows P_yy toward the barostat's target."""
        barostat.update(sim, schedule.rate_at(sim.steps - 1))

    def next_piece(sim):
        """The particles' profile takes the rate of the ramp's next piece."""
        accelerate_profile(sim, ramp_labels(sim),
                           schedule.rate_at(sim.steps) - schedule.rate_at(sim.steps - 1))

    events = []
    if barostat is not None:
        events.append(Event(lambda n: (n // barostat.every + 1) * barostat.every, update_box))
    if schedule.ramped:
        events.append(Event(schedule.next_change, next_piece))
    drive(sim, total, every, snap_steps, take_sample, snapshot, events, state=state,
          progress=progress, checkpoint=checkpoint, checkpoint_every_s=checkpoint_every_s)
    if progress is not None:
        progress.done(sim.t, series[-1]["n_bond"])
    if at_end is not None:
        at_end(state())
    return shear_dataset(sim, series, snaps, side, rate, n_unbonded, barostat, schedule)


def matched_pressure(volume_runs, window):
    """The normal stress P_yy [k_n] that a pressure-controlled run holds to be compared with
    volume-controlled runs at the same N and rate: per run the block mean of its P_yy
    over the strain ``window`` (lo, hi), then the mean over the runs (independent
    samples). Returns ``(P_yy, error)``; the error is that of ``observables.sample_mean``.
    Holding the stress the volume-controlled runs have once the start's transient is
    over, the two controls differ in what the box may do, not in how hard the particles
    are pressed."""
    lo, hi = strain_window(window, "matched_pressure")
    if not volume_runs:
        raise ValueError("matched_pressure: no volume-controlled runs to match")
    pairs = []
    for ds in volume_runs:
        name = ds.encoding.get("source", "a run")
        if str(ds.control.values) != "volume":
            raise ValueError(f"matched_pressure: {name} is {ds.control.values}-controlled, "
                             "not volume-controlled")
        if float(ds.strain[-1]) < hi:
            raise ValueError(f"matched_pressure: {name} ends at strain "
                             f"{float(ds.strain[-1]):g}, before the window's end {hi:g}")
        pairs.append(window_mean(ds, "P_yy", lo, hi))
    P_yy, err = sample_mean(pairs)
    if not P_yy > 0:
        raise ValueError(f"matched_pressure: the volume-controlled runs have P_yy = {P_yy:g} "
                         f"k_n over strain {lo:g}-{hi:g}; a pressure control needs P_yy > 0")
    return P_yy, err



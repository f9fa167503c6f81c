"""Two-disc collisions: the user's own check of the contact law.

Disc 0 (diameter ``d1``) approaches disc 1 (``d2``) along x at relative speed ``V`` in
their centre-of-mass frame, offset in y by the impact parameter ``b`` (``y_0 - y_1``), with
spins ``w1``, ``w2``. The observables are computed from free flight before and after the
contact, so they do not depend on which step the contact started or ended in:

* ``e_n = -(v_rel(t_c).n(t_c)) / (v_rel(0).n(0))``, normal restitution, n from 1 to 0;
* ``tangential_ratio = v_t(t_c) / v_t(0)``, contact-point sliding velocity
  ``v_t = v_rel.t - (r_0 w_0 + r_1 w_1)``, ``t = z x n`` (at touching, delta = 0, the lever
  arms ``r_i - delta/2`` of the contact law are the radii);
* contact duration ``t_c - t_0`` and the spins after the contact.

The same function serves our engine and LAMMPS (``crush.dev.lammps_ref``).
"""

from dataclasses import dataclass

import numpy as np

from .engine import Discs, Simulation
from .params import (
    OVERLAP_LIMIT,
    PRODUCTION_DT,
    STEP_LIMIT,
    ContactLaw,
    check_time_step,
    disc_mass,
    max_speed,
)


@dataclass
class BinarySetup:
    """Initial state of a two-disc collision, arrays indexed by disc (0, 1).

    ``x`` (2, 2) positions [d], ``v`` (2, 2) velocities [d sqrt(k_n/m)], ``w`` (2,) spins
    [sqrt(k_n/m)], ``d`` (2,) diameters [d], ``m`` (2,) masses [m], ``t_flight`` the time
    [sqrt(m/k_n)] from the start to first contact.
    """

    x: np.ndarray
    v: np.ndarray
    w: np.ndarray
    d: np.ndarray
    m: np.ndarray
    t_flight: float


def check_speed(V, law: ContactLaw, d1, d2, dt):
    """Raise ``ValueError`` unless ``0 < V <= max_speed(law, d1, d2, dt)``."""
    limit = max_speed(law, d1, d2, dt)
    if not (np.isfinite(V) and 0 < V <= limit):
        raise ValueError(f"relative speed V = {V:g} d sqrt(k_n/m) must lie in (0, {limit:.4g}] "
                         f"for discs d = {d1:g}, {d2:g} at dt = {dt:g} "
                         "(crush.params.max_speed: beyond it the head-on overlap passes "
                         f"{OVERLAP_LIMIT} d or a disc moves more than {STEP_LIMIT} d per step)")


def setup(d1=1.0, d2=1.0, V=0.01, b=0.0, w1=0.0, w2=0.0, gap=None):
    """Place two discs a small ``gap`` [d] (along x) short of contact. ``b`` [d] must be
    below the contact distance (d1 + d2)/2."""
    for name, value in (("d1", d1), ("d2", d2)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"disc diameter {name} must be finite and > 0, got {value}")
    for name, value in (("b", b), ("w1", w1), ("w2", w2)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
    d = np.array([d1, d2], dtype=np.float64)
    d_ij = 0.5 * (d1 + d2)
    if not (V > 0 and np.isfinite(V)):
        raise ValueError(f"relative speed V must be > 0, got {V}")
    if not abs(b) < d_ij:
        raise ValueError(f"impact parameter |b| = {abs(b)} must be below d_ij = {d_ij}")
    m = disc_mass(d)
    big_m = m.sum()
    gap = 0.01 * d_ij if gap is None else gap
    sep = np.sqrt(d_ij**2 - b**2) + gap
    x = np.array([[-sep * m[1] / big_m, b * m[1] / big_m],
                  [sep * m[0] / big_m, -b * m[0] / big_m]])
    v = np.array([[V * m[1] / big_m, 0.0], [-V * m[0] / big_m, 0.0]])
    return BinarySetup(x, v, np.array([w1, w2], float), d, m, gap / V)


def _crossing(r, v, d_ij, future):
    """Time (relative to the state (r, v)) at which |r + v t| = d_ij in free flight: the
    first future crossing, or the last past one."""
    a = v @ v
    bb = 2.0 * r @ v
    c = r @ r - d_ij**2
    disc = bb * bb - 4 * a * c
    if a == 0 or disc < 0:
        raise ValueError("the discs never touch in free flight")
    roots = ((-bb - np.sqrt(disc)) / (2 * a), (-bb + np.sqrt(disc)) / (2 * a))
    return roots[0] if future else roots[1]


def observables(start: BinarySetup, x, v, w, t_end):
    """Restitution, sliding ratio, spins and contact duration from the state at the start
    (``start``) and the state ``x, v, w`` at time ``t_end`` after the contact is over."""
    d_ij = 0.5 * start.d.sum()
    r0, v0 = start.x[0] - start.x[1], start.v[0] - start.v[1]
    r1, v1 = x[0] - x[1], v[0] - v[1]
    if np.linalg.norm(r1) <= d_ij or r1 @ v1 <= 0:
        raise RuntimeError("the discs are still in contact at the end of the run; run longer")
    t0 = _crossing(r0, v0, d_ij, future=True)
    tc = t_end + _crossing(r1, v1, d_ij, future=False)
    n0 = (r0 + v0 * t0) / d_ij
    n1 = (r1 + v1 * (tc - t_end)) / d_ij
    rad = 0.5 * start.d

    def sliding(vrel, n, spins):
        return vrel @ np.array([-n[1], n[0]]) - (rad[0] * spins[0] + rad[1] * spins[1])

    vt0 = sliding(v0, n0, start.w)
    vt1 = sliding(v1, n1, w)
    return {
        "e_n": float(-(v1 @ n1) / (v0 @ n0)),
        "tangential_ratio": float(vt1 / vt0) if vt0 != 0 else float("nan"),
        "v_t_before": float(vt0),
        "v_t_after": float(vt1),
        "w_after": np.array(w, dtype=float),
        "contact_duration": float(tc - t0),
        "t_contact_start": float(t0),
    }


def run_steps(start: BinarySetup, law: ContactLaw, dt):
    """Number of steps that covers the approach, the contact and a margin."""
    m_eff = start.m.prod() / start.m.sum()
    omega2 = law.k_n / m_eff - (law.eta_n / (2 * m_eff)) ** 2
    t_contact = np.pi / np.sqrt(omega2) if omega2 > 0 else 10.0 * m_eff / law.eta_n
    return int(np.ceil((start.t_flight + 2.0 * t_contact + 2.0) / dt))


def _check_run(start: BinarySetup, law, dt):
    """A stable ``dt`` and a relative speed within ``max_speed``."""
    check_time_step(dt, law)
    check_speed(float(np.linalg.norm(start.v[0] - start.v[1])), law, *start.d, dt)


def collide(start: BinarySetup, law=ContactLaw(), dt=PRODUCTION_DT, n_steps=None):
    """Run the collision with crush's engine; return ``(observables, n_steps)``. ``dt``
    must be below the engine's stable limit (``params.stable_dt_limit``), the speed within
    ``max_speed``."""
    _check_run(start, law, dt)
    n_steps = run_steps(start, law, dt) if n_steps is None else n_steps
    discs = Discs.make(start.x[:, 0], start.x[:, 1], start.d, vx=start.v[:, 0],
                       vy=start.v[:, 1], w=start.w, m=start.m)
    sim = Simulation(discs, law, dt, skin=0.3, overlap_limit=OVERLAP_LIMIT, speed_limit=np.inf)
    sim.run(n_steps)
    x = np.column_stack([discs.x, discs.y])
    v = np.column_stack([discs.vx, discs.vy])
    return observables(start, x, v, discs.w.copy(), sim.t), n_steps


def collide_lammps(start: BinarySetup, law=ContactLaw(), dt=PRODUCTION_DT, n_steps=None):
    """The same collision in LAMMPS ``pair_style granular`` (same dt, same start)."""
    from .dev.lammps_ref import run_binary

    _check_run(start, law, dt)
    n_steps = run_steps(start, law, dt) if n_steps is None else n_steps
    out = run_binary(start.d, start.m, start.x, start.v, start.w, dt, n_steps,
                     k_n=law.k_n, eta_n=law.eta_n, k_t=law.k_t,
                     eta_t_ratio=law.eta_t / law.eta_n, mu=law.mu)
    return observables(start, out["x"], out["v"], out["omega"], n_steps * dt), n_steps


def analytic_head_on(law: ContactLaw, d1, d2):
    """Analytic e_n and contact duration of a head-on contact of discs d1, d2."""
    m = disc_mass([d1, d2])
    return law.restitution(m[0], m[1]), law.contact_duration(m[0], m[1])


__all__ = ["setup", "collide", "collide_lammps", "observables", "analytic_head_on",
           "check_speed", "PRODUCTION_DT"]

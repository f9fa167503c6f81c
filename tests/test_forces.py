"""Bond breakage (paper eq. 1: -F_n/F0_n + |F_t|/F0_t >= 1) under slow, controlled loads.

Loading is kinematic: the two discs get a huge mass (1e12 m, and so I = m d^2/8), so the
bond forces (<= ~1e-2 k_n d) change their velocities by < 1e-15 per step and the imposed
velocities and spins stay constant to rounding. (Re-setting the velocities of unit-mass
discs after each ``run(1)`` does not work quasi-statically: the half kicks inside the step
move the discs back by F dt^2/m per step, which at v = 1e-5 stalls the stretch near
v/(k dt) ~ 2e-4 d, far below F0_n/k_n.)

Geometry: disc 0 at the origin, disc 1 at (L0, 0), so the engine's pair is (i, j) = (0, 1),
``n = (x_0 - x_1)/|r| = (-1, 0)``, ``t = z x n = (0, -1)``; separating at relative speed v
gives ``v_n = +v``; equal spins w give ``v_t = -(a_0 + a_1) w = -|r| w``, the lever arms
``a_i = d_i/2 - delta/2`` adding up to the distance of the centres (docs/model.md).

Laws: the paper's (``k_t = k_n``, ``F0_n = F0_t``) and ``UNEQUAL`` (``k_t != k_n``,
``F0_n != F0_t``), so that a swapped stiffness or strength cannot pass.

Discretisation tolerance: the load grows by ``k v dt`` per step, so the first step at
which eq. 1 holds overshoots 1 by at most ``k v dt / F0`` (plus the dashpot terms, which
are constant here). That is the stated tolerance on every logged criterion.
"""

import numpy as np
import pytest

from crush.engine import Discs, Simulation
from crush.params import ContactLaw

HEAVY = 1e12
DT = 0.05
L0 = 1.003  # a gap bond, as most bonds of a relaxed packing are (|r| up to 1.005 d_ij)
UNEQUAL = ContactLaw(k_t=0.6, eta_t=0.7, F0_n=4.0e-3, F0_t=7.0e-3)
LAWS = pytest.mark.parametrize("law", [ContactLaw(), UNEQUAL], ids=["paper", "unequal"])


def arms(sim):
    """Lever arms (a_0, a_1) [d] of the pair (0, 1): d_i/2 - delta/2."""
    d = sim.discs
    r = np.hypot(d.x[0] - d.x[1], d.y[0] - d.y[1])
    delta = 0.5 * (d.d[0] + d.d[1]) - r
    return 0.5 * (d.d[0] - delta), 0.5 * (d.d[1] - delta)


def pair_sim(v_rel=(0.0, 0.0), w=(0.0, 0.0), law=ContactLaw(), dt=DT, rest=L0):
    """Two heavy bonded discs; disc 1 moves at ``v_rel`` relative to disc 0 (split
    symmetrically), spins ``w``."""
    vx = [-0.5 * v_rel[0], 0.5 * v_rel[0]]
    vy = [-0.5 * v_rel[1], 0.5 * v_rel[1]]
    discs = Discs.make([0.0, rest], [0.0, 0.0], [1.0, 1.0], vx, vy, w, m=[HEAVY, HEAVY])
    return Simulation(discs, law, dt=dt, bonds=([0], [1], [rest]))


def run_until_break(sim, max_steps):
    """Advance one step at a time until the bond breaks; returns the number of steps."""
    for k in range(1, max_steps + 1):
        sim.run(1)
        if sim.breaks.n:
            return k
    raise AssertionError(f"bond did not break in {max_steps} steps")


def criterion(sim, s, law, rest=L0):
    """Both terms of eq. 1 from the state of the pair (0, 1), with tangential spring
    displacement ``s`` [d]: (normal term, tangential term, spring-only terms)."""
    d = sim.discs
    dx, dy = d.x[0] - d.x[1], d.y[0] - d.y[1]
    r = np.hypot(dx, dy)
    nx, ny = dx / r, dy / r
    rvx, rvy = d.vx[0] - d.vx[1], d.vy[0] - d.vy[1]
    v_n = rvx * nx + rvy * ny
    a0, a1 = arms(sim)
    v_t = -rvx * ny + rvy * nx - (a0 * d.w[0] + a1 * d.w[1])
    fn_s = law.k_n * (rest - r)
    ft_s = -law.k_t * s
    fn = fn_s - law.eta_n * v_n
    ft = ft_s - law.eta_t * v_t
    return -fn / law.F0_n, abs(ft) / law.F0_t, -fn_s / law.F0_n, abs(ft_s) / law.F0_t


def v_t_of(sim):
    d = sim.discs
    dx, dy = d.x[0] - d.x[1], d.y[0] - d.y[1]
    r = np.hypot(dx, dy)
    rvx, rvy = d.vx[0] - d.vx[1], d.vy[0] - d.vy[1]
    a0, a1 = arms(sim)
    return (-rvx * dy + rvy * dx) / r - (a0 * d.w[0] + a1 * d.w[1])


# -- (a) pure tension ---------------------------------------------------------------------
@LAWS
@pytest.mark.parametrize("v", [1e-5, 1e-4])
def test_pure_tension_breaks_at_F0n(v, law):
    sim = pair_sim(v_rel=(v, 0.0), law=law)
    steps = run_until_break(sim, 20000)
    t, ij, crit = sim.breaks.records()
    assert ij.tolist() == [[0, 1]] and t[0] == pytest.approx(steps * DT)
    inc = law.k_n * v * DT / law.F0_n  # load increment per step, relative to F0_n
    assert 1.0 <= crit[0, 0] <= 1.0 + inc * (1 + 1e-6)
    assert crit[0, 1] == pytest.approx(0.0, abs=1e-12)  # no tangential load at all
    # stretch at break: k (r - L0) + eta_n v_n = F0_n (the dashpot resists separation and
    # so adds to the tension), to within one step's stretch v dt
    stretch = np.hypot(sim.discs.x[1] - sim.discs.x[0], sim.discs.y[1] - sim.discs.y[0]) - L0
    expected = (law.F0_n - law.eta_n * v) / law.k_n
    assert expected - 1e-12 <= stretch <= expected + v * DT * (1 + 1e-6)
    assert sim.pairs.n_intact() == 0


# -- (b) pure shear -----------------------------------------------------------------------
@LAWS
@pytest.mark.parametrize("w", [1e-5, 1e-4])
def test_pure_shear_breaks_at_F0t(w, law):
    """Equal spins shear the bond with no change of distance: crit_n is exactly 0. The
    contact points slide at ``|v_t| = (a_0 + a_1) w = L0 w``."""
    sim = pair_sim(w=(w, w), law=law)
    steps = run_until_break(sim, 40000)
    _, _, crit = sim.breaks.records()
    v_t = L0 * w
    inc = law.k_t * v_t * DT / law.F0_t
    assert abs(crit[0, 0]) < 1e-12
    assert 1.0 <= crit[0, 1] <= 1.0 + inc * (1 + 1e-6)
    # |F_t| = k_t |xi| + eta_t |v_t| with xi = v_t t (the tangential spring is the sliding
    # displacement since the bond was made) reaches F0_t at t* = (F0 - eta v_t)/(k v_t);
    # the break is the first step at or past t* (rounding may push an exact hit one step on)
    t_star = (law.F0_t - law.eta_t * v_t) / (law.k_t * v_t)
    assert t_star * (1 - 1e-9) <= steps * DT <= t_star + DT * (1 + 1e-6)
    # distance unchanged: the heavy discs only spin
    assert sim.discs.x[1] - sim.discs.x[0] == L0


def test_pure_shear_by_translation_has_small_normal_term():
    """Shear by sliding disc 1 sideways: the pair also turns and stretches by ~(v t)^2/2L0,
    so crit_n is small but not 0: bound (xi^2 / 2 L0) k_n / F0_n with xi = F0_t/k_t."""
    law = ContactLaw()
    v = 1e-4
    sim = pair_sim(v_rel=(0.0, v), law=law)
    run_until_break(sim, 20000)
    _, _, crit = sim.breaks.records()
    xi = law.F0_t / law.k_t
    bound_n = law.k_n * (xi * xi / (2 * L0)) / law.F0_n * 1.5
    assert 0.0 < crit[0, 0] < bound_n
    assert 1.0 - bound_n <= crit[0, 1] <= 1.0 + law.k_t * v * DT / law.F0_t * (1 + 1e-6)


# -- (c) combined loads -------------------------------------------------------------------
@LAWS
@pytest.mark.parametrize("load", ["translation_50deg", "separation_and_spin"])
def test_combined_load_breaks_on_first_step_with_eq1(load, law):
    """Both terms contribute; the bond breaks at the first step at which eq. 1, evaluated
    on the pair's state (positions, velocities, the engine's tangential spring), reaches 1,
    and the logged terms are that evaluation (relative 1e-9: the same float64 formula,
    written once in the kernel and once here). The overshoot past 1 is at most one step's
    load increment, ``dt (k_n v_n / F0_n + k_t |v_t| / F0_t)``."""
    if load == "translation_50deg":
        a = np.radians(50.0)
        sim = pair_sim(v_rel=(1e-4 * np.cos(a), 1e-4 * np.sin(a)), law=law)
        rate_n, rate_t = 1e-4 * np.cos(a), 1e-4 * np.sin(a)
    else:
        sim = pair_sim(v_rel=(6e-5, 0.0), w=(8e-5, 8e-5), law=law)
        rate_n, rate_t = 6e-5, 8e-5 * 1.01 * L0  # the arms grow with the stretch (< 1 %)
    inc = DT * (law.k_n * rate_n / law.F0_n + law.k_t * rate_t / law.F0_t)
    prev_xi = sim.pairs.xi[0]
    assert prev_xi == 0.0  # no sliding yet at t = 0
    for k in range(1, 20000):
        sim.run(1)
        if sim.breaks.n:
            break
        # still intact: eq. 1 on the state must be below 1
        cn, ct, _, _ = criterion(sim, sim.pairs.xi[0], law)
        assert cn + ct < 1.0, k
        assert sim.pairs.xi[0] == pytest.approx(prev_xi + v_t_of(sim) * DT, rel=1e-9)
        prev_xi = sim.pairs.xi[0]
    else:
        raise AssertionError("no break")
    _, _, crit = sim.breaks.records()
    cn, ct, _, _ = criterion(sim, prev_xi + v_t_of(sim) * DT, law)
    assert cn + ct >= 1.0
    assert crit[0, 0] == pytest.approx(cn, rel=1e-9)
    assert crit[0, 1] == pytest.approx(ct, rel=1e-9)
    assert crit[0, 0] > 0.2 and crit[0, 1] > 0.2
    assert 1.0 <= crit[0].sum() <= 1.0 + inc * (1 + 1e-6)
    assert sim.pairs.xi[0] == 0.0 and sim.pairs.n_intact() == 0


def test_broken_bond_is_an_ordinary_contact():
    """After breaking in tension the discs are apart (gap > 0): no force at all."""
    sim = pair_sim(v_rel=(1e-3, 0.0))
    run_until_break(sim, 2000)
    sim.run(10)
    assert sim.fx[0] == 0.0 and sim.fx[1] == 0.0 and sim.tq[0] == 0.0
    assert sim.pairs.bond[0] == 0


@LAWS
def test_bond_broken_in_compression_and_shear_becomes_a_contact(law):
    """The discs approach at 1e-4 while spinning: the bond is compressed (normal term of
    eq. 1 negative) and breaks by shear once ``|F_t| >= F0_t (1 + F_n/F0_n)``, with the
    discs overlapping (|r| < d_ij). From then on the pair is an ordinary contact: it repels
    while overlapping, and its tangential force, which as a bond exceeded ``mu F_n``, is
    capped at ``mu |F_n|`` (the cap bites once the new contact's spring has grown).

    Forces on disc 0 along n = r_01/|r_01| (~(-1, 0)) and t = z x n."""
    v, w = 1e-4, 2.5e-4 * law.F0_t / 5e-3
    sim = pair_sim(v_rel=(-v, 0.0), w=(w, w), law=law)
    run_until_break(sim, 5000)
    _, _, crit = sim.breaks.records()
    assert crit[0, 0] < -0.5 and crit[0, 1] >= 1.0 - crit[0, 0]  # compressed, broken in shear
    gap = sim.discs.x[1] - sim.discs.x[0] - 1.0
    assert gap < 0.0  # overlapping when it broke
    f_n, f_t = [], []
    for _ in range(600):
        sim.run(1)
        d = sim.discs
        r = np.hypot(d.x[0] - d.x[1], d.y[0] - d.y[1])
        nx, ny = (d.x[0] - d.x[1]) / r, (d.y[0] - d.y[1]) / r
        f_n.append(sim.fx[0] * nx + sim.fy[0] * ny)
        f_t.append(-sim.fx[0] * ny + sim.fy[0] * nx)
    f_n, f_t = np.array(f_n), np.array(f_t)
    assert np.all(f_n > 0.0)  # repulsive while overlapping
    assert np.all(np.abs(f_t) <= law.mu * f_n * (1 + 1e-12))
    assert np.any(np.abs(f_t) >= law.mu * f_n * (1 - 1e-12))  # the cap bites
    assert sim.pairs.bond[0] == 0 and sim.pairs.n_intact() == 0


# -- (d) spring-only reading of eq. 1 -----------------------------------------------------
def test_spring_only_breaks_later_with_fast_dashpot():
    """Separation at v = 2e-3: the dashpot adds eta_n v = 0.4 F0_n to the tension, so the
    default (total force) breaks at stretch (F0 - eta v)/k = 3e-3 d, the spring-only
    reading at F0/k = 5e-3 d. Tolerance: one step of stretch (v dt = 1e-4 d)."""
    v = 2e-3
    steps = {}
    crits = {}
    for so in (False, True):
        law = ContactLaw(spring_only=so)
        sim = pair_sim(v_rel=(v, 0.0), law=law)
        steps[so] = run_until_break(sim, 5000)
        crits[so] = sim.breaks.records()[2][0]
        stretch = sim.discs.x[1] - sim.discs.x[0] - L0
        target = (law.F0_n - (0.0 if so else law.eta_n * v)) / law.k_n
        assert target - 1e-12 <= stretch <= target + v * DT * (1 + 1e-6)
        assert 1.0 <= crits[so][0] <= 1.0 + law.k_n * v * DT / law.F0_n * (1 + 1e-6)
    assert steps[True] > steps[False]
    assert (steps[True] - steps[False]) * DT == pytest.approx(
        ContactLaw().eta_n * v / ContactLaw().k_n / v, abs=1.01 * DT)

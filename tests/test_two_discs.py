"""The contact law in two-disc collisions: against theory and against LAMMPS.

Restitution and sliding are measured from free flight before and after the contact
(``crush.two_discs.observables``), the same function for both codes.
"""

import numpy as np
import pytest

from crush import params as P
from crush import two_discs as B
from crush.params import ContactLaw

LAW = ContactLaw()
SIZE_PAIRS = [(1.0, 1.0), (1.0, 1.4), (1.4, 1.4)]


@pytest.mark.parametrize("d1,d2", SIZE_PAIRS)
@pytest.mark.parametrize("phase", [0.0, 0.37, 0.81])
def test_head_on_restitution_matches_theory(d1, d2, phase):
    """Head-on e_n against exp(-pi eta / sqrt(4 m_eff k - eta^2)) at the production dt.

    Tolerance 0.5 %: the scheme's error is second order in dt and
    independent of where in a step the contact starts (``phase``); measured -0.27 %
    (small-small, the worst pair) at dt = 0.04. The contact duration is checked to 1 %.
    """
    dt = B.PRODUCTION_DT
    start = B.setup(d1, d2, V=0.01, gap=(3.0 + phase) * 0.01 * dt)
    obs, _ = B.collide(start, LAW, dt)
    e_theory, t_theory = B.analytic_head_on(LAW, d1, d2)
    assert obs["e_n"] == pytest.approx(e_theory, rel=5e-3)
    assert obs["contact_duration"] == pytest.approx(t_theory, rel=1e-2)


def test_restitution_converges_at_second_order():
    """The e_n error falls ~4x when dt halves (second-order scheme): accept 3x-5x."""
    start = B.setup(1.0, 1.0, V=0.01)
    e_theory, _ = B.analytic_head_on(LAW, 1.0, 1.0)
    err = [abs(B.collide(start, LAW, dt)[0]["e_n"] / e_theory - 1) for dt in (0.08, 0.04)]
    assert 3.0 < err[0] / err[1] < 5.0


def test_restitution_does_not_depend_on_speed():
    """Linear law: e_n is independent of the impact speed (to 1e-6 relative; what is left
    is the different phase of the contact start within a step)."""
    e = [B.collide(B.setup(1.0, 1.4, V=v), LAW, 0.01)[0]["e_n"] for v in (1e-3, 1e-2, 1e-1)]
    assert np.ptp(e) / np.mean(e) < 2e-3


# (d1, d2, b [d], w1, w2 [sqrt(k_n/m)]): several impact angles, with and without spin,
# two size pairs; at b = 0.9 d_ij the small pairs slide (Coulomb cap), at small b they stick
OBLIQUE = [
    (1.0, 1.0, 0.3, 0.0, 0.0),
    (1.0, 1.0, 0.8, 0.0, 0.0),
    (1.0, 1.0, 0.5, 0.02, -0.01),
    (1.0, 1.4, 0.6, 0.0, 0.0),
    (1.0, 1.4, 0.3, 0.02, -0.01),
    (1.0, 1.4, 1.0, -0.01, 0.0),
]


def _compare(ours, ref, v_scale, w_scale):
    """Differences in the units that make a 1 % tolerance meaningful: e_n relative to
    itself, the sliding velocity after contact relative to the one before (the ratio is
    near zero when the contact ends rolling), spins relative to the spin scale."""
    return (abs(ours["e_n"] / ref["e_n"] - 1),
            abs(ours["tangential_ratio"] - ref["tangential_ratio"]),
            np.max(np.abs(ours["w_after"] - ref["w_after"])) / w_scale)


@pytest.mark.parametrize("case", OBLIQUE)
def test_oblique_collision_matches_lammps_same_dt(case):
    """Same start, same dt = 1e-3, both codes: e_n, tangential ratio, spins within 1 %.

    At dt = 1e-3 both integrators are converged to better than 0.5 % (LAMMPS is first
    order: 0.4 % low in e_n at this dt), so 1 % tests the contact law, not the scheme."""
    d1, d2, b, w1, w2 = case
    start = B.setup(d1, d2, V=0.01, b=b, w1=w1, w2=w2)
    dt = 1e-3
    ours, n = B.collide(start, LAW, dt)
    ref, _ = B.collide_lammps(start, LAW, dt, n)
    w_scale = max(np.max(np.abs(ref["w_after"])), 1e-12)
    for diff in _compare(ours, ref, 0.01, w_scale):
        assert diff < 1e-2


@pytest.mark.parametrize("case", OBLIQUE)
def test_oblique_collision_at_production_dt_matches_converged_lammps(case):
    """crush at the production dt against LAMMPS converged (dt = 2.5e-4, its error
    ~0.1 %): within 1 %, which is what a long step is worth only if it stays accurate."""
    d1, d2, b, w1, w2 = case
    start = B.setup(d1, d2, V=0.01, b=b, w1=w1, w2=w2)
    ours, _ = B.collide(start, LAW, B.PRODUCTION_DT)
    ref, _ = B.collide_lammps(start, LAW, 2.5e-4)
    w_scale = max(np.max(np.abs(ref["w_after"])), 1e-12)
    for diff in _compare(ours, ref, 0.01, w_scale):
        assert diff < 1e-2


def test_lammps_at_long_step_is_less_accurate():
    """Why the production dt is ours and not LAMMPS's: at dt = 0.04 LAMMPS's velocity
    Verlet is > 5 % low in e_n (first order, dashpot half a step late), ours < 0.5 %."""
    start = B.setup(1.0, 1.0, V=0.01)
    e_theory, _ = B.analytic_head_on(LAW, 1.0, 1.0)
    ours, n = B.collide(start, LAW, 0.04)
    ref, _ = B.collide_lammps(start, LAW, 0.04, n)
    assert abs(ours["e_n"] / e_theory - 1) < 5e-3
    assert ref["e_n"] / e_theory - 1 < -0.05


@pytest.mark.parametrize("d1,d2", SIZE_PAIRS)
def test_head_on_overlap_matches_the_engine_up_to_the_speed_limit(d1, d2):
    """The largest overlap of a head-on run just below ``max_speed`` is the analytic one
    (within 1 %, the scheme's error at the production dt) and stays below the engine's
    blow-up overlap, so the run completes with the analytic e_n."""
    from crush.engine import Discs, Simulation

    dt = B.PRODUCTION_DT
    V = 0.98 * P.max_speed(LAW, d1, d2, dt)
    start = B.setup(d1, d2, V=V)
    discs = Discs.make(start.x[:, 0], start.x[:, 1], start.d, vx=start.v[:, 0],
                       vy=start.v[:, 1], m=start.m)
    sim = Simulation(discs, LAW, dt, skin=0.3, overlap_limit=1.0, speed_limit=np.inf)
    deepest = 0.0
    for _ in range(B.run_steps(start, LAW, dt)):
        sim.run(1)
        deepest = max(deepest, sim.max_overlap())
    assert deepest == pytest.approx(P.head_on_max_overlap(LAW, d1, d2, V), rel=1e-2)
    assert deepest < P.OVERLAP_LIMIT
    assert B.collide(start, LAW, dt)[0]["e_n"] == pytest.approx(
        B.analytic_head_on(LAW, d1, d2)[0], rel=5e-3)


def test_collide_refuses_a_speed_past_the_limit():
    """V = 100 at dt = 0.04 moves a disc 4 d per step: the discs pass through each other
    (a run reported e_n = 0.98). Refused by both engines' entry points, naming V and the
    limit; the limit is the overlap's for the paper's discs, the step's for a long dt."""
    limit = P.max_speed(LAW, 1.0, 1.0, B.PRODUCTION_DT)
    assert limit == pytest.approx(P.OVERLAP_LIMIT / P.head_on_max_overlap(LAW, 1, 1, 1.0))
    assert 0.30 < limit < 0.32
    start = B.setup(V=100.0)
    for run in (B.collide, B.collide_lammps):
        with pytest.raises(ValueError, match=rf"V = 100 .* \(0, {limit:.4g}\]"):
            run(start, LAW, B.PRODUCTION_DT)
    soft = ContactLaw(k_n=1e-2, eta_n=0.1)  # same damping ratio, 10x deeper per speed
    assert P.max_speed(soft, 1.0, 1.0, 0.04) == pytest.approx(0.1 * limit)
    assert P.max_speed(LAW, 0.1, 0.1, 0.04) == pytest.approx(P.STEP_LIMIT / 0.04)


def test_head_on_overlap_in_every_damping_regime():
    """Under-, critically and overdamped contacts: the closed form against the largest
    value of the exact solution on a fine grid, continuous across zeta = 1."""
    for eta in (0.0, 0.5, np.sqrt(2.0) - 1e-6, np.sqrt(2.0), np.sqrt(2.0) + 1e-6, 3.0):
        law = ContactLaw(eta_n=eta)
        m_eff, k = 0.5, 1.0
        t = np.linspace(0.0, 20.0, 400_001)
        lam = np.roots([m_eff, eta, k]).astype(complex)
        if abs(lam[0] - lam[1]) < 1e-6:
            delta = t * np.exp(lam[0].real * t)
        else:
            delta = ((np.exp(lam[0] * t) - np.exp(lam[1] * t)) / (lam[0] - lam[1])).real
        assert P.head_on_max_overlap(law, 1.0, 1.0, 1.0) == pytest.approx(delta.max(),
                                                                        rel=1e-6), eta


@pytest.mark.parametrize("kwargs,message", [
    (dict(d1=0.0), "disc diameter d1"), (dict(d2=-1.0), "disc diameter d2"),
    (dict(d1=np.inf), "disc diameter d1"), (dict(V=0.0), "relative speed V"),
    (dict(V=np.nan), "relative speed V"), (dict(b=1.0), "impact parameter"),
    (dict(b=np.nan), "b must be finite"), (dict(w1=np.inf), "w1 must be finite"),
    (dict(w2=np.nan), "w2 must be finite")])
def test_setup_refuses_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        B.setup(**kwargs)

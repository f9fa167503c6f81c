"""Invariants of the time stepping: momentum, angular momentum, energy with the dashpots
off, blow-up detection, and reproducibility across thread counts and seeds."""

import numba
import numpy as np
import pytest

from crush.engine import BlowUpError, Discs, Simulation
from crush.params import ContactLaw

#: the production time step (crush.params.PRODUCTION_DT); the tests that need a bonded
#: triangular patch of small discs run at it, see test_bonded_lattice_stable
DT = 0.04


# -- helpers ------------------------------------------------------------------------------
def two_patches(triangular_patch, bonds_within, seed, V=0.05, b=6.0, origin=(2.0, -1.0)):
    """Two bonded, jittered hexagonal patches (109 small discs each, D ~ 12 d) heading
    for each other along x at relative speed V [d sqrt(k_n/m)], offset by b [d] in y (an
    impact parameter ~0.5 D, so that the bodies spin up), with small random velocity
    noise. The pair's centre is put at ``origin`` so the angular momentum about the origin
    has an orbital part. Bonds: the paper's rule |r| <= 1.005 d_ij."""
    rng = np.random.default_rng(seed)
    a = triangular_patch(5.5, 1.002, 0.0015, rng, centre=(-6.5, 0.5 * b))
    c = triangular_patch(5.5, 1.002, 0.0015, rng, centre=(6.5, -0.5 * b))
    pos = np.vstack([a, c]) + np.asarray(origin)
    n, na = len(pos), len(a)
    body = (np.arange(n) >= na).astype(np.int32)
    d = np.ones(n)
    bi, bj, L0 = bonds_within(pos[:, 0], pos[:, 1], d)
    assert np.all(body[bi] == body[bj])  # no bond between the two bodies
    vx = np.where(body == 0, 0.5 * V, -0.5 * V) + rng.normal(0, 1e-3, n)
    vy = rng.normal(0, 1e-3, n)
    w = rng.normal(0, 1e-3, n)
    return Discs.make(pos[:, 0], pos[:, 1], d, vx, vy, w, body=body), (bi, bj, L0)


def potential_energy(sim):
    """Elastic energy [k_n d^2] held in the pair springs: bonds 0.5 k_n (L0 - r)^2 +
    0.5 k_t xi^2, unbonded contacts (delta > 0) 0.5 k_n delta^2 + 0.5 k_t xi^2."""
    s, p, law = sim.discs, sim.pairs, sim.law
    i = np.repeat(np.arange(s.n), np.diff(p.row_ptr))
    j = p.pair_j
    r = np.hypot(s.x[i] - s.x[j], s.y[i] - s.y[j])
    d_ij = sim.rad[i] + sim.rad[j]
    bonded = p.bond == 1
    touching = ~bonded & (r < d_ij)
    u_n = np.sum((p.L0[bonded] - r[bonded]) ** 2) + np.sum((d_ij[touching] - r[touching]) ** 2)
    u_t = np.sum(p.xi[bonded] ** 2) + np.sum(p.xi[touching] ** 2)
    return 0.5 * law.k_n * u_n + 0.5 * law.k_t * u_t


def total_energy(sim):
    return sim.discs.kinetic_energy() + potential_energy(sim)


def state(sim):
    s = sim.discs
    t, ij, crit = sim.breaks.records()
    pos, stretch = sim.breaks.sites()
    return {"x": s.x, "y": s.y, "vx": s.vx, "vy": s.vy, "w": s.w, "fx": sim.fx,
            "tq": sim.tq, "break_t": t, "break_ij": ij, "break_crit": crit,
            "break_pos": pos, "break_stretch": stretch,
            "bonds_i": sim.pairs.bonds()[0], "bonds_j": sim.pairs.bonds()[1],
            "ledger": sim.ledger.copy(), "virial": sim.virial.copy()}


# -- (a) momentum and angular momentum ----------------------------------------------------
def test_momentum_conserved_in_breaking_collision(triangular_patch, bonds_within):
    """Pair forces are equal and opposite and the torques are -(r_i - delta/2) f_t and
    -(r_j - delta/2) f_t, which exactly cancel the orbital torque r f_t about any origin;
    velocity Verlet then conserves p and L (orbital + spin) up to rounding. Tolerance
    1e-12 relative to sum |m v| (resp. sum m |x x v| + I |w|): rounding of ~1e5 disc
    steps is ~1e-15 per step in a random walk; measured ~5e-16."""
    discs, bonds = two_patches(triangular_patch, bonds_within, seed=0)
    sim = Simulation(discs, ContactLaw(), dt=DT, bonds=bonds)
    p0, l0 = discs.momentum(), discs.angular_momentum()
    p_scale = np.sum(discs.m * np.hypot(discs.vx, discs.vy))
    l_scale = (np.sum(discs.m * np.abs(discs.x * discs.vy - discs.y * discs.vx))
               + np.sum(discs.inertia * np.abs(discs.w)))
    worst_p = worst_l = 0.0
    for _ in range(50):  # t = 200: contact from t ~ 30, the bodies separate again
        sim.run(100)
        worst_p = max(worst_p, np.abs(discs.momentum() - p0).max() / p_scale)
        worst_l = max(worst_l, abs(discs.angular_momentum() - l0) / l_scale)
    assert worst_p < 1e-12
    assert worst_l < 1e-12
    # the test is not vacuous: bonds broke, and the offset impact spun the bodies up
    assert sim.breaks.n > 20
    spin = []
    for k in (0, 1):
        sel = discs.body == k
        m = discs.m[sel]
        cx, cy = np.average(discs.x[sel], weights=m), np.average(discs.y[sel], weights=m)
        vx, vy = np.average(discs.vx[sel], weights=m), np.average(discs.vy[sel], weights=m)
        spin.append(np.sum(m * ((discs.x[sel] - cx) * (discs.vy[sel] - vy)
                                - (discs.y[sel] - cy) * (discs.vx[sel] - vx)))
                    + np.sum(discs.inertia[sel] * discs.w[sel]))
    assert min(abs(s) for s in spin) > 0.1 * l_scale / discs.n


# -- (b) energy with the dashpots off -----------------------------------------------------
def _energy_deviation(patch, bonds_within, dt, k_t, drop, T=100.0, seed=0, gap=False,
                      omega=0.0, eta=0.0):
    """Max |E(t) - E(0)|/E(0) over t in (0, T], and the same over the first and second
    halves, for a bonded perfect triangular patch (109 small discs, spacing = d = L0,
    so no bond starts with an overlap) with random velocities and spins ~1e-3, dashpots
    off, no friction cap, unbreakable bonds. A fraction ``drop`` of the bonds is left out:
    those pairs touch at rest and make and break contact as the patch vibrates.

    ``gap``: spacing 1.0025 d and rest lengths drawn uniformly in [d_ij, (1 + u) d_ij]
    (u = 5e-3), so every bond has a gap (delta < 0) and a rest length that differs from
    both d_ij and the distance; ``omega`` [sqrt(k_n/m)]: the patch also turns rigidly at
    that rate (velocities omega z x r, spins omega) on top of the noise. ``eta``: the
    contacts' dashpots ``eta_n = eta_t`` with the bonds' switched off (``bond_dashpots``
    false), so that only contacts could take energy out."""
    rng = np.random.default_rng(seed)
    pos = patch(5.5, 1.0025 if gap else 1.0)
    n = len(pos)
    d = np.ones(n)
    bi, bj, L0 = bonds_within(pos[:, 0], pos[:, 1], d)
    if gap:
        L0 = rng.uniform(1.0, 1.005, bi.size)
    keep = rng.random(bi.size) >= drop
    vx, vy, w = rng.normal(0.0, 1e-3, (3, n))
    vx -= vx.mean()
    vy -= vy.mean()
    vx, vy, w = vx - omega * pos[:, 1], vy + omega * pos[:, 0], w + omega
    discs = Discs.make(pos[:, 0], pos[:, 1], d, vx, vy, w)
    law = ContactLaw(k_t=k_t, eta_n=eta, eta_t=eta, mu=1e9, F0_n=1e9, F0_t=1e9,
                     bond_dashpots=eta == 0.0)
    sim = Simulation(discs, law, dt=dt, bonds=(bi[keep], bj[keep], L0[keep]))
    e0 = total_energy(sim)
    chunk = int(round(0.4 / dt))
    dev, touching = [], []
    for _ in range(int(round(T / dt)) // chunk):
        sim.run(chunk)
        dev.append(abs(total_energy(sim) - e0) / e0)
        i = np.repeat(np.arange(n), np.diff(sim.pairs.row_ptr))
        j = sim.pairs.pair_j
        r = np.hypot(discs.x[i] - discs.x[j], discs.y[i] - discs.y[j])
        touching.append(np.count_nonzero((sim.pairs.bond == 0) & (r < 1.0)))
    dev = np.array(dev)
    half = dev.size // 2
    return dev.max(), dev[:half].max(), dev[half:].max(), np.array(touching)


@pytest.mark.parametrize("k_t, drop, gap, omega, eta",
                         [(0.0, 0.1, False, 0.0, 0.0), (1.0, 0.0, False, 0.0, 0.0),
                          (0.7, 0.0, True, 2e-3, 0.0), (0.7, 0.0, True, 2e-3, 1.0)],
                         ids=["normal-springs-and-contacts", "full-bond-law",
                              "spinning-gap-bonds", "gap-bonds-without-bond-dashpots"])
def test_energy_conserved_without_damping(triangular_patch, bonds_within, k_t, drop, gap,
                                          omega, eta):
    """Velocity Verlet keeps a shadow energy: |E - E0| stays bounded (no drift) and
    shrinks as dt^2. Tolerances: the ratio of the max deviations at dt = 0.04 and 0.02
    must lie in [3, 5.5] (4 for second order; measured 4.00 and 4.02); no secular drift:
    the max deviation of the second half of the run is within 1.5x that of the first
    half; and a bound of 5e-3 at dt = 0.04 (measured 0.9e-3 and 1.9e-3), a loose multiple
    of (omega_max dt)^2/8 ~ 2e-3 for omega_max ~ sqrt(12 k_n/m).

    The tangential springs are only tested on bonds (``full-bond-law``): for a contact that
    opens with xi != 0 and no Coulomb cap the spring energy 0.5 k_t xi^2 is dropped with the
    history, which is the model (docs/model.md), not an integration error, so intermittent
    contacts are tested with k_t = 0.

    ``spinning-gap-bonds``: every bond has a gap and a rest length of its own, k_t != k_n,
    and the patch turns by 0.2 rad. The tangential spring's work equals the power of the
    tangential force only if the sliding velocity uses the torques' lever arms
    ``a_i = d_i/2 - delta/2``; with the full radii the spring winds up by ~(|r| - d_ij)
    per radian and the energy drifts.

    ``gap-bonds-without-bond-dashpots``: the same gap bonds (no unbonded pair touches) with
    the paper's dashpots ``eta_n = eta_t = 1`` but ``bond_dashpots`` false: energy is
    conserved as without damping (with the bonds' dashpots on, it falls to 35 % of E0
    within T)."""
    coarse, c1, c2, touching = _energy_deviation(triangular_patch, bonds_within, 0.04, k_t,
                                                 drop, gap=gap, omega=omega, eta=eta)
    fine = _energy_deviation(triangular_patch, bonds_within, 0.02, k_t, drop, gap=gap,
                             omega=omega, eta=eta)[0]
    assert coarse < 5e-3
    assert c2 <= 1.5 * c1
    assert 3.0 <= coarse / fine <= 5.5, (coarse, fine)
    if drop:
        # contacts did open and close: the number of touching unbonded pairs varies
        assert touching.max() > touching.min() and touching.max() > 5


# -- (b') stability of the dashpot treatment at the time step -----------------------------
@pytest.mark.parametrize("dt", [0.04, 0.05, 0.07])
def test_bonded_lattice_stable(triangular_patch, bonds_within, dt):
    """A bonded perfect triangular patch of small discs at rest with 1e-6 velocity and spin
    noise and the paper's law (dashpots on) must stay quiet: no bond breaks, and max |w|
    over t in (0, 100] stays below twice the initial noise (~3e-6): it may redistribute
    between discs but not grow.

    A dashpot fed the predicted velocity v(t) = v(t - dt/2) + F dt/2m makes the pure
    decay dw/dt = -g w stable only for g dt < 1 (half-step velocity: g dt < 2). For the
    all-same-sense spin mode of a disc with z bonds, g = z eta_t r_i d_ij / I_i = 4 z
    (small discs): z = 6 would need dt < 1/24 ~ 0.042. The spins therefore enter the
    tangential dashpot at mid-step (dt < 0.083 here); this test failed at dt = 0.05
    before that change."""
    rng = np.random.default_rng(1)
    pos = triangular_patch(5.5, 1.0)
    n = len(pos)
    d = np.ones(n)
    discs = Discs.make(pos[:, 0], pos[:, 1], d, *rng.normal(0.0, 1e-6, (3, n)))
    noise = np.abs(discs.w).max()
    sim = Simulation(discs, ContactLaw(), dt=dt, bonds=bonds_within(pos[:, 0], pos[:, 1], d))
    worst = 0.0
    for _ in range(100):
        sim.run(int(round(1.0 / dt)))
        worst = max(worst, np.abs(discs.w).max())
    assert worst < 2.0 * noise  # measured 0.3x at dt = 0.04; 1e3x at dt = 0.05
    assert sim.breaks.n == 0  # at dt = 0.05, 92 of 288 bonds break from the noise alone


# -- (c) blow-ups -------------------------------------------------------------------------
def test_huge_time_step_raises(triangular_patch, bonds_within):
    """dt = 2 is far beyond the stability limit (omega dt ~ 7): the engine must stop with a
    BlowUpError before anything is non-finite."""
    rng = np.random.default_rng(2)
    pos = triangular_patch(4.5, 1.002, 0.0015, rng)
    n = len(pos)
    d = np.ones(n)
    discs = Discs.make(pos[:, 0], pos[:, 1], d, *rng.normal(0.0, 1e-3, (3, n)))
    sim = Simulation(discs, ContactLaw(), dt=2.0, bonds=bonds_within(pos[:, 0], pos[:, 1], d))
    with pytest.raises(BlowUpError, match=r"t = .*(overlap|faster|non-finite)"):
        sim.run(1000)
    for a in (discs.x, discs.y, discs.vx, discs.vy, discs.w):
        assert np.all(np.isfinite(a))


def test_deep_overlap_at_start_raises():
    discs = Discs.make([0.0, 0.5], [0.0, 0.0], [1.0, 1.0])
    with pytest.raises(BlowUpError, match=r"overlap 0\.5 d exceeds the limit 0\.1 d"):
        Simulation(discs, ContactLaw(), dt=0.05)


def test_fast_head_on_collision_raises():
    """Two discs closing at 0.9 d per time unit (below the speed limit 1 = 0.05 d/step):
    the overlap would reach ~0.9 sqrt(m/2k) ~ 0.6 d, past the limit 0.1 d."""
    discs = Discs.make([0.0, 1.05], [0.0, 0.0], [1.0, 1.0], vx=[0.45, -0.45])
    sim = Simulation(discs, ContactLaw(), dt=0.05)
    with pytest.raises(BlowUpError, match="exceeds the limit 0.1 d"):
        sim.run(200)
    assert np.all(np.isfinite(discs.x)) and np.all(np.isfinite(discs.vx))


def test_speed_limit_raises():
    discs = Discs.make([0.0, 5.0], [0.0, 0.0], [1.0, 1.0], vx=[1.5, 0.0])
    sim = Simulation(discs, ContactLaw(), dt=0.05)
    with pytest.raises(BlowUpError, match="1 faster than 1 d/time unit"):
        sim.run(1)


def test_construction_does_not_change_state():
    """Building a Simulation evaluates the forces at t = 0 only: no kick to the velocities
    and no growth of the tangential springs (a force-bearing state restarts unchanged)."""
    discs = Discs.make([0.0, 0.95], [0.0, 0.0], [1.0, 1.0], w=[1e-3, 1e-3])
    v0 = (discs.vx.copy(), discs.vy.copy(), discs.w.copy())
    sim = Simulation(discs, ContactLaw(), dt=0.05)
    for a, b in zip(v0, (discs.vx, discs.vy, discs.w)):
        assert np.array_equal(a, b)
    assert np.all(sim.pairs.xi == 0.0)
    assert sim.fx[0] < 0 < sim.fx[1]  # but the forces of the overlap are there


# -- (d) reproducibility ------------------------------------------------------------------
def _collision_run(triangular_patch, bonds_within, seed, threads, steps=2500):
    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        discs, bonds = two_patches(triangular_patch, bonds_within, seed=seed)
        sim = Simulation(discs, ContactLaw(), dt=DT, bonds=bonds)
        sim.run(steps)
    finally:
        numba.set_num_threads(before)
    return state(sim)


def test_bitwise_identical_across_thread_counts(triangular_patch, bonds_within):
    """Every reduction has a fixed order (blocked pair loop, fixed gather order), so one
    and two threads give the same bits, broken-bond log and energy ledger included."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs at least 2 numba threads")
    one = _collision_run(triangular_patch, bonds_within, 0, 1)
    two = _collision_run(triangular_patch, bonds_within, 0, 2)
    assert one["break_t"].size > 10  # bonds did break within the run
    for key in one:
        assert np.array_equal(one[key], two[key]), key


def test_same_seed_same_result(triangular_patch, bonds_within):
    a = _collision_run(triangular_patch, bonds_within, 3, numba.get_num_threads())
    b = _collision_run(triangular_patch, bonds_within, 3, numba.get_num_threads())
    c = _collision_run(triangular_patch, bonds_within, 4, numba.get_num_threads())
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    assert not np.array_equal(a["x"], c["x"])


def test_stress_of_hand_built_configuration():
    """Two small discs at rest overlapping by 0.1 d along x (spring force 0.1 k_n d, no
    dashpot at rest) plus a third disc far away moving at (0.2, 0.1): in an area of 100 d^2,
    P_xx = (r f + m u_x^2)/A = (0.9 * 0.1 + 0.04)/100, P_yy = 0.01/100, P_xy = 0.02/100,
    worked out by hand (equal to 1e-15: the same products in a different order)."""
    from crush.observables import stress_tensor

    discs = Discs.make([0.0, 0.9, 50.0], [0.0, 0.0, 50.0], [1.0, 1.0, 1.0],
                       vx=[0.0, 0.0, 0.2], vy=[0.0, 0.0, 0.1])
    sim = Simulation(discs, ContactLaw(), dt=0.01)
    p = stress_tensor(sim, 100.0)
    assert p[0, 0] == pytest.approx((0.9 * 0.1 + 0.04) / 100, abs=1e-15)
    assert p[1, 1] == pytest.approx(0.01 / 100, abs=1e-15)
    assert p[0, 1] == pytest.approx(0.02 / 100, abs=1e-15)
    assert p[1, 0] == pytest.approx(0.02 / 100, abs=1e-15)
    # streaming profile removed from the kinetic part
    q = stress_tensor(sim, 100.0, shear_rate=0.2 / 50.0)
    assert q[0, 0] == pytest.approx(0.9 * 0.1 / 100, abs=1e-15)


def test_checkpoint_restart_is_bitwise_identical(triangular_patch, bonds_within):
    """A run stopped half way, saved with ``checkpoint()`` and continued in a new
    Simulation from copies of the state gives the same bits as the uninterrupted run
    (positions, velocities, spins, forces, springs, break log)."""
    pos = triangular_patch(5.5, 1.0)
    n = len(pos)
    d = np.ones(n)
    bonds = bonds_within(pos[:, 0], pos[:, 1], d)

    def fresh():
        return Discs.make(pos[:, 0], pos[:, 1], d, *rng_v.normal(0.0, 3e-3, (3, n)))

    rng_v = np.random.default_rng(9)
    full = Simulation(fresh(), ContactLaw(), dt=0.04, bonds=bonds)
    full.run(400)
    rng_v = np.random.default_rng(9)
    first = Simulation(fresh(), ContactLaw(), dt=0.04, bonds=bonds)
    first.run(200)
    saved = first.checkpoint()
    discs = first.discs.copy()
    second = Simulation(discs, ContactLaw(), dt=0.04, bonds=first.pairs.bonds(), restart=saved)
    second.run(200)
    for name in ("x", "y", "vx", "vy", "w"):
        assert np.array_equal(getattr(full.discs, name), getattr(second.discs, name)), name
    assert np.array_equal(full.fx, second.fx) and np.array_equal(full.tq, second.tq)
    assert full.t == second.t and full.steps == second.steps
    for a, b in zip(full.breaks.records(), second.breaks.records()):
        assert np.array_equal(a, b)
    assert full.breaks.n > 0  # the noise is strong enough to break some bonds


# -- (e) frame indifference -----------------------------------------------------------------
def test_rigid_rotation_does_not_strain_bonds():
    """A factory particle (N = 300, 95 % of its bonds with a gap) turning rigidly in open
    space at Omega = 5e-4 sqrt(k_n/m) (v = Omega z x (r - r_com), w = Omega on every disc):
    nothing loads its bonds but the centripetal acceleration, which deforms it by ~3e-5 d
    once and for all. So no bond may break in two turns, and the largest tangential spring
    displacement after one turn and after two must agree to 1e-6 d (measured: 3.0e-5 d
    both, differing by 1e-8 d). With the full radii in the sliding velocity each gap bond
    winds up by ~(|r| - d_ij) per radian: 4.2e-3 d after one turn, 17 bonds broken after
    two."""
    from crush.packing import bonded_particle

    omega, dt = 5e-4, DT
    packing, bonds, _ = bonded_particle(300, 7)
    discs = Discs.make(packing.x, packing.y, packing.d)
    cx = np.sum(discs.m * discs.x) / discs.m.sum()
    cy = np.sum(discs.m * discs.y) / discs.m.sum()
    discs.vx[:] = -omega * (discs.y - cy)
    discs.vy[:] = omega * (discs.x - cx)
    discs.w[:] = omega
    sim = Simulation(discs, ContactLaw(), dt, bonds=bonds)
    turn = int(round(2.0 * np.pi / (omega * dt)))
    worst = []
    for _ in range(2):
        sim.run(turn)
        worst.append(np.abs(sim.pairs.xi[sim.pairs.bond == 1]).max())
    assert sim.breaks.n == 0
    assert worst[0] < 0.1 * ContactLaw().F0_t / ContactLaw().k_t
    assert abs(worst[1] - worst[0]) < 1e-6, worst


def test_state_is_held_once_in_the_kernels_rows():
    """x, y, vx, vy, w are views of the discs' ``kin`` rows, which the kernels step: after a
    run they are the run's state (no copy to fall behind), and writing one writes the row."""
    from crush.kernels.state import KIN_VX, KIN_W, KIN_X

    discs = Discs.make([0.0, 1.19], [0.0, 0.1], [1.0, 1.4], vx=[1e-3, -2e-3], w=[0.0, 1e-3])
    sim = Simulation(discs, ContactLaw(), dt=DT)
    sim.run(30)
    assert np.shares_memory(discs.x, discs.kin) and np.shares_memory(discs.w, discs.kin)
    assert np.shares_memory(sim.kernel_state().discs.kin, discs.kin)
    np.testing.assert_array_equal(discs.vx, discs.kin[:, KIN_VX])
    discs.x = [5.0, 7.0]
    np.testing.assert_array_equal(discs.kin[:, KIN_X], [5.0, 7.0])
    discs.w[1] = 0.25
    assert discs.kin[1, KIN_W] == 0.25


@pytest.mark.parametrize("bad", [{"y": [0.0]}, {"vx": [0.0, 0.0, 0.0]}, {"d": 1.0},
                                 {"body": [[0, 1]]}])
def test_discs_of_mismatched_lengths_are_refused(bad):
    args = {"x": [0.0, 2.0], "y": [0.0, 0.0], "d": [1.0, 1.0], **bad}
    with pytest.raises(ValueError, match="one value per disc"):
        Discs.make(**args)

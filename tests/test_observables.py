"""crush.observables on hand-made data: fragment masses, moments, mass bins and the largest
piece of each body."""

import numpy as np
import pytest

from crush.observables import (
    fragment_moments,
    fragments_by_body,
    largest_piece_by_body,
    mass_bin_edges,
)


def test_fragment_statistics_of_hand_made_fragments():
    """Two bodies of 10 discs (masses 1, body B's heavier): A whole, B in pieces of 4, 3,
    2 discs and a single disc."""
    body = np.repeat([0, 1], 10)
    m = np.where(body == 0, 1.0, 2.0)
    labels = np.array([0] * 10 + [1] * 4 + [2] * 3 + [3] * 2 + [4])
    mass, size, f_body, largest = fragments_by_body(labels, m, body)
    np.testing.assert_array_equal(mass, [10.0, 8.0, 6.0, 4.0, 2.0])
    np.testing.assert_array_equal(size, [10, 4, 3, 2, 1])
    np.testing.assert_array_equal(f_body, [0, 1, 1, 1, 1])
    np.testing.assert_array_equal(largest, [True, True, False, False, False])
    out = fragment_moments(mass, size, f_body, largest, np.array([10.0, 20.0]))
    assert out["largest_fraction"] == pytest.approx((1.0 + 0.4) / 2)
    assert out["second_fraction"] == pytest.approx((0.0 + 0.3) / 2)
    assert out["M2"] == pytest.approx((0.0 + 0.3**2 + 0.2**2 + 0.1**2) / 2)
    assert out["shattering"] == pytest.approx((0.0 + 0.1) / 2)


def test_fragment_moments_of_whole_and_dust():
    """A whole body has M2 = 0 and no shattering; a body ground to single discs has M2 =
    (n - 1)/n^2 and shattering 1."""
    n = 8
    body = np.zeros(n, np.int64)
    m = np.ones(n)
    whole = fragment_moments(*fragments_by_body(np.zeros(n, np.int64), m, body), [n])
    assert whole == {"largest_fraction": 1.0, "second_fraction": 0.0, "M2": 0.0,
                     "shattering": 0.0}
    dust = fragment_moments(*fragments_by_body(np.arange(n), m, body), [n])
    assert dust["largest_fraction"] == pytest.approx(1 / n)
    assert dust["M2"] == pytest.approx((n - 1) / n**2)
    assert dust["shattering"] == 1.0


def test_mass_bins_cover_the_body_and_pool():
    edges = mass_bin_edges(640.0)
    assert edges[0] < 1.0 < edges[1] and edges[-1] >= 640.0
    np.testing.assert_allclose(np.diff(np.log10(edges)), 0.2)
    np.testing.assert_array_equal(mass_bin_edges(500.0), edges[: mass_bin_edges(500.0).size])


def test_largest_piece_of_each_body():
    """Three bodies, labels shuffled across them: A whole, B (heavier discs) split 4 + 3 +
    2 + 1 discs, C ground to single discs; the fractions are by mass, in body order."""
    body = np.repeat([0, 1, 2], [5, 10, 4])
    m = np.where(body == 1, 2.0, 1.0)
    m[5] = 5.0  # one heavy disc in B's largest piece
    labels = np.array([7] * 5 + [3] * 4 + [0] * 3 + [5] * 2 + [1] + [2, 4, 6, 8])
    largest = largest_piece_by_body(labels, m, body)
    b_mass = 5.0 + 9 * 2.0
    np.testing.assert_allclose(largest, [1.0, (5.0 + 3 * 2.0) / b_mass, 0.25])


def test_break_modes_count_the_larger_term():
    from crush.observables import break_modes

    n, share = break_modes([1.2, 0.3, 0.5, 0.0], [0.1, 0.9, 0.5, 1.0])  # a tie counts tensile
    assert n == 4 and share == 0.5
    assert np.isnan(break_modes([], [])[1])
    with pytest.raises(ValueError):
        break_modes([1.0], [0.5, 0.5])


def test_bursts_split_where_the_gap_exceeds_the_window():
    from crush.observables import bursts

    sizes, waits = bursts([5.0, 0.0, 0.5, 1.0, 9.0, 9.2], window=1.0)  # unsorted on purpose
    assert sizes.tolist() == [3, 1, 2] and waits.tolist() == [4.0, 4.0]
    assert bursts([3.0], 1.0)[0].tolist() == [1] and bursts([], 1.0)[0].size == 0
    assert bursts([0.0, 1.0], 1.0)[0].tolist() == [2]  # a gap equal to the window joins
    with pytest.raises(ValueError):
        bursts([0.0], 0.0)


def test_break_log_of_a_collision_is_the_bonds_it_lost():
    """The break log of a collision of factory particles holds exactly the bonds the bond
    count lost, each with eq. 1's terms summing to at least 1 (F0_n != F0_t, so a swapped
    term would show), and the table's tension share is read from it."""
    from crush import packing as P
    from crush.analysis import collision_row
    from crush.collision import run_collision
    from crush.params import ContactLaw

    law = ContactLaw(F0_n=5e-3, F0_t=7e-3, k_t=0.8)
    particles = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        particles.append((relaxed, P.detect_bonds(relaxed)))
    ds = run_collision(*particles[0], *particles[1], 0.04, 0.3, law=law, t_max=400.0)
    lost = int(ds.n_bond_initial) - int(ds.n_bond_final)
    assert lost > 20 and ds.sizes["break"] == lost
    total = ds.break_normal.values + ds.break_tangential.values
    assert (total >= 1.0 - 1e-12).all()
    pairs = set(zip(ds.break_i.values.tolist(), ds.break_j.values.tolist()))
    assert len(pairs) == lost  # each bond breaks once
    share = collision_row(ds)["tension_share"]
    assert share == np.mean(ds.break_normal.values >= ds.break_tangential.values)


def test_break_catalogue_says_where_and_how_far_each_bond_was_pulled():
    """With eq. 1 on the springs alone the normal term is k_n (|r| - L0) / F0_n exactly: the
    catalogue's stretch gives it back, in a collision of factory particles (the particle
    of the break is both discs'); and a lone bond pulled apart symmetrically breaks at its
    midpoint, at a stretch of F0_n / k_n plus at most one step's growth."""
    from crush import packing as P
    from crush.collision import run_collision
    from crush.engine import Discs, Simulation
    from crush.params import ContactLaw

    law = ContactLaw(F0_n=5e-3, F0_t=7e-3, k_t=0.8, k_n=1.3, spring_only=True)
    particles = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        particles.append((relaxed, P.detect_bonds(relaxed)))
    ds = run_collision(*particles[0], *particles[1], 0.04, 0.3, law=law, t_max=400.0)
    assert ds.sizes["break"] > 20
    pulled = ds.break_normal.values > 0
    assert pulled.sum() > 10
    np.testing.assert_allclose(ds.break_normal.values[pulled],
                               1.3 * ds.break_stretch.values[pulled] / 5e-3, rtol=1e-9)
    body = ds.body.values
    i, j = ds.break_i.values, ds.break_j.values
    assert (ds.break_body.values == body[i]).all() and (body[i] == body[j]).all()

    v = 0.01  # each disc outward: the bond stretches by 2 v dt per step at first
    pair = Discs.make(np.array([2.5, 3.5]), np.array([4.0, 4.0]), np.ones(2),
                      vx=np.array([-v, v]), body=np.zeros(2, np.int64))
    sim = Simulation(pair, law, 0.04, bonds=(np.array([0]), np.array([1]), np.array([1.0])))
    sim.run(500)
    (mid,), (stretch,) = sim.breaks.sites()
    assert sim.breaks.n == 1
    np.testing.assert_allclose(mid, [3.0, 4.0], atol=1e-12)
    assert 5e-3 / 1.3 <= stretch < 5e-3 / 1.3 + 2 * v * 0.04


def test_stress_of_a_disc_under_known_loads():
    """Disc 0 at rest between a bond pulled to 1.02 d (k_n 1.3: tension 0.026 k_n d) on its
    right and a contact pressed 0.01 d deep on its left (compression 0.013 k_n d), moving
    at u = 0.1 along x: P_xx = (m u^2 - sum b_x f_x) / A to rounding, nothing else; its
    load is the bond's eq. 1 term 0.026 / F0_n. The discs' stresses add up to the
    system's pressure tensor."""
    from crush.engine import Discs, Simulation
    from crush.observables import disc_area, disc_stresses, principal_stresses, stress_tensor
    from crush.params import ContactLaw

    law = ContactLaw(k_n=1.3, k_t=0.7, F0_n=0.05, F0_t=0.07, eta_n=0.0, eta_t=0.0)
    x = np.array([0.0, 1.02, -0.99])
    discs = Discs.make(x, np.zeros(3), np.ones(3), body=np.zeros(3, np.int64))
    sim = Simulation(discs, law, 0.04, bonds=(np.array([0]), np.array([1]), np.array([1.0])))
    ux = np.array([0.1, 0.0, 0.0])
    P, load = disc_stresses(sim, ux, np.zeros(3))
    A = disc_area(1.0)
    # bond: f on 0 = +x 0.026 (pulled toward 1), branch +(0.5 + 0.01) x
    # contact: f on 0 = +x 0.013 (pushed away from 2), branch -(0.5 - 0.005) x
    moment_xx = 0.51 * 1.3 * 0.02 - 0.495 * 1.3 * 0.01
    want = (1.0 * 0.1**2 - moment_xx) / A
    np.testing.assert_allclose(P[0], [[want, 0.0], [0.0, 0.0]], rtol=1e-12, atol=1e-15)
    assert load[0] == pytest.approx(1.3 * 0.02 / 0.05, rel=1e-12) and load[2] == 0.0
    p, tau, s1, s2 = principal_stresses(P[0])
    assert p == pytest.approx(want / 2) and tau == pytest.approx(abs(want) / 2)
    assert s1 == pytest.approx(max(want, 0.0)) and s2 == pytest.approx(min(want, 0.0))
    at_rest, _ = disc_stresses(sim, sim.discs.vx, sim.discs.vy)  # all at rest: no kinetic part
    np.testing.assert_allclose(np.einsum("i,iab->ab", disc_area(sim.discs.d), at_rest),
                               stress_tensor(sim, 1.0), rtol=1e-12, atol=1e-15)


def test_disc_stresses_add_up_to_the_system_and_the_pieces_to_their_discs():
    """Under shear (Lees-Edwards, bonds breaking, k_t != k_n, F0_n != F0_t), at the start
    (no kick since the forces) and after 300 steps: the discs' area-weighted stresses sum
    to the box's pressure tensor to rounding, and each particle's largest piece has the
    area-weighted mean of its discs' stresses."""
    from crush import packing as P
    from crush.kernels.geometry import LX, LY
    from crush.observables import (
        disc_area,
        disc_stresses,
        group_stresses,
        largest_fragment_groups,
        piece_stresses,
        stress_tensor,
    )
    from crush.params import ContactLaw
    from crush.shear import profile_velocities, setup, start_simulation

    law = ContactLaw(k_t=0.7, F0_n=5e-3, F0_t=7e-3)
    particles = [P.bonded_particle(160, 100 + k)[:2] for k in range(8)]
    discs, bonds, springs, side, _ = setup(particles, 0.82, seed=1, settle_time=100.0, law=law)
    sim = start_simulation(discs, bonds, side, 1e-2, law=law, springs=springs)
    for steps in (0, 300):
        sim.run(steps)
        u = profile_velocities(sim.discs, 1e-2, sim.box[LY] / 2)
        Pd, _ = disc_stresses(sim, *u)
        A = disc_area(sim.discs.d)
        area = sim.box[LX] * sim.box[LY]
        want = stress_tensor(sim, area, 1e-2, sim.box[LY] / 2) * area
        np.testing.assert_allclose(np.einsum("i,iab->ab", A, Pd), want, rtol=1e-12,
                                   atol=1e-13 * np.abs(want).max())
    from crush.kernels.fragments import label_fragments

    bi, bj, _ = sim.pairs.bonds()
    assert bi.size < sum(b[1][0].size for b in particles)  # bonds broke
    labels, _ = label_fragments(sim.discs.n, bi, bj)
    group = largest_fragment_groups(labels, sim.discs.m, sim.discs.body)
    G = group_stresses(Pd, A, group, 8)
    for k in range(8):
        mine = group == k
        np.testing.assert_allclose(G[k], np.einsum("i,iab->ab", A[mine], Pd[mine]) /
                                   A[mine].sum(), rtol=1e-12)
    _, pieces = piece_stresses(sim, *u, group, 8)
    np.testing.assert_allclose(pieces["piece_P"], 0.5 * (G[:, 0, 0] + G[:, 1, 1]), rtol=1e-12)


def test_bonded_mean_size_leaves_the_never_bonded_discs_out():
    """<k> of Fig. 6: 10 discs in 4 fragments, 2 of them never-bonded single discs, give
    (10 - 2) / (4 - 2) = 4 discs, where the plain mean over all fragments is 2.5; no
    fragment of bonded discs left, no mean."""
    from crush.observables import bonded_mean_size

    assert bonded_mean_size(10, 4, 2) == 4.0
    assert bonded_mean_size(10, 4, 0) == 2.5
    assert np.isnan(bonded_mean_size(10, 2, 2))

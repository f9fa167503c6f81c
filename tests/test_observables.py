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

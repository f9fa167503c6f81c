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

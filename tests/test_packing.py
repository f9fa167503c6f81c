"""The crushable-particle factory: geometry, relaxation, bonds, reproducibility."""

import numpy as np
import pytest

from crush import packing as P
from crush.kernels.geometry import open_space
from crush.kernels.neighbours import brute_force_pairs


@pytest.fixture(scope="module")
def relaxed500():
    placed = P.place(500, seed=0)
    relaxed, info = P.relax(placed)
    return placed, relaxed, info


def test_diameter_gives_exact_area_fraction():
    """D = d sqrt((1 + 1.4^2) N / (2 phi)) makes the disc area fraction phi exactly
    (to round-off), with N/2 discs of each size; D(10^4) ~ 136 d, D(500) ~ 30.4 d."""
    for n, phi in [(500, 0.8), (10_000, 0.8), (100, 0.5)]:
        placed = P.place(n, seed=1, phi=phi)
        assert placed.phi == pytest.approx(phi, rel=1e-12)
        assert np.count_nonzero(placed.d == 1.0) == n // 2
        assert np.count_nonzero(placed.d == 1.4) == n // 2
    assert P.particle_diameter(10_000, 0.8) == pytest.approx(136.0, abs=0.1)
    assert P.particle_diameter(500, 0.8) == pytest.approx(30.41, abs=0.01)


def test_placement_inside_circle_and_seeded():
    a, b, c = P.place(500, 7), P.place(500, 7), P.place(500, 8)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.d, b.d)
    assert not np.array_equal(a.x, c.x)
    assert np.all(np.hypot(a.x, a.y) + a.d / 2 <= a.D / 2 + 1e-12)


def test_relaxed_packing_has_no_overlap(relaxed500):
    """Largest overlap <= 1e-6 d (the factory's tolerance, OVERLAP_TOL), checked by brute
    force over all pairs and against the wall, independently of the relaxation's own
    bookkeeping."""
    _, relaxed, info = relaxed500
    rad = relaxed.d / 2
    worst = 0.0
    for i, j in brute_force_pairs(relaxed.x, relaxed.y, rad, skin=0.0, box=open_space()):
        worst = max(worst, rad[i] + rad[j] - np.hypot(relaxed.x[i] - relaxed.x[j],
                                                      relaxed.y[i] - relaxed.y[j]))
    wall = np.max(np.hypot(relaxed.x, relaxed.y) + rad - relaxed.D / 2)
    assert worst <= 1e-6 and wall <= 1e-6
    assert info["max_overlap"] <= 1e-6
    assert relaxed.phi == pytest.approx(0.8, rel=1e-12)


def test_bonds_are_all_pairs_within_bond_distance(relaxed500):
    """Bond detection equals the brute-force set {|r_ij| <= (1+u) d_ij}; rest length =
    distance at creation, so the fresh particle is force free."""
    _, relaxed, _ = relaxed500
    u = 5e-3
    bi, bj, rest = P.detect_bonds(relaxed, u)
    rad = relaxed.d / 2
    listed = brute_force_pairs(relaxed.x, relaxed.y, rad, skin=0.1, box=open_space())
    brute = {(i, j) for i, j in listed
             if np.hypot(relaxed.x[i] - relaxed.x[j], relaxed.y[i] - relaxed.y[j])
             <= (1 + u) * (rad[i] + rad[j])}
    assert set(zip(bi.tolist(), bj.tolist())) == brute
    assert np.allclose(rest, np.hypot(relaxed.x[bi] - relaxed.x[bj],
                                      relaxed.y[bi] - relaxed.y[bj]), rtol=0, atol=0)


def test_bonds_at_contact_length_start_stretched(relaxed500):
    """With ``rest_length="contact"`` the same bonds get L0 = d_ij: a bond with a gap
    starts in tension k_n (|r_ij| - d_ij), which eq. 1 compares with F0_n (the defaults'
    largest gap u d_ij gives up to k_n u d_ij = 5e-3 to 7e-3 > F0_n = 5e-3 for the larger
    pairs: some break at once)."""
    _, relaxed, _ = relaxed500
    bi, bj, rest = P.detect_bonds(relaxed, 5e-3, "contact")
    assert (bi.tolist(), bj.tolist()) == tuple(a.tolist() for a in P.detect_bonds(relaxed)[:2])
    np.testing.assert_array_equal(rest, (relaxed.d[bi] + relaxed.d[bj]) / 2)
    stretch = np.hypot(relaxed.x[bi] - relaxed.x[bj], relaxed.y[bi] - relaxed.y[bj]) - rest
    assert stretch.max() > 5e-3 and np.mean(stretch > 0) > 0.5
    with pytest.raises(ValueError, match="rest_length"):
        P.detect_bonds(relaxed, 5e-3, "zero")


def test_bonds_per_disc_near_paper_value():
    """N_bond/N ~ 1.7 (paper). Band for the mean of seeds 0-2 at N = 500: 1.6-1.85.
    Seed-to-seed scatter at N = 500 is sigma = 0.04 (10 seeds; docs/validation.md), the paper gives
    1.7 without an error, and the same protocol in LAMMPS gives 1.76-1.79: the band is
    the paper's 1.7 +- 0.1 widened up by that LAMMPS offset."""
    values = []
    for seed in range(3):
        relaxed, _ = P.relax(P.place(500, seed))
        bi, bj, _ = P.detect_bonds(relaxed)
        values.append(bi.size / relaxed.n)
    assert 1.6 <= np.mean(values) <= 1.85


def test_changing_u_only_changes_bonds(relaxed500):
    """Bond detection is a separate step: a larger u on the same packing adds bonds and
    keeps all the old ones."""
    _, relaxed, _ = relaxed500
    small = set(zip(*map(np.ndarray.tolist, P.detect_bonds(relaxed, 1e-3)[:2])))
    large = set(zip(*map(np.ndarray.tolist, P.detect_bonds(relaxed, 5e-3)[:2])))
    assert small < large


def test_same_seed_same_packing():
    a, _ = P.relax(P.place(200, 3))
    b, _ = P.relax(P.place(200, 3))
    assert np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y)


@pytest.mark.parametrize("n,phi", [(501, 0.8), (0, 0.8), (-4, 0.8), (98, 0.8), (500, 0.0),
                                   (500, 0.95)])
def test_bad_input_is_an_error(n, phi):
    with pytest.raises(ValueError):
        P.place(n, 0, phi)


def test_unrelaxable_packing_is_an_error():
    """A packing that cannot reach the tolerance raises, never returns a bad packing."""
    with pytest.raises(P.PackingError):
        P.relax(P.place(200, 0, phi=0.89), max_steps=500)


def test_relaxation_of_coincident_discs_fails_clearly():
    """Two discs at the same point have no direction to be pushed apart: the relaxation
    says so instead of stepping NaNs until it runs out of steps."""
    x, y = np.array([0.0, 0.0, 2.0]), np.zeros(3)
    with pytest.raises(P.PackingError, match="non-finite forces"):
        P.fire_relax(x, y, np.full(3, 0.5), P.circular_wall(0.0, 0.0, 5.0, 1.0), tol=1e-6,
                     max_steps=1000)

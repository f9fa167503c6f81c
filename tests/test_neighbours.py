"""The cell/Verlet neighbour list against O(N^2) brute force.

These are exact tests: the fast path and the reference use the same cutoff test on the same
float64 separations (``geometry.min_image``), so the pair sets must be equal, with no
tolerance. Per-pair state carried across rebuilds must be bitwise unchanged.
"""

import numpy as np
import pytest

from crush.engine import Discs, PairList, Simulation
from crush.kernels.geometry import circular_wall, lees_edwards, min_image, open_space
from crush.kernels.neighbours import brute_force_pairs
from crush.params import ContactLaw

D_CHOICES = np.array([1.0, 1.4])


def listed(pl):
    """The pairs of a PairList as a set of (i, j); also checks the CSR invariants."""
    row_ptr, pj = pl.row_ptr, pl.pair_j
    n = row_ptr.size - 1
    rows = np.repeat(np.arange(n), np.diff(row_ptr))
    assert row_ptr[0] == 0 and row_ptr[-1] == pj.size == pl.n_pairs
    assert np.all(pj > rows), "half list must hold i < j only"
    for i in range(n):  # rows sorted strictly ascending (no duplicates)
        seg = pj[row_ptr[i]:row_ptr[i + 1]]
        assert np.all(np.diff(seg) > 0)
    return set(zip(rows.tolist(), pj.tolist()))


def brute(x, y, rad, skin, box):
    return {tuple(p) for p in brute_force_pairs(x, y, rad, skin, box)}


def build(x, y, rad, skin, box):
    pl = PairList(skin, box)
    pl.build(np.asarray(x, float), np.asarray(y, float), np.asarray(rad, float))
    return pl


# -- (a) random positions in open space (and inside a circular wall: pairs see open space)
@pytest.mark.parametrize("skin", [0.3, 0.05])
@pytest.mark.parametrize("box", [open_space(), circular_wall(0.0, 0.0, 40.0, 1.0)],
                         ids=["open", "wall"])
def test_random_bidisperse_matches_brute_force(skin, box):
    rng = np.random.default_rng(1)
    n = 2000
    x, y = rng.uniform(-30.0, 30.0, (2, n))
    rad = 0.5 * rng.choice(D_CHOICES, n)
    pl = build(x, y, rad, skin, box)
    ref = brute(x, y, rad, skin, box)
    assert len(ref) > 1000  # the case is not trivially empty
    assert listed(pl) == ref


def test_sparse_huge_extent_grows_cells():
    """A bounding box far larger than max_cells cells of the minimum size: the grid falls
    back to bigger cells; still exact."""
    rng = np.random.default_rng(2)
    n = 2000
    x, y = rng.uniform(0.0, 2000.0, (2, n))
    x[:200] = rng.uniform(0, 8, 200)  # one dense corner so that there are pairs at all
    y[:200] = rng.uniform(0, 8, 200)
    rad = 0.5 * rng.choice(D_CHOICES, n)
    pl = build(x, y, rad, 0.3, open_space())
    ref = brute(x, y, rad, 0.3, open_space())
    assert len(ref) > 100
    assert listed(pl) == ref


# -- (b) dense packing -------------------------------------------------------------------
@pytest.mark.parametrize("skin", [0.3, 0.1])
def test_dense_lattice_matches_brute_force(triangular_patch, skin):
    rng = np.random.default_rng(3)
    pts = triangular_patch(26.0, spacing=1.05, jitter=0.05, rng=rng)
    n = len(pts)
    assert n > 2000
    rad = np.full(n, 0.5)
    rad[rng.random(n) < 0.2] = 0.55  # a few bigger discs, overlapping their neighbours
    pl = build(pts[:, 0], pts[:, 1], rad, skin, open_space())
    ref = brute(pts[:, 0], pts[:, 1], rad, skin, open_space())
    assert len(ref) > 2 * n  # 2-3 listed neighbours per disc in a triangular lattice
    assert listed(pl) == ref


# -- (c) Lees-Edwards boxes ----------------------------------------------------------------
CELL = 1.4 + 0.3  # the list's minimum cell size: largest diameter + skin


@pytest.mark.parametrize("lx_cells, ly_cells", [(6.3, 5.6), (3.2, 6.1), (18.5, 12.2)])
@pytest.mark.parametrize("offset_cells", [0.0, 0.37, 1.0, 1.5, 2.71, "half", "almost_lx"])
def test_lees_edwards_matches_brute_force(lx_cells, ly_cells, offset_cells):
    lx, ly = lx_cells * CELL, ly_cells * CELL
    offset = {"half": 0.5 * lx, "almost_lx": lx - 1e-3}.get(offset_cells, None)
    if offset is None:
        offset = offset_cells * CELL
    box = lees_edwards(lx, ly, offset, 0.1)
    rng = np.random.default_rng(4)
    n = int(0.7 * lx * ly)  # dense enough that every cell is occupied
    x = rng.uniform(0.0, lx, n)
    y = rng.uniform(0.0, ly, n)
    # a few discs right at the edges, where images matter most
    x[:8] = [0.0, lx * (1 - 1e-15), 0.0, lx * (1 - 1e-15), 0.2, lx - 0.2, 0.5 * lx, 1e-9]
    y[:8] = [0.0, 0.0, ly * (1 - 1e-15), ly * (1 - 1e-15), ly - 0.1, 0.1, ly - 1e-9, 0.5 * ly]
    rad = 0.5 * rng.choice(D_CHOICES, n)
    pl = build(x, y, rad, 0.3, box)
    ref = brute(x, y, rad, 0.3, box)
    # sanity: some listed pairs do wrap across the sheared (y) boundary
    i, j = np.array(sorted(ref)).T
    assert np.any(np.abs(y[i] - y[j]) > 0.5 * ly)
    assert listed(pl) == ref


def test_lees_edwards_sheared_image_is_used():
    """Two discs touching only through the sheared image: listed, with the offset applied."""
    lx, ly, off = 12.0, 10.0, 3.7
    box = lees_edwards(lx, ly, off, 0.0)
    # disc 1 near the top at x1; its image below sits at x1 - off (min_image convention)
    x = np.array([5.0, 5.0 + off, 5.0])
    y = np.array([0.2, ly - 0.5, ly - 0.5])
    rad = np.full(3, 0.5)
    pairs = listed(build(x, y, rad, 0.3, box))
    assert (0, 1) in pairs and (0, 2) not in pairs
    dx, dy, dvx = min_image(x[0] - x[1], y[0] - y[1], box)
    assert dx == pytest.approx(0.0, abs=1e-12) and dy == pytest.approx(0.7)


# -- (d) a moving system through many rebuilds --------------------------------------------
def _spread(n, extent, rng):
    """Non-overlapping random positions by rejection on a coarse grid of sites."""
    gx = np.arange(0.75, extent[0] - 0.7, 1.5)
    gy = np.arange(0.75, extent[1] - 0.7, 1.5)
    sites = np.array(np.meshgrid(gx, gy)).reshape(2, -1).T
    pick = rng.choice(len(sites), n, replace=False)
    return sites[pick] + rng.uniform(-0.04, 0.04, (n, 2))


@pytest.mark.parametrize("kind", ["open", "lees_edwards"])
def test_list_stays_complete_through_rebuilds(kind):
    """After every chunk of steps: (1) the list equals brute force at the positions where
    it was last built; (2) it holds every pair that can have come within d_ij + skin minus
    the two discs' displacements since then (the Verlet guarantee), in particular every
    touching pair."""
    rng = np.random.default_rng(5)
    lx, ly = 24.0, 20.0
    box = (lees_edwards(lx, ly, 5.3, 0.0) if kind == "lees_edwards"
           else open_space())
    n = 150
    pos = _spread(n, (lx, ly), rng)
    d = rng.choice(D_CHOICES, n)
    v = rng.normal(0.0, 0.06, (2, n))
    discs = Discs.make(pos[:, 0], pos[:, 1], d, v[0], v[1], rng.normal(0.0, 0.05, n))
    skin = 0.3
    # nearly elastic discs so that the gas keeps moving; a generous overlap limit, since
    # this checks the list, not the contact physics
    law = ContactLaw(eta_n=0.05, eta_t=0.05)
    sim = Simulation(discs, law, dt=0.05, box=box, skin=skin, overlap_limit=0.4)
    rad = sim.rad
    n_touch_seen = 0
    for _ in range(30):
        sim.run(20)
        pl = sim.pairs
        have = listed(pl)
        assert have == brute(pl.x_ref, pl.y_ref, rad, skin, box)
        x, y = discs.x, discs.y
        disp = np.array([np.hypot(*min_image(x[k] - pl.x_ref[k], y[k] - pl.y_ref[k], box)[:2])
                         for k in range(n)])
        assert disp.max() <= 0.5 * skin + 1e-12
        for i, j in brute(x, y, rad, skin, box):
            dx, dy, _ = min_image(x[i] - x[j], y[i] - y[j], box)
            r = np.hypot(dx, dy)
            if r < rad[i] + rad[j] + skin - disp[i] - disp[j]:
                assert (i, j) in have, (i, j, r)
            if r < rad[i] + rad[j]:
                n_touch_seen += 1
                assert (i, j) in have
    assert sim.pairs.n_builds >= 5, "the run should have rebuilt the list several times"
    assert n_touch_seen > 0, "the run should have had contacts"


# -- (e) tangential history and bonds survive rebuilds ------------------------------------
def _state(sim):
    s = sim.discs
    return [s.x.copy(), s.y.copy(), s.vx.copy(), s.vy.copy(), s.w.copy()]


def _pair_map(pl, values):
    rows = np.repeat(np.arange(pl.row_ptr.size - 1), np.diff(pl.row_ptr))
    return {(int(i), int(j)): v for i, j, v in zip(rows, pl.pair_j, values)}


def test_sliding_contact_keeps_history_across_forced_rebuild():
    """A glancing, sliding contact between two discs, with the list rebuilt by hand in the
    middle of the contact: the tangential spring xi is carried over unchanged and the whole
    run is bitwise identical to the run without the extra rebuild (forces of pairs that
    cannot touch are exactly zero, so list membership cannot change any sum)."""
    def make():
        discs = Discs.make([0.0, -0.65], [0.0, 0.8], [1.0, 1.0], vx=[0.0, 0.05], w=[0.02, 0.0])
        return Simulation(discs, ContactLaw(), dt=0.05)

    ref, forced = make(), make()
    steps = 0
    while not np.any(forced.pairs.xi != 0):
        forced.run(1)
        steps += 1
        assert steps < 200, "the discs should have touched"
    forced.run(10)
    ref.run(steps + 10)
    # now in contact and sliding
    (p,) = np.nonzero(np.abs(forced.pairs.xi) > 0)[0]
    assert forced.pairs.pair_j[p] == 1
    xi_before = _pair_map(forced.pairs, forced.pairs.xi)
    builds = forced.pairs.n_builds
    forced.pairs.build(forced.discs.x, forced.discs.y, forced.rad)
    assert forced.pairs.n_builds == builds + 1
    assert _pair_map(forced.pairs, forced.pairs.xi) == xi_before
    for _ in range(6):
        ref.run(5)
        forced.run(5)
        forced.pairs.build(forced.discs.x, forced.discs.y, forced.rad)
    ref.run(100)
    forced.run(100)
    for a, b in zip(_state(ref), _state(forced)):
        assert np.array_equal(a, b)
    assert ref.pairs.n_builds < forced.pairs.n_builds


def test_bonded_cluster_identical_with_forced_rebuilds(triangular_patch, bonds_within):
    """A bonded, jostling cluster with contacts inside a circular wall: rebuilding the list
    every 7 steps by hand changes nothing, bitwise (positions, velocities, bonds, xi)."""
    def make():
        rng = np.random.default_rng(6)
        pts = triangular_patch(5.5, spacing=1.003, jitter=0.003, rng=rng)
        n = len(pts)
        d = np.ones(n)
        v = rng.normal(0.0, 0.02, (3, n))
        discs = Discs.make(pts[:, 0], pts[:, 1], d, v[0], v[1], v[2])
        bi, bj, L0 = bonds_within(pts[:, 0], pts[:, 1], d, 1.004)
        box = circular_wall(0.0, 0.0, 6.2, 1.0)
        return Simulation(discs, ContactLaw(), dt=0.04, box=box, bonds=(bi, bj, L0))

    ref, forced = make(), make()
    n_bonds0 = ref.pairs.n_intact()
    n_contacts_sliding = 0
    for _ in range(40):
        ref.run(7)
        forced.run(7)
        forced.pairs.build(forced.discs.x, forced.discs.y, forced.rad)
        bonded = forced.pairs.bond == 1
        n_contacts_sliding += int(np.count_nonzero((forced.pairs.xi != 0) & ~bonded))
    for a, b in zip(_state(ref), _state(forced)):
        assert np.array_equal(a, b)
    xr, xf = _pair_map(ref.pairs, ref.pairs.xi), _pair_map(forced.pairs, forced.pairs.xi)
    for k in set(xr) | set(xf):  # a pair listed in one list only has no history
        assert xr.get(k, 0.0) == xf.get(k, 0.0), k
    rb, fb = ref.pairs.bonds(), forced.pairs.bonds()
    for a, b in zip(rb, fb):
        assert np.array_equal(a, b)
    assert 0 < rb[0].size <= n_bonds0
    assert n_contacts_sliding > 0, "the case should have unbonded contacts with history"

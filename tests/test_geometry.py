"""Boundaries in the engine: Lees-Edwards (box kind 2) wrapping and the velocity jump, the
circular wall (kind 1)."""

import numpy as np
import pytest
from numba import njit

from crush.engine import Discs, Simulation
from crush.kernels.forces import wall_forces
from crush.kernels.geometry import (
    CIRCULAR_WALL,
    K_WALL,
    KIND,
    NEAR,
    OFFSET,
    RADIUS,
    circular_wall,
    image_of,
    lees_edwards,
    min_image,
    min_image_le,
    periods_below,
    periods_to_nearest,
)
from crush.kernels.state import Discs as KernelDiscs
from crush.params import ContactLaw

L = 20.0


def _box(rate, t):
    """Box at time t for shear rate ``rate``: image offset rate L t mod L, jump rate L."""
    return lees_edwards(L, L, (rate * L * t) % L, rate * L)


def test_disc_crossing_the_sheared_boundary():
    """A free disc leaving through the top reappears at the bottom shifted back by the
    offset, with the velocity jump -gamma_dot L subtracted (exact to round-off)."""
    rate, offset_t = 0.01, 37.0
    box = _box(rate, offset_t)
    discs = Discs.make([5.0], [L - 0.01], [1.0], vx=[0.1], vy=[0.5])
    sim = Simulation(discs, ContactLaw(), dt=0.04, box=box)
    sim.run(1)
    x_free = 5.0 + 0.1 * 0.04
    assert discs.y[0] == pytest.approx(L - 0.01 + 0.02 - L, abs=1e-12)
    assert discs.x[0] == pytest.approx((x_free - box[OFFSET]) % L, abs=1e-12)
    assert discs.vx[0] == pytest.approx(0.1 - rate * L, abs=1e-12)
    assert discs.vy[0] == pytest.approx(0.5, abs=1e-12)


def test_pair_across_the_sheared_boundary_interacts():
    """Two discs that touch only through the shifted image repel each other along the
    image separation: the same force as the pair placed side by side."""
    offset = 3.3
    box = lees_edwards(L, L, offset, 0.0)
    # disc 1 at the top; its image below the box sits at x - offset (the images above move
    # with +gamma_dot L and are shifted by +offset); disc 0 just above that image
    discs = Discs.make([(2.0 - offset + 0.3) % L, 2.0], [0.3, L - 0.6], [1.0, 1.0])
    dx, dy, _ = min_image(discs.x[0] - discs.x[1], discs.y[0] - discs.y[1], box)
    assert (dx, dy) == pytest.approx((0.3, 0.9))
    sim = Simulation(discs, ContactLaw(), dt=0.04, box=box)
    r = np.hypot(0.3, 0.9)
    f = (1.0 - r)  # k_n delta, at rest
    assert sim.fx[0] == pytest.approx(f * 0.3 / r, rel=1e-12)
    assert sim.fy[0] == pytest.approx(f * 0.9 / r, rel=1e-12)
    assert sim.fx[1] == pytest.approx(-sim.fx[0], rel=1e-15)


def test_dilute_gas_keeps_linear_velocity_profile():
    """An undamped (eta = 0, mu = 0) dilute gas started on the linear profile
    v_x = gamma_dot (y - L/2) keeps it: the mean v_x in horizontal slabs stays on the line
    within the slab's statistical error (3 standard errors), and the engine advances the
    image offset as gamma_dot L t (mod L)."""
    rng = np.random.default_rng(3)
    side, rate, dt = 14, 0.02, 0.04
    n = side * side
    grid = (np.arange(side) + 0.5) * L / side
    x, y = [a.ravel() + 0.2 * rng.standard_normal(n) for a in np.meshgrid(grid, grid)]
    x, y = x % L, y % L
    vx = rate * (y - L / 2) + 0.01 * rng.standard_normal(n)
    vy = 0.01 * rng.standard_normal(n)
    discs = Discs.make(x, y, np.full(n, 0.5), vx=vx, vy=vy)
    law = ContactLaw(eta_n=0.0, eta_t=0.0, mu=0.0)
    sim = Simulation(discs, law, dt=dt, box=_box(rate, 0.0))
    for _ in range(50):
        sim.run(10)
    assert sim.box[OFFSET] == pytest.approx((rate * L * sim.t) % L, abs=1e-9)
    slabs = np.digitize(discs.y, np.linspace(0, L, 5)[1:-1])
    for k in range(4):
        sel = slabs == k
        centre = np.mean(discs.y[sel])
        mean = np.mean(discs.vx[sel])
        err = np.std(discs.vx[sel]) / np.sqrt(sel.sum())
        assert abs(mean - rate * (centre - L / 2)) < 3 * err + 1e-3


def test_circular_wall_pushes_a_disc_back_in():
    """A disc poking out of the wall by 0.1 d feels k_wall 0.1 d inward, along the radius
    (k_wall != k_n, centre off the origin, so that a swapped slot cannot pass); a disc
    inside feels nothing. The force goes through the kernel the factory uses."""
    centre_x, centre_y, radius, k_wall = 1.0, -2.0, 5.0, 3.0
    box = circular_wall(centre_x, centre_y, radius, k_wall)
    assert box[KIND] == CIRCULAR_WALL and box[RADIUS] == radius and box[K_WALL] == k_wall
    angle = 0.6
    rho = radius - 0.5 + 0.1  # disc of diameter 1, out by 0.1 d
    discs = Discs.make([centre_x + rho * np.cos(angle), centre_x],
                       [centre_y + rho * np.sin(angle), centre_y], [1.0, 1.0])
    n = discs.n
    group = KernelDiscs(kin=discs.kin, fx=np.zeros(n), fy=np.zeros(n), tq=np.zeros(n),
                        inv_m=1.0 / discs.m, inv_inertia=1.0 / discs.inertia,
                        rad=0.5 * discs.d)
    wall_forces(group, box)
    np.testing.assert_allclose(group.fx, [-k_wall * 0.1 * np.cos(angle), 0.0], atol=1e-14)
    np.testing.assert_allclose(group.fy, [-k_wall * 0.1 * np.sin(angle), 0.0], atol=1e-14)


def test_period_counts_skip_the_division_only_where_the_formula_gives_zero():
    """``periods_to_nearest`` and ``periods_below`` return 0 without dividing for most
    coordinates; they must give floor(a/L + 1/2) and floor(a/L) bit for bit everywhere,
    also at the edges of the fast test (0.49 L, 0.99 L, one ulp either side), at the
    half-period and period themselves, for negative and non-finite values and -0.0."""
    rng = np.random.default_rng(3)
    for length in (20.0, 7.3, 1e-3, 123.456):
        edges = np.array([0.0, -0.0, 0.49, 0.5, 0.99, 1.0, 1.5, 2.0, 0.25]) * length
        near = np.concatenate([edges, np.nextafter(edges, np.inf), np.nextafter(edges, -np.inf)])
        values = np.concatenate([near, -near, rng.uniform(-3, 3, 2000) * length,
                                 [np.inf, -np.inf, np.nan]])
        for a in values:
            for fast, formula in ((periods_to_nearest(a, length), np.floor(a / length + 0.5)),
                                  (periods_below(a, length), np.floor(a / length))):
                assert np.array_equal(np.array(fast), np.array(formula), equal_nan=True), a
                assert np.signbit(fast) == np.signbit(formula) or np.isnan(formula), a


def _formula_image(dx, dy, image):
    """The minimum image by its formula, every term computed (no shortcut)."""
    shift = np.floor(dy / image.ly + 0.5)
    dx -= shift * image.offset
    dy -= shift * image.ly
    dx -= np.floor(dx / image.lx + 0.5) * image.lx
    return dx, dy, -shift * image.jump


_FLAGS = {"plain": {}, "contracted": {"fastmath": {"contract"}}}  # as in the force kernel
_FAST_IMAGE = {k: njit(**f)(lambda dx, dy, image: min_image_le(dx, dy, image))
               for k, f in _FLAGS.items()}
_FORMULA_IMAGE = {k: njit(**f)(_formula_image) for k, f in _FLAGS.items()}


def test_minimum_image_of_near_pairs_is_the_formula_bit_for_bit():
    """``min_image_le`` returns a pair nearer than ``NEAR`` of a period both ways without
    the shift arithmetic; separation and velocity term must be the formula's bit for bit,
    signs of zeros included, at the edges of that test (one ulp either side of 0.49 L in
    x and in y), across it (0.5 L, 1.2 L) and with zero, positive and negative offsets and
    jumps, compiled as in the force kernel (multiply-adds contracted) and plainly."""
    rng = np.random.default_rng(11)
    for lx, ly in ((20.0, 20.0), (7.3, 131.45)):
        def coords(length):
            edges = np.array([0.0, 0.25, NEAR, 0.5, 1.2]) * length
            near = np.concatenate([edges, np.nextafter(edges, np.inf),
                                   np.nextafter(edges, -np.inf)])
            return np.concatenate([near, -near, [-0.0], rng.uniform(-1.5, 1.5, 12) * length])
        xs, ys = coords(lx), coords(ly)
        for offset in (0.0, 0.3 * lx, np.nextafter(lx, 0.0), -0.2 * lx):
            for jump in (0.0, 0.05, -0.05):
                image = image_of(lees_edwards(lx, ly, offset, jump))
                for dx in xs:
                    for dy in ys:
                        for flags in _FLAGS:
                            fast = _FAST_IMAGE[flags](dx, dy, image)
                            formula = _FORMULA_IMAGE[flags](dx, dy, image)
                            for a, b in zip(fast, formula):
                                assert a == b and np.signbit(a) == np.signbit(b), (
                                    flags, lx, ly, offset, jump, dx, dy, fast, formula)

"""FIRE (``crush.minimize``) as a minimiser of its own, on an energy whose minimum is known."""

import numpy as np
import pytest

from crush.kernels.state import KIN_COLUMNS, KIN_X, KIN_Y
from crush.minimize import FireParams, fire_init, fire_step


def _quadratic_forces(kin, centre, k_x, k_y):
    """Forces [k_n d] of the energy sum k_x (x - c_x)^2 / 2 + k_y (y - c_y)^2 / 2."""
    return (-k_x * (kin[:, KIN_X] - centre[:, 0]), -k_y * (kin[:, KIN_Y] - centre[:, 1]))


def test_fire_finds_the_minimum_of_an_anisotropic_well():
    """Discs in an anisotropic harmonic well (stiffness 1 along x, 0.05 along y: a valley
    that plain steepest descent crosses slowly) reach its centre; the energy at the end
    is below 1e-20 of the start, and FIRE restarted (a step with negative power) at least
    once on the way."""
    rng = np.random.default_rng(3)
    n = 40
    centre = rng.uniform(-5.0, 5.0, (n, 2))
    kin = np.zeros((n, KIN_COLUMNS))
    kin[:, KIN_X] = centre[:, 0] + rng.normal(0.0, 2.0, n)
    kin[:, KIN_Y] = centre[:, 1] + rng.normal(0.0, 2.0, n)
    m = rng.uniform(1.0, 1.96, n)
    k_x, k_y = 1.0, 0.05

    def energy():
        return 0.5 * np.sum(k_x * (kin[:, KIN_X] - centre[:, 0]) ** 2
                            + k_y * (kin[:, KIN_Y] - centre[:, 1]) ** 2)

    params = FireParams()
    state = fire_init(n, params)
    e0 = energy()
    restarts = 0
    for _ in range(3000):
        fx, fy = _quadratic_forces(kin, centre, k_x, k_y)
        before = state.n_positive
        fire_step(state, kin, fx, fy, m, params)
        restarts += state.n_positive == 0 and before > 0
        assert state.dt <= params.dt_max
    assert energy() < 1e-20 * e0
    np.testing.assert_allclose(kin[:, KIN_X], centre[:, 0], atol=1e-9)
    np.testing.assert_allclose(kin[:, KIN_Y], centre[:, 1], atol=1e-9)
    assert restarts > 0


def test_fire_step_grows_to_dt_max_and_a_restart_cuts_it():
    """A step whose power is not positive (the first one, from rest, too) multiplies the
    step by f_dec, resets alpha and stops the discs; after more than n_min steps of
    positive power the step grows by f_inc per step, up to dt_max."""
    params = FireParams(dt_start=0.1, dt_max=0.15, n_min=2, f_inc=1.2, f_dec=0.4)
    kin = np.zeros((1, KIN_COLUMNS))
    state = fire_init(n=1, params=params)
    m = np.ones(1)
    push = np.array([1.0])
    zero = np.zeros(1)
    expect = [0.04, 0.04, 0.04, 0.048, 0.0576, 0.06912, 0.082944, 0.0995328]
    for dt in expect:  # a constant push: positive power from the second step on
        fire_step(state, kin, push, zero, m, params)
        assert state.dt == pytest.approx(dt)
    for _ in range(5):
        fire_step(state, kin, push, zero, m, params)
    assert state.dt == params.dt_max and state.alpha < params.alpha_start
    fire_step(state, kin, -push, zero, m, params)  # against the motion: restart
    assert state.dt == pytest.approx(0.4 * params.dt_max)
    assert state.alpha == params.alpha_start and state.n_positive == 0


@pytest.mark.parametrize("bad", [{"dt_start": 0.0}, {"dt_start": 0.3, "dt_max": 0.2},
                                 {"f_dec": 1.0}, {"f_inc": 0.9}, {"alpha_start": 1.5},
                                 {"n_min": -1}, {"dt_max": float("inf")}])
def test_fire_parameters_are_checked(bad):
    with pytest.raises(ValueError, match="FireParams"):
        FireParams(**bad)

"""FIRE, the minimiser of the packings: its parameters named, its state explicit, an
init/step pair over it (as jax-md's ``minimize.fire_descent``).

FIRE (Bitzek et al., PRL 97, 170201, 2006) is molecular dynamics with a velocity mixed
towards the force, ``v <- (1 - alpha) v + alpha |v| F/|F|``, whose step grows while the
power ``P = F.v`` stays positive and which stops and restarts when it turns negative;
with the FIRE 2.0 restart (Guenole et al., Comput. Mater. Sci. 175, 109584, 2020) the
positions step back half a step first. The caller evaluates the forces at the positions
``fire_step`` leaves (``crush.packing.fire_relax``); the kernels are ``kernels.fire``.
"""

from dataclasses import dataclass

import numpy as np

from .kernels.fire import fire_move, fire_sums
from .kernels.state import KIN_X, KIN_Y


@dataclass(frozen=True)
class FireParams:
    """FIRE's parameters: the first and the largest step ``dt_start, dt_max``
    [sqrt(m/k_n)]; ``n_min`` steps of positive power before the step may grow, by
    ``f_inc``, while the mixing decays by ``f_alpha`` from ``alpha_start``; ``f_dec`` the
    step's factor at a restart (Bitzek et al.'s values but for the steps, which suit the
    project's packings)."""

    dt_start: float = 0.05
    dt_max: float = 0.25
    n_min: int = 5
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.1
    f_alpha: float = 0.99

    def __post_init__(self):
        if not (0 < self.dt_start <= self.dt_max and np.isfinite(self.dt_max)):
            raise ValueError(f"FireParams: need 0 < dt_start <= dt_max < inf, got "
                             f"{self.dt_start}, {self.dt_max}")
        if not (self.f_inc >= 1 and 0 < self.f_dec < 1 and 0 < self.alpha_start < 1
                and 0 < self.f_alpha <= 1 and self.n_min >= 0):
            raise ValueError(f"FireParams: need f_inc >= 1, 0 < f_dec < 1, "
                             f"0 < alpha_start < 1, 0 < f_alpha <= 1, n_min >= 0: {self}")


@dataclass
class FireState:
    """FIRE's own state: velocities ``vx, vy`` [d sqrt(k_n/m)], the current step ``dt``
    [sqrt(m/k_n)], the mixing ``alpha`` [1] and the count of steps with positive power
    ``n_positive``."""

    vx: np.ndarray
    vy: np.ndarray
    dt: float
    alpha: float
    n_positive: int = 0


def fire_init(n, params=FireParams()):
    """FIRE's state for ``n`` discs at rest."""
    return FireState(np.zeros(n), np.zeros(n), params.dt_start, params.alpha_start)


def fire_step(state, kin, fx, fy, m, params=FireParams()):
    """One FIRE step of the discs whose positions are the ``kin`` rows' (``state.Discs``)
    under the forces ``fx, fy`` [k_n d] at those positions, masses ``m`` [m]: updates
    ``state`` and the positions in place. A step whose power ``F.v`` is not positive (the
    first, from rest, too) is a restart."""
    power, v2, f2 = fire_sums(state.vx, state.vy, fx, fy)
    if power > 0.0:
        state.n_positive += 1
        if state.n_positive > params.n_min:
            state.dt = min(params.f_inc * state.dt, params.dt_max)
            state.alpha *= params.f_alpha
    else:
        state.n_positive = 0
        state.dt *= params.f_dec
        state.alpha = params.alpha_start
        kin[:, KIN_X] -= 0.5 * state.dt * state.vx  # FIRE 2.0: step back half a step
        kin[:, KIN_Y] -= 0.5 * state.dt * state.vy
        state.vx[:] = 0.0
        state.vy[:] = 0.0
    fire_move(kin, state.vx, state.vy, fx, fy, m, state.dt, state.alpha, np.sqrt(v2),
              np.sqrt(f2))

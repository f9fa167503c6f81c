"""Time integration: velocity Verlet with a predicted full-step velocity for the dashpots,
the only integrator of the dynamics (FIRE, the minimiser of the packings, is in ``fire``).

One step of length dt (all arrays per disc; x [d], v [d sqrt(k_n/m)], w [sqrt(k_n/m)],
F [k_n d], torque [k_n d^2]; the kernels take the inverse mass 1/m [1/m] and inverse
moment of inertia 1/I [1/(m d^2)]):

1. ``kick_drift``: v += F dt/2m, x += v dt, and the prediction of v(t + dt) used by the
   dashpots, ``v_p = v + F dt/2m`` (second order, no half-step lag);
2. forces at t + dt from x and v_p (``forces``);
3. ``kick``: v += F dt/2m.

In a run, step 3 and the next step's step 1 are fused with the force gather
(``gather_kick_drift``): one pass over the discs per step besides the pair loop.

The state lives in the ``kin`` rows of ``state.Discs`` (positions, half-step velocities
and spins, with the predicted velocities and rim speeds the force kernel reads), written
once per step by the drift.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .forces import U, gather_forces, wall_forces
from .geometry import (
    CIRCULAR_WALL,
    KIND,
    far_image,
    image_of,
    is_own_image,
    periods_below,
)
from .state import KIN_RIM, KIN_VX, KIN_VX_PRED, KIN_VY, KIN_VY_PRED, KIN_W, KIN_X, KIN_Y


@njit(inline="always", cache=True)
def _kick_drift_one(i, kin, fx, fy, tq, inv_m, inv_inertia, rad, dt, image, x_ref, y_ref,
                    half_skin, speed_limit):
    """Half kick and drift of disc i in its ``kin`` row (``state.Discs``): the half-step
    velocity and spin, the position, the velocity predicted at the new time and the rim
    speed, in the box read once per pass as ``image`` (``geometry.image_of``). Returns
    (moved beyond half_skin, state bad)."""
    hm = 0.5 * dt * inv_m[i]
    hi = 0.5 * dt * inv_inertia[i]
    fxi = fx[i]
    fyi = fy[i]
    vxi = kin[i, KIN_VX] + hm * fxi
    vyi = kin[i, KIN_VY] + hm * fyi
    wi = kin[i, KIN_W] + hi * tq[i]
    xi = kin[i, KIN_X] + dt * vxi
    yi = kin[i, KIN_Y] + dt * vyi
    if image.sheared:
        if yi >= image.ly:
            yi -= image.ly
            xi -= image.offset
            vxi -= image.jump
        elif yi < 0.0:
            yi += image.ly
            xi += image.offset
            vxi += image.jump
        xi -= periods_below(xi, image.lx) * image.lx
    kin[i, KIN_X] = xi
    kin[i, KIN_Y] = yi
    kin[i, KIN_VX_PRED] = vxi + hm * fxi
    kin[i, KIN_VY_PRED] = vyi + hm * fyi
    kin[i, KIN_VX] = vxi
    kin[i, KIN_VY] = vyi
    kin[i, KIN_RIM] = rad[i] * wi
    kin[i, KIN_W] = wi
    ex = xi - x_ref[i]
    ey = yi - y_ref[i]
    if image.sheared and not is_own_image(ex, ey, image):
        # a wrapped disc has moved by about a box length: compare with its image
        ex, ey, _ = far_image(ex, ey, image)
    moved = ex * ex + ey * ey > half_skin * half_skin
    sp2 = vxi * vxi + vyi * vyi
    bad = not (sp2 <= speed_limit * speed_limit and np.isfinite(xi + yi + wi))
    return moved, bad


@njit(parallel=prange_only(), cache=True)
def kick_drift(discs, pairs, box, dt, limits):
    """First half kick and drift of every disc (``state.Discs``; ``_kick_drift_one``).

    Lees-Edwards boxes (kind 2) wrap positions into [0, L) and apply the velocity jump
    to a disc crossing the sheared boundary. Returns ``(n_moved, n_bad)``: discs that moved
    more than ``limits.half_skin`` [d] since the list ``pairs`` was built (it must be
    rebuilt), and discs whose state is not finite or whose speed exceeds
    ``limits.speed_limit``.
    """
    kin = discs.kin
    fx = discs.fx
    fy = discs.fy
    tq = discs.tq
    rad = discs.rad
    inv_m = discs.inv_m
    inv_inertia = discs.inv_inertia
    x_ref = pairs.x_ref
    y_ref = pairs.y_ref
    half_skin = limits.half_skin
    speed_limit = limits.speed_limit
    image = image_of(box)
    n_moved = 0
    n_bad = 0
    for i in prange(fx.size):
        moved, bad = _kick_drift_one(U(i), kin, fx, fy, tq, inv_m, inv_inertia, rad, dt, image,
                                     x_ref, y_ref, half_skin, speed_limit)
        n_moved += moved
        n_bad += bad
    return n_moved, n_bad


@njit(parallel=prange_only(), cache=True)
def gather_kick_drift(discs, pairs, box, dt, drift, limits):
    """Close a step and, if ``drift``, open the next one, in one pass over the discs.

    Completes the forces (row sums already in ``discs.fx, fy, tq``, plus the j-side
    pair contributions of ``pairs`` and the circular wall), applies the closing half kick
    to the ``kin`` rows' half-step velocities and spins, and then the next step's
    ``kick_drift``. Returns ``(n_moved, n_bad)`` as ``kick_drift`` (zeros when not
    drifting).
    """
    kin = discs.kin
    fx = discs.fx
    fy = discs.fy
    tq = discs.tq
    rad = discs.rad
    inv_m = discs.inv_m
    inv_inertia = discs.inv_inertia
    x_ref = pairs.x_ref
    y_ref = pairs.y_ref
    half_skin = limits.half_skin
    speed_limit = limits.speed_limit
    n = fx.size
    # the cross-block terms and the wall first, each in a pass of its own, so that the
    # kick and drift below have no inner loop
    gather_forces(discs, pairs)
    if box[KIND] == CIRCULAR_WALL:
        wall_forces(discs, box)
    image = image_of(box)
    n_moved = 0
    n_bad = 0
    for i_s in prange(n):
        i = U(i_s)
        fxi = fx[i]
        fyi = fy[i]
        tqi = tq[i]
        hm = 0.5 * dt * inv_m[i]
        kin[i, KIN_VX] += hm * fxi
        kin[i, KIN_VY] += hm * fyi
        kin[i, KIN_W] += 0.5 * dt * tqi * inv_inertia[i]
        if drift:
            moved, bad = _kick_drift_one(i, kin, fx, fy, tq, inv_m, inv_inertia, rad, dt, image,
                                         x_ref, y_ref, half_skin, speed_limit)
            n_moved += moved
            n_bad += bad
    return n_moved, n_bad


@njit(cache=True)
def start_kinematics(kin, rad):
    """Fill the derived columns of the ``kin`` rows (``state.Discs``) of a state whose
    velocities serve as both the predicted and the half-step ones (the start of a run, or
    a state changed by hand): predicted velocity = velocity, rim speed = r w."""
    for i in range(rad.size):
        kin[i, KIN_VX_PRED] = kin[i, KIN_VX]
        kin[i, KIN_VY_PRED] = kin[i, KIN_VY]
        kin[i, KIN_RIM] = rad[i] * kin[i, KIN_W]


@njit(parallel=prange_only(), cache=True)
def max_displacement_count(x, y, x_ref, y_ref, half_skin):
    """Number of discs farther than ``half_skin`` [d] from where the list was built."""
    c = 0
    for i in prange(x.size):
        ex = x[i] - x_ref[i]
        ey = y[i] - y_ref[i]
        if ex * ex + ey * ey > half_skin * half_skin:
            c += 1
    return c

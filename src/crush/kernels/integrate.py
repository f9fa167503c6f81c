"""Time integration: velocity Verlet with a predicted full-step velocity for the dashpots,
and FIRE relaxation for packings.

One step of length dt (all arrays per disc; x [d], v [d sqrt(k_n/m)], w [sqrt(k_n/m)],
F [k_n d], torque [k_n d^2]; the kernels take the inverse mass 1/m [1/m] and inverse
moment of inertia 1/I [1/(m d^2)]):

1. ``kick_drift``: v += F dt/2m, x += v dt, and the prediction of v(t + dt) used by the
   dashpots, ``v_p = v + F dt/2m`` (second order, no half-step lag);
2. forces at t + dt from x and v_p (``forces``);
3. ``kick``: v += F dt/2m.

In a run, step 3 and the next step's step 1 are fused with the force gather
(``gather_kick_drift``): one pass over the discs per step besides the pair loop.

FIRE (Bitzek et al., PRL 97, 170201, 2006, with the FIRE 2.0 restart of Guenole et al.,
Comput. Mater. Sci. 175, 109584, 2020) reuses the same forces with the dashpots off.
Every reduction over discs is done in a fixed number of chunks summed in order, so
results do not depend on the thread count.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .forces import gather_one, wall_one
from .geometry import CIRCULAR_WALL, LEES_EDWARDS

N_CHUNKS = 64


@njit(inline="always", cache=True)
def _kick_drift_one(i, x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt, box,
                    x_ref, y_ref, half_skin, speed_limit, kin):
    """Half kick and drift of disc i, and its row of ``kin`` for the force kernel;
    returns (moved beyond half_skin, state bad)."""
    hm = 0.5 * dt * inv_m[i]
    hi = 0.5 * dt * inv_inertia[i]
    vxi = vx[i] + hm * fx[i]
    vyi = vy[i] + hm * fy[i]
    wi = w[i] + hi * tq[i]
    xi = x[i] + dt * vxi
    yi = y[i] + dt * vyi
    le = box[0] == LEES_EDWARDS
    if le:
        if yi >= box[2]:
            yi -= box[2]
            xi -= box[3]
            vxi -= box[4]
        elif yi < 0.0:
            yi += box[2]
            xi += box[3]
            vxi += box[4]
        xi -= np.floor(xi / box[1]) * box[1]
    vx[i] = vxi
    vy[i] = vyi
    w[i] = wi
    x[i] = xi
    y[i] = yi
    k = kin[i]
    k[0] = xi
    k[1] = yi
    k[2] = vxi + hm * fx[i]
    k[3] = vyi + hm * fy[i]
    k[4] = vxi
    k[5] = vyi
    k[6] = rad[i] * wi
    k[7] = wi
    ex = xi - x_ref[i]
    ey = yi - y_ref[i]
    if le:
        # a wrapped disc has moved by about a box length: compare with its image
        sy = np.floor(ey / box[2] + 0.5)
        ex -= sy * box[3]
        ey -= sy * box[2]
        ex -= np.floor(ex / box[1] + 0.5) * box[1]
    moved = ex * ex + ey * ey > half_skin * half_skin
    sp2 = vxi * vxi + vyi * vyi
    bad = not (sp2 <= speed_limit * speed_limit and np.isfinite(xi + yi + wi))
    return moved, bad


@njit(parallel=prange_only(), cache=True)
def kick_drift(x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt, box,
               x_ref, y_ref, half_skin, speed_limit, kin):
    """First half kick and drift; writes ``kin`` (see ``forces.pair_forces``): positions,
    the predicted velocities at the new time, the half-step velocities and rim speeds.

    Lees-Edwards boxes (kind 2) wrap positions into [0, L) and apply the velocity jump
    to a disc crossing the sheared boundary. Returns ``(n_moved, n_bad)``: discs that moved
    more than ``half_skin`` [d] since the list was built (the list must be rebuilt), and
    discs whose state is not finite or whose speed exceeds ``speed_limit``.
    """
    n_moved = 0
    n_bad = 0
    for i in prange(x.size):
        moved, bad = _kick_drift_one(i, x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt,
                                     box, x_ref, y_ref, half_skin, speed_limit, kin)
        n_moved += moved
        n_bad += bad
    return n_moved, n_bad


@njit(parallel=prange_only(), cache=True)
def gather_kick_drift(x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt, box,
                      t_ptr, t_pair, pfx, pfy, ptq_j, drift,
                      x_ref, y_ref, half_skin, speed_limit, kin):
    """Close a step and, if ``drift``, open the next one, in one pass over the discs.

    Completes the forces (row sums already in ``fx, fy, tq``, plus the j-side pair
    contributions and the circular wall), applies the closing half kick, and then the
    next step's ``kick_drift``. Returns ``(n_moved, n_bad)`` as ``kick_drift`` (zeros when
    not drifting).
    """
    n_moved = 0
    n_bad = 0
    wall = box[0] == CIRCULAR_WALL
    for i in prange(x.size):
        sx, sy, st = gather_one(i, t_ptr, t_pair, pfx, pfy, ptq_j)
        fxi = fx[i] + sx
        fyi = fy[i] + sy
        if wall:
            wx, wy = wall_one(x[i], y[i], rad[i], box)
            fxi += wx
            fyi += wy
        tqi = tq[i] + st
        fx[i] = fxi
        fy[i] = fyi
        tq[i] = tqi
        hm = 0.5 * dt * inv_m[i]
        vx[i] += hm * fxi
        vy[i] += hm * fyi
        w[i] += 0.5 * dt * tqi * inv_inertia[i]
        if drift:
            moved, bad = _kick_drift_one(i, x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad,
                                         dt, box, x_ref, y_ref, half_skin, speed_limit,
                                         kin)
            n_moved += moved
            n_bad += bad
    return n_moved, n_bad


def pack_kinematics(x, y, vx, vy, w, rad):
    """``kin`` rows (see ``forces.pair_forces``) for a state whose velocities serve as
    both the predicted and the half-step ones (the start of a run, or statics)."""
    return np.ascontiguousarray(np.column_stack([x, y, vx, vy, vx, vy, rad * w, w]))


@njit(parallel=prange_only(), cache=True)
def fire_sums(vx, vy, fx, fy):
    """Return ``(P, |v|^2, |F|^2)`` with ``P = F.v`` over all discs, summed in fixed chunks."""
    n = vx.size
    parts = np.zeros((N_CHUNKS, 3))
    size = (n + N_CHUNKS - 1) // N_CHUNKS
    for c in prange(N_CHUNKS):
        p = 0.0
        v2 = 0.0
        f2 = 0.0
        for i in range(c * size, min(n, (c + 1) * size)):
            p += fx[i] * vx[i] + fy[i] * vy[i]
            v2 += vx[i] * vx[i] + vy[i] * vy[i]
            f2 += fx[i] * fx[i] + fy[i] * fy[i]
        parts[c, 0] = p
        parts[c, 1] = v2
        parts[c, 2] = f2
    tot = np.zeros(3)
    for c in range(N_CHUNKS):
        tot += parts[c]
    return tot[0], tot[1], tot[2]


@njit(parallel=prange_only(), cache=True)
def fire_move(x, y, vx, vy, fx, fy, m, dt, alpha, v_norm, f_norm):
    """Semi-implicit Euler step with the FIRE velocity mixing
    ``v <- (1 - alpha) v + alpha |v| F/|F|`` (norms over the whole system)."""
    scale = alpha * v_norm / f_norm if f_norm > 0.0 else 0.0
    for i in prange(x.size):
        vxi = vx[i] + dt * fx[i] / m[i]
        vyi = vy[i] + dt * fy[i] / m[i]
        vxi = (1.0 - alpha) * vxi + scale * fx[i]
        vyi = (1.0 - alpha) * vyi + scale * fy[i]
        vx[i] = vxi
        vy[i] = vyi
        x[i] += dt * vxi
        y[i] += dt * vyi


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

"""Time integration: velocity Verlet with a predicted full-step velocity for the dashpots,
and FIRE relaxation for packings.

One step of length dt (all arrays per disc; x [d], v [d sqrt(k_n/m)], w [sqrt(k_n/m)],
F [k_n d], torque [k_n d^2], m [m], I [m d^2]):

1. ``kick_drift``: v += F dt/2m, x += v dt, and the prediction of v(t + dt) used by the
   dashpots, ``v_p = v + F dt/2m`` (second order, no half-step lag);
2. forces at t + dt from x and v_p (``forces``);
3. ``kick``: v += F dt/2m.

FIRE (Bitzek et al., PRL 97, 170201, 2006, with the FIRE 2.0 restart of Guenole et al.,
Comput. Mater. Sci. 175, 109584, 2020) reuses the same forces with the dashpots off.
Every reduction over discs is done in a fixed number of chunks summed in order, so
results do not depend on the thread count.
"""

import numpy as np
from numba import njit, prange

from .geometry import LEES_EDWARDS

N_CHUNKS = 64


@njit(parallel=True, cache=True)
def kick_drift(x, y, vx, vy, w, fx, fy, tq, m, inertia, dt, box,
               x_ref, y_ref, half_skin, speed_limit, vpx, vpy, wp):
    """First half kick and drift; writes the predicted velocities ``vpx, vpy, wp``.

    Lees-Edwards boxes (kind 2) wrap positions into [0, L) and apply the velocity jump
    to a disc crossing the sheared boundary. Returns ``(n_moved, n_bad)``: discs that moved
    more than ``half_skin`` [d] since the list was built (the list must be rebuilt), and
    discs whose state is not finite or whose speed exceeds ``speed_limit``.
    """
    n = x.size
    n_moved = 0
    n_bad = 0
    le = box[0] == LEES_EDWARDS
    for i in prange(n):
        hm = 0.5 * dt / m[i]
        vxi = vx[i] + hm * fx[i]
        vyi = vy[i] + hm * fy[i]
        wi = w[i] + 0.5 * dt * tq[i] / inertia[i]
        xi = x[i] + dt * vxi
        yi = y[i] + dt * vyi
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
        vpx[i] = vxi + hm * fx[i]
        vpy[i] = vyi + hm * fy[i]
        wp[i] = wi + 0.5 * dt * tq[i] / inertia[i]
        ex = xi - x_ref[i]
        ey = yi - y_ref[i]
        if le:
            # a wrapped disc has moved by about a box length: compare with its image
            sy = np.floor(ey / box[2] + 0.5)
            ex -= sy * box[3]
            ey -= sy * box[2]
            ex -= np.floor(ex / box[1] + 0.5) * box[1]
        if ex * ex + ey * ey > half_skin * half_skin:
            n_moved += 1
        sp2 = vxi * vxi + vyi * vyi
        if not (sp2 <= speed_limit * speed_limit and np.isfinite(xi + yi + wi)):
            n_bad += 1
    return n_moved, n_bad


@njit(parallel=True, cache=True)
def kick(vx, vy, w, fx, fy, tq, m, inertia, dt):
    """Second half kick: v += F dt/2m, w += torque dt/2I."""
    for i in prange(vx.size):
        hm = 0.5 * dt / m[i]
        vx[i] += hm * fx[i]
        vy[i] += hm * fy[i]
        w[i] += 0.5 * dt * tq[i] / inertia[i]


@njit(parallel=True, cache=True)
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


@njit(parallel=True, cache=True)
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


@njit(parallel=True, cache=True)
def max_displacement_count(x, y, x_ref, y_ref, half_skin):
    """Number of discs farther than ``half_skin`` [d] from where the list was built."""
    c = 0
    for i in prange(x.size):
        ex = x[i] - x_ref[i]
        ey = y[i] - y_ref[i]
        if ex * ex + ey * ey > half_skin * half_skin:
            c += 1
    return c

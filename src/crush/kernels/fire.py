"""FIRE's two kernels: the global sums that steer it and its move.

FIRE (Bitzek et al., PRL 97, 170201, 2006, with the FIRE 2.0 restart of Guenole et al.,
Comput. Mater. Sci. 175, 109584, 2020) is driven by ``crush.minimize``. Every reduction
over discs is done in a fixed number of chunks summed in order, so results do not depend
on the thread count.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .state import KIN_X, KIN_Y

N_CHUNKS = 64  #: chunks of the sums over discs (fixed: the same bits on any thread count)


@njit(parallel=prange_only(), cache=True)
def fire_sums(vx, vy, fx, fy):
    """Return ``(P, |v|^2, |F|^2)`` with ``P = F.v`` over all discs (velocities [d
    sqrt(k_n/m)], forces [k_n d]), summed in fixed chunks."""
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
def fire_move(kin, vx, vy, fx, fy, m, dt, alpha, v_norm, f_norm):
    """Semi-implicit Euler step of length ``dt`` [sqrt(m/k_n)] with the FIRE velocity
    mixing ``v <- (1 - alpha) v + alpha |v| F/|F|`` (norms ``v_norm, f_norm`` over the
    whole system): velocities ``vx, vy`` and the positions in the ``kin`` rows
    (``state.Discs``) of discs of mass ``m`` [m] under the forces ``fx, fy`` [k_n d]."""
    scale = alpha * v_norm / f_norm if f_norm > 0.0 else 0.0
    for i in prange(vx.size):
        vxi = vx[i] + dt * fx[i] / m[i]
        vyi = vy[i] + dt * fy[i] / m[i]
        vxi = (1.0 - alpha) * vxi + scale * fx[i]
        vyi = (1.0 - alpha) * vyi + scale * fy[i]
        vx[i] = vxi
        vy[i] = vyi
        kin[i, KIN_X] += dt * vxi
        kin[i, KIN_Y] += dt * vyi

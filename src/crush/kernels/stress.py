"""Per-disc stress moments and bond loads, from the pair law as the step applies it.

A diagnostic pass, not a step, between steps: for every listed pair it evaluates the force
of the last force evaluation again (``forces.pair_force`` and ``forces.bond_law`` with no
spring growth, ``hist_dt = 0``, at the positions, predicted velocities and mid-step spins
the step used; the springs ``xi`` already hold what the step grew them to) and adds the
pair's moment to each of its two discs. The Love-Weber moment of disc i is

    ``M_i = sum_j b_ij (x) f_ij``   [k_n d^2],

``b_ij = -a_i n`` the branch vector from i's centre to the contact point (``n`` from j to
i, ``a_i = d_i/2 - delta/2`` the lever arm of ``forces``, so ``a_i + a_j = |r_ij|``) and
``f_ij`` the force on i. Summed over the discs, ``sum_i M_i = -sum_pairs r_ij (x) f_ij``,
minus the engine's pair virial (``tallies.virial``): the stresses of the discs add up to
the system's. The bond load of disc i is the largest ``-F_n/F0_n + |F_t|/F0_t`` (paper
eq. 1, broken at 1) over its intact bonds, 0 without one.
"""

import numpy as np
from numba import njit

from .forces import INTACT, bond_law, out_of_reach, pair_force, pair_frame
from .geometry import image_of, min_image_le
from .state import KIN_RIM, KIN_VX, KIN_VX_PRED, KIN_VY, KIN_VY_PRED, KIN_W, KIN_X, KIN_Y


@njit(cache=True)
def disc_moments(discs, pairs, law, box, dt, kick_dt, moment, load):
    """Fill ``moment`` (N, 4) [k_n d^2] (xx, xy, yx, yy of ``M_i``) and ``load`` (N,) [1]
    for the state of ``discs`` (``state.Discs``), ``pairs`` (``state.Pairs``), ``law``
    (``state.Law``), ``box`` and step ``dt`` [sqrt(m/k_n)] (the contact window);
    ``kick_dt`` the step of the half kick that followed the last forces (0 if none:
    the forces of a run's start)."""
    kin = discs.kin
    rad = discs.rad
    tq = discs.tq
    inv_inertia = discs.inv_inertia
    row_ptr = pairs.row_ptr
    pair_j = pairs.pair_j
    xi = pairs.xi
    bond = pairs.bond
    L0 = pairs.L0
    image = image_of(box)
    moment[:, :] = 0.0
    load[:] = 0.0
    for i in range(row_ptr.size - 1):
        for p in range(row_ptr[i], row_ptr[i + 1]):
            j = pair_j[p]
            dx, dy, dvx = min_image_le(kin[i, KIN_X] - kin[j, KIN_X],
                                       kin[i, KIN_Y] - kin[j, KIN_Y], image)
            rvx = kin[i, KIN_VX_PRED] - kin[j, KIN_VX_PRED] + dvx
            rvy = kin[i, KIN_VY_PRED] - kin[j, KIN_VY_PRED]
            rvhx = kin[i, KIN_VX] - kin[j, KIN_VX] + dvx
            rvhy = kin[i, KIN_VY] - kin[j, KIN_VY]
            rim_sum = kin[i, KIN_RIM] + kin[j, KIN_RIM]
            # the spins at mid-step, as the step's tangential dashpots saw them: the closing
            # half kick since added kick_dt tq / 2I (the rim speeds are still mid-step's)
            w_pair = (kin[i, KIN_W] - 0.5 * kick_dt * tq[i] * inv_inertia[i]
                      + kin[j, KIN_W] - 0.5 * kick_dt * tq[j] * inv_inertia[j])
            d_ij = rad[i] + rad[j]
            r = np.sqrt(dx * dx + dy * dy)
            if bond[p] == INTACT:
                nx, ny, delta, v_n, v_t, v_th = pair_frame(dx, dy, rvx, rvy, rvhx, rvhy,
                                                           rim_sum, w_pair, d_ij, r)
                fn, ft, _, cn, ct = bond_law(r, v_n, v_t, v_th, xi[p], L0[p], law, 0.0)
                f_x = fn * nx - ft * ny
                f_y = fn * ny + ft * nx
                load[i] = max(load[i], cn + ct)
                load[j] = max(load[j], cn + ct)
            else:
                if out_of_reach(r * r, d_ij, rvx, rvy, dt):
                    continue
                pf = pair_force(dx, dy, rvx, rvy, rvhx, rvhy, rim_sum, w_pair, rad[i],
                                rad[j], False, xi[p], L0[p], law, dt, 0.0)
                f_x, f_y, delta = pf.f_x, pf.f_y, pf.delta
                nx = dx / r
                ny = dy / r
            a_i = rad[i] - 0.5 * delta
            a_j = rad[j] - 0.5 * delta
            # b_i = -a_i n with f on i; b_j = +a_j n with -f on j: both -a n (x) f
            moment[i, 0] -= a_i * nx * f_x
            moment[i, 1] -= a_i * nx * f_y
            moment[i, 2] -= a_i * ny * f_x
            moment[i, 3] -= a_i * ny * f_y
            moment[j, 0] -= a_j * nx * f_x
            moment[j, 1] -= a_j * nx * f_y
            moment[j, 2] -= a_j * ny * f_x
            moment[j, 3] -= a_j * ny * f_y

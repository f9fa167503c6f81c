"""Contact and bond forces: the only place where the interaction law is written.

Model (``shared/MODEL.md``; identical to LAMMPS ``pair_style granular`` with
``hooke k_n eta_n tangential linear_history k_t 1 mu damping velocity``):

* normal: ``F_n = k_n delta - eta_n v_n`` while ``delta = d_ij - |r_ij| > 0`` (contact) or
  ``F_n = k_n (L0 - |r_ij|) - eta_n v_n`` (intact bond, tension too), positive repulsive;
* tangential: spring on the accumulated tangential displacement ``xi`` plus dashpot on the
  contact-point sliding velocity ``v_t = (v_i - v_j).t - (r_i w_i + r_j w_j)``, capped at
  ``mu |F_n|`` for contacts (Cundall-Strack; the spring is reset to the capped elastic
  part), uncapped for bonds;
* bond breakage (paper eq. 1): ``-F_n/F0_n + |F_t|/F0_t >= 1``, on the total forces or on
  the spring parts alone (``spring_only``).

In 2D the tangential history vector stays along ``t = z x n`` once it is rotated into the
tangent plane and rescaled to its old length (what LAMMPS does each step), so it is kept as
one signed scalar ``xi`` per pair.

Time discretisation (see ``integrate``): velocities are the predicted full-step values
``v(t) ~ v(t - dt/2) + F(t - dt) dt / 2m``, so the dashpot does not lag by half a step.
A contact that opens or closes inside the step contributes the exact step average of its
piecewise-linear force: with ``delta`` linear over ``[t - dt/2, t + dt/2]``, the fraction
of the step in contact is ``w`` and the spring force is the mean of ``k_n max(delta, 0)``.
This removes the first-order error of sampling the force jump ``eta_n v_n`` at the start
and end of a contact.
"""

import numpy as np
from numba import njit, prange

from .geometry import min_image

BROKEN_NOW = -1  # bond flag of a bond that broke in the current step (caller records it)
NO_BOND = 0
INTACT = 1


@njit(parallel=True, cache=True)
def pair_forces(x, y, vx, vy, w, rad, row_ptr, pair_j, xi, bond, L0,
                k_n, eta_n, k_t, eta_t, mu, F0_n, F0_t, spring_only, dt, box,
                pfx, pfy, ptq_i, ptq_j, crit_n, crit_t, overlap_limit):
    """Forces of every listed pair, written per pair (gathered by ``gather_forces``).

    Inputs: positions ``x, y`` [d], predicted velocities ``vx, vy`` [d sqrt(k_n/m)] and
    spins ``w`` [sqrt(k_n/m)], radii ``rad`` [d]; CSR pair list; per-pair state ``xi``
    (tangential spring displacement along t [d], updated in place), ``bond`` (1 intact,
    0 none; set to -1 when it breaks here) and ``L0`` (rest length [d]). Parameters in
    reduced units; ``spring_only`` 1 to test eq. 1 on the spring forces alone.
    Outputs per pair p (i = row, j = pair_j[p]): force on i ``pfx, pfy`` [k_n d] (j gets
    the opposite), torques ``ptq_i, ptq_j`` [k_n d^2], and for a bond broken here the two
    terms of eq. 1 in ``crit_n, crit_t``.
    Returns ``(n_broken, n_deep)``: bonds broken in this call and pairs overlapping by more
    than ``overlap_limit`` [d] (a blow-up).
    """
    n = x.size
    n_broken = 0
    n_deep = 0
    half_dt = 0.5 * dt
    for i in prange(n):
        for p in range(row_ptr[i], row_ptr[i + 1]):
            j = pair_j[p]
            dx, dy, dvx = min_image(x[i] - x[j], y[i] - y[j], box)
            r2 = dx * dx + dy * dy
            d_ij = rad[i] + rad[j]
            bonded = bond[p] == INTACT
            if not bonded and r2 >= d_ij * d_ij * 1.21:
                # more than 0.1 d_ij apart: cannot touch within the step (speeds < d/dt)
                pfx[p] = 0.0
                pfy[p] = 0.0
                ptq_i[p] = 0.0
                ptq_j[p] = 0.0
                xi[p] = 0.0
                continue
            r = np.sqrt(r2)
            nx = dx / r
            ny = dy / r
            delta = d_ij - r
            rvx = vx[i] - vx[j] + dvx
            rvy = vy[i] - vy[j]
            v_n = rvx * nx + rvy * ny
            v_t = -rvx * ny + rvy * nx - (rad[i] * w[i] + rad[j] * w[j])
            if delta > overlap_limit:
                n_deep += 1
            if bonded:
                s = xi[p] + v_t * dt
                fn_spring = k_n * (L0[p] - r)
                fn = fn_spring - eta_n * v_n
                ft_spring = -k_t * s
                ft = ft_spring - eta_t * v_t
                if spring_only:
                    cn = -fn_spring / F0_n
                    ct = abs(ft_spring) / F0_t
                else:
                    cn = -fn / F0_n
                    ct = abs(ft) / F0_t
                if cn + ct < 1.0:
                    xi[p] = s
                else:
                    bond[p] = BROKEN_NOW
                    crit_n[p] = cn
                    crit_t[p] = ct
                    n_broken += 1
                    bonded = False
                    xi[p] = 0.0
            if not bonded:
                # overlap at the two ends of the step, delta linear in time
                a = delta + v_n * half_dt
                b = delta - v_n * half_dt
                if a <= 0.0 and b <= 0.0:
                    pfx[p] = 0.0
                    pfy[p] = 0.0
                    ptq_i[p] = 0.0
                    ptq_j[p] = 0.0
                    xi[p] = 0.0
                    continue
                if a > 0.0 and b > 0.0:
                    frac = 1.0
                    fn_spring = k_n * delta
                else:
                    hi = max(a, b)
                    frac = hi / abs(b - a)
                    fn_spring = 0.5 * k_n * hi * frac
                fn = fn_spring - eta_n * v_n * frac
                s = xi[p] + v_t * dt * frac
                ft = -k_t * s - eta_t * v_t * frac
                cap = mu * abs(fn)
                if abs(ft) > cap:
                    ft = cap if ft > 0.0 else -cap
                    s = -(ft + eta_t * v_t * frac) / k_t if k_t > 0.0 else 0.0
                xi[p] = s
            pfx[p] = fn * nx - ft * ny
            pfy[p] = fn * ny + ft * nx
            ptq_i[p] = -(rad[i] - 0.5 * delta) * ft
            ptq_j[p] = -(rad[j] - 0.5 * delta) * ft
    return n_broken, n_deep


@njit(parallel=True, cache=True)
def gather_forces(row_ptr, t_ptr, t_pair, pfx, pfy, ptq_i, ptq_j, fx, fy, tq):
    """Sum the pair forces onto the discs in a fixed order (independent of threads).

    ``fx, fy`` [k_n d] and ``tq`` [k_n d^2] are overwritten.
    """
    n = fx.size
    for i in prange(n):
        sx = 0.0
        sy = 0.0
        st = 0.0
        for p in range(row_ptr[i], row_ptr[i + 1]):
            sx += pfx[p]
            sy += pfy[p]
            st += ptq_i[p]
        for a in range(t_ptr[i], t_ptr[i + 1]):
            p = t_pair[a]
            sx -= pfx[p]
            sy -= pfy[p]
            st += ptq_j[p]
        fx[i] = sx
        fy[i] = sy
        tq[i] = st


@njit(parallel=True, cache=True)
def wall_forces(x, y, rad, box, fx, fy):
    """Add the force of a rigid circular wall (box kind 1): a frictionless linear spring
    ``k_wall * overlap`` [k_n d] pushing a disc that pokes out of radius R back inside.
    Returns the largest wall overlap [d]."""
    cx, cy, big_r, k_wall = box[1], box[2], box[3], box[4]
    n = x.size
    worst = np.zeros(n)
    for i in prange(n):
        ex = x[i] - cx
        ey = y[i] - cy
        rho = np.sqrt(ex * ex + ey * ey)
        over = rho + rad[i] - big_r
        if over > 0.0 and rho > 0.0:
            fx[i] -= k_wall * over * ex / rho
            fy[i] -= k_wall * over * ey / rho
            worst[i] = over
    return worst.max()


@njit(parallel=True, cache=True)
def max_overlap(x, y, rad, row_ptr, pair_j, box):
    """Largest overlap ``d_ij - |r_ij|`` [d] over the listed pairs (0 if none overlap)."""
    n = x.size
    worst = np.zeros(n)
    for i in prange(n):
        m = 0.0
        for p in range(row_ptr[i], row_ptr[i + 1]):
            j = pair_j[p]
            dx, dy, _ = min_image(x[i] - x[j], y[i] - y[j], box)
            over = rad[i] + rad[j] - np.sqrt(dx * dx + dy * dy)
            if over > m:
                m = over
        worst[i] = m
    return worst.max() if n > 0 else 0.0

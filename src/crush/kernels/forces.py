"""Contact and bond forces: the only place where the interaction law is written.

Model (``docs/model.md``; LAMMPS ``pair_style granular`` with ``hooke k_n eta_n tangential
linear_history k_t 1 mu damping velocity`` but for the lever arms in ``v_t``, below):

* normal: ``F_n = k_n delta - eta_n v_n`` while ``delta = d_ij - |r_ij| > 0`` (contact) or
  ``F_n = k_n (L0 - |r_ij|) - eta_n v_n`` (intact bond, tension too), positive repulsive;
* tangential: spring on the accumulated tangential displacement ``xi`` plus dashpot on the
  contact-point sliding velocity ``v_t = (v_i - v_j).t - (a_i w_i + a_j w_j)``, capped at
  ``mu |F_n|`` for contacts (Cundall-Strack; the spring is reset to the capped elastic
  part), uncapped for bonds. The lever arms ``a_i = d_i/2 - delta/2`` (so ``a_i + a_j =
  |r_ij|``) are the same in ``v_t`` and in the torques ``-a_i F_t``: any rigid motion of a
  bonded pair, gap bonds (``delta < 0``) included, has ``v_t = 0``, and the tangential
  spring's work equals the power of the tangential force;
* bond breakage (paper eq. 1): ``-F_n/F0_n + |F_t|/F0_t >= 1``, on the total forces or on
  the spring parts alone (``spring_only``).

In 2D the tangential history vector stays along ``t = z x n`` once it is rotated into the
tangent plane and rescaled to its old length (what LAMMPS does each step), so it is kept as
one signed scalar ``xi`` per pair.

Time discretisation (see ``integrate``): the dashpots see the predicted full-step
velocities ``v(t) ~ v(t - dt/2) + F(t - dt) dt / 2m``, so they do not lag by half a step;
the tangential spring grows by the mid-step sliding velocity times dt (both second order).
Spins enter the tangential dashpot at mid-step: the predicted spin would limit the
all-same-sense spin mode of a 6-bonded small disc (damping rate 24 sqrt(k_n/m)) to
dt < 0.042; at mid-step the limit is dt < 0.083, at the price of a first-order term that
stays below 1 % of the sliding velocity at dt = 0.04 (tests/test_binary.py).
A contact that opens or closes inside the step contributes the exact step average of its
piecewise-linear force: with ``delta`` linear over ``[t - dt/2, t + dt/2]``, the fraction
of the step in contact is ``w`` and the spring force is the mean of ``k_n max(delta, 0)``.
This removes the first-order error of sampling the force jump ``eta_n v_n`` at the start
and end of a contact.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .geometry import LEES_EDWARDS, min_image, min_image_le

BROKEN_NOW = -1  # bond flag of a bond that broke in the current step (caller records it)
NO_BOND = 0
INTACT = 1


# IEEE semantics kept except that a*b+c may fuse into one rounding (FMA); no NaN/inf
# assumptions, so blow-up checks still see them. Same binary -> same bits on any thread count.
_FAST = {"contract"}


@njit(inline="always", cache=True, fastmath=_FAST)
def breakage_terms(fn, ft, fn_spring, ft_spring, inv_F0_n, inv_F0_t, spring_only):
    """The two terms of paper eq. 1, ``(-F_n/F0_n, |F_t|/F0_t)`` [1], of a bond with
    total normal and tangential forces ``fn, ft`` and their spring parts ``fn_spring,
    ft_spring`` [k_n d]: on the total forces (the paper's reading) or, with
    ``spring_only``, on the springs alone. The bond breaks once their sum reaches 1."""
    if spring_only:
        return -fn_spring * inv_F0_n, abs(ft_spring) * inv_F0_t
    return -fn * inv_F0_n, abs(ft) * inv_F0_t


@njit(inline="always", cache=True, fastmath=_FAST)
def pair_frame(dx, dy, rvx, rvy, rvhx, rvhy, rim_sum, w_pair, d_ij, r):
    """A pair's frame and relative motion (arguments as ``pair_force``'s, ``r = |r_ij|``
    [d]): the normal ``n = r_ij/r`` (from j to i), the overlap ``delta = d_ij - r`` [d],
    the normal velocity ``v_n`` and the sliding velocities ``v_t`` (predicted at t) and
    ``v_th`` (at mid-step) [d sqrt(k_n/m)] along ``t = z x n``, the spins acting on the
    arms ``a_i = r_i - delta/2``. Returns ``(nx, ny, delta, v_n, v_t, v_th)``."""
    inv_r = 1.0 / r
    nx = dx * inv_r
    ny = dy * inv_r
    delta = d_ij - r
    v_n = rvx * nx + rvy * ny
    # spins' share of the contact-point velocity, on the arms a_i = r_i - delta/2
    w_arm = rim_sum - 0.5 * delta * w_pair
    v_t = -rvx * ny + rvy * nx - w_arm
    # sliding velocity at mid-step: the increment of the tangential spring
    v_th = -rvhx * ny + rvhy * nx - w_arm
    return nx, ny, delta, v_n, v_t, v_th


@njit(inline="always", cache=True, fastmath=_FAST)
def bond_law(r, v_n, v_t, v_th, xi_p, L0_p, k_n, eta_n, k_t, eta_t, inv_F0_n, inv_F0_t,
             spring_only, hist_dt):
    """An intact bond of rest length ``L0_p`` [d] and tangential spring ``xi_p`` [d] at
    distance ``r`` [d] with the velocities of ``pair_frame``: the spring grown over
    ``hist_dt``, ``s`` [d], the normal and tangential forces ``fn, ft`` [k_n d] (springs
    plus dashpots, uncapped) and the two terms ``cn, ct`` of eq. 1 (``breakage_terms``).
    Returns ``(fn, ft, s, cn, ct)``; the bond holds while ``cn + ct < 1``."""
    s = xi_p + v_th * hist_dt
    fn_spring = k_n * (L0_p - r)
    fn = fn_spring - eta_n * v_n
    ft_spring = -k_t * s
    ft = ft_spring - eta_t * v_t
    cn, ct = breakage_terms(fn, ft, fn_spring, ft_spring, inv_F0_n, inv_F0_t, spring_only)
    return fn, ft, s, cn, ct


@njit(inline="always", cache=True, fastmath=_FAST)
def out_of_reach(r2, d_ij, rvx, rvy, dt):
    """Whether a pair at squared distance ``r2`` [d^2] with relative velocity ``rvx, rvy``
    [d sqrt(k_n/m)] is apart by more than the step window [t - dt/2, t + dt/2] can close,
    ``|v_n| dt/2 <= (|v_x| + |v_y|) dt/2``: no contact anywhere in the window."""
    reach = d_ij + 0.5 * dt * (abs(rvx) + abs(rvy))
    return r2 > reach * reach


@njit(inline="always", cache=True, fastmath=_FAST)
def pair_force(dx, dy, rvx, rvy, rvhx, rvhy, rim_sum, w_pair, rad_i, rad_j, bonded, xi_p, L0_p,
               k_n, eta_n, k_t, eta_t, mu, inv_F0_n, inv_F0_t, spring_only, dt, hist_dt,
               eta_n_bond, eta_t_bond):
    """Force of one pair on disc i, and the pair's new state.

    ``dx, dy`` = r_i - r_j [d]; ``rvx, rvy`` = v_i - v_j predicted at t and ``rvhx, rvhy``
    at t - dt/2 [d sqrt(k_n/m)]; ``rim_sum = r_i w_i + r_j w_j`` [d sqrt(k_n/m)] and
    ``w_pair = w_i + w_j`` [sqrt(k_n/m)], spins at mid-step, from which the spins' share
    of ``v_t`` is ``a_i w_i + a_j w_j = rim_sum - (delta/2) w_pair`` (dashpot and spring
    alike); ``bonded``: the pair is an intact bond of rest length ``L0_p`` [d]; ``xi_p``
    its tangential spring [d]; ``eta_n_bond, eta_t_bond`` the dashpots of an intact bond
    (``eta_n, eta_t``, or 0 without dashpots on bonds). Scalars only: an array handed to
    an inlined function costs numba a reference count per call, which in the pair loop
    costs more than the force.
    Returns ``(f_x, f_y, f_t, delta, xi_new, broke, cn, ct, dash_n, dash_t, slide,
    released)``: force on i [k_n d] (j gets the opposite), its tangential component
    (torques are ``-(r - delta/2) f_t`` on each disc), the overlap [d], the new spring
    [d], whether the bond broke in this call and then the two terms of eq. 1 at the break,
    and the pair's energy ledger: the power of the normal and tangential dashpots
    ``eta_n v_n^2 w``, ``eta_t v_t^2 w`` [k_n d^2 sqrt(k_n/m)] (``w`` the fraction of the
    step in contact; the tangential one only while the contact sticks); the energy lost
    to Coulomb sliding [k_n d^2], on a step where the cap acts the work of the capped
    force ``-f_t v_t hist_dt`` less the change of the spring's energy ``k_t (s^2 -
    s_old^2)/2``, and the spring energy ``k_t s^2/2`` of a contact that opens; for a bond
    broken here, the elastic energy of its springs less what the pair keeps as a contact,
    ``k_n (L0 - r)^2/2 + k_t s^2/2 - k_n max(delta, 0)^2/2`` [k_n d^2]. An untouched pair
    returns zeros.
    """
    d_ij = rad_i + rad_j
    r2 = dx * dx + dy * dy
    if not bonded and out_of_reach(r2, d_ij, rvx, rvy, dt):
        # (the contact path would give zeros too)
        lost = 0.5 * k_t * xi_p * xi_p  # a spring left by a contact that opened
        return 0.0, 0.0, 0.0, -1.0, 0.0, False, 0.0, 0.0, 0.0, 0.0, lost, 0.0
    r = np.sqrt(r2)
    nx, ny, delta, v_n, v_t, v_th = pair_frame(dx, dy, rvx, rvy, rvhx, rvhy, rim_sum, w_pair,
                                               d_ij, r)
    broke = False
    released = 0.0
    cn = 0.0
    ct = 0.0
    s_old = xi_p
    if bonded:
        fn, ft, s, cn, ct = bond_law(r, v_n, v_t, v_th, xi_p, L0_p, k_n, eta_n_bond, k_t,
                                     eta_t_bond, inv_F0_n, inv_F0_t, spring_only, hist_dt)
        if cn + ct < 1.0:
            return (fn * nx - ft * ny, fn * ny + ft * nx, ft, delta, s, False, 0.0, 0.0,
                    eta_n_bond * v_n * v_n, eta_t_bond * v_t * v_t, 0.0, 0.0)
        stretch = L0_p - r
        released = 0.5 * (k_n * stretch * stretch + k_t * s * s)
        if delta > 0.0:
            released -= 0.5 * k_n * delta * delta
        broke = True
        s_old = 0.0
    # contact: overlap at the two ends of the force window, delta linear in time
    a = delta + v_n * 0.5 * dt
    b = delta - v_n * 0.5 * dt
    if a <= 0.0 and b <= 0.0:
        lost = 0.5 * k_t * s_old * s_old
        return 0.0, 0.0, 0.0, delta, 0.0, broke, cn, ct, 0.0, 0.0, lost, released
    if a > 0.0 and b > 0.0:
        frac = 1.0
        fn_spring = k_n * delta
    else:
        top = max(a, b)
        frac = top / abs(b - a)
        fn_spring = 0.5 * k_n * top * frac
    fn = fn_spring - eta_n * v_n * frac
    # the spring grows only over the part of [t - dt, t] spent in contact
    before = delta + (rvhx * nx + rvhy * ny) * hist_dt
    if delta > 0.0 and before > 0.0:
        frac_h = 1.0
    elif delta <= 0.0 and before <= 0.0:
        frac_h = 0.0
    else:
        frac_h = max(delta, before) / abs(delta - before)
    s = s_old + v_th * hist_dt * frac_h
    ft = -k_t * s - eta_t * v_t * frac
    cap = mu * abs(fn)
    dash_t = eta_t * v_t * v_t * frac
    slide = 0.0
    if abs(ft) > cap:
        ft = cap if ft > 0.0 else -cap
        s = -(ft + eta_t * v_t * frac) / k_t if k_t > 0.0 else 0.0
        # sliding: the work the capped force takes from the motion less what the spring
        # keeps; the dashpot's share is in it
        slide = -ft * v_t * hist_dt - 0.5 * k_t * (s * s - s_old * s_old)
        dash_t = 0.0
    return (fn * nx - ft * ny, fn * ny + ft * nx, ft, delta, s, broke, cn, ct,
            eta_n * v_n * v_n * frac, dash_t, slide, released)


@njit(inline="always", cache=True, fastmath=_FAST)
def _one_pair(ki0, ki1, ki2, ki3, ki4, ki5, ki6, ki7, kj0, kj1, kj2, kj3, kj4, kj5, kj6, kj7,
              rad_i, rad_j, bonded, xi_p, L0_p, image, law):
    """``pair_force`` of a pair from the discs' ``kin`` rows ``ki*``, ``kj*`` (the columns
    of ``pair_forces``' ``kin``) under the boundary ``image = (sheared, lx, ly, offset,
    jump)`` (``min_image_le``), with ``law = (k_n, eta_n, k_t, eta_t, mu, inv_F0_n,
    inv_F0_t, spring_only, dt, hist_dt, eta_n_bond, eta_t_bond)``; returns ``(dx, dy)`` [d] and then
    ``pair_force``'s tuple. (Tuples keep the call under the 30 arguments beyond which
    Python passes them as ``*args``, which numba cannot inline.)"""
    sheared, lx, ly, offset, jump = image
    (k_n, eta_n, k_t, eta_t, mu, inv_F0_n, inv_F0_t, spring_only, dt, hist_dt, eta_n_b,
     eta_t_b) = law
    dx, dy, dvx = min_image_le(ki0 - kj0, ki1 - kj1, sheared, lx, ly, offset, jump)
    f_x, f_y, f_t, delta, xi_new, broke, cn, ct, dash_n, dash_t, slide, released = pair_force(
        dx, dy, ki2 - kj2 + dvx, ki3 - kj3, ki4 - kj4 + dvx, ki5 - kj5,
        ki6 + kj6, ki7 + kj7,  # spins at mid-step
        rad_i, rad_j, bonded, xi_p, L0_p, k_n, eta_n, k_t, eta_t, mu, inv_F0_n, inv_F0_t,
        spring_only, dt, hist_dt, eta_n_b, eta_t_b)
    return (dx, dy, f_x, f_y, f_t, delta, xi_new, broke, cn, ct, dash_n, dash_t, slide,
            released)


#: rows of ``bond_pass``'s output, one column per indexed bond
BOND_FX, BOND_FY, BOND_FT, BOND_DELTA, BOND_DASH_N, BOND_DASH_T, BOND_S, BOND_CRIT, BOND_DX, \
    BOND_DY = range(10)
N_BOND_OUT = 10


@njit(cache=True, fastmath=_FAST, error_model="numpy")
def _bond_one(q, kin, rad, bond_i, bond_j, bond_p, xi, L0, k_n, eta_n, k_t, eta_t, inv_F0_n,
              inv_F0_t, spring_only, hist_dt, sheared, lx, ly, offset, jump):
    """Column q of ``bond_pass``'s output, as a tuple."""
    i = bond_i[q]
    j = bond_j[q]
    p = bond_p[q]
    dx, dy, dvx = min_image_le(kin[i, 0] - kin[j, 0], kin[i, 1] - kin[j, 1], sheared, lx, ly,
                               offset, jump)
    r = np.sqrt(dx * dx + dy * dy)
    nx, ny, delta, v_n, v_t, v_th = pair_frame(
        dx, dy, kin[i, 2] - kin[j, 2] + dvx, kin[i, 3] - kin[j, 3],
        kin[i, 4] - kin[j, 4] + dvx, kin[i, 5] - kin[j, 5],
        kin[i, 6] + kin[j, 6], kin[i, 7] + kin[j, 7], rad[i] + rad[j], r)
    fn, ft, s, cn, ct = bond_law(r, v_n, v_t, v_th, xi[p], L0[p], k_n, eta_n, k_t, eta_t,
                                 inv_F0_n, inv_F0_t, spring_only, hist_dt)
    return (fn * nx - ft * ny, fn * ny + ft * nx, ft, delta, eta_n * v_n * v_n,
            eta_t * v_t * v_t, s, cn + ct, dx, dy)


# A parallel loop of its own: numba declares the arrays of a parallel loop's body
# non-aliasing (which lets LLVM vectorise it, with gathers for the discs' rows) unless the
# body holds numba-inlined tuples, hence the plain call of ``_bond_one``, which LLVM
# inlines. The numpy error model removes the branch that would raise on r = 0: the force is
# NaN instead, and the block loop then sends the pair to ``pair_force``, where r = 0 raises.
@njit(parallel=prange_only(), cache=True, fastmath=_FAST, error_model="numpy")
def bond_pass(kin, rad, bond_i, bond_j, bond_p, xi, L0, k_n, eta_n, k_t, eta_t, inv_F0_n,
              inv_F0_t, spring_only, hist_dt, sheared, lx, ly, offset, jump, out):
    """``bond_law`` for every indexed bond ``q`` (pair ``bond_p[q]`` = (``bond_i[q]``,
    ``bond_j[q]``)) as if intact, in one branch-free loop; arguments as
    ``pair_forces``'. Writes column q of ``out`` (N_BOND_OUT, n_bonds): the force on i
    ``f_x, f_y`` [k_n d], its tangential component [k_n d], the overlap [d], the dashpot
    powers ``eta_n v_n^2, eta_t v_t^2`` [k_n d^2 sqrt(k_n/m)], the grown spring ``s``
    [d], ``cn + ct`` of eq. 1 and the separation ``dx, dy`` [d]: what ``pair_force``
    returns for an intact bond that holds. The state (``xi``) is not touched."""
    for q in prange(bond_i.size):
        c = _bond_one(q, kin, rad, bond_i, bond_j, bond_p, xi, L0, k_n, eta_n, k_t, eta_t,
                      inv_F0_n, inv_F0_t, spring_only, hist_dt, sheared, lx, ly, offset, jump)
        out[BOND_FX, q] = c[0]
        out[BOND_FY, q] = c[1]
        out[BOND_FT, q] = c[2]
        out[BOND_DELTA, q] = c[3]
        out[BOND_DASH_N, q] = c[4]
        out[BOND_DASH_T, q] = c[5]
        out[BOND_S, q] = c[6]
        out[BOND_CRIT, q] = c[7]
        out[BOND_DX, q] = c[8]
        out[BOND_DY, q] = c[9]


@njit(parallel=prange_only(), cache=True, fastmath=_FAST)
def pair_forces(kin, rad, blocks, pair_j, xi, bond, L0, bonds,
                k_n, eta_n, k_t, eta_t, mu, F0_n, F0_t, spring_only, dt, hist_dt, box,
                fx, fy, tq, pfx, pfy, ptq_j, crit_n, crit_t, overlap_limit, virial, ledger,
                bond_damping):
    """Forces of every listed pair (``pair_force``), summed onto the discs.

    Inputs: ``kin`` (N, 8), one row per disc (one cache line): position x, y [d] at time
    t; velocity vx, vy [d sqrt(k_n/m)] predicted at t (for the dashpots); velocity vx, vy
    and rim speed r w [d sqrt(k_n/m)] at t - dt/2 (for the increment of the tangential
    spring over [t - dt, t], second order, and the spins' share of the tangential
    dashpot); column 7 the spin w [sqrt(k_n/m)] at t - dt/2; radii ``rad`` [d]; the
    partner ``pair_j`` of each listed pair and its state: ``xi`` (tangential spring
    displacement along t [d], updated in place), ``bond`` (1 intact, 0 none; set to -1 when
    it breaks here) and ``L0`` (rest length [d]); ``bonds``: the pairs in the kernel's
    order with two buffers (``PairList.bond_index``, ``neighbours.index_pairs``).
    Parameters in reduced units; ``spring_only`` 1 to test eq. 1 on the spring forces
    alone; ``bond_damping`` 1 for the dashpots on intact bonds too, 0 for springs alone
    there (contacts keep theirs); ``dt`` the step [sqrt(m/k_n)] (window of the contact
    average), ``hist_dt`` the time over which the tangential springs grow in this call (dt
    in a step, 0 for a force evaluation only).

    The pairs of the bond graph first go through ``bond_pass`` (vectorised, as if
    intact); then each block deposits its intact bonds that hold, and sends the rest
    (bonds breaking now or broken, contacts) through ``pair_force``; a pair out of reach of
    the step window leaves that loop after the distance test (``out_of_reach``).
    Discs are processed in the fixed blocks ``blocks[b]:blocks[b+1]``, one thread each:
    a pair inside a block adds its force to both discs at once; a pair that crosses into
    a later block stores the force on i ``pfx, pfy`` [k_n d] (j gets the opposite) and the
    torque on j ``ptq_j`` [k_n d^2] for ``gather_forces``. Every disc thus sums its terms
    in an order fixed by the block layout, whatever the number of threads.
    Outputs: ``fx, fy`` [k_n d], ``tq`` [k_n d^2] (all but the cross-block terms); for a
    bond broken here the two terms of eq. 1 in ``crit_n, crit_t``; ``virial`` (4,) the
    pair virial ``sum r_ij,a f_ij,b`` [k_n d^2] in the order xx, xy, yx, yy (r_ij = r_i -
    r_j under the boundary, f_ij the force on i; positive trace for repulsion);
    ``ledger`` (4,) adds, in this order, the energy [k_n d^2] taken out over ``hist_dt``
    by the normal dashpots and the tangential dashpots (their power times ``hist_dt``),
    by Coulomb sliding, and released by the bonds broken here (``pair_force``).
    Returns ``(n_broken, n_deep)``: bonds broken in this call and pairs overlapping by more
    than ``overlap_limit`` [d] (a blow-up).
    """
    n_blocks = blocks.size - 1
    counts = np.zeros((n_blocks, 2), dtype=np.int64)
    block_virial = np.zeros((n_blocks, 4))
    block_ledger = np.zeros((n_blocks, 4))
    inv_F0_n = 1.0 / F0_n
    inv_F0_t = 1.0 / F0_t
    sheared = box[0] == LEES_EDWARDS
    lx, ly, offset, jump = box[1], box[2], box[3], box[4]
    bond_i, bond_j, bond_p, bond_blk, other_i, other_p, other_blk, bond_out, deferred = bonds
    eta_n_bond = eta_n * bond_damping
    eta_t_bond = eta_t * bond_damping
    bond_pass(kin, rad, bond_i, bond_j, bond_p, xi, L0, k_n, eta_n_bond, k_t, eta_t_bond,
              inv_F0_n, inv_F0_t, spring_only, hist_dt, sheared, lx, ly, offset, jump, bond_out)
    image = (sheared, lx, ly, offset, jump)
    law = (k_n, eta_n, k_t, eta_t, mu, inv_F0_n, inv_F0_t, spring_only, dt, hist_dt,
           eta_n_bond, eta_t_bond)
    for blk in prange(n_blocks):
        lo = blocks[blk]
        end = blocks[blk + 1]
        for i in range(lo, end):
            fx[i] = 0.0
            fy[i] = 0.0
            tq[i] = 0.0
        n_broken = 0
        n_deep = 0
        wxx = 0.0
        wxy = 0.0
        wyx = 0.0
        wyy = 0.0
        e_n = 0.0
        e_t = 0.0
        e_slide = 0.0
        e_break = 0.0
        # the block's intact bonds that hold: bond_pass did pair_force's work. (The
        # deposit below is written out again in the next loop: one loop over both
        # kinds of pair was 10 % slower, 36-40 against 32-33 ns per disc at N = 2e4.)
        k0 = bond_blk[blk]
        k1 = bond_blk[blk + 1]
        n_left = k0  # the bonds left to pair_force go to deferred[k0:n_left]
        for k in range(k0, k1):
            p = bond_p[k]
            if bond[p] != INTACT or not bond_out[BOND_CRIT, k] < 1.0:
                deferred[n_left] = k
                n_left += 1
                continue
            i = bond_i[k]
            j = bond_j[k]
            dx = bond_out[BOND_DX, k]
            dy = bond_out[BOND_DY, k]
            f_x = bond_out[BOND_FX, k]
            f_y = bond_out[BOND_FY, k]
            f_t = bond_out[BOND_FT, k]
            delta = bond_out[BOND_DELTA, k]
            xi[p] = bond_out[BOND_S, k]
            e_n += bond_out[BOND_DASH_N, k]
            e_t += bond_out[BOND_DASH_T, k]
            n_deep += delta > overlap_limit
            if j < end:
                fx[j] -= f_x
                fy[j] -= f_y
                tq[j] -= (rad[j] - 0.5 * delta) * f_t
            else:
                pfx[p] = f_x
                pfy[p] = f_y
                ptq_j[p] = -(rad[j] - 0.5 * delta) * f_t
            wxx += dx * f_x
            wxy += dx * f_y
            wyx += dy * f_x
            wyy += dy * f_y
            fx[i] += f_x
            fy[i] += f_y
            tq[i] -= (rad[i] - 0.5 * delta) * f_t
        # then the bonds that break now or broke since the indexing, and the other pairs
        o0 = other_blk[blk]
        for k in range(k0, n_left + other_blk[blk + 1] - o0):
            if k < n_left:
                p = np.int64(bond_p[deferred[k]])
                i = np.int64(bond_i[deferred[k]])
            else:
                i = np.int64(other_i[o0 + k - n_left])
                p = np.int64(other_p[o0 + k - n_left])
            j = pair_j[p]
            bonded = bond[p] == INTACT
            if not bonded:
                # most listed pairs: out of reach, no force
                dx, dy, dvx = min_image_le(kin[i, 0] - kin[j, 0], kin[i, 1] - kin[j, 1],
                                           sheared, lx, ly, offset, jump)
                if out_of_reach(dx * dx + dy * dy, rad[i] + rad[j],
                                kin[i, 2] - kin[j, 2] + dvx, kin[i, 3] - kin[j, 3], dt):
                    e_slide += 0.5 * k_t * xi[p] * xi[p]  # a spring left by a contact
                    xi[p] = 0.0
                    if j >= end:  # gather_forces reads the pair's slot
                        pfx[p] = 0.0
                        pfy[p] = 0.0
                        ptq_j[p] = 0.0
                    continue
            (dx, dy, f_x, f_y, f_t, delta, xi_new, broke, cn, ct, dash_n, dash_t, slide,
             released) = _one_pair(
                kin[i, 0], kin[i, 1], kin[i, 2], kin[i, 3], kin[i, 4], kin[i, 5],
                kin[i, 6], kin[i, 7], kin[j, 0], kin[j, 1], kin[j, 2], kin[j, 3],
                kin[j, 4], kin[j, 5], kin[j, 6], kin[j, 7], rad[i], rad[j],
                bonded, xi[p], L0[p], image, law)
            xi[p] = xi_new
            if broke:
                bond[p] = BROKEN_NOW
                crit_n[p] = cn
                crit_t[p] = ct
                n_broken += 1
            e_n += dash_n
            e_t += dash_t
            e_slide += slide
            e_break += released
            n_deep += delta > overlap_limit
            if j < end:
                fx[j] -= f_x
                fy[j] -= f_y
                tq[j] -= (rad[j] - 0.5 * delta) * f_t
            else:
                pfx[p] = f_x
                pfy[p] = f_y
                ptq_j[p] = -(rad[j] - 0.5 * delta) * f_t
            wxx += dx * f_x
            wxy += dx * f_y
            wyx += dy * f_x
            wyy += dy * f_y
            fx[i] += f_x
            fy[i] += f_y
            tq[i] -= (rad[i] - 0.5 * delta) * f_t
        block_virial[blk, 0] = wxx
        block_virial[blk, 1] = wxy
        block_virial[blk, 2] = wyx
        block_virial[blk, 3] = wyy
        block_ledger[blk, 0] = e_n * hist_dt
        block_ledger[blk, 1] = e_t * hist_dt
        block_ledger[blk, 2] = e_slide
        block_ledger[blk, 3] = e_break
        counts[blk, 0] = n_broken
        counts[blk, 1] = n_deep
    total_broken = 0
    total_deep = 0
    virial[:] = 0.0
    for blk in range(n_blocks):
        virial += block_virial[blk]
        ledger += block_ledger[blk]
        total_broken += counts[blk, 0]
        total_deep += counts[blk, 1]
    return total_broken, total_deep


@njit(inline="always", cache=True)
def gather_one(i, t_ptr, t_pair, pfx, pfy, ptq_j):
    """Cross-block force and torque on disc i: the sum over the pairs (k, i) with k in an
    earlier block, in a fixed order (so the result does not depend on the thread count)."""
    sx = 0.0
    sy = 0.0
    st = 0.0
    for a in range(t_ptr[i], t_ptr[i + 1]):
        p = t_pair[a]
        sx -= pfx[p]
        sy -= pfy[p]
        st += ptq_j[p]
    return sx, sy, st


@njit(inline="always", cache=True)
def wall_one(xi, yi, radius, box):
    """Force [k_n d] of a rigid circular wall (box kind 1) on one disc: a frictionless
    linear spring ``k_wall * overlap`` pushing a disc that pokes out of radius R back in."""
    ex = xi - box[1]
    ey = yi - box[2]
    rho = np.sqrt(ex * ex + ey * ey)
    over = rho + radius - box[3]
    if over > 0.0 and rho > 0.0:
        return -box[4] * over * ex / rho, -box[4] * over * ey / rho
    return 0.0, 0.0


@njit(parallel=prange_only(), cache=True)
def gather_forces(t_ptr, t_pair, pfx, pfy, ptq_j, fx, fy, tq):
    """Add the cross-block pair terms to ``fx, fy`` [k_n d] and ``tq`` [k_n d^2]."""
    for i in prange(fx.size):
        sx, sy, st = gather_one(i, t_ptr, t_pair, pfx, pfy, ptq_j)
        fx[i] += sx
        fy[i] += sy
        tq[i] += st


@njit(parallel=prange_only(), cache=True)
def wall_forces(x, y, rad, box, fx, fy):
    """Add the circular wall's force (``wall_one``) to ``fx, fy`` [k_n d]."""
    for i in prange(x.size):
        wx, wy = wall_one(x[i], y[i], rad[i], box)
        fx[i] += wx
        fy[i] += wy


@njit(parallel=prange_only(), cache=True)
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

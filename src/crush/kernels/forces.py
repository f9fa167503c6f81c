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
stays below 1 % of the sliding velocity at dt = 0.04 (tests/test_two_discs.py).
A contact that opens or closes inside the step contributes the exact step average of its
piecewise-linear force: with ``delta`` linear over ``[t - dt/2, t + dt/2]``, the fraction
of the step in contact is ``w`` and the spring force is the mean of ``k_n max(delta, 0)``.
This removes the first-order error of sampling the force jump ``eta_n v_n`` at the start
and end of a contact.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .geometry import CENTRE_X, CENTRE_Y, K_WALL, RADIUS, image_of, min_image, min_image_le
from .state import (
    KIN_RIM,
    KIN_VX,
    KIN_VX_PRED,
    KIN_VY,
    KIN_VY_PRED,
    KIN_W,
    KIN_X,
    KIN_Y,
    PairForce,
)

#: Array indices in the hot loops are unsigned (``U``): numba wraps a negative signed index
#: round the array's length, an extra shift, mask and add (and a register spilled) on
#: every access by an index it cannot prove non-negative, one loaded from memory or a
#: ``prange`` variable; in the plainest bond loop they took 40 % of its time. Unsigned
#: arithmetic keeps to unsigned operands (``ONE``): numba types uint64 with int64 as
#: float64.
U = np.uint64
ONE = np.uint64(1)

BROKEN_NOW = -1  # bond flag of a bond that broke in the current step (caller records it)
NO_BOND = 0
INTACT = 1


# IEEE semantics kept except that a*b+c may fuse into one rounding (FMA); no NaN/inf
# assumptions, so blow-up checks still see them. Same binary -> same bits on any thread count.
_FAST = {"contract"}


@njit(inline="always", cache=True, fastmath=_FAST)
def spring_energy(k_n, k_t, stretch, xi):
    """Elastic energy [k_n d^2] of a pair's two springs, ``k_n stretch^2/2 + k_t xi^2/2``:
    ``stretch`` the normal spring's extension or compression [d] (``L0 - r`` of a bond,
    the overlap ``delta`` of a contact), ``xi`` the tangential spring [d]; the energy of
    the forces ``bond_law`` and ``pair_force`` apply, which a bond releases as it breaks."""
    return 0.5 * (k_n * stretch * stretch + k_t * xi * xi)


@njit(cache=True)
def spring_energies(k_n, k_t, stretch, xi):
    """``spring_energy`` of every pair [k_n d^2], from the arrays ``stretch`` and ``xi``
    [d] (``observables.elastic_state``)."""
    out = np.empty(stretch.size)
    for p in range(stretch.size):
        out[p] = spring_energy(k_n, k_t, stretch[p], xi[p])
    return out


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
def bond_law(r, v_n, v_t, v_th, xi_p, L0_p, law, hist_dt):
    """An intact bond of rest length ``L0_p`` [d] and tangential spring ``xi_p`` [d] at
    distance ``r`` [d] with the velocities of ``pair_frame``, under ``law``
    (``state.Law``; its bond dashpots): the spring grown over ``hist_dt``, ``s`` [d], the
    normal and tangential forces ``fn, ft`` [k_n d] (springs plus dashpots, uncapped) and
    the two terms ``cn, ct`` of eq. 1 (``breakage_terms``).
    Returns ``(fn, ft, s, cn, ct)``; the bond holds while ``cn + ct < 1``."""
    s = xi_p + v_th * hist_dt
    fn_spring = law.k_n * (L0_p - r)
    fn = fn_spring - law.eta_n_bond * v_n
    ft_spring = -law.k_t * s
    ft = ft_spring - law.eta_t_bond * v_t
    cn, ct = breakage_terms(fn, ft, fn_spring, ft_spring, law.inv_F0_n, law.inv_F0_t,
                            law.spring_only)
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
               law, dt, hist_dt):
    """Force of one pair on disc i, and the pair's new state.

    ``dx, dy`` = r_i - r_j [d]; ``rvx, rvy`` = v_i - v_j predicted at t and ``rvhx, rvhy``
    at t - dt/2 [d sqrt(k_n/m)]; ``rim_sum = r_i w_i + r_j w_j`` [d sqrt(k_n/m)] and
    ``w_pair = w_i + w_j`` [sqrt(k_n/m)], spins at mid-step, from which the spins' share
    of ``v_t`` is ``a_i w_i + a_j w_j = rim_sum - (delta/2) w_pair`` (dashpot and spring
    alike); ``bonded``: the pair is an intact bond of rest length ``L0_p`` [d]; ``xi_p``
    its tangential spring [d]; ``law`` a ``state.Law`` (scalars), ``dt`` the step
    [sqrt(m/k_n)] (the window of the contact average) and ``hist_dt`` the time over
    which the spring grows. Scalars only: an array handed to an inlined function costs
    numba a reference count per call, which in the pair loop costs more than the force.
    Returns a ``state.PairForce`` (read by field name): force on i [k_n d] (j gets the
    opposite), its tangential component (torques are ``-(r - delta/2) f_t`` on each disc),
    the overlap [d], the new spring [d], whether the bond broke in this call and then the
    two terms of eq. 1 at the break, and the pair's energy ledger: the power of the normal
    and tangential dashpots ``eta_n v_n^2 w``, ``eta_t v_t^2 w`` [k_n d^2 sqrt(k_n/m)]
    (``w`` the fraction of the step in contact; the tangential one only while the contact
    sticks); the energy lost to Coulomb sliding [k_n d^2], on a step where the cap acts the
    work of the capped force ``-f_t v_t hist_dt`` less the change of the spring's energy
    ``k_t (s^2 - s_old^2)/2``, and the spring energy ``k_t s^2/2`` of a contact that opens;
    for a bond broken here, the elastic energy of its springs less what the pair keeps as a
    contact, ``k_n (L0 - r)^2/2 + k_t s^2/2 - k_n max(delta, 0)^2/2`` [k_n d^2]. An
    untouched pair returns zeros.
    """
    k_n = law.k_n
    k_t = law.k_t
    eta_n = law.eta_n
    eta_t = law.eta_t
    mu = law.mu
    d_ij = rad_i + rad_j
    r2 = dx * dx + dy * dy
    if not bonded and out_of_reach(r2, d_ij, rvx, rvy, dt):
        # (the contact path would give zeros too)
        lost = 0.5 * k_t * xi_p * xi_p  # a spring left by a contact that opened
        return PairForce(0.0, 0.0, 0.0, -1.0, 0.0, False, 0.0, 0.0, 0.0, 0.0, lost, 0.0)
    r = np.sqrt(r2)
    nx, ny, delta, v_n, v_t, v_th = pair_frame(dx, dy, rvx, rvy, rvhx, rvhy, rim_sum, w_pair,
                                               d_ij, r)
    broke = False
    released = 0.0
    cn = 0.0
    ct = 0.0
    s_old = xi_p
    if bonded:
        fn, ft, s, cn, ct = bond_law(r, v_n, v_t, v_th, xi_p, L0_p, law, hist_dt)
        if cn + ct < 1.0:
            return PairForce(fn * nx - ft * ny, fn * ny + ft * nx, ft, delta, s, False, 0.0,
                             0.0, law.eta_n_bond * v_n * v_n, law.eta_t_bond * v_t * v_t, 0.0,
                             0.0)
        stretch = L0_p - r
        released = spring_energy(k_n, k_t, stretch, s)
        if delta > 0.0:
            released -= 0.5 * k_n * delta * delta
        broke = True
        s_old = 0.0
    # contact: overlap at the two ends of the force window, delta linear in time
    a = delta + v_n * 0.5 * dt
    b = delta - v_n * 0.5 * dt
    if a <= 0.0 and b <= 0.0:
        lost = 0.5 * k_t * s_old * s_old
        return PairForce(0.0, 0.0, 0.0, delta, 0.0, broke, cn, ct, 0.0, 0.0, lost, released)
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
    return PairForce(fn * nx - ft * ny, fn * ny + ft * nx, ft, delta, s, broke, cn, ct,
                     eta_n * v_n * v_n * frac, dash_t, slide, released)


@njit(inline="always", cache=True, fastmath=_FAST)
def virial_sums(wxx, wxy, wyx, wyy, dx, dy, f_x, f_y):
    """The pair virial's sums ``w_ab`` [k_n d^2] with the term ``r_a f_b`` of one more
    pair added: its separation ``dx, dy`` [d] and the force on i ``f_x, f_y`` [k_n d]."""
    return wxx + dx * f_x, wxy + dx * f_y, wyx + dy * f_x, wyy + dy * f_y


@njit(inline="always", cache=True)
def _deposit_j(j, end, p, f_x, f_y, torque_j, fx, fy, tq, pfx, pfy, ptq_j):
    """The force ``-f`` [k_n d] and torque ``torque_j`` [k_n d^2] of a pair on its disc j:
    summed at once if j lies in the current block (below ``end``), else kept in the
    pair's slot ``p`` for ``gather_forces``."""
    if j < end:
        fx[j] -= f_x
        fy[j] -= f_y
        tq[j] += torque_j
    else:
        pfx[p] = f_x
        pfy[p] = f_y
        ptq_j[p] = torque_j


@njit(parallel=prange_only(), cache=True, fastmath=_FAST, error_model="numpy")
def pair_forces(discs, pairs, law, box, dt, hist_dt, overlap_limit, tallies):
    """Forces of every listed pair (``pair_force``), summed onto the discs.

    ``discs``, ``pairs``: ``state.Discs`` (the ``kin`` rows at the force time: positions
    [d], predicted and half-step velocities [d sqrt(k_n/m)], rim speeds and spins at the
    half step, for the dashpots and the springs' growth) and ``state.Pairs`` (the
    neighbour list, its per-pair state ``xi`` [d], ``bond``, ``L0`` [d], updated in place,
    and its ``PairIndex``); ``law`` a ``state.Law``; ``box`` the boundary
    (``geometry``); ``dt`` the step [sqrt(m/k_n)] (window of the contact average),
    ``hist_dt`` the time over which the tangential springs grow in this call (dt in a
    step, 0 for a force evaluation only); ``overlap_limit`` [d].

    Discs are processed in the fixed blocks ``blocks[b]:blocks[b+1]``, one thread each.
    A block first runs over its pairs of the bond graph in their order: an intact bond
    that holds (``bond_law``) deposits its force at once; the others (a bond that breaks
    now, or broke) are left to a second loop with the block's other pairs, which goes
    through ``pair_force``; a pair out of reach of the step window leaves that loop after
    the distance test (``out_of_reach``). A pair inside a block adds its force to both
    discs at once; a pair that crosses into a later block stores the force on i ``pfx,
    pfy`` [k_n d] (j gets the opposite) and the torque on j ``ptq_j`` [k_n d^2] for
    ``gather_forces``. Every disc thus sums its terms in an order fixed by the bond graph
    and the block layout, whatever the number of threads or the time of the last list
    build.

    Outputs: ``discs.fx, fy`` [k_n d], ``tq`` [k_n d^2] (all but the cross-block terms);
    for a bond broken here ``bond`` -1 (``BROKEN_NOW``) and the two terms of eq. 1 in
    ``crit_n, crit_t``; ``tallies.virial`` (4,) the pair virial ``sum r_ij,a f_ij,b``
    [k_n d^2] in the order xx, xy, yx, yy (r_ij = r_i - r_j under the boundary, f_ij the
    force on i; positive trace for repulsion); ``tallies.ledger`` (4,) adds, in this
    order, the energy [k_n d^2] taken out over ``hist_dt`` by the normal dashpots and the
    tangential dashpots (their power times ``hist_dt``), by Coulomb sliding, and released
    by the bonds broken here (``pair_force``).
    Returns ``(n_broken, n_deep)``: bonds broken in this call and pairs overlapping by more
    than ``overlap_limit`` [d] (a blow-up). The numpy error model: coincident discs give
    non-finite forces, which the integrator's state check reports.
    """
    kin = discs.kin
    rad = discs.rad
    fx = discs.fx
    fy = discs.fy
    tq = discs.tq
    blocks = pairs.blocks
    pair_j = pairs.pair_j
    xi = pairs.xi
    bond = pairs.bond
    L0 = pairs.L0
    pfx = pairs.pfx
    pfy = pairs.pfy
    ptq_j = pairs.ptq_j
    crit_n = pairs.crit_n
    crit_t = pairs.crit_t
    index = pairs.index
    bond_i = index.bond_i
    bond_j = index.bond_j
    bond_p = index.bond_p
    bond_blk = index.bond_blk
    other_i = index.other_i
    other_p = index.other_p
    other_blk = index.other_blk
    deferred = index.deferred
    image = image_of(box)
    n_blocks = blocks.size - 1
    counts = np.zeros((n_blocks, 2), dtype=np.int64)
    block_virial = np.zeros((n_blocks, 4))
    block_ledger = np.zeros((n_blocks, 4))
    for blk in prange(n_blocks):
        lo = U(blocks[blk])
        end = U(blocks[blk + 1])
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
        # the block's pairs of the bond graph, in order: the intact bonds that hold. Each
        # adds its force to both discs at once; summing disc i's row in registers instead
        # gives the same bits but ran slower (docs/performance.md): a branch on the data
        # ends every row, and rows hold 1.7 bonds on average
        k = U(bond_blk[blk])
        k1 = U(bond_blk[blk + 1])
        n_left = k  # the pairs left to pair_force go to deferred[bond_blk[blk]:n_left]
        while k < k1:
            p = U(bond_p[k])
            if bond[p] == INTACT:
                i = U(bond_i[k])
                j = U(bond_j[k])
                dx, dy, dvx = min_image_le(kin[i, KIN_X] - kin[j, KIN_X],
                                           kin[i, KIN_Y] - kin[j, KIN_Y], image)
                r = np.sqrt(dx * dx + dy * dy)
                nx, ny, delta, v_n, v_t, v_th = pair_frame(
                    dx, dy, kin[i, KIN_VX_PRED] - kin[j, KIN_VX_PRED] + dvx,
                    kin[i, KIN_VY_PRED] - kin[j, KIN_VY_PRED],
                    kin[i, KIN_VX] - kin[j, KIN_VX] + dvx, kin[i, KIN_VY] - kin[j, KIN_VY],
                    kin[i, KIN_RIM] + kin[j, KIN_RIM], kin[i, KIN_W] + kin[j, KIN_W],
                    rad[i] + rad[j], r)
                fn, ft, s, cn, ct = bond_law(r, v_n, v_t, v_th, xi[p], L0[p], law, hist_dt)
                if cn + ct < 1.0:
                    f_x = fn * nx - ft * ny
                    f_y = fn * ny + ft * nx
                    xi[p] = s
                    e_n += law.eta_n_bond * v_n * v_n
                    e_t += law.eta_t_bond * v_t * v_t
                    n_deep += delta > overlap_limit
                    _deposit_j(j, end, p, f_x, f_y, -(rad[j] - 0.5 * delta) * ft, fx, fy, tq,
                               pfx, pfy, ptq_j)
                    wxx, wxy, wyx, wyy = virial_sums(wxx, wxy, wyx, wyy, dx, dy, f_x, f_y)
                    fx[i] += f_x
                    fy[i] += f_y
                    tq[i] -= (rad[i] - 0.5 * delta) * ft
                    k += ONE
                    continue
            deferred[n_left] = k
            n_left += ONE
            k += ONE
        # then the bonds that break now or broke, and the other pairs
        k0 = U(bond_blk[blk])
        o0 = U(other_blk[blk])
        for k in range(k0, n_left + U(other_blk[blk + 1]) - o0):
            if k < n_left:
                q = U(deferred[k])
                p = U(bond_p[q])
                i = U(bond_i[q])
            else:
                i = U(other_i[o0 + k - n_left])
                p = U(other_p[o0 + k - n_left])
            j = U(pair_j[p])
            dx, dy, dvx = min_image_le(kin[i, KIN_X] - kin[j, KIN_X],
                                       kin[i, KIN_Y] - kin[j, KIN_Y], image)
            rvx = kin[i, KIN_VX_PRED] - kin[j, KIN_VX_PRED] + dvx
            rvy = kin[i, KIN_VY_PRED] - kin[j, KIN_VY_PRED]
            bonded = bond[p] == INTACT
            if not bonded and out_of_reach(dx * dx + dy * dy, rad[i] + rad[j], rvx, rvy, dt):
                # most listed pairs: out of reach, no force
                e_slide += 0.5 * law.k_t * xi[p] * xi[p]  # a spring left by a contact
                xi[p] = 0.0
                if j >= end:  # gather_forces reads the pair's slot
                    pfx[p] = 0.0
                    pfy[p] = 0.0
                    ptq_j[p] = 0.0
                continue
            pf = pair_force(dx, dy, rvx, rvy, kin[i, KIN_VX] - kin[j, KIN_VX] + dvx,
                            kin[i, KIN_VY] - kin[j, KIN_VY], kin[i, KIN_RIM] + kin[j, KIN_RIM],
                            kin[i, KIN_W] + kin[j, KIN_W], rad[i], rad[j], bonded, xi[p],
                            L0[p], law, dt, hist_dt)
            f_x, f_y, f_t, delta = pf.f_x, pf.f_y, pf.f_t, pf.delta
            xi[p] = pf.xi
            if pf.broke:
                bond[p] = BROKEN_NOW
                crit_n[p] = pf.crit_n
                crit_t[p] = pf.crit_t
                n_broken += 1
            e_n += pf.dash_n
            e_t += pf.dash_t
            e_slide += pf.slide
            e_break += pf.released
            n_deep += delta > overlap_limit
            _deposit_j(j, end, p, f_x, f_y, -(rad[j] - 0.5 * delta) * f_t, fx, fy, tq, pfx,
                       pfy, ptq_j)
            wxx, wxy, wyx, wyy = virial_sums(wxx, wxy, wyx, wyy, dx, dy, f_x, f_y)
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
    virial = tallies.virial
    ledger = tallies.ledger
    virial[:] = 0.0
    for blk in range(n_blocks):
        virial += block_virial[blk]
        ledger += block_ledger[blk]
        total_broken += counts[blk, 0]
        total_deep += counts[blk, 1]
    return total_broken, total_deep


@njit(inline="always", cache=True)
def gather_one(i, t_ptr, t_pair, pfx, pfy, ptq_j):
    """Cross-block force and torque on disc ``i`` (unsigned, ``U``): the sum over the pairs
    (k, i) with k in an earlier block, in a fixed order (so the result does not depend on
    the thread count)."""
    sx = 0.0
    sy = 0.0
    st = 0.0
    for a in range(U(t_ptr[i]), U(t_ptr[i + ONE])):
        p = U(t_pair[a])
        sx -= pfx[p]
        sy -= pfy[p]
        st += ptq_j[p]
    return sx, sy, st


@njit(inline="always", cache=True)
def wall_one(xi, yi, radius, box):
    """Force [k_n d] of a rigid circular wall (box kind 1) on one disc: a frictionless
    linear spring ``k_wall * overlap`` pushing a disc that pokes out of radius R back in."""
    ex = xi - box[CENTRE_X]
    ey = yi - box[CENTRE_Y]
    rho = np.sqrt(ex * ex + ey * ey)
    over = rho + radius - box[RADIUS]
    if over > 0.0 and rho > 0.0:
        return -box[K_WALL] * over * ex / rho, -box[K_WALL] * over * ey / rho
    return 0.0, 0.0


@njit(parallel=prange_only(), cache=True)
def gather_forces(discs, pairs):
    """Add the cross-block pair terms of ``pairs`` (``state.Pairs``) to the forces
    ``discs.fx, fy`` [k_n d] and torques ``discs.tq`` [k_n d^2] (``state.Discs``) of the
    discs that have any."""
    t_ptr = pairs.t_ptr
    t_pair = pairs.t_pair
    pfx = pairs.pfx
    pfy = pairs.pfy
    ptq_j = pairs.ptq_j
    fx = discs.fx
    fy = discs.fy
    tq = discs.tq
    for i_s in prange(fx.size):
        i = U(i_s)
        if t_ptr[i + ONE] > t_ptr[i]:
            sx, sy, st = gather_one(i, t_ptr, t_pair, pfx, pfy, ptq_j)
            fx[i] += sx
            fy[i] += sy
            tq[i] += st


@njit(parallel=prange_only(), cache=True)
def wall_forces(discs, box):
    """Add the circular wall's force (``wall_one``) to ``discs.fx, fy`` [k_n d]."""
    kin = discs.kin
    rad = discs.rad
    fx = discs.fx
    fy = discs.fy
    for i in prange(fx.size):
        wx, wy = wall_one(kin[i, KIN_X], kin[i, KIN_Y], rad[i], box)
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

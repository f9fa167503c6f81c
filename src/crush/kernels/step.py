"""The time-step loop, compiled so that a run of steps costs no Python per step.

``advance`` runs up to ``n`` steps and returns early, with a status, when the caller has
work to do: rebuild the neighbour list (positions already drifted; the caller rebuilds,
evaluates the forces with ``_forces`` and closes the step with
``integrate.gather_kick_drift``) or stop on a blow-up. Broken bonds are recorded here, in order of
pair index, into a log whose capacity is the number of bonds (a bond breaks once).
"""

import numpy as np
from numba import njit

from ..params import BOND_DAMPING, ETA_N, ETA_T, F0_N, F0_T, K_N, K_T, MU
from .forces import BROKEN_NOW, INTACT, NO_BOND, pair_forces
from .geometry import LEES_EDWARDS
from .integrate import gather_kick_drift, kick_drift

OK = 0
REBUILD = 1
BAD_STATE = 2  # non-finite state or a speed beyond the limit
DEEP_OVERLAP = 3  # an overlap beyond the limit


@njit(cache=True)
def _forces(t, discs, pairs, log, box, law, spring_only, dt, hist_dt, overlap_limit, virial,
            ledger):
    """Pair forces at the drifted positions (time ``t``) and bond-break bookkeeping.

    ``discs``, ``pairs``, ``log``: the tuples of ``advance``; ``law``:
    ``ContactLaw.as_array()``, read by the names of ``params.LAW_FIELDS``; the springs
    grow over ``hist_dt`` (0 for a force evaluation only). Returns the number of too-deep
    overlaps.
    """
    kin, fx, fy, tq, rad = discs[5], discs[6], discs[7], discs[8], discs[11]
    (blocks, row_ptr, pair_j, xi, bond, L0, _, _, pfx, pfy, ptq_j, crit_n, crit_t, _,
     _, bonds) = pairs
    log_t, log_ij, log_c, log_n = log
    n_broken, n_deep = pair_forces(
        kin, rad, blocks, pair_j, xi, bond, L0, bonds,
        law[K_N], law[ETA_N], law[K_T], law[ETA_T], law[MU], law[F0_N], law[F0_T],
        spring_only, dt, hist_dt, box,
        fx, fy, tq, pfx, pfy, ptq_j, crit_n, crit_t, overlap_limit, virial, ledger,
        law[BOND_DAMPING])
    if n_broken > 0:
        k = log_n[0]
        for i in range(row_ptr.size - 1):
            for p in range(row_ptr[i], row_ptr[i + 1]):
                if bond[p] == BROKEN_NOW:
                    bond[p] = NO_BOND
                    log_t[k] = t
                    log_ij[k, 0] = i
                    log_ij[k, 1] = pair_j[p]
                    log_c[k, 0] = crit_n[p]
                    log_c[k, 1] = crit_t[p]
                    k += 1
        log_n[0] = k
    return n_deep


@njit(cache=True)
def _close_and_open(discs, pairs, box, dt, drift, limits):
    """``integrate.gather_kick_drift`` on the tuples of ``advance``."""
    x, y, vx, vy, w, kin, fx, fy, tq, inv_m, inv_inertia, rad = discs
    (_, _, _, _, _, _, t_ptr, t_pair, pfx, pfy, ptq_j, _, _, x_ref, y_ref, _) = pairs
    half_skin, speed_limit, _ = limits
    return gather_kick_drift(x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt, box,
                             t_ptr, t_pair, pfx, pfy, ptq_j, drift, x_ref, y_ref, half_skin,
                             speed_limit, kin)


@njit(cache=True)
def advance(n, t0, discs, pairs, log, box, law, spring_only, dt, limits, virial, ledger):
    """Run up to ``n`` steps from time ``t0``. Returns ``(steps_completed, status)``.

    Arguments grouped by what they describe (``engine.Simulation`` builds them):

    * ``discs``: ``(x, y, vx, vy, w, kin, fx, fy, tq, inv_m, inv_inertia, rad)``, the
      per-disc state, its ``kin`` rows, forces and torques, inverse masses and inertias,
      radii;
    * ``pairs``: ``(blocks, row_ptr, pair_j, xi, bond, L0, t_ptr, t_pair, pfx, pfy, ptq_j,
      crit_n, crit_t, x_ref, y_ref, bonds)``, the neighbour list with its per-pair state and
      buffers, the positions it was built at and the force kernel's index of its pairs
      (``PairList.bond_index``, ``forces.pair_forces``);
    * ``log``: ``(t, ij, crit, count)``, the break log (``engine.BreakLog``);
    * ``limits``: ``(half_skin, speed_limit, overlap_limit)`` [d, d sqrt(k_n/m), d];
    * ``virial`` (4,) of the last force evaluation, ``ledger`` (4,) accumulated
      (``forces.pair_forces``).

    A Lees-Edwards image offset (box kind 2) advances with each step, before the drift.

    On ``REBUILD`` the positions of step ``steps_completed + 1`` are drifted but its forces
    are not computed: rebuild the list, then finish the step (``_forces``, then
    ``gather_kick_drift`` without the next drift). On ``BAD_STATE`` the
    state is left as drifted; on ``DEEP_OVERLAP`` the step is complete.
    """
    if n <= 0:
        return 0, OK
    x, y, vx, vy, w, kin, fx, fy, tq, inv_m, inv_inertia, rad = discs
    x_ref, y_ref = pairs[13], pairs[14]
    half_skin, speed_limit, overlap_limit = limits
    advance_offset(box, dt)
    n_moved, n_bad = kick_drift(x, y, vx, vy, w, fx, fy, tq, inv_m, inv_inertia, rad, dt, box,
                                x_ref, y_ref, half_skin, speed_limit, kin)
    for s in range(n):
        if n_bad > 0:
            return s, BAD_STATE
        if n_moved > 0:
            return s, REBUILD
        n_deep = _forces(t0 + (s + 1) * dt, discs, pairs, log, box, law, spring_only, dt, dt,
                         overlap_limit, virial, ledger)
        more = s + 1 < n and n_deep == 0
        if more:
            advance_offset(box, dt)
        n_moved, n_bad = _close_and_open(discs, pairs, box, dt, more, limits)
        if n_deep > 0:
            return s + 1, DEEP_OVERLAP
    return n, OK


@njit(cache=True)
def advance_offset(box, dt):
    """Move the Lees-Edwards image offset on by one step: ``offset += gamma_dot L_y dt``,
    kept in [0, L_x) (nothing for other boundaries)."""
    if box[0] == LEES_EDWARDS:
        box[3] = (box[3] + box[4] * dt) % box[1]


@njit(cache=True)
def mark_bonds(row_ptr, pair_j, bi, bj, rest, bond, L0):
    """Flag the pairs (bi[k], bj[k]), bi < bj, as intact bonds of rest length ``rest[k]``.
    Returns the number of bonds whose pair is not in the list (must be 0)."""
    missing = 0
    for k in range(bi.size):
        i, j = bi[k], bj[k]
        found = False
        for p in range(row_ptr[i], row_ptr[i + 1]):
            if pair_j[p] == j:
                bond[p] = INTACT
                L0[p] = rest[k]
                found = True
                break
        if not found:
            missing += 1
    return missing


@njit(cache=True)
def intact_bonds(row_ptr, pair_j, bond, L0):
    """The intact bonds as arrays ``(i, j, L0)``, i < j, in pair order."""
    count = 0
    for p in range(bond.size):
        if bond[p] == INTACT:
            count += 1
    bi = np.empty(count, dtype=np.int64)
    bj = np.empty(count, dtype=np.int64)
    rest = np.empty(count)
    k = 0
    for i in range(row_ptr.size - 1):
        for p in range(row_ptr[i], row_ptr[i + 1]):
            if bond[p] == INTACT:
                bi[k] = i
                bj[k] = pair_j[p]
                rest[k] = L0[p]
                k += 1
    return bi, bj, rest

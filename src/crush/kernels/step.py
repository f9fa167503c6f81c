"""The time-step loop, compiled so that a run of steps costs no Python per step.

``advance`` runs up to ``n`` steps and returns early, with a status, when the caller has
work to do: rebuild the neighbour list (positions already drifted; the caller rebuilds,
evaluates the forces with ``evaluate_forces`` and closes the step with
``integrate.gather_kick_drift``) or stop on a blow-up. Both take the engine's state as one
``state.Engine`` of named groups. Broken bonds are recorded here, in order of
pair index, into a log whose capacity is the number of bonds (a bond breaks once).
"""

import numpy as np
from numba import njit

from .forces import BROKEN_NOW, INTACT, NO_BOND, pair_forces
from .geometry import JUMP, KIND, LEES_EDWARDS, LX, OFFSET, min_image
from .integrate import gather_kick_drift, kick_drift
from .state import KIN_X, KIN_Y

OK = 0
REBUILD = 1
BAD_STATE = 2  # non-finite state or a speed beyond the limit
DEEP_OVERLAP = 3  # an overlap beyond the limit


@njit(cache=True)
def evaluate_forces(t, engine, dt, hist_dt):
    """Pair forces at the drifted positions (time ``t`` [sqrt(m/k_n)]) of ``engine``
    (``state.Engine``) and the break log: ``forces.pair_forces`` with the step ``dt``, the
    springs grown over ``hist_dt`` (0 for a force evaluation only), then each bond broken
    now recorded (time, pair, the terms of eq. 1, midpoint and stretch), in pair order,
    and flagged broken. Returns the number of too-deep
    overlaps."""
    pairs = engine.pairs
    breaks = engine.breaks
    n_broken, n_deep = pair_forces(engine.discs, pairs, engine.law, engine.box, dt, hist_dt,
                                   engine.limits.overlap_limit, engine.tallies)
    if n_broken > 0:
        row_ptr = pairs.row_ptr
        pair_j = pairs.pair_j
        bond = pairs.bond
        kin = engine.discs.kin
        k = breaks.count[0]
        for i in range(row_ptr.size - 1):
            for p in range(row_ptr[i], row_ptr[i + 1]):
                if bond[p] == BROKEN_NOW:
                    bond[p] = NO_BOND
                    breaks.t[k] = t
                    breaks.ij[k, 0] = i
                    breaks.ij[k, 1] = pair_j[p]
                    breaks.crit[k, 0] = pairs.crit_n[p]
                    breaks.crit[k, 1] = pairs.crit_t[p]
                    j = pair_j[p]
                    dx, dy, _ = min_image(kin[i, KIN_X] - kin[j, KIN_X],
                                          kin[i, KIN_Y] - kin[j, KIN_Y], engine.box)
                    breaks.pos[k, 0] = kin[i, KIN_X] - 0.5 * dx
                    breaks.pos[k, 1] = kin[i, KIN_Y] - 0.5 * dy
                    breaks.stretch[k] = np.sqrt(dx * dx + dy * dy) - pairs.L0[p]
                    k += 1
        breaks.count[0] = k
    return n_deep


@njit(cache=True)
def advance(n, step0, engine, dt):
    """Run up to ``n`` steps of ``dt`` [sqrt(m/k_n)] from step ``step0`` on ``engine``
    (``state.Engine``, which ``crush.engine.Simulation.kernel_state`` builds). Returns
    ``(steps_completed, status)``.

    A Lees-Edwards image offset (box kind 2) advances with each step, before the drift.

    On ``REBUILD`` the positions of step ``steps_completed + 1`` are drifted but its forces
    are not computed: rebuild the list, then finish the step (``evaluate_forces``, then
    ``integrate.gather_kick_drift`` without the next drift). On ``BAD_STATE`` the state is
    left as drifted; on ``DEEP_OVERLAP`` the step is complete. The time of step k is
    ``k dt`` (as ``Simulation.t``), never ``t0 + s dt``: a break's time must not depend on
    where a run of steps began (a list rebuild or a restart splits it elsewhere).
    """
    if n <= 0:
        return 0, OK
    discs = engine.discs
    pairs = engine.pairs
    box = engine.box
    limits = engine.limits
    advance_offset(box, dt)
    n_moved, n_bad = kick_drift(discs, pairs, box, dt, limits)
    for s in range(n):
        if n_bad > 0:
            return s, BAD_STATE
        if n_moved > 0:
            return s, REBUILD
        n_deep = evaluate_forces((step0 + s + 1) * dt, engine, dt, dt)
        more = s + 1 < n and n_deep == 0
        if more:
            advance_offset(box, dt)
        n_moved, n_bad = gather_kick_drift(discs, pairs, box, dt, more, limits)
        if n_deep > 0:
            return s + 1, DEEP_OVERLAP
    return n, OK


@njit(cache=True)
def advance_offset(box, dt):
    """Move the Lees-Edwards image offset on by one step: ``offset += jump dt`` (the jump
    is gamma_dot L_y), kept in [0, L_x) (nothing for other boundaries)."""
    if box[KIND] == LEES_EDWARDS:
        box[OFFSET] = (box[OFFSET] + box[JUMP] * dt) % box[LX]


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

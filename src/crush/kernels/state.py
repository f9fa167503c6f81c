"""The argument groups of the step kernels: named tuples of arrays and scalars.

The engine (``crush.engine.Simulation``) builds each group once, and again only when the
arrays behind it are reallocated (a neighbour-list build); every caller of a kernel
(engine, ``crush.minimize``, ``crush.dev.bench``, the tests) passes the same groups, read by
field name inside the kernels. numba compiles a named tuple as a struct, so a field read
costs nothing; hot loops still read the fields they need into locals at their top (an
array handed to an inlined helper costs a reference count per call: ``forces.pair_force``
takes scalars only), one field per statement: in a parallel kernel, numba 0.68 drops the
writes to arrays bound by a tuple assignment such as ``fx, fy = discs.fx, discs.fy``
(``wall_forces`` written that way added nothing; ``tests/test_geometry.py`` checks it).
"""

from collections import namedtuple

#: The pair law as the kernels take it (``crush.params.ContactLaw.kernel_law``): the
#: stiffnesses ``k_n, k_t`` [k_n] and dashpots ``eta_n, eta_t`` [sqrt(m k_n)] of a contact,
#: the friction coefficient ``mu`` [1], the inverse thresholds of paper eq. 1 ``inv_F0_n,
#: inv_F0_t`` [1/(k_n d)], the dashpots of an intact bond ``eta_n_bond, eta_t_bond``
#: [sqrt(m k_n)] (the contact's, or 0 for springs alone) and ``spring_only`` (1: eq. 1 on
#: the spring forces alone, 0: on the total forces).
Law = namedtuple("Law", ["k_n", "k_t", "eta_n", "eta_t", "mu", "inv_F0_n", "inv_F0_t",
                         "eta_n_bond", "eta_t_bond", "spring_only"])

#: Per-disc arrays, length N. ``kin`` (N, 8) float64, one row (one cache line) per disc,
#: the state itself and what the force kernel reads of it, columns ``KIN_*``:
#: position x, y [d]; velocity vx, vy predicted at the force time [d sqrt(k_n/m)] (for the
#: dashpots); velocity vx, vy at the half step [d sqrt(k_n/m)] (the state; the tangential
#: springs grow with it); rim speed r w [d sqrt(k_n/m)]; spin w [sqrt(k_n/m)] at the half
#: step (the state). ``fx, fy`` [k_n d], ``tq`` [k_n d^2] the forces and torques; ``inv_m``
#: [1/m], ``inv_inertia`` [1/(m d^2)]; ``rad`` the radii [d].
Discs = namedtuple("Discs", ["kin", "fx", "fy", "tq", "inv_m", "inv_inertia", "rad"])
KIN_X, KIN_Y, KIN_VX_PRED, KIN_VY_PRED, KIN_VX, KIN_VY, KIN_RIM, KIN_W = range(8)
KIN_COLUMNS = 8

#: The listed pairs in the force kernel's order (``neighbours.index_pairs``): graph pair q
#: is pair ``bond_p[q]`` = (``bond_i[q]``, ``bond_j[q]``), those of block b are
#: ``bond_blk[b]:bond_blk[b+1]``; the other pairs likewise (``other_i, other_p,
#: other_blk``); ``deferred``, a buffer for the graph pairs the bond loop leaves to the
#: pair law (as many as there are graph pairs).
PairIndex = namedtuple("PairIndex", ["bond_i", "bond_j", "bond_p", "bond_blk", "other_i",
                                     "other_p", "other_blk", "deferred"])

#: The neighbour list (``engine.PairList``) and its per-pair state and buffers: the block
#: boundaries ``blocks``; the CSR rows ``row_ptr, pair_j``; per pair the tangential spring
#: ``xi`` [d], the ``bond`` flag (``forces.INTACT``...) and rest length ``L0`` [d], the
#: cross-block force on i ``pfx, pfy`` [k_n d] and torque on j ``ptq_j`` [k_n d^2], the
#: two terms of eq. 1 of a bond broken now ``crit_n, crit_t`` [1]; the cross-block pairs
#: seen from j ``t_ptr, t_pair``; the positions the list was built at ``x_ref, y_ref`` [d];
#: ``index`` the ``PairIndex``.
Pairs = namedtuple("Pairs", ["blocks", "row_ptr", "pair_j", "xi", "bond", "L0", "pfx", "pfy",
                             "ptq_j", "crit_n", "crit_t", "t_ptr", "t_pair", "x_ref", "y_ref",
                             "index"])

#: The break log (``engine.BreakLog``): time ``t`` [sqrt(m/k_n)], pair ``ij`` (n, 2), the
#: two terms of eq. 1 ``crit`` (n, 2) [1], where it broke ``pos`` (n, 2) [d] (the midpoint
#: of the pair, in disc i's image), its stretch ``stretch`` (n,) [d] (``|r_ij| - L0``,
#: positive when pulled apart) and ``count`` (1,), the entries written.
Breaks = namedtuple("Breaks", ["t", "ij", "crit", "pos", "stretch", "count"])

#: One pair's force and new state (``forces.pair_force``): the force on disc i ``f_x, f_y``
#: [k_n d] (j gets the opposite) and its tangential component ``f_t``, the overlap
#: ``delta`` [d], the new tangential spring ``xi`` [d], ``broke`` (the bond broke in this
#: call) with the two terms of eq. 1 at the break ``crit_n, crit_t`` [1], and the pair's
#: energy ledger: the dashpots' power ``dash_n, dash_t`` [k_n d^2 sqrt(k_n/m)], the energy
#: lost to sliding ``slide`` and released by the break ``released`` [k_n d^2].
PairForce = namedtuple("PairForce", ["f_x", "f_y", "f_t", "delta", "xi", "broke", "crit_n",
                                     "crit_t", "dash_n", "dash_t", "slide", "released"])

#: A run's limits: ``half_skin`` [d] (a disc that moved farther since the list was built
#: asks for a rebuild), ``speed_limit`` [d sqrt(k_n/m)] and ``overlap_limit`` [d] (beyond
#: them the run has blown up).
Limits = namedtuple("Limits", ["half_skin", "speed_limit", "overlap_limit"])

#: What a force evaluation adds up: ``virial`` (4,) the pair virial of the last
#: evaluation [k_n d^2] (xx, xy, yx, yy), ``ledger`` (4,) the energy [k_n d^2] taken out
#: since the start (``engine.LEDGER``).
Tallies = namedtuple("Tallies", ["virial", "ledger"])

#: Everything a step reads and writes, the groups above by name (``step.advance``):
#: ``discs`` (``Discs``), ``pairs`` (``Pairs``), ``breaks`` (``Breaks``), ``law``
#: (``Law``), ``box`` (the boundary array, ``geometry``), ``limits`` (``Limits``),
#: ``tallies`` (``Tallies``).
Engine = namedtuple("Engine", ["discs", "pairs", "breaks", "law", "box", "limits", "tallies"])

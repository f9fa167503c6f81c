"""The DEM engine: disc state, neighbour list with per-pair state, and the step loop.

This layer owns buffers and turns kernel status codes into exceptions; the physics lives
in ``crush.kernels``. Units are reduced (d = m = k_n = 1).
"""

from dataclasses import dataclass, field

import numpy as np

from .kernels import neighbours as nb
from .kernels import state as ks
from .kernels import step as st
from .kernels.forces import INTACT, max_overlap
from .kernels.geometry import open_space
from .kernels.integrate import gather_kick_drift, start_kinematics
from .kernels.state import KIN_COLUMNS, KIN_VX, KIN_VY, KIN_W, KIN_X, KIN_Y
from .params import OVERLAP_LIMIT, PRODUCTION_DT, STEP_LIMIT, ContactLaw, disc_inertia, disc_mass

#: the channels of ``Simulation.ledger``, in its order: energy [k_n d^2] taken out by the
#: normal dashpots, the tangential dashpots, Coulomb sliding, and released by broken bonds
LEDGER = ("dissipated_normal", "dissipated_tangential", "dissipated_sliding",
          "released_by_breaks")


class BlowUpError(RuntimeError):
    """The state became non-finite, too fast, or two discs overlap too deeply."""


class Discs:
    """Per-disc state, held once: the ``kin`` rows (N, 8) float64 that the kernels read and
    write (``kernels.state.Discs``; one cache line per disc), with the disc constants.

    ``x, y`` position [d]; ``vx, vy`` velocity [d sqrt(k_n/m)]; ``w`` spin about z
    [sqrt(k_n/m)], counter-clockwise positive: views of their ``kin`` columns (assigning
    to one writes the column); ``d`` diameter [d]; ``m`` mass [m]; ``inertia`` moment of
    inertia [m d^2]; ``body`` the crushable particle each disc was built into (int). The
    other ``kin`` columns (the velocity predicted for the dashpots, the rim speed r w) are
    the engine's: ``Simulation`` fills them from the state
    (``kernels.integrate.start_kinematics``).
    """

    def __init__(self, x, y, vx, vy, w, d, m, inertia, body):
        x = np.asarray(x, dtype=np.float64)
        given = {"y": y, "vx": vx, "vy": vy, "w": w, "d": d, "m": m, "inertia": inertia,
                 "body": body}
        for name, value in given.items():
            if np.shape(value) != x.shape or x.ndim != 1:
                raise ValueError(f"Discs: {name} has shape {np.shape(value)}, x has "
                                 f"{x.shape}; every per-disc array must be one value per disc")
        self.kin = np.zeros((x.size, KIN_COLUMNS))
        self.x, self.y, self.vx, self.vy, self.w = x, y, vx, vy, w
        self.d = np.array(d, dtype=np.float64)
        self.m = np.array(m, dtype=np.float64)
        self.inertia = np.array(inertia, dtype=np.float64)
        self.body = np.array(body, dtype=np.int32)

    @classmethod
    def make(cls, x, y, d, vx=None, vy=None, w=None, body=None, m=None):
        """Discs at ``x, y`` with diameters ``d``; mass d^2 (area) and I = m d^2/8 unless
        ``m`` is given; velocities and spins default to zero, bodies to 0."""
        x = np.array(x, dtype=np.float64)
        n = x.size
        d = np.array(d, dtype=np.float64)
        m = disc_mass(d) if m is None else np.array(m, dtype=np.float64)

        def arr(a):
            return np.zeros(n) if a is None else np.array(a, dtype=np.float64)

        return cls(x, np.array(y, dtype=np.float64), arr(vx), arr(vy), arr(w), d, m,
                   disc_inertia(m, d),
                   np.zeros(n, np.int32) if body is None else np.array(body, np.int32))

    def _column(k):
        def get(self):
            return self.kin[:, k]

        def put(self, value):
            self.kin[:, k] = value

        return property(get, put)

    x = _column(KIN_X)
    y = _column(KIN_Y)
    vx = _column(KIN_VX)
    vy = _column(KIN_VY)
    w = _column(KIN_W)
    del _column

    @property
    def n(self):
        return self.kin.shape[0]

    def copy(self):
        return Discs(self.x, self.y, self.vx, self.vy, self.w, self.d, self.m, self.inertia,
                     self.body)

    def kinetic_energy(self):
        """Translational plus rotational kinetic energy [k_n d^2]."""
        return 0.5 * float(np.sum(self.m * (self.vx**2 + self.vy**2))
                           + np.sum(self.inertia * self.w**2))

    def momentum(self):
        """Total linear momentum (p_x, p_y) [m d sqrt(k_n/m)]."""
        return np.array([np.sum(self.m * self.vx), np.sum(self.m * self.vy)])

    def angular_momentum(self):
        """Total angular momentum about the origin, orbital plus spin [m d^2 sqrt(k_n/m)]."""
        return float(np.sum(self.m * (self.x * self.vy - self.y * self.vx))
                     + np.sum(self.inertia * self.w))


_PAIR_FLOAT = ("xi", "L0", "pfx", "pfy", "ptq_j", "crit_n", "crit_t")


class PairList:
    """Verlet list (half, CSR) with fixed-capacity per-pair buffers.

    Buffers are grown (x1.5) when a build needs more pairs than they hold; a build never
    drops a pair. Per-pair state (tangential spring ``xi``, ``bond`` flag, rest length
    ``L0``) is carried over from the previous build. Each row lists the pairs of the bond
    graph (every pair ever bonded, ``set_bonds``) first, then the others
    (``kernels.neighbours``).
    """

    def __init__(self, skin, box, cells_per_disc=4):
        if not skin > 0:
            raise ValueError(f"neighbour skin must be > 0, got {skin}")
        self.skin = float(skin)
        self.box = box
        self.cells_per_disc = cells_per_disc
        self.capacity = 0
        self.n_pairs = 0
        self.n_builds = 0
        self.row_ptr = np.zeros(1, np.int64)
        self.graph_ptr = None  # bond graph (CSR over discs, rows sorted), set on first build
        self.graph_j = np.zeros(0, np.int64)
        self._group = None
        self._alloc(0)

    def _alloc(self, capacity):
        self.capacity = capacity
        self._j = np.zeros(capacity, np.int64)
        self._bond = np.zeros(capacity, np.int8)
        for name in _PAIR_FLOAT:
            setattr(self, "_" + name, np.zeros(capacity))

    def __getstate__(self):
        # a copy rebuilds the kernels' group from its own buffers (a copied view would be
        # a buffer of its own)
        return {**self.__dict__, "_group": None}

    def __getattr__(self, name):
        # views of the live part of each buffer: pair_j, bond, xi, L0, pfx, ...
        key = {"pair_j": "_j"}.get(name, "_" + name)
        if key in ("_j", "_bond") or name in _PAIR_FLOAT:
            return self.__dict__[key][: self.__dict__["n_pairs"]]
        raise AttributeError(name)

    def n_intact(self):
        return int(np.count_nonzero(self.bond == INTACT))

    def build(self, x, y, rad):
        """(Re)build the list for positions ``x, y`` [d] and radii ``rad`` [d]."""
        n = x.size
        if self.graph_ptr is None or self.graph_ptr.size != n + 1:
            self.graph_ptr = np.zeros(n + 1, np.int64)
            self.graph_j = np.zeros(0, np.int64)
        cell_start, cell_items, grid = nb.bin_particles(
            x, y, self.box, 2.0 * rad.max() + self.skin, max(1024, self.cells_per_disc * n))
        counts = np.empty(n, np.int64)
        nb.count_pairs(x, y, rad, self.skin, self.box, cell_start, cell_items, grid, counts)
        row_ptr = np.zeros(n + 1, np.int64)
        np.cumsum(counts, out=row_ptr[1:])
        n_new = int(row_ptr[-1])
        old = None  # the previous list's rows and per-pair state, by name
        if self.n_builds > 0:
            old = {"old_ptr": self.row_ptr, "old_j": self.pair_j.copy(),
                   "old_xi": self.xi.copy(), "old_bond": self.bond.copy(),
                   "old_L0": self.L0.copy()}
        if n_new > self.capacity:
            self._alloc(int(1.5 * n_new) + 64)
        self.n_pairs = n_new
        self.row_ptr = row_ptr
        nb.fill_pairs(x, y, rad, self.skin, self.box, cell_start, cell_items, grid,
                      row_ptr, self.pair_j, self.graph_ptr, self.graph_j)
        if old is None:
            self.xi[:] = 0.0
            self.bond[:] = 0
            self.L0[:] = 0.0
        else:
            n_old_bonds = int(np.count_nonzero(old["old_bond"] == INTACT))
            kept = nb.carry_pair_state(**old, new_ptr=row_ptr, new_j=self.pair_j,
                                       new_xi=self.xi, new_bond=self.bond, new_L0=self.L0)
            if kept != n_old_bonds:
                raise BlowUpError(
                    f"{n_old_bonds - kept} intact bond(s) stretched beyond the neighbour "
                    f"cutoff d_ij + {self.skin} d; the state is unphysical")
        self.blocks = nb.make_blocks(n)
        self.t_ptr, self.t_pair = nb.transpose_pairs(n, row_ptr, self.pair_j, self.blocks)
        self.index_pairs()
        self.x_ref = x.copy()
        self.y_ref = y.copy()
        self._group = None
        self.n_builds += 1

    def set_bonds(self, bi, bj, rest):
        """Make the pairs (bi, bj) intact bonds with rest lengths ``rest`` [d]; they join
        the bond graph."""
        bi, bj = np.asarray(bi, np.int64), np.asarray(bj, np.int64)
        rest = np.asarray(rest, np.float64)
        n = self.graph_ptr.size - 1
        if not bi.shape == bj.shape == rest.shape:
            raise ValueError(f"bond arrays of shapes {bi.shape}, {bj.shape}, {rest.shape}")
        if np.any((bi < 0) | (bi >= n) | (bj < 0) | (bj >= n) | (bi == bj)):
            raise ValueError(f"bonds must join two different discs of the {n}")
        if not np.all(np.isfinite(rest) & (rest > 0)):
            raise ValueError("bond rest lengths must be finite and > 0")
        lo, hi = np.minimum(bi, bj), np.maximum(bi, bj)
        gi, gj = self.graph()
        self.set_graph(np.concatenate([gi, lo]), np.concatenate([gj, hi]))
        missing = st.mark_bonds(self.row_ptr, self.pair_j, lo, hi, rest, self.bond, self.L0)
        if missing:
            raise ValueError(f"{missing} bond(s) join discs farther apart than the "
                             f"neighbour cutoff d_ij + {self.skin} d")

    def graph(self):
        """The bond graph, every pair ever bonded (intact or broken), as ``(i, j)``
        arrays, i < j, sorted."""
        n = self.graph_ptr.size - 1
        return np.repeat(np.arange(n), np.diff(self.graph_ptr)), self.graph_j.copy()

    def set_graph(self, gi, gj):
        """Replace the bond graph by the pairs ``(gi, gj)``, i < j, and reorder the rows
        (graph pairs first) with their per-pair state."""
        n = self.graph_ptr.size - 1
        key = np.unique(np.asarray(gi, np.int64) * n + np.asarray(gj, np.int64))
        counts = np.bincount(key // n, minlength=n)
        self.graph_ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.graph_j = (key % n).astype(np.int64)
        order = np.empty(self.n_pairs, np.int64)
        nb.partition_rows(self.row_ptr, self.pair_j, self.graph_ptr, self.graph_j, order)
        for name in ("xi", "bond", "L0"):
            view = getattr(self, name)
            view[:] = view[order]
        self.t_ptr, self.t_pair = nb.transpose_pairs(n, self.row_ptr, self.pair_j, self.blocks)
        self.index_pairs()

    def index_pairs(self):
        """Index the listed pairs for the force kernel (``neighbours.index_pairs``;
        ``bond_index``, a ``kernels.state.PairIndex``, with the buffer of the graph pairs
        its bond loop leaves to the pair law). It depends on the bond graph and
        the listed pairs, not on the bond flags: called by every method that changes the
        graph or the list."""
        bond_i, bond_j, bond_p, bond_blk, other_i, other_p, other_blk = nb.index_pairs(
            self.row_ptr, self.pair_j, self.graph_ptr, self.graph_j, self.blocks)
        self.bond_index = ks.PairIndex(
            bond_i=bond_i, bond_j=bond_j, bond_p=bond_p, bond_blk=bond_blk, other_i=other_i,
            other_p=other_p, other_blk=other_blk, deferred=np.empty(bond_i.size, np.int64))
        self._group = None

    def group(self):
        """The list as the kernels take it (``kernels.state.Pairs``), built once per list
        build or change of the bond graph (the arrays behind it change then)."""
        if self._group is None:
            self._group = ks.Pairs(
                blocks=self.blocks, row_ptr=self.row_ptr, pair_j=self.pair_j, xi=self.xi,
                bond=self.bond, L0=self.L0, pfx=self.pfx, pfy=self.pfy, ptq_j=self.ptq_j,
                crit_n=self.crit_n, crit_t=self.crit_t, t_ptr=self.t_ptr, t_pair=self.t_pair,
                x_ref=self.x_ref, y_ref=self.y_ref, index=self.bond_index)
        return self._group

    def bonds(self):
        """Intact bonds as ``(i, j, L0)`` arrays."""
        return st.intact_bonds(self.row_ptr, self.pair_j, self.bond, self.L0)

    def springs(self):
        """Tangential springs of the listed pairs that carry one, bonds and contacts, as
        ``(i, j, xi)`` arrays (xi [d] along t = z x n, n from j to i)."""
        keep = self.xi != 0.0
        return pair_indices(self)[keep], self.pair_j[keep].copy(), self.xi[keep].copy()

    def set_springs(self, si, sj, xi):
        """Give the listed pairs (si[k], sj[k]) the tangential springs ``xi[k]`` [d] (the
        pairs as ``springs`` returns them: i < j in the list's order)."""
        n = self.row_ptr.size - 1
        key = pair_indices(self) * n + self.pair_j
        order = np.argsort(key)
        want = np.asarray(si, np.int64) * n + np.asarray(sj, np.int64)
        pos = np.searchsorted(key, want, sorter=order)
        if want.size and (np.any(pos >= key.size)
                          or np.any(key[order[np.minimum(pos, key.size - 1)]] != want)):
            raise ValueError("a pair with a tangential spring is not in the neighbour list")
        self.xi[order[pos]] = xi


@dataclass
class BreakLog:
    """Broken bonds in the order they broke: time [sqrt(m/k_n)], pair (i, j), the two
    terms of paper eq. 1, ``-F_n/F0_n`` and ``|F_t|/F0_t`` [1], at the moment of breaking,
    where (the pair's midpoint [d]) and at what stretch ``|r_ij| - L0`` [d]."""

    t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ij: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    crit: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    pos: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    stretch: np.ndarray = field(default_factory=lambda: np.zeros(0))
    count: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))

    def reserve(self, capacity):
        k = int(self.count[0])
        if capacity <= self.t.size:
            return
        grown = {"t": np.zeros(capacity), "ij": np.zeros((capacity, 2), np.int64),
                 "crit": np.zeros((capacity, 2)), "pos": np.zeros((capacity, 2)),
                 "stretch": np.zeros(capacity)}
        for name, arr in grown.items():
            arr[:k] = getattr(self, name)[:k]
            setattr(self, name, arr)

    @property
    def n(self):
        return int(self.count[0])

    def group(self):
        """The log as the kernels take it (``kernels.state.Breaks``)."""
        return ks.Breaks(t=self.t, ij=self.ij, crit=self.crit, pos=self.pos,
                         stretch=self.stretch, count=self.count)

    def records(self):
        k = self.n
        return self.t[:k], self.ij[:k], self.crit[:k]

    def sites(self):
        """Where each bond broke (midpoint [d], (n, 2)) and its stretch [d]."""
        k = self.n
        return self.pos[:k], self.stretch[:k]


#: overlap limit of a run whose bodies meet at speed V, in units of V sqrt(m/k_n) [d]: two
#: discs meeting head-on at V overlap by up to ~0.7 V sqrt(m/k_n), and the discs of a
#: particle pressed by the impact by up to ~1.4 V sqrt(m/k_n) (measured in a collision at
#: V = 0.08, N = 500, b = 0.3 D: 0.10-0.11 d); beyond 2.5 V the overlap is a blow-up
OVERLAP_PER_SPEED = 2.5


def overlap_limit(V):
    """Overlap [d] beyond which a run whose bodies meet at relative speed ``V``
    [d sqrt(k_n/m)] is a blow-up: ``OVERLAP_LIMIT``, or ``OVERLAP_PER_SPEED V`` d at speeds
    where the impact itself presses discs that deep (V > 0.04; unit m = k_n = 1)."""
    return max(OVERLAP_LIMIT, OVERLAP_PER_SPEED * V)




def _check_discs(discs):
    """Refuse a state the kernels cannot start from (a NaN position would index the cell
    grid out of bounds): every position, velocity and spin finite, every size > 0."""
    for name in ("x", "y", "vx", "vy", "w", "d", "m"):
        v = getattr(discs, name)
        bad = ~np.isfinite(v) if name not in ("d", "m") else ~(np.isfinite(v) & (v > 0))
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{int(bad.sum())} disc(s) with {name} "
                             f"{'not finite' if name not in ('d', 'm') else 'not finite and > 0'}"
                             f" (the first: disc {k}, {name} = {v[k]})")


class Simulation:
    """Velocity-Verlet DEM of discs with contacts and breakable bonds.

    Parameters: ``discs`` (modified in place as the run goes), ``law`` (ContactLaw),
    ``dt`` [sqrt(m/k_n)], ``box`` (``kernels.geometry``: ``open_space()`` by default,
    ``circular_wall`` or ``lees_edwards``), ``skin`` [d] of the neighbour list, ``bonds``
    ``(i, j, L0)`` arrays or None,
    ``overlap_limit`` [d]: an overlap beyond it is a blow-up, ``speed_limit``
    [d sqrt(k_n/m)]: a disc faster than it is a blow-up (default 0.05 d per step).
    ``springs``: ``(i, j, xi)`` tangential springs to start from (``PairList.springs`` of
    an earlier run of the same discs), e.g. to continue from a prepared state without
    releasing its friction; ``restart``: a dict from ``checkpoint()`` to continue a run
    exactly where it was (forces, tangential springs, time, break log); the discs and
    bonds must be the checkpoint's.
    """

    def __init__(self, discs, law=ContactLaw(), dt=PRODUCTION_DT, box=None, skin=0.3, bonds=None,
                 overlap_limit=OVERLAP_LIMIT, speed_limit=None, springs=None, restart=None):
        if not dt > 0:
            raise ValueError(f"time step dt must be > 0, got {dt}")
        _check_discs(discs)
        self.discs = discs
        self.law = law
        self.dt = float(dt)
        self.box = open_space() if box is None else np.asarray(box, np.float64)
        self.rad = 0.5 * discs.d
        self.inv_m = 1.0 / discs.m
        self.inv_inertia = 1.0 / discs.inertia
        self.t = 0.0
        self.steps = 0
        self.kernel_law = law.kernel_law()
        n = discs.n
        self.fx, self.fy, self.tq = np.zeros(n), np.zeros(n), np.zeros(n)
        #: pair virial sum r_ij,a f_ij,b [k_n d^2] of the last force evaluation (xx, xy, yx, yy)
        self.virial = np.zeros(4)
        #: energy [k_n d^2] taken out since t = 0, accumulated step by step from the pair
        #: forces (``LEDGER``): normal dashpots, tangential dashpots, Coulomb sliding, and
        #: released by broken bonds
        self.ledger = np.zeros(len(LEDGER))
        self.kernel_discs = ks.Discs(kin=discs.kin, fx=self.fx, fy=self.fy, tq=self.tq,
                                     inv_m=self.inv_m, inv_inertia=self.inv_inertia,
                                     rad=self.rad)
        self.limits = ks.Limits(
            half_skin=0.5 * skin, overlap_limit=float(overlap_limit),
            speed_limit=STEP_LIMIT / self.dt if speed_limit is None else float(speed_limit))
        self.tallies = ks.Tallies(virial=self.virial, ledger=self.ledger)
        self.pairs = PairList(skin, self.box)
        self.pairs.build(discs.x, discs.y, self.rad)
        if bonds is not None:
            self.pairs.set_bonds(*bonds)
        if springs is not None:
            self.pairs.set_springs(*springs)
        self.breaks = BreakLog()
        self.breaks.reserve(max(1, self.pairs.n_intact()))
        self.n_bonds_initial = self.pairs.n_intact()
        start_kinematics(discs.kin, self.rad)
        if restart is None:
            # forces at t = 0, with the current velocities as the dashpots' velocities
            self._finish(apply_kick=False)
        else:
            self._restore(restart)
            # a saved state lies between steps: a kick followed its forces, unless at t = 0
            self.kick_dt = self.dt if self.steps > 0 else 0.0

    def kernel_state(self):
        """The engine's state as the step kernels take it (``kernels.state.Engine``):
        each group built once (the pairs' again after a list build), passed by name."""
        return ks.Engine(discs=self.kernel_discs, pairs=self.pairs.group(),
                         breaks=self.breaks.group(), law=self.kernel_law, box=self.box,
                         limits=self.limits, tallies=self.tallies)

    def _finish(self, apply_kick=True):
        """Forces at the current (drifted) positions and, unless this is the force
        evaluation at the start, the half kick that completes the step (``kick_dt``: the
        step of that kick, 0 without one; the spins have moved by ``kick_dt tq / 2I``
        since the forces, which a diagnostic of those forces undoes)."""
        kick_dt = self.dt if apply_kick else 0.0
        self.kick_dt = kick_dt
        engine = self.kernel_state()
        n_deep = st.evaluate_forces(self.t, engine, self.dt, kick_dt)
        gather_kick_drift(engine.discs, engine.pairs, engine.box, kick_dt, drift=False,
                          limits=engine.limits)
        self._check(st.DEEP_OVERLAP if n_deep > 0 else st.OK)

    def _check(self, status):
        if status == st.DEEP_OVERLAP:
            worst = self.max_overlap()
            raise BlowUpError(f"t = {self.t:.6g}: overlap {worst:.4g} d exceeds the limit "
                              f"{self.limits.overlap_limit} d (time step too long or speeds "
                              "too high)")
        if status == st.BAD_STATE:
            s = self.discs
            bad = ~np.isfinite(s.x + s.y + s.vx + s.vy + s.w)
            fast = np.hypot(s.vx, s.vy) > self.limits.speed_limit
            raise BlowUpError(f"t = {self.t:.6g}: {bad.sum()} disc(s) with non-finite state, "
                              f"{fast.sum()} faster than {self.limits.speed_limit:.4g} d/time "
                              "unit")

    def max_overlap(self):
        """Largest overlap of any listed pair (bonded or not) now [d]."""
        return max_overlap(self.discs.x, self.discs.y, self.rad, self.pairs.row_ptr,
                           self.pairs.pair_j, self.box)

    def refresh(self):
        """Rebuild the list and recompute the forces after the caller moved discs by hand
        (tangential springs and bonds are kept)."""
        s = self.discs
        self.pairs.build(s.x, s.y, self.rad)
        start_kinematics(s.kin, self.rad)
        self._finish(apply_kick=False)

    def checkpoint(self):
        """Everything beyond the discs and bonds that a restart needs, as plain arrays:
        forces, the tangential springs of the listed pairs, time, steps, box, break log."""
        t, ij, crit = self.breaks.records()
        pos, stretch = self.breaks.sites()
        pair_i, pair_j, pair_xi = self.pairs.springs()
        graph_i, graph_j = self.pairs.graph()
        return {"fx": self.fx.copy(), "fy": self.fy.copy(), "tq": self.tq.copy(),
                "pair_i": pair_i, "pair_j": pair_j, "pair_xi": pair_xi,
                "graph_i": graph_i, "graph_j": graph_j,
                "t": self.t, "steps": self.steps,
                "box": self.box.copy(), "virial": self.virial.copy(),
                "ledger": self.ledger.copy(),
                "n_bonds_initial": self.n_bonds_initial,
                "break_t": t.copy(), "break_ij": ij.copy(), "break_crit": crit.copy(),
                "break_pos": pos.copy(), "break_stretch": stretch.copy()}

    def _restore(self, c):
        self.fx[:], self.fy[:], self.tq[:] = c["fx"], c["fy"], c["tq"]
        self.box[:] = c["box"]
        self.virial[:] = c["virial"]
        self.ledger[:] = c["ledger"]
        self.t, self.steps = float(c["t"]), int(c["steps"])
        self.n_bonds_initial = int(c["n_bonds_initial"])
        self.pairs.set_graph(c["graph_i"], c["graph_j"])  # broken bonds keep their place
        self.pairs.set_springs(c["pair_i"], c["pair_j"], c["pair_xi"])
        k = len(c["break_t"])
        self.breaks.reserve(max(k + self.pairs.n_intact(), 1))
        self.breaks.t[:k], self.breaks.ij[:k], self.breaks.crit[:k] = (
            c["break_t"], c["break_ij"], c["break_crit"])
        self.breaks.pos[:k], self.breaks.stretch[:k] = c["break_pos"], c["break_stretch"]
        self.breaks.count[0] = k

    def run(self, n_steps):
        """Advance ``n_steps`` steps of length ``dt``."""
        s = self.discs
        done = 0
        while done < n_steps:
            k, status = st.advance(n_steps - done, self.steps, self.kernel_state(), self.dt)
            if k > 0:
                self.kick_dt = self.dt  # the closing half kick of a step followed its forces
            done += k
            self.steps += k
            self.t = self.steps * self.dt
            if status == st.REBUILD:
                self.pairs.build(s.x, s.y, self.rad)
                done += 1
                self.steps += 1
                self.t = self.steps * self.dt
                self._finish()
            else:
                self._check(status)


def pair_indices(pairs):
    """Row index i of every listed pair (the j are ``pairs.pair_j``)."""
    return np.repeat(np.arange(pairs.row_ptr.size - 1), np.diff(pairs.row_ptr))

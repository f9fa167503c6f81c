"""The crushable-particle factory: placement -> inflation and relaxation -> bonds.

A crushable particle of ``N`` constituents (N/2 of diameter d, N/2 of 1.4 d) fills a circle
of diameter ``D = d sqrt((1 + 1.4^2) N / (2 phi))``, which makes the discs' area fraction
exactly ``phi``. The three steps are separate so that a pipeline can cache each:

1. ``place``: centres uniformly at random inside the circle (seeded numpy Generator);
2. ``relax``: staged inflation from a fraction of full size, each stage relaxed by FIRE
   inside a rigid circular wall of diameter D, until the largest overlap (pairs and wall)
   is at most ``1e-6 d``; a packing that cannot get there raises ``PackingError``;
3. ``detect_bonds``: bonds between all pairs with ``|r_ij| <= (1 + u) d_ij``, rest length
   the distance at creation.
"""

import sys
import time
from dataclasses import dataclass

import numpy as np

from .engine import Discs, PairList
from .kernels.forces import gather_forces, max_overlap, pair_forces, wall_forces
from .kernels.geometry import (
    CENTRE_X,
    CENTRE_Y,
    CIRCULAR_WALL,
    KIND,
    LEES_EDWARDS,
    LX,
    LY,
    RADIUS,
    circular_wall,
    open_space,
)
from .kernels.integrate import max_displacement_count
from .kernels.state import KIN_X, KIN_Y, Tallies
from .kernels.state import Discs as KernelDiscs
from .minimize import FireParams, fire_init, fire_step
from .params import D_SMALL, SIZE_RATIO, ContactLaw, disc_mass
from .plan import PACK_MIN_N, particle_diameter
from .schema import schema_bounds, schema_default

OVERLAP_TOL = 1e-6  #: largest overlap of a relaxed packing [d]
WALL_STIFFNESS = 1.0  #: stiffness of the circular wall the factory packs in [k_n]


class PackingError(RuntimeError):
    """The packing could not be relaxed to the overlap tolerance."""



def check_n_phi(n, phi):
    if int(n) != n or n < PACK_MIN_N or n % 2:
        raise ValueError(f"N must be an even integer >= {PACK_MIN_N} (N/2 discs of each size; "
                         f"the factory relaxes no smaller particle), got {n}")
    from .config import memory_error

    error = memory_error(int(n), f"a particle of N = {int(n)}")
    if error:
        raise ValueError(error)
    lo, hi = schema_bounds("packing", "phi")
    if not lo < phi < hi:
        raise ValueError(f"phi must lie in ({lo:g}, {hi:g}) (the schema's packing.phi), got "
                         f"{phi}")


@dataclass
class Packing:
    """Disc centres ``x, y`` [d] (circle centred at the origin), diameters ``d`` [d],
    and the circle diameter ``D`` [d]."""

    x: np.ndarray
    y: np.ndarray
    d: np.ndarray
    D: float

    @property
    def n(self):
        return self.x.size

    @property
    def phi(self):
        return float(np.sum(self.d**2) / self.D**2)


def place(n, seed, phi=schema_default("packing", "phi")):
    """N/2 small and N/2 large discs with centres uniformly at random in the circle of
    diameter D, each centre within ``D/2 - d_i/2`` of the centre (overlaps allowed)."""
    check_n_phi(n, phi)
    rng = np.random.default_rng(seed)
    d = np.repeat([D_SMALL, SIZE_RATIO * D_SMALL], n // 2)
    rng.shuffle(d)
    big_d = particle_diameter(n, phi)
    reach = 0.5 * (big_d - d)
    rho = reach * np.sqrt(rng.random(n))
    theta = 2.0 * np.pi * rng.random(n)
    x, y = rho * np.cos(theta), rho * np.sin(theta)
    order = z_order(x, y, cell=SIZE_RATIO * D_SMALL)
    return Packing(x[order], y[order], d[order], float(big_d))


def z_order(x, y, cell):
    """Permutation that sorts points along a Morton (Z-order) curve of cells of size
    ``cell`` [d], so that discs near in space are near in memory (cache locality)."""
    ix = np.floor((x - x.min()) / cell).astype(np.uint64)
    iy = np.floor((y - y.min()) / cell).astype(np.uint64)
    key = np.zeros(x.size, dtype=np.uint64)
    for bit in range(21):
        key |= ((ix >> np.uint64(bit)) & np.uint64(1)) << np.uint64(2 * bit)
        key |= ((iy >> np.uint64(bit)) & np.uint64(1)) << np.uint64(2 * bit + 1)
    return np.argsort(key, kind="stable")


def _largest_overlap(pairs, x, y, rad, box, pair_box):
    pair = max_overlap(x, y, rad, pairs.row_ptr, pairs.pair_j, pair_box)
    if box[KIND] != CIRCULAR_WALL:
        return max(pair, 0.0)
    wall = np.max(np.hypot(x - box[CENTRE_X], y - box[CENTRE_Y]) + rad - box[RADIUS])
    return max(pair, wall, 0.0)


#: the static law of a relaxation: normal springs only (no dashpots, no friction), bonds'
#: thresholds irrelevant (a packing has no bonds)
SPRINGS_ONLY = ContactLaw(k_n=1.0, k_t=0.0, eta_n=0.0, eta_t=0.0, mu=0.0,
                          bond_dashpots=False).kernel_law()


def fire_relax(x, y, rad, box, tol, max_steps, skin=0.3, params=FireParams(), progress=None):
    """Minimise the elastic energy (normal springs, k_n = 1: ``SPRINGS_ONLY``) with FIRE
    (``crush.minimize``, parameters ``params``) until the largest overlap is at most
    ``tol`` [d]. ``box``: a circular wall (kind 1; pairs in open space, plus the wall) or a
    periodic box (kind 2 with zero offset; positions kept in [0, L)). Positions are
    updated in place. Returns ``(steps, largest overlap)``; raises PackingError after
    ``max_steps`` or on non-finite forces."""
    n = x.size
    m = disc_mass(2.0 * rad)
    periodic = box[KIND] == LEES_EDWARDS
    pair_box = box if periodic else open_space()
    state = Discs.make(x, y, 2.0 * rad, m=m)  # positions in kin rows, velocities zero
    kin = state.kin
    discs = KernelDiscs(kin=kin, fx=np.zeros(n), fy=np.zeros(n), tq=np.zeros(n),
                        inv_m=1.0 / m, inv_inertia=1.0 / state.inertia, rad=rad)
    tallies = Tallies(np.zeros(4), np.zeros(4))

    def wrap():
        if periodic:
            kin[:, KIN_X] %= box[LX]
            kin[:, KIN_Y] %= box[LY]

    def done(it, worst):
        wrap()
        x[:], y[:] = state.x, state.y
        return it, worst

    pairs = PairList(skin, pair_box)
    wrap()
    pairs.build(state.x, state.y, rad)
    fire = fire_init(n, params)
    worst = np.inf
    for it in range(max_steps):
        if max_displacement_count(state.x, state.y, pairs.x_ref, pairs.y_ref, 0.5 * skin):
            wrap()
            pairs.build(state.x, state.y, rad)
        # static forces: the velocities in kin stay zero and dt = 0 switches off the
        # contact averaging window
        pair_forces(discs, pairs.group(), SPRINGS_ONLY, pair_box, dt=0.0, hist_dt=0.0,
                    overlap_limit=np.inf, tallies=tallies)
        gather_forces(discs, pairs.group())
        if not periodic:
            wall_forces(discs, box)
        if it % 50 == 0:
            if not np.isfinite(discs.fx).all():
                raise PackingError("non-finite forces in the relaxation (coincident discs?)")
            worst = _largest_overlap(pairs, state.x, state.y, rad, box, pair_box)
            if progress is not None and it % 5000 == 0:
                progress(it, worst)
            if worst <= tol:
                return done(it, worst)
        fire_step(fire, kin, discs.fx, discs.fy, m, params)
    x[:], y[:] = state.x, state.y
    raise PackingError(f"FIRE did not bring the largest overlap below {tol:g} d within "
                       f"{max_steps} steps (reached {worst:.3g} d)")


#: default inflation schedule: diameters grow from 80 % to full size in 1 % steps. The
#: bond count of the result depends on the protocol (a packing at phi = 0.80 is below
#: jamming, and N_bond counts near-contacts left when the overlaps vanish): at N = 10^4,
#: 5 coarse stages from 50 % give N_bond/N = 1.66, a single stage 1.60, this schedule
#: 1.74, which also varies least with N (docs/model.md, "N_bond/N").
INFLATION_STAGES = tuple(np.round(np.linspace(0.8, 1.0, 21), 6))


def relax(placed: Packing, stages=INFLATION_STAGES, stage_tol=1e-3,
          tol=OVERLAP_TOL, max_steps=400_000, verbose=False):
    """Inflate the discs through ``stages`` (fractions of full diameter), relaxing each
    stage inside the wall (to ``stage_tol``, the last to ``tol`` [d]). Returns the relaxed
    Packing and a dict of diagnostics (steps per stage, largest overlap, wall time)."""
    x, y = placed.x.copy(), placed.y.copy()
    box = circular_wall(0.0, 0.0, 0.5 * placed.D, WALL_STIFFNESS)
    started = time.perf_counter()
    steps = []

    def report(it, worst):
        if verbose:
            print(f"  FIRE step {it}: largest overlap {worst:.3g} d", file=sys.stderr)

    worst = np.inf
    for k, s in enumerate(stages):
        rad = 0.5 * s * placed.d
        final = k == len(stages) - 1
        it, worst = fire_relax(x, y, rad, box, tol if final else stage_tol, max_steps,
                               progress=report)
        steps.append(it)
        if verbose:
            print(f"inflation stage {s:.2f}: {it} FIRE steps, largest overlap {worst:.3g} d",
                  file=sys.stderr)
    info = {"fire_steps": np.array(steps), "stages": np.array(stages, float),
            "max_overlap": float(worst), "wall_time_s": time.perf_counter() - started}
    return Packing(x, y, placed.d.copy(), placed.D), info


#: how a bond's rest length is set: the distance at creation (a fresh particle is force
#: free) or the contact distance d_ij (every bond with a gap starts stretched)
REST_LENGTHS = ("created", "contact")


def detect_bonds(packing: Packing, u=schema_default("packing", "u"),
                 rest_length=schema_default("packing", "rest_length")):
    """Bonds between every pair with ``|r_ij| <= (1 + u) d_ij``: arrays ``(i, j, L0)``
    with ``i < j`` and the rest length ``L0`` [d]: ``|r_ij|`` at creation, or ``d_ij``
    (``rest_length="contact"``)."""
    if not u >= 0:
        raise ValueError(f"bond factor u must be >= 0, got {u}")
    if rest_length not in REST_LENGTHS:
        raise ValueError(f"rest_length must be one of {REST_LENGTHS}, got {rest_length!r}")
    rad = 0.5 * packing.d
    pairs = PairList(max(0.1, 1.5 * u * SIZE_RATIO), open_space())
    pairs.build(packing.x, packing.y, rad)
    i = np.repeat(np.arange(packing.n), np.diff(pairs.row_ptr))
    j = pairs.pair_j.copy()
    r = np.hypot(packing.x[i] - packing.x[j], packing.y[i] - packing.y[j])
    d_ij = rad[i] + rad[j]
    keep = r <= (1.0 + u) * d_ij
    return i[keep], j[keep], (r if rest_length == "created" else d_ij)[keep]


def bonded_particle(n, seed, phi=schema_default("packing", "phi"), u=schema_default("packing", "u"),
                    verbose=False, rest_length=schema_default("packing", "rest_length")):
    """The whole factory for one crushable particle: ``place``, ``relax``, ``detect_bonds``.
    Returns ``(packing, (bi, bj, L0), relax_info)``; raises PackingError like ``relax``."""
    relaxed, info = relax(place(n, seed, phi), verbose=verbose)
    return relaxed, detect_bonds(relaxed, u, rest_length), info


def bonds_per_disc_by_layer(packing: Packing, bi, bj, layer=None):
    """N_bond/N over all discs, over the outer layer (centres within ``layer`` [d] of the
    wall, default 1.4 d) and over the interior. Each bond counts half for each disc."""
    layer = SIZE_RATIO * D_SMALL if layer is None else layer
    count = np.bincount(bi, minlength=packing.n) + np.bincount(bj, minlength=packing.n)
    outer = np.hypot(packing.x, packing.y) > 0.5 * packing.D - layer
    half = 0.5 * count
    return (float(half.sum() / packing.n), float(half[outer].mean()),
            float(half[~outer].mean()) if (~outer).any() else float("nan"))

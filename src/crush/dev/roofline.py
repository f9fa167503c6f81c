"""Roofline limits for the engine's two per-step kernels: one core's measured memory
bandwidth and peak flop rate, and the bytes and flops each kernel needs per disc.

Counting rule (the counts below were read off ``kernels/forces.py`` ``pair_forces``,
``pair_frame``, ``bond_law`` and ``pair_force`` and ``kernels/integrate.py``
``gather_kick_drift`` and ``_kick_drift_one``; they must follow those kernels when they
change):

* bytes: the compulsory memory traffic of one pass, every array element the pass touches
  counted once at its width, twice if it is both read and written (a buffer written by
  one loop and read by the next counts twice); a disc's own data (its ``kin`` row, (N, 8)
  float64 = 64 B, radius, forces) counted once per disc, the neighbour j's data assumed
  to be in the cache (the discs are spatially ordered, so j's row came in for a nearby
  i). Write-allocate reads are not counted, as in STREAM's own count of the triad that
  measures the bandwidth. The time these bytes need at the DRAM bandwidth is an upper
  bound for a working set that fits in the caches.
* flops: additions, subtractions, multiplications, divisions, square roots and floors,
  one each (a fused multiply-add is two; a division or square root costs several cycles,
  so the compute bound is optimistic where they are frequent); comparisons, abs,
  negations folded into a multiply-add and integer work are not counted; a loop-invariant
  subexpression (``0.5 * dt``) is counted once per pass, i.e. not at all per disc.
  A pair's flops depend on the path it takes: an intact bond that holds is computed and
  deposited in the bond loop; the other pairs of the bond graph (broken bonds) are
  deferred to the pair loop, where all other pairs take ``pair_force``'s branches:
  touching contact (the elastic path, the Coulomb cap not taken), near (listed, not
  touching, but within the reach of the step window, ``d_ij + (|v_x| + |v_y|) dt/2``) or
  far (beyond it: rejected after the distance test, in the loop itself).

Pair forces per disc: ``kin`` row 64 B, ``rad`` 8 B, ``fx, fy, tq`` 24 B written. Per
listed pair of the bond graph, the bond loop: ``bond_i, bond_j, bond_p`` (uint32) 12 B,
``bond`` 1 B, ``L0`` 8 B read, ``xi`` read and written 16 B (nothing else leaves the loop
for an intact bond that holds: its force goes to the discs); a graph pair deferred to the
pair loop writes and reads its index in ``deferred`` (16 B). Per other pair:
``other_i, other_p`` 8 B, ``pair_j`` 8 B, ``bond`` 1 B, ``xi`` read and written 16 B,
``L0`` 8 B (fetched with its cache line); a pair whose j lies in a later block also
writes ``pfx, pfy, ptq_j`` (24 B).
Integration (``gather_kick_drift`` with the next drift) per disc: ``t_ptr`` 8 B, ``fx, fy,
tq`` read and written 48 B (and once more, 48 B, for a disc that receives cross-block
terms: the gather is a pass of its own), ``inv_m, inv_inertia`` 16 B, the ``kin`` row (the state:
positions, velocities, spin, and what the force kernel reads) read and written 128 B,
``x_ref, y_ref`` 16 B, ``rad`` 8 B; per cross-block pair gathered: ``t_pair`` 8 B and
``pfx, pfy, ptq_j`` 24 B.
"""

import glob
import time

import numpy as np
from numba import njit

from ..kernels.forces import INTACT
from ..kernels.geometry import KIND, LEES_EDWARDS, min_image_array

#: flops per intact bond that holds, in the bond loop: separation and relative
#: velocities, distance, ``pair_frame``, ``bond_law``, the force components and dashpot
#: powers (53), then dashpot sums, virial, torques, sums onto i and j (22)
BOND_FLOPS = 75
#: flops per other pair by the branch it takes (``pair_force`` plus the loop's
#: separation, relative velocities, torques, virial and sums); far pairs stop at the
#: distance test and the spring they release
OTHER_PAIR_FLOPS = {"touching": 81, "near": 58, "far": 13}
#: flops per pair of the Lees-Edwards minimum image (``geometry.min_image_le``) for a pair
#: nearer than 0.49 of a period both ways, as nearly all are: the two bounds of the test and
#: the zero shift of x and of the velocity (no division, no shift arithmetic)
LE_IMAGE_FLOPS = 5
PAIR_DISC_BYTES = 96  #: pair forces, per disc [B]
BOND_BYTES = 37  #: pair forces, per listed pair of the bond graph (bond loop) [B]
DEFERRED_BYTES = 16  #: pair forces, per graph pair deferred to the pair loop [B]
OTHER_PAIR_BYTES = 41  #: pair forces, per other pair (deferred ones too) [B]
CROSS_PAIR_BYTES = 24  #: pair forces, per pair whose j is in a later block [B]

#: flops per disc of the gather, closing half kick and next drift
INTEGRATION_FLOPS = 38
#: flops per disc of the Lees-Edwards wrap and image of the displacement check, for a disc
#: well inside the cell that moved less than half a period since the list was built: the
#: wrap's bound and zero shift (``periods_below``), the two bounds of the image test
LE_INTEGRATION_FLOPS = 5
GATHER_FLOPS = 3  #: per cross-block pair gathered onto its disc j
INTEGRATION_DISC_BYTES = 224  #: integration, per disc [B]
GATHER_BYTES = 32  #: integration, per cross-block pair gathered [B]
RECEIVER_BYTES = 48  #: integration, per disc that receives cross-block terms [B]

FMA_CHAIN_FLOPS = 2 * 8 * 16 + 14  #: flops per element of ``_fma_chains``


def pair_census(sim):
    """Listed pairs of ``sim`` per disc, by the path they take in ``pair_forces`` now:
    dict of ``pairs``, ``graph`` (pairs of the bond graph: the bond loop), ``bonded``
    (intact bonds), ``touching``, ``near`` and ``far`` (the other pairs by the branch of
    ``pair_force``; broken bonds among them), ``cross`` (j in a later block) and
    ``receivers`` (discs with cross-block terms to gather).
    Touching is judged by the overlap at the current positions (``pair_force`` looks at
    both ends of the step)."""
    from ..engine import pair_indices

    p, s, n = sim.pairs, sim.discs, sim.discs.n
    i, j = pair_indices(p), p.pair_j
    dx, dy = min_image_array(s.x[i] - s.x[j], s.y[i] - s.y[j], sim.box)
    r2 = dx * dx + dy * dy
    d_ij = sim.rad[i] + sim.rad[j]
    bonded = p.bond == INTACT
    reach = d_ij + 0.5 * sim.dt * (np.abs(s.vx[i] - s.vx[j]) + np.abs(s.vy[i] - s.vy[j]))
    far = ~bonded & (r2 > reach * reach)
    touching = ~bonded & (r2 < d_ij * d_ij)
    block_end = p.blocks[np.searchsorted(p.blocks, i, side="right")]
    counts = {"pairs": i.size, "graph": p.bond_index.bond_i.size, "bonded": bonded.sum(),
              "touching": touching.sum(), "near": (~bonded & ~far & ~touching).sum(),
              "far": far.sum(), "cross": np.count_nonzero(j >= block_end),
              "receivers": np.count_nonzero(np.diff(p.t_ptr))}
    return {k: float(v) / n for k, v in counts.items()}


def kernel_traffic(sim):
    """Bytes and flops per disc per step of the pair forces and of the integration pass
    at ``sim``'s current state (module docstring), as ``{name: (bytes, flops)}``."""
    c = pair_census(sim)
    sheared = sim.box[KIND] == LEES_EDWARDS
    others = c["pairs"] - c["bonded"]
    pair_flops = ((BOND_FLOPS + sheared * LE_IMAGE_FLOPS) * c["bonded"]
                  + sum(OTHER_PAIR_FLOPS[k] * c[k] for k in OTHER_PAIR_FLOPS)
                  + sheared * LE_IMAGE_FLOPS * (c["touching"] + c["near"]))
    pair_bytes = (PAIR_DISC_BYTES + BOND_BYTES * c["graph"]
                  + DEFERRED_BYTES * (c["graph"] - c["bonded"]) + OTHER_PAIR_BYTES * others
                  + CROSS_PAIR_BYTES * c["cross"])
    integ_flops = (INTEGRATION_FLOPS + sheared * LE_INTEGRATION_FLOPS
                   + GATHER_FLOPS * c["cross"])
    integ_bytes = (INTEGRATION_DISC_BYTES + GATHER_BYTES * c["cross"]
                   + RECEIVER_BYTES * c["receivers"])
    return {"pair forces": (pair_bytes, pair_flops), "integration": (integ_bytes, integ_flops)}


def working_set_bytes(sim):
    """Bytes of the arrays a step of ``sim`` touches (the discs' ``kin`` rows, forces and
    constants, the list and its per-pair state): compare with the caches to judge the
    memory bound."""
    s, p = sim.discs, sim.pairs
    arrays = (s.kin, sim.fx, sim.fy, sim.tq, sim.inv_m, sim.inv_inertia, sim.rad, p.x_ref,
              p.y_ref, p.t_ptr, p.t_pair, p.pair_j, p.xi, p.bond, p.L0, p.pfx, p.pfy, p.ptq_j,
              *p.bond_index)
    return sum(a.nbytes for a in arrays)


@njit(cache=True)
def _triad(a, b, c, s):
    """STREAM triad a = b + s c (one thread)."""
    for i in range(a.size):
        a[i] = b[i] + s * c[i]


def _cache_bytes():
    """Size of the largest cache of CPU 0 [B] as Linux reports it (64 MiB if it does not)."""
    sizes = []
    for path in glob.glob("/sys/devices/system/cpu/cpu0/cache/index*/size"):
        with open(path) as fh:
            text = fh.read().strip()
        scale = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}.get(text[-1:], 1)
        digits = text.rstrip("KMG")
        if digits.isdigit():
            sizes.append(int(digits) * scale)
    return max(sizes, default=64 << 20)


def memory_bandwidth(repeats=3):
    """One thread's memory bandwidth [B/s]: the best of ``repeats`` STREAM triads (24 B per
    element) over three arrays that together hold twice the largest cache (at least
    384 MiB, at most 1 GiB: a virtual machine may report its host's whole cache, and
    touching the pages is slow there). Returns ``(bandwidth, bytes of the three arrays)``."""
    total = min(max(2 * _cache_bytes(), 384 << 20), 1 << 30)
    n = total // 24
    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    _triad(a, b, c, 3.0)  # compiled, pages touched
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        _triad(a, b, c, 3.0)
        best = min(best, time.perf_counter() - t0)
    return 24 * n / best, 24 * n


@njit(cache=True, fastmath={"contract"})
def _fma_chains(y, a, b, reps):
    """``reps`` sweeps over ``y`` (small: it stays in L1); per element eight independent
    chains of 16 multiply-adds, vectorised across elements by LLVM."""
    for _ in range(reps):
        for k in range(y.size):
            v0 = y[k]
            v1 = v0 + 1.0
            v2 = v0 + 2.0
            v3 = v0 + 3.0
            v4 = v0 + 4.0
            v5 = v0 + 5.0
            v6 = v0 + 6.0
            v7 = v0 + 7.0
            for _ in range(16):
                v0 = v0 * a + b
                v1 = v1 * a + b
                v2 = v2 * a + b
                v3 = v3 * a + b
                v4 = v4 * a + b
                v5 = v5 * a + b
                v6 = v6 * a + b
                v7 = v7 * a + b
            y[k] = ((v0 + v1) + (v2 + v3)) + ((v4 + v5) + (v6 + v7))


def peak_flops(seconds=0.1, repeats=3):
    """One thread's double-precision peak as compiled numba code reaches it [flop/s]: the
    best of ``repeats`` runs of ``_fma_chains`` of about ``seconds`` each."""
    y = np.ones(256)
    _fma_chains(y, 1.0 - 1e-9, 1e-9, 1)
    reps = 1
    while True:  # grow the run until it lasts long enough to time
        t0 = time.perf_counter()
        _fma_chains(y, 1.0 - 1e-9, 1e-9, reps)
        took = time.perf_counter() - t0
        if took > 0.01:
            break
        reps *= 4
    reps = max(1, int(reps * seconds / took))
    best = np.inf
    for _ in range(repeats):
        y[:] = 1.0
        t0 = time.perf_counter()
        _fma_chains(y, 1.0 - 1e-9, 1e-9, reps)
        best = min(best, time.perf_counter() - t0)
    return FMA_CHAIN_FLOPS * y.size * reps / best

"""Cell list + Verlet list (half list in CSR form), O(N).

Pairs are stored once, ``i < j``, row ``i`` of a CSR structure:
``pair_j[row_ptr[i]:row_ptr[i+1]]``. A pair is listed while
``|r_ij| < (d_i + d_j)/2 + skin``. Each row holds first the pairs of the bond graph (the
pairs ever bonded, given as a CSR ``graph_ptr, graph_j`` with sorted rows; intact or
broken), then the others, each part sorted by j. ``index_pairs`` lists them again in the
force kernel's order (the graph's pairs for its bond loop, then the others), so
the order of every sum depends on the bond graph and the positions only, never on when the
list was built. The caller
owns the buffers: ``count_pairs`` reports how many pairs there are, the caller grows
``pair_j`` if needed and then ``fill_pairs`` writes them; nothing is ever dropped.
Per-pair state (tangential spring, bond) survives a rebuild through ``carry_pair_state``.
"""

import numpy as np
from numba import njit, prange

from . import prange_only
from .forces import INTACT
from .geometry import KIND, LEES_EDWARDS, LX, LY, OFFSET, min_image


@njit(cache=True)
def bin_particles(x, y, box, cell_min, max_cells):
    """Counting-sort the discs into square-ish cells no smaller than ``cell_min`` [d].

    Open space and the circular wall use the bounding box of the discs, with the cell size
    grown if the grid would exceed ``max_cells``; Lees-Edwards uses the periodic box
    (positions must lie in [0, L)). Returns ``(cell_start, cell_items, grid)`` where
    ``grid = [x0, y0, cell_w, cell_h, nx, ny]`` and cell ``c = cx + nx*cy`` holds
    ``cell_items[cell_start[c]:cell_start[c+1]]``.
    """
    n = x.size
    if box[KIND] == LEES_EDWARDS:
        x0, y0 = 0.0, 0.0
        nx = max(1, int(box[LX] / cell_min))
        ny = max(1, int(box[LY] / cell_min))
        cw, ch = box[LX] / nx, box[LY] / ny
    else:
        x0, y0 = x.min(), y.min()
        w = max(x.max() - x0, cell_min)
        h = max(y.max() - y0, cell_min)
        c = cell_min
        if (w / c) * (h / c) > max_cells:
            c = np.sqrt(w * h / max_cells)
        nx = max(1, int(w / c))
        ny = max(1, int(h / c))
        cw, ch = w / nx * (1 + 1e-12), h / ny * (1 + 1e-12)
    cell_of = np.empty(n, dtype=np.int64)
    counts = np.zeros(nx * ny + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int((x[i] - x0) / cw), nx - 1)
        cy = min(int((y[i] - y0) / ch), ny - 1)
        cell_of[i] = cx + nx * cy
        counts[cell_of[i] + 1] += 1
    cell_start = np.cumsum(counts)
    fill = cell_start[:-1].copy()
    cell_items = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell_of[i]
        cell_items[fill[c]] = i
        fill[c] += 1
    grid = np.array([x0, y0, cw, ch, float(nx), float(ny)])
    return cell_start, cell_items, grid


@njit(inline="always", cache=True)
def _stencil(xi, yi, grid, box, out):
    """Write the distinct cells that can hold a neighbour of (xi, yi) into ``out``."""
    nx, ny = int(grid[4]), int(grid[5])
    cx = min(int((xi - grid[0]) / grid[2]), nx - 1)
    cy = min(int((yi - grid[1]) / grid[3]), ny - 1)
    periodic = box[KIND] == LEES_EDWARDS
    m = 0
    for oy in range(-1, 2):
        ry = cy + oy
        wrapped = ry < 0 or ry >= ny
        if wrapped and not periodic:
            continue
        # across the sheared boundary the image row is shifted by the offset: widen by one
        half = 2 if (wrapped and periodic) else 1
        shift = 0
        if wrapped:
            sgn = 1.0 if ry < 0 else -1.0
            shift = int(np.floor(sgn * box[OFFSET] / grid[2]))
        ry = ry % ny
        for ox in range(-half, half + 1):
            rx = cx + ox + shift
            if rx < 0 or rx >= nx:
                if not periodic:
                    continue
                rx = rx % nx
            c = rx + nx * ry
            dup = False
            for q in range(m):
                if out[q] == c:
                    dup = True
            if not dup:
                out[m] = c
                m += 1
    return m


@njit(inline="always", cache=True)
def _listed(i, j, x, y, rad, skin, box):
    """Whether pair (i, j) belongs in the list: |r_ij| < d_ij + skin under the boundary."""
    dx, dy, _ = min_image(x[i] - x[j], y[i] - y[j], box)
    cut = rad[i] + rad[j] + skin
    return dx * dx + dy * dy < cut * cut


@njit(parallel=prange_only(), cache=True)
def count_pairs(x, y, rad, skin, box, cell_start, cell_items, grid, counts):
    """Number of listed partners j > i of each disc, into ``counts`` (length N)."""
    n = x.size
    for i in prange(n):
        cells = np.empty(15, dtype=np.int64)
        m = _stencil(x[i], y[i], grid, box, cells)
        c = 0
        for q in range(m):
            for a in range(cell_start[cells[q]], cell_start[cells[q] + 1]):
                j = cell_items[a]
                if j > i and _listed(i, j, x, y, rad, skin, box):
                    c += 1
        counts[i] = c


@njit(parallel=prange_only(), cache=True)
def fill_pairs(x, y, rad, skin, box, cell_start, cell_items, grid, row_ptr, pair_j,
               graph_ptr, graph_j):
    """Write the partners of each disc into its row of ``pair_j``: the bond graph's pairs
    first, then the others, each part sorted by j (``partition_rows``)."""
    n = x.size
    no_order = np.empty(0, dtype=np.int64)
    for i in prange(n):
        cells = np.empty(15, dtype=np.int64)
        m = _stencil(x[i], y[i], grid, box, cells)
        p = row_ptr[i]
        for q in range(m):
            for a in range(cell_start[cells[q]], cell_start[cells[q] + 1]):
                j = cell_items[a]
                if j > i and _listed(i, j, x, y, rad, skin, box):
                    pair_j[p] = j
                    p += 1
        _order_row(i, row_ptr, pair_j, graph_ptr, graph_j, no_order)


@njit(inline="always", cache=True)
def _in_graph(i, j, graph_ptr, graph_j):
    for g in range(graph_ptr[i], graph_ptr[i + 1]):
        if graph_j[g] == j:
            return True
    return False


@njit(inline="always", cache=True)
def _order_row(i, row_ptr, pair_j, graph_ptr, graph_j, order):
    """Sort row i of ``pair_j`` with the bond graph's pairs first, each part by j
    (insertion sort on the key (not in graph, j) of the short row), moving the entries of
    ``order`` along with their pairs unless it is empty."""
    lo, hi = row_ptr[i], row_ptr[i + 1]
    n = graph_ptr.size - 1
    carry = order.size > 0
    for a in range(lo + 1, hi):
        v = pair_j[a]
        ov = order[a] if carry else 0
        kv = v + (0 if _in_graph(i, v, graph_ptr, graph_j) else n)
        b = a - 1
        while b >= lo:
            u = pair_j[b]
            if u + (0 if _in_graph(i, u, graph_ptr, graph_j) else n) <= kv:
                break
            pair_j[b + 1] = u
            if carry:
                order[b + 1] = order[b]
            b -= 1
        pair_j[b + 1] = v
        if carry:
            order[b + 1] = ov


@njit(cache=True)
def partition_rows(row_ptr, pair_j, graph_ptr, graph_j, order):
    """Reorder every row as ``fill_pairs`` does (graph pairs first) after the graph has
    changed; ``order`` (length n_pairs) receives the old index of each pair's new slot,
    so that the caller can permute its per-pair state the same way."""
    for p in range(order.size):
        order[p] = p
    for i in range(row_ptr.size - 1):
        _order_row(i, row_ptr, pair_j, graph_ptr, graph_j, order)


@njit(parallel=prange_only(), cache=True)
def carry_pair_state(old_ptr, old_j, old_xi, old_bond, old_L0,
                     new_ptr, new_j, new_xi, new_bond, new_L0):
    """Copy per-pair state (tangential spring, bond flag, rest length) from the old list
    (rows of a few pairs each, searched linearly: their order is not by j alone).

    Pairs new to the list start with no history and no bond. Returns the number of intact
    bonds found in the new list; the caller compares it with the old count, so a bonded
    pair that left the list is an error, never a silent loss.
    """
    n = old_ptr.size - 1
    kept = 0
    for i in prange(n):
        for p in range(new_ptr[i], new_ptr[i + 1]):
            j = new_j[p]
            new_xi[p] = 0.0
            new_bond[p] = 0
            new_L0[p] = 0.0
            for a in range(old_ptr[i], old_ptr[i + 1]):
                if old_j[a] == j:
                    new_xi[p] = old_xi[a]
                    new_bond[p] = old_bond[a]
                    new_L0[p] = old_L0[a]
                    if old_bond[a] == INTACT:
                        kept += 1
                    break
    return kept


@njit(cache=True)
def index_pairs(row_ptr, pair_j, graph_ptr, graph_j, blocks):
    """The listed pairs in the force kernel's order (``forces.pair_forces``): the pairs of
    the bond graph (``graph_ptr, graph_j``: every pair ever bonded, intact or broken) and
    the other pairs, each in pair order, and for each part the boundaries of the blocks of
    discs ``blocks``. Returns ``(bond_i, bond_j, bond_p, bond_blk, other_i, other_p,
    other_blk)``: graph pair q is pair ``bond_p[q]`` = (``bond_i[q]``, ``bond_j[q]``), those
    of the rows in block b are ``bond_blk[b]:bond_blk[b+1]``; likewise the others, whose j
    is ``pair_j[other_p[k]]``. Indices are uint32 (half the bytes of int64 to stream).
    The parts depend on the graph and the listed pairs only, not on which bonds
    have broken, so the order of every sum does not depend on when the list was built;
    the kernel checks each bond's flag."""
    n_pairs = row_ptr[-1]
    if n_pairs >= 2**32:
        raise ValueError("more than 2^32 listed pairs")
    in_graph = np.zeros(n_pairs, dtype=np.bool_)
    for i in range(row_ptr.size - 1):
        for p in range(row_ptr[i], row_ptr[i + 1]):
            in_graph[p] = _in_graph(i, pair_j[p], graph_ptr, graph_j)
    n_bonds = np.count_nonzero(in_graph)
    bond_i = np.empty(n_bonds, dtype=np.uint32)
    bond_j = np.empty(n_bonds, dtype=np.uint32)
    bond_p = np.empty(n_bonds, dtype=np.uint32)
    other_i = np.empty(n_pairs - n_bonds, dtype=np.uint32)
    other_p = np.empty(n_pairs - n_bonds, dtype=np.uint32)
    bond_blk = np.zeros(blocks.size, dtype=np.int64)
    other_blk = np.zeros(blocks.size, dtype=np.int64)
    q = 0
    k = 0
    for b in range(blocks.size - 1):
        for i in range(blocks[b], blocks[b + 1]):
            for p in range(row_ptr[i], row_ptr[i + 1]):
                if in_graph[p]:
                    bond_i[q] = i
                    bond_j[q] = pair_j[p]
                    bond_p[q] = p
                    q += 1
                else:
                    other_i[k] = i
                    other_p[k] = p
                    k += 1
        bond_blk[b + 1] = q
        other_blk[b + 1] = k
    return bond_i, bond_j, bond_p, bond_blk, other_i, other_p, other_blk


def make_blocks(n, n_blocks=16):
    """Fixed block layout of discs ``0..n-1`` for the force kernel: ``n_blocks + 1``
    boundaries. It depends on N only, never on the thread count, so that sums are
    reproduced bit for bit with any number of threads."""
    return np.linspace(0, n, n_blocks + 1).astype(np.int64)


@njit(cache=True)
def transpose_pairs(n, row_ptr, pair_j, blocks):
    """Cross-block pairs seen from their j side: ``t_pair[t_ptr[j]:t_ptr[j+1]]`` are the
    pair indices p with ``pair_j[p] == j`` whose row lies in an earlier block than j,
    ascending (a fixed order for the gather)."""
    counts = np.zeros(n + 1, dtype=np.int64)
    for b in range(blocks.size - 1):
        for i in range(blocks[b], blocks[b + 1]):
            for p in range(row_ptr[i], row_ptr[i + 1]):
                if pair_j[p] >= blocks[b + 1]:
                    counts[pair_j[p] + 1] += 1
    t_ptr = np.cumsum(counts)
    fill = t_ptr[:-1].copy()
    t_pair = np.empty(t_ptr[n], dtype=np.int64)
    for b in range(blocks.size - 1):
        for i in range(blocks[b], blocks[b + 1]):
            for p in range(row_ptr[i], row_ptr[i + 1]):
                j = pair_j[p]
                if j >= blocks[b + 1]:
                    t_pair[fill[j]] = p
                    fill[j] += 1
    return t_ptr, t_pair


@njit(cache=True)
def brute_force_pairs(x, y, rad, skin, box):
    """All pairs i < j with |r_ij| < d_ij + skin by O(N^2) search (reference for tests)."""
    n = x.size
    out = []
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy, _ = min_image(x[i] - x[j], y[i] - y[j], box)
            cut = rad[i] + rad[j] + skin
            if dx * dx + dy * dy < cut * cut:
                out.append((i, j))
    return out

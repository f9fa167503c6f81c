"""Fragments: connected components of the intact-bond graph (union-find, O(N + N_bond)).

A disc with no intact bond is a fragment of size 1.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]  # path halving
        i = parent[i]
    return i


@njit(cache=True)
def label_fragments(n, bi, bj):
    """Fragment label of each of the ``n`` discs, given intact bonds (bi[k], bj[k]).

    Labels are 0..n_fragments-1, numbered in order of each fragment's lowest disc index
    (so they are reproducible). Returns ``(labels, sizes)`` with ``sizes[f]`` the number of
    discs in fragment f.
    """
    parent = np.arange(n)
    for k in range(bi.size):
        a = _root(parent, bi[k])
        b = _root(parent, bj[k])
        if a != b:
            if a < b:
                parent[b] = a
            else:
                parent[a] = b
    labels = np.empty(n, dtype=np.int64)
    remap = -np.ones(n, dtype=np.int64)
    count = 0
    for i in range(n):
        r = _root(parent, i)
        if remap[r] < 0:
            remap[r] = count
            count += 1
        labels[i] = remap[r]
    sizes = np.zeros(count, dtype=np.int64)
    for i in range(n):
        sizes[labels[i]] += 1
    return labels, sizes


def mean_fragment_sizes(sizes, masses=None):
    """Number mean ``<k> = N / n_fragments`` [discs] and the mass-weighted mean
    ``sum_f M_f k_f / sum_f M_f`` [discs], ``M_f`` the fragment masses [m] (``masses``;
    by default every disc has the same mass, ``M_f = k_f``, and it is ``sum k^2 / sum k``).
    Plain numpy: it runs once per sample, not per step."""
    sizes = np.asarray(sizes, dtype=np.float64)
    masses = sizes if masses is None else np.asarray(masses, dtype=np.float64)
    return float(sizes.sum() / sizes.size), float((masses * sizes).sum() / masses.sum())

"""Shared fixtures for the engine tests: small lattice patches of discs and their bonds."""

import numpy as np
import pytest

from crush.kernels.geometry import open_space
from crush.kernels.neighbours import brute_force_pairs


def _triangular_patch(radius, spacing=1.0, jitter=0.0, rng=None, centre=(0.0, 0.0)):
    """Sites of a triangular lattice of ``spacing`` [d] inside a circle of ``radius`` [d]
    about ``centre``, each moved by a uniform jitter in [-jitter, jitter]^2 [d].
    Returns an (n, 2) float64 array."""
    m = int(radius / spacing) + 2
    i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1), indexing="ij")
    x = spacing * (i + 0.5 * j).ravel()
    y = spacing * (np.sqrt(3.0) / 2.0 * j).ravel()
    keep = x * x + y * y <= radius * radius
    pts = np.column_stack([x[keep], y[keep]])
    if jitter > 0:
        rng = np.random.default_rng(0) if rng is None else rng
        pts = pts + rng.uniform(-jitter, jitter, pts.shape)
    return pts + np.asarray(centre, float)


def _bonds_within(x, y, d, factor=1.005):
    """Bonds of every pair with |r_ij| <= factor * d_ij (the paper's rule, u = factor - 1),
    rest length = current distance. Returns ``(bi, bj, L0)``, bi < bj."""
    x, y, d = (np.asarray(a, float) for a in (x, y, d))
    rad = 0.5 * d
    listed = brute_force_pairs(x, y, rad, skin=(factor - 1.0) * d.max(), box=open_space())
    pairs = np.array(listed, dtype=np.int64).reshape(-1, 2)
    bi, bj = pairs[:, 0], pairs[:, 1]
    r = np.hypot(x[bi] - x[bj], y[bi] - y[bj])
    ok = r <= factor * (rad[bi] + rad[bj])
    return bi[ok], bj[ok], r[ok]


@pytest.fixture
def triangular_patch():
    """``f(radius, spacing=1.0, jitter=0.0, rng=None, centre=(0, 0)) -> (n, 2) sites``."""
    return _triangular_patch


@pytest.fixture
def bonds_within():
    """``f(x, y, d, factor=1.005) -> (bi, bj, L0)``: the paper's bond rule."""
    return _bonds_within

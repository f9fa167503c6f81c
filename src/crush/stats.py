"""Statistics of few samples: Student's t intervals for a mean of n independent samples
(n is small here: 2 to 5 particle pairs, 1 to 3 shear samples), paired differences, a
least-squares slope, and the bound a search range gives a value found on its edge.

The t distribution's two-sided quantile is computed from its closed-form distribution
function for integer degrees of freedom (Abramowitz & Stegun 26.7.3-4), so that the
package needs no statistics library.
"""

import math

import numpy as np

#: two-sided confidence of the intervals the tables report
CONFIDENCE = 0.95
#: blocks of the second half of a run for the standard errors of its means
BLOCKS = 5


def t_central(t, dof):
    """P(|T| < t) for Student's t with ``dof`` (a positive integer) degrees of freedom."""
    if dof < 1 or int(dof) != dof:
        raise ValueError(f"t_central: dof = {dof} must be a positive integer")
    dof = int(dof)
    theta = math.atan(abs(t) / math.sqrt(dof))
    s, c = math.sin(theta), math.cos(theta)
    if dof % 2:  # odd: (2/pi) (theta + sin cos (1 + 2/3 cos^2 + ... ))
        term, total = c, c if dof > 1 else 0.0
        for k in range(3, dof - 1, 2):
            term *= (k - 1) / k * c * c
            total += term
        return 2.0 / math.pi * (theta + s * total)
    term, total = 1.0, 1.0  # even: sin (1 + 1/2 cos^2 + 1 3 / (2 4) cos^4 + ...)
    for k in range(2, dof - 1, 2):
        term *= (k - 1) / k * c * c
        total += term
    return s * total


def t_quantile(dof, confidence=CONFIDENCE):
    """The t with P(|T| < t) = ``confidence`` for ``dof`` degrees of freedom (bisection
    to 1e-12 relative)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"t_quantile: confidence = {confidence} must lie in (0, 1)")
    lo, hi = 0.0, 1.0
    while t_central(hi, dof) < confidence:
        hi *= 2.0
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if t_central(mid, dof) < confidence else (lo, mid)
    return 0.5 * (lo + hi)


def t_interval(values, confidence=CONFIDENCE):
    """Mean of independent samples ``values`` (NaNs are refused, not dropped) with the
    half width of its t interval and n: ``(mean, half_width, n)``; the half width is NaN
    for one sample (no scatter to estimate it from)."""
    x = np.asarray(values, dtype=np.float64).ravel()
    if x.size == 0:
        raise ValueError("t_interval: no samples")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"t_interval: a sample is not finite: {x.tolist()}")
    if x.size == 1:
        return float(x[0]), float("nan"), 1
    se = float(np.std(x, ddof=1) / math.sqrt(x.size))
    return float(x.mean()), t_quantile(x.size - 1, confidence) * se, int(x.size)


def paired_interval(a, b, confidence=CONFIDENCE):
    """The mean of the paired differences ``a - b`` (one pair per sample: the same
    particles under two conditions) with its t interval: ``(mean, half_width, n)``."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise ValueError(f"paired_interval: {a.shape} and {b.shape} pairs differ")
    return t_interval(a - b, confidence)


def slope_interval(x, y, confidence=CONFIDENCE):
    """The least-squares slope of ``y`` against ``x`` (independent points) with the half
    width of its t interval (n - 2 degrees of freedom) and n: ``(slope, half_width, n)``.
    The slope is NaN where the ``x`` do not differ, the half width NaN for fewer than
    three points (a line through two has no scatter to estimate it from)."""
    x, y = np.asarray(x, dtype=np.float64).ravel(), np.asarray(y, dtype=np.float64).ravel()
    if x.shape != y.shape:
        raise ValueError(f"slope_interval: {x.size} x and {y.size} y")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("slope_interval: a point is not finite")
    n = int(x.size)
    sxx = float(np.sum((x - x.mean()) ** 2)) if n else 0.0
    if sxx == 0.0:
        return float("nan"), float("nan"), n
    slope = float(np.sum((x - x.mean()) * (y - y.mean())) / sxx)
    if n < 3:
        return slope, float("nan"), n
    residual = y - y.mean() - slope * (x - x.mean())
    se = math.sqrt(float(np.sum(residual ** 2)) / (n - 2) / sxx)
    return slope, t_quantile(n - 2, confidence) * se, n


def edge_bound(value, grid):
    """Where ``value`` lies in the searched ``grid``: ``'<='`` on its lowest point,
    ``'>='`` on its highest (to 1e-6 relative: the value is then a bound, the truth may
    lie beyond), ``''`` inside."""
    grid = np.asarray(grid, dtype=np.float64)
    if not np.isfinite(value) or grid.size == 0:
        return ""
    if np.isclose(value, grid.min(), rtol=1e-6, atol=0.0):
        return "<="
    if np.isclose(value, grid.max(), rtol=1e-6, atol=0.0):
        return ">="
    return ""


def n_text(counts):
    """A number of samples as the figures and the results page state it: ``2``, or the
    range ``2-3`` where they differ."""
    lo, hi = int(np.min(counts)), int(np.max(counts))
    return f"{lo}" if lo == hi else f"{lo}-{hi}"

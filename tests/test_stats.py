"""Student's t intervals of few samples and the bound of a search range (crush.stats)."""

import math

import numpy as np
import pytest

from crush import stats


@pytest.mark.parametrize("dof, t", [(1, 12.7062047), (2, 4.3026527), (3, 3.1824463),
                                    (4, 2.7764451), (9, 2.2621572), (30, 2.0422725)])
def test_quantiles_are_the_tables(dof, t):
    """The two-sided 95 % quantiles of the t distribution's tables (to 7 digits)."""
    assert stats.t_quantile(dof) == pytest.approx(t, rel=1e-7)


@pytest.mark.parametrize("dof", [1, 2, 3, 6, 7])
def test_central_probability_is_the_density_integrated(dof):
    """P(|T| < t) from the closed form equals the integral of the density, odd and even
    degrees of freedom alike."""
    def density(x):
        c = math.gamma((dof + 1) / 2) / (math.sqrt(dof * math.pi) * math.gamma(dof / 2))
        return c * (1 + x * x / dof) ** (-(dof + 1) / 2)

    for t in (0.3, 1.0, 2.5):
        x = np.linspace(-t, t, 20001)
        assert stats.t_central(t, dof) == pytest.approx(np.trapezoid(density(x), x),
                                                        rel=1e-7)


def test_interval_of_samples():
    """Mean, t quantile times the standard error, n; one sample has no interval; a NaN
    sample is refused, not dropped."""
    x = [1.0, 2.0, 4.0]
    mean, half, n = stats.t_interval(x)
    assert (mean, n) == (pytest.approx(7 / 3), 3)
    assert half == pytest.approx(stats.t_quantile(2) * np.std(x, ddof=1) / math.sqrt(3))
    assert np.isnan(stats.t_interval([5.0])[1])
    with pytest.raises(ValueError, match="not finite"):
        stats.t_interval([1.0, np.nan])
    with pytest.raises(ValueError, match="no samples"):
        stats.t_interval([])


def test_paired_interval_cancels_what_each_pair_shares():
    """Pairs whose members differ by 0.1 while the pairs differ by a lot: the paired
    interval is the difference's, far narrower than that of the two means apart."""
    a = np.array([1.0, 5.0, 9.0, 20.0])
    b = a - 0.1 + np.array([0.01, -0.01, 0.02, -0.02])
    mean, half, n = stats.paired_interval(a, b)
    assert mean == pytest.approx(0.1) and n == 4 and half < 0.05
    assert stats.t_interval(a)[1] > 10 * half
    with pytest.raises(ValueError, match="pairs differ"):
        stats.paired_interval(a, b[:3])


def test_slope_interval_is_the_least_squares_line():
    """The slope of points on a line is exact with zero width; with scatter the half width
    is t(n - 2) times the slope's standard error; two points give no width, one x no slope."""
    x = np.array([1.0, 2.0, 3.0, 4.0])
    assert stats.slope_interval(x, 3.0 * x - 1.0)[:2] == (pytest.approx(3.0), 0.0)
    y = 3.0 * x + np.array([0.1, -0.1, -0.1, 0.1])
    slope, half, n = stats.slope_interval(x, y)
    fit = np.polyfit(x, y, 1, cov="unscaled")
    se = math.sqrt(np.sum((y - np.polyval(fit[0], x)) ** 2) / 2 * fit[1][0, 0])
    assert (slope, n) == (pytest.approx(fit[0][0]), 4)
    assert half == pytest.approx(stats.t_quantile(2) * se)
    assert np.isnan(stats.slope_interval(x[:2], y[:2])[1])
    assert np.isnan(stats.slope_interval([2.0, 2.0, 2.0], [1.0, 2.0, 3.0])[0])
    with pytest.raises(ValueError, match="not finite"):
        stats.slope_interval(x, [1.0, np.nan, 2.0, 3.0])


def test_a_value_on_its_search_edge_is_a_bound():
    grid = [0.004, 0.006, 0.008, 0.016]
    assert stats.edge_bound(0.004, grid) == "<="
    assert stats.edge_bound(0.016, grid) == ">="
    assert stats.edge_bound(0.0061, grid) == ""
    assert stats.edge_bound(float("nan"), grid) == ""

"""Breaks and precursors on made-up data whose answer is known: a power law that holds, an
exponential where it fails, too few values; grains that fail at known times, a stress that
rises before failure and one that does not."""

import numpy as np
import pytest
import xarray as xr

from crush import grain_breaks


def _discrete_power_law(alpha, n, seed):
    """Integers >= 1 drawn from p(s) ~ s^-alpha (inverse transform of the continuous law
    above 0.5, rounded: the approximation the fit itself uses)."""
    u = np.random.default_rng(seed).random(n)
    return np.floor(0.5 * (1.0 - u) ** (-1.0 / (alpha - 1.0)) + 0.5).astype(int)


def test_power_law_fit_recovers_the_exponent_and_says_when_it_holds():
    sizes = _discrete_power_law(2.5, 4000, 0)
    fit = grain_breaks.power_law(sizes, discrete=True)
    assert fit["alpha"] == pytest.approx(2.5, abs=0.12)
    assert fit["verdict"] == "holds" and fit["R"] > 0 and fit["n_tail"] >= grain_breaks.MIN_TAIL
    waits = 2.0 * (1.0 - np.random.default_rng(1).random(4000)) ** (-1.0 / 0.8)
    fit_w = grain_breaks.power_law(waits, discrete=False)
    assert fit_w["alpha"] == pytest.approx(1.8, abs=0.1) and fit_w["verdict"] == "holds"


def test_power_law_fails_on_an_exponential_and_is_not_judged_on_few_values():
    exp = np.random.default_rng(2).exponential(5.0, 4000) + 1.0
    fit = grain_breaks.power_law(exp, discrete=False)
    assert fit["verdict"] in ("fails", "too few")  # no decade of tail, or the ratio says no
    geometric = np.random.default_rng(3).geometric(0.05, 4000)
    assert grain_breaks.power_law(geometric, discrete=True)["verdict"] in ("fails", "too few")
    few = grain_breaks.power_law(_discrete_power_law(2.5, 30, 4), discrete=True)
    assert few["verdict"] == "too few" and np.isnan(few["alpha"])


def _run(fail_at, rising, n_t=201, rate=1e-2):
    """A made-up shear run of two grains sampled every 1 time unit: grain k loses 20 % of
    its mass at ``fail_at[k]``; its pressure rises linearly over the 50 time units before
    (``rising``) or stays flat; its breaks come at a steady rate of one per time unit."""
    t = np.arange(n_t, dtype=float)
    frac = np.ones((n_t, 2))
    P = np.full((n_t, 2), 1e-4)
    for k, tf in enumerate(fail_at):
        frac[t >= tf, k] = 0.8
        if rising:
            ramp = (t > tf - 50) & (t <= tf)
            P[ramp, k] += 1e-5 * (t[ramp] - (tf - 50))
    bt = np.concatenate([np.arange(5.0, n_t, 1.0), np.arange(5.5, n_t, 1.0)])
    bb = np.concatenate([np.zeros(n_t - 5, int), np.ones(n_t - 5, int)])
    dims = ("t", "body_id")
    return xr.Dataset({"t": ("t", t), "piece_fraction": (dims, frac), "piece_P": (dims, P),
                       "piece_tau": (dims, 0.5 * P), "piece_load": (dims, np.full((n_t, 2), 0.5)),
                       "break_time": ("break", bt), "break_body": ("break", bb),
                       "gamma_dot": ((), rate)})


def test_failure_is_the_first_sample_below_the_mass_left_and_breaks_count_per_grain():
    first, fail = grain_breaks.failure_times(_run([120.0, 150.0], True), mass_loss=0.1)
    np.testing.assert_array_equal(fail, [120.0, 150.0])
    np.testing.assert_array_equal(first, [5.0, 5.5])
    never = _run([120.0, 150.0], True)
    never["piece_fraction"][:] = 0.95
    assert np.isnan(grain_breaks.failure_times(never, 0.1)[1]).all()


def test_a_stress_that_rises_before_failure_is_a_precursor_and_a_flat_one_is_not():
    lag = np.linspace(-0.5, 0.0, 26)  # strain: 50 time units at rate 1e-2
    runs = [_run([120.0, 150.0], True), _run([100.0, 170.0], True)]
    hist = grain_breaks.aligned_histories(runs, 0.1, lag, "strain")
    means = grain_breaks.precursor_means(hist)
    assert means["piece_P"].iloc[-1] == pytest.approx(1e-4 + 5e-4, rel=1e-9)
    assert means["piece_P"].iloc[0] == pytest.approx(1e-4, rel=1e-9)
    assert means["break_rate"].iloc[5] == pytest.approx(100.0)  # one per 0.01 of strain
    first = grain_breaks.precursor_means(
        grain_breaks.aligned_histories(runs, 0.1, lag, "strain", "first"))
    assert (first["break_rate"].fillna(0.0) == 0.0).all()  # nothing breaks before the first
    verdict = grain_breaks.precursor_verdicts(hist).set_index("quantity")
    assert verdict.loc["piece_P", "precursor"] and not verdict.loc["piece_load", "precursor"]
    assert not verdict.loc["break_rate", "precursor"]
    flat = grain_breaks.precursor_verdicts(grain_breaks.aligned_histories(
        [_run([120.0, 150.0], False), _run([100.0, 170.0], False)], 0.1, lag, "strain"))
    assert not flat.set_index("quantity").loc["piece_P", "precursor"]


def test_histories_leave_out_lags_before_the_run_began():
    """A grain failing 20 time units into the run has no history 50 units before."""
    hist = grain_breaks.aligned_histories([_run([20.0, 150.0], True)], 0.1,
                                    np.linspace(-0.5, 0.0, 26), "strain")
    early = hist[(hist.grain == 0) & (hist.lag < -0.2)]
    assert early["piece_P"].isna().all() and not early["known"].any()
    with pytest.raises(ValueError, match="lag unit"):
        grain_breaks.aligned_histories([_run([20.0, 150.0], True)], 0.1, [-1.0, 0.0], "seconds")

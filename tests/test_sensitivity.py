"""The sensitivity study's definitions (crush.sensitivity): which experiments a variant
reaches, its configuration, and the shear's flatness and rate spread on series whose
answers are known."""

import numpy as np
import pytest
import xarray as xr
import yaml

from crush import plan
from crush import sensitivity as S
from crush.config import ConfigError, check, variant_config

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def default_config():
    return check(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))


def test_a_variant_reaches_the_experiments_its_keys_act_in():
    assert plan.experiments({}) == ("collision", "shear")
    assert plan.experiments({"physics": {"spring_only": True}}) == ("collision", "shear")
    assert plan.experiments({"collision": {"dt": 0.02}}) == ("collision",)
    assert plan.experiments({"control": "pressure"}) == ("shear",)
    assert plan.experiments({"shear": {"pressure": 2e-5}, "control": "pressure"}) == ("shear",)
    with pytest.raises(ValueError, match="fig6"):
        plan.experiments({"fig6": {}})


def test_variant_config_changes_only_its_keys_and_is_validated():
    cfg = default_config()
    v, control = variant_config(cfg, "x", {"physics": {"bond_dashpots": False},
                                             "control": "pressure"})
    assert v["physics"]["bond_dashpots"] is False and cfg["physics"]["bond_dashpots"] is True
    assert v["physics"]["k_n"] == cfg["physics"]["k_n"] and control == "pressure"
    assert variant_config(cfg, "d", {})[1] == cfg["shear"]["controls"][0]
    with pytest.raises(ConfigError, match="(?s)variant .bad.*physics.bogus"):
        variant_config(cfg, "bad", {"physics": {"bogus": 1}})
    with pytest.raises(ConfigError, match="variant 'slow'"):
        variant_config(cfg, "slow", {"collision": {"dt": 0.2}})  # beyond the stable step
    assert S.describe({"physics": {"spring_only": True}, "control": "pressure"}) == \
        "physics.spring_only = True; control = pressure"
    assert S.describe({}) == "-"


def _run(strain, tau, n_bond=(100, 90), rate_log10=-3.0, control="volume", noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    tau = tau + noise * rng.normal(size=strain.size)
    return xr.Dataset({"strain": ("t", strain), "shear_stress": ("t", tau),
                       "P": ("t", 0 * tau + 1e-4), "P_yy": ("t", 0 * tau + 2e-4),
                       "n_bond": ("t", np.linspace(*n_bond, strain.size)),
                       "control": ((), control), "N": ((), 200)},
                      attrs={"rate_log10": rate_log10})


STRAIN = np.arange(0, 3.0001, 0.005)


def test_flatness_of_a_flat_stress_after_a_start_transient_is_one():
    """A stress that overshoots at the start (strain < 0.2) and then stays at 1e-4: the
    flatness is 1 within its error; the overshoot, which a window from strain 0 would
    count, does not enter."""
    tau = 1e-4 * (1 + 4 * np.exp(-STRAIN / 0.03))
    runs = {-3.0: [_run(STRAIN, tau, noise=1e-6, seed=k) for k in range(2)],
            -2.0: [_run(STRAIN, 2 * tau, noise=1e-6, seed=5 + k, rate_log10=-2.0)
                   for k in range(2)]}
    out = S.shear_summary(runs)
    value, err = out[-3.0]
    assert abs(value - 1) < 3 * err + 1e-3 and err < 0.01
    assert out["rate_spread"][0] == pytest.approx(2.0, rel=0.01)
    assert out["broken_fraction_slow"] == pytest.approx(0.1)
    assert out["mu_late_slow"] == pytest.approx(1.0, rel=0.02)  # tau / P of the means
    assert out["P_yy_late_slow"] == out["P_yy_late_fast"] == pytest.approx(2e-4, rel=1e-12)
    assert out["fast"] == -2.0 and out["slow"] == -3.0 and out["strain_end"] == 3.0


def test_flatness_of_a_stress_that_halves():
    """tau falls linearly from 1e-4 at strain 0.6 (mid early window) to 0.5e-4 at 2.5
    (mid last third): flatness 0.5."""
    tau = 1e-4 * (1 - 0.5 * (STRAIN - 0.6) / 1.9)
    runs = {-3.0: [_run(STRAIN, tau)], -2.0: [_run(STRAIN, tau, rate_log10=-2.0)]}
    assert S.shear_summary(runs)[-3.0][0] == pytest.approx(0.5, rel=1e-6)


def test_sample_error_is_the_scatter_when_samples_disagree():
    value, err = S.sample_mean([(1.0, 0.01), (2.0, 0.01)])
    assert value == 1.5 and err == pytest.approx(0.5)
    assert S.sample_mean([(1.0, 0.1), (1.0, 0.1)])[1] == pytest.approx(0.1 / np.sqrt(2))


def test_flatness_table_per_size_control_and_rate():
    """One row per (N, control, rate), fastest first: the flatness and the late stress
    against the slowest rate's at the same N and control, errors over the samples; a
    control with one sample has its block error only."""
    tau = 1e-4 * (1 + 4 * np.exp(-STRAIN / 0.03))
    runs = [_run(STRAIN, tau, noise=1e-6, seed=k) for k in range(3)]  # N = 200, volume
    runs += [_run(STRAIN, 3 * tau, noise=1e-6, seed=3 + k, rate_log10=-2.0) for k in range(3)]
    runs += [_run(STRAIN, tau * (1 - 0.5 * (STRAIN - 0.6) / 1.9), control="pressure"),
             _run(STRAIN, tau, control="pressure", rate_log10=-2.0)]
    big = _run(STRAIN, 2 * tau, noise=1e-6, seed=9)
    big["N"] = 500
    table = S.flatness_table(runs + [big])
    assert list(table.columns) == S.FLATNESS_BASE
    key = table.set_index(["N", "control", "rate_log10"])
    assert list(key.index) == [(200, "pressure", -2.0), (200, "pressure", -3.0),
                               (200, "volume", -2.0), (200, "volume", -3.0),
                               (500, "volume", -3.0)]
    vol = key.loc[(200, "volume", -3.0)]
    assert vol.n_samples == 3 and abs(vol.flatness - 1) < 3 * vol.flatness_err + 1e-3
    assert key.loc[(200, "volume", -2.0)].tau_late_over_slowest == pytest.approx(3, rel=0.01)
    assert vol.tau_late_over_slowest == 1.0 and vol.mu_late == pytest.approx(1.0, rel=0.02)
    falls = key.loc[(200, "pressure", -3.0)]
    assert falls.flatness == pytest.approx(0.5, rel=0.02) and falls.n_samples == 1
    assert key.loc[(200, "pressure", -2.0)].tau_late_over_slowest == \
        pytest.approx(2.0, rel=0.02)  # flat against a stress that halved
    # after the transient: the windows as fractions of the strain reached, the linear fall's
    # ratio of its window means
    windows = [[[0.2, 0.4], [0.8, 1.0]], [[0.3, 0.5], [0.6, 1.0]]]
    after = S.flatness_table(runs + [big], windows).set_index(["N", "control", "rate_log10"])
    assert list(after.columns[-6:]) == ["window_after_0", "flatness_after_0",
                                        "flatness_after_0_err", "window_after_1",
                                        "flatness_after_1", "flatness_after_1_err"]
    end = float(STRAIN[-1])
    line = lambda s: 1 - 0.5 * (s - 0.6) / 1.9  # noqa: E731
    for k, (early, late) in enumerate(windows):
        expect = line(end * np.mean(late)) / line(end * np.mean(early))
        assert after.loc[(200, "pressure", -3.0), f"flatness_after_{k}"] == \
            pytest.approx(expect, rel=0.02)
    assert after.loc[(200, "volume", -3.0), "window_after_0"] == \
        f"{0.2 * end:.3g}-{0.4 * end:.3g} against {0.8 * end:.3g}-{end:.3g}"
    assert key.loc[(500, "volume", -3.0)].tau_late == pytest.approx(2e-4, rel=0.01)
    np.testing.assert_allclose(table.broken_fraction, 0.1)


def test_matched_pressure_is_the_mean_p_yy_of_the_volume_runs_in_the_window():
    """The pressure-controlled run's target: per volume-controlled run the mean P_yy over
    the window (a start transient before it and a drift after it do not count), then the
    mean over the runs with the error of their scatter."""
    from crush.shear import matched_pressure

    def run(level, seed):
        ds = _run(STRAIN, 1e-4 + 0 * STRAIN, noise=0.0, seed=seed)
        p = np.full(STRAIN.size, level)
        p[STRAIN < 0.2] = 10 * level  # the start
        p[STRAIN > 1.0] = 0.1 * level  # later
        ds["P_yy"] = ("t", p + 1e-7 * np.random.default_rng(seed).normal(size=p.size))
        return ds

    runs = [run(2e-4, 0), run(3e-4, 1), run(4e-4, 2)]
    P_yy, err = matched_pressure(runs, (0.2, 1.0))
    assert P_yy == pytest.approx(3e-4, rel=1e-3)
    assert err == pytest.approx(1e-4 / np.sqrt(3), rel=1e-2)  # the runs' scatter
    with pytest.raises(ValueError, match="ends at strain"):
        matched_pressure(runs, (0.2, 3.5))
    with pytest.raises(ValueError, match="not volume-controlled"):
        matched_pressure([_run(STRAIN, 0 * STRAIN, control="pressure")], (0.2, 1.0))
    with pytest.raises(ValueError, match="P_yy > 0"):
        matched_pressure([run(-1e-4, 3)], (0.2, 1.0))
    with pytest.raises(ValueError, match="no volume-controlled runs"):
        matched_pressure([], (0.2, 1.0))
    with pytest.raises(ValueError, match="lo < hi"):
        matched_pressure(runs, (1.0, 0.2))


def test_runs_too_short_for_a_last_third_are_rejected():
    short = np.arange(0, 1.2, 0.005)
    with pytest.raises(ValueError, match="last third"):
        S.shear_summary({-3.0: [_run(short, 1e-4 + 0 * short)],
                         -2.0: [_run(short, 1e-4 + 0 * short, rate_log10=-2.0)]})


def test_figure_draws_every_variant_and_leaves_out_what_a_variant_does_not_reach():
    import matplotlib

    matplotlib.use("Agg")
    import pandas as pd

    from crush.figures import fig_sensitivity

    rows = []
    for name, coll, shear in (("default", True, True), ("collisions_only", True, False),
                              ("shear_only", False, True)):
        row = {k: np.nan for k in S.UNITS}
        row.update(variant=name, changes="-", control="volume", n_collision_runs=0,
                   n_shear_samples=0)
        if coll:
            row.update(V_c=0.01, V_c_err=0.002, slope_ratio=0.4, slope_ratio_err=0.1,
                       max_local_slope=2.0, max_local_slope_err=0.3, N_collision=500,
                       n_collision_runs=24)
        if shear:
            row.update(flatness_fast=0.6, flatness_fast_err=0.05, flatness_slow=0.9,
                       flatness_slow_err=0.1, rate_spread=3.0, rate_spread_err=0.4,
                       broken_fraction_slow=0.05, N_shear=200, n_shear_samples=1,
                       strain_end=3.0, rate_fast_log10=-2.5, rate_slow_log10=-3.5)
        rows.append(row)
    fig = fig_sensitivity(pd.DataFrame(rows))
    v_c_panel, flat_panel = fig.axes[0], fig.axes[3]
    # the panels name the rates, the title the sizes, samples and strain
    assert "10^{-3.5}" in fig.axes[4].get_xlabel() and "10^{-2.5}" in flat_panel.get_xlabel()
    title = fig._suptitle.get_text()
    assert "N = 500, 24 runs" in title and "N = 200, 1 sample, to strain 3" in title
    assert [t.get_text() for t in v_c_panel.get_yticklabels()] == \
        ["default", "collisions_only", "shear_only"]
    points = lambda ax: ax.lines[0].get_xydata()  # noqa: E731
    assert len(points(v_c_panel)) == 2 and len(points(flat_panel)) == 2

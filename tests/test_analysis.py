"""The analysis helpers on hand-made data: seed means, running mean, shear means, block
means, and the stable time step (crush.analysis, crush.observables, crush.params)."""

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from crush import analysis as A
from crush.observables import block_mean
from crush.params import ContactLaw, check_time_step, stable_dt_limit


def test_seed_means_over_defined_values():
    """Mean, standard error and count per (N, b, V); a NaN (a run with no e) is left out
    of its column only."""
    table = pd.DataFrame({"N": 500, "b": 0.0, "V": [0.01, 0.01, 0.01, 0.02],
                          "broken_fraction": [0.1, 0.2, 0.3, 0.5],
                          "e": [0.4, np.nan, 0.2, 0.1], "e_tilde": 0.3, "V_n": 0.01})
    m = A.seed_means(table).set_index("V")
    assert m.loc[0.01, "broken_fraction"] == pytest.approx(0.2)
    assert m.loc[0.01, "broken_fraction_se"] == pytest.approx(0.1 / np.sqrt(3))
    assert m.loc[0.01, "e"] == pytest.approx(0.3) and m.loc[0.01, "e_count"] == 2
    assert m.loc[0.01, "n_samples"] == 3 and m.loc[0.02, "n_samples"] == 1
    assert np.isnan(m.loc[0.02, "e_se"])  # one sample: no error


def test_running_mean_is_centred_and_shrinks_at_the_ends():
    x = np.array([1.0, 2.0, 3.0, 4.0, 10.0])
    np.testing.assert_allclose(A.running_mean(x, 3), [1.5, 2.0, 3.0, 17 / 3, 7.0])
    np.testing.assert_allclose(A.running_mean(x, 1), x)
    # a sample without a value leaves its windows, and only a window of none is NaN
    gap = np.array([1.0, np.nan, 3.0, np.nan, np.nan, np.nan, 7.0])
    np.testing.assert_allclose(A.running_mean(gap, 3), [1.0, 2.0, 3.0, 3.0, np.nan, 7.0, 7.0])
    # a linear series is its own centred mean away from the ends
    y = np.arange(20.0)
    np.testing.assert_allclose(A.running_mean(y, 5)[2:-2], y[2:-2])


def _run(strain, tau, k):
    return xr.Dataset({"strain": ("t", strain), "shear_stress": ("t", tau),
                       "mu": ("t", tau / 10), "inertial": ("t", 0 * tau + 0.1),
                       "k_mean": ("t", k), "k_bonded": ("t", k + 1), "k_mass": ("t", 2 * k)})


def test_shear_means_average_samples_then_smooth():
    """Sample mean of the shear stress, mu, I and the fragment sizes, cut to the shortest
    run; smoothing over 0.02 of strain at a 0.01 spacing is a 3-point running mean, for
    mu and I as for the stress."""
    strain = np.arange(6) * 0.01
    a = _run(strain, np.array([1.0, 2, 3, 4, 5, 6]), np.arange(6.0))
    b = _run(strain[:5], np.array([3.0, 2, 1, 0, 1]), np.arange(5.0) + 2)
    m = A.shear_means([a, b], smooth_strain=0.02)
    assert len(m) == 5 and (m.n_samples == 2).all()
    raw = np.array([2.0, 2, 2, 2, 3])
    np.testing.assert_allclose(m.shear_stress_raw, raw)
    np.testing.assert_allclose(m.shear_stress, A.running_mean(raw, 3))
    np.testing.assert_allclose(m.k_mean, np.arange(5.0) + 1)
    np.testing.assert_allclose(m.k_mass, 2 * (np.arange(5.0) + 1))
    np.testing.assert_allclose(m.k_bonded, np.arange(5.0) + 2)
    np.testing.assert_allclose(m.mu, A.running_mean(raw / 10, 3))
    np.testing.assert_allclose(m.inertial, 0.1)
    with pytest.raises(ValueError, match="different strains"):
        A.shear_means([a, _run(strain * 2, a.shear_stress.values, a.k_mean.values)])


def test_shear_means_error_is_the_scatter_of_the_smoothed_samples():
    """The band of Fig. 6: at each strain the standard error over the samples of their
    smoothed series, NaN for one sample; for mu a sample without a value leaves it."""
    strain = np.arange(5) * 0.01
    a = _run(strain, np.array([1.0, 2, 3, 4, 5]), np.arange(5.0))
    b = _run(strain, np.array([3.0, 2, 1, 0, 1]), np.arange(5.0))
    c = _run(strain, np.array([2.0, 2, 2, 2, 2]), np.arange(5.0))
    m = A.shear_means([a, b, c], smooth_strain=0.02)
    smooth = np.array([A.running_mean(ds.shear_stress.values, 3) for ds in (a, b, c)])
    np.testing.assert_allclose(m.shear_stress_err, smooth.std(axis=0, ddof=1) / np.sqrt(3),
                               atol=1e-15)
    assert m.shear_stress_err[1] == pytest.approx(0.0, abs=1e-15)  # all three at 2
    b["mu"].values[:] = np.nan
    np.testing.assert_allclose(A.shear_means([a, b, c]).mu_err,
                               np.abs(a.mu.values - c.mu.values) / 2, atol=1e-15)  # a, c
    one = A.shear_means([a])
    assert one.shear_stress_err.isna().all() and one.mu_err.isna().all()


def test_runs_group_by_size_then_rate():
    runs = [xr.Dataset({"N": ((), n)}, attrs={"rate_log10": lg})
            for n, lg in ((1000, -2.5), (500, -3.5), (500, -2.5), (500, -3.5))]
    groups = A.runs_by_size(runs)
    assert list(groups) == [500, 1000]
    assert {lg: len(r) for lg, r in groups[500].items()} == {-3.5: 2, -2.5: 1}
    assert groups[500][-3.5] == [runs[1], runs[3]] and groups[1000][-2.5] == [runs[0]]


def test_block_mean_error_of_independent_samples():
    """For uncorrelated samples the block error estimates sigma / sqrt(n)."""
    x = np.random.default_rng(3).normal(2.0, 1.0, 100_000)
    mean, err = block_mean(x, blocks=10)
    assert mean == pytest.approx(x.mean())
    assert err == pytest.approx(1.0 / np.sqrt(x.size), rel=0.5)


def test_stable_dt_limit_binding_mode():
    """The paper's law: the spin mode binds, dt < 1/(12 eta_t) = 0.0833; without the
    dashpots the springs bind, 2/sqrt(12 k); a stiffer tangential spring binds first."""
    assert stable_dt_limit(ContactLaw()) == pytest.approx(1 / 12)
    undamped = ContactLaw(eta_n=0.0, eta_t=0.0)
    assert stable_dt_limit(undamped) == pytest.approx(2 / np.sqrt(12))
    stiff = ContactLaw(eta_n=0.0, eta_t=0.0, k_t=4.0)
    assert stable_dt_limit(stiff) == pytest.approx(2 / np.sqrt(48))
    assert stable_dt_limit(ContactLaw(eta_n=3.0, eta_t=0.1)) == pytest.approx(1 / 18)
    check_time_step(0.04, ContactLaw())
    for bad in (0.0, -0.01, 1 / 12, 0.5, np.nan):
        with pytest.raises(ValueError, match="stable limit"):
            check_time_step(bad, ContactLaw())


def test_convergence_pairs_samples_across_time_steps():
    """Runs at dt = 0.04 and 0.02 on the same samples: the 0.04 runs carry a bias of +0.01
    in the broken fraction on top of sample-to-sample scatter (0.05) shared by both time
    steps and run-to-run noise (0.002). The paired difference finds the bias to its small
    error although the scatter between samples is five times larger; e of runs that
    reached t_max is left out; V_c comes per time step."""
    from crush.analysis import convergence

    rng = np.random.default_rng(0)
    grid = [0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032]
    rows = []
    for s in range(6):
        scatter = rng.normal(0, 0.05)
        for v in grid:
            base = 0.05 * (v / 0.01) ** (2.0 if v < 0.01 else 0.7) * (1 + scatter)
            for dt, bias in ((0.04, 0.01), (0.02, 0.0)):
                rows.append({"N": 500, "b": 0.0, "V": v, "sample": s, "dt": dt,
                             "broken_fraction": base + bias + rng.normal(0, 0.002),
                             "e": 0.3, "e_tilde": 0.3, "bonds_per_disc_initial": 1.7,
                             "end_reason": "t_max" if s == 0 else "separated"})
    by_speed, thresholds = convergence(pd.DataFrame(rows), u=5e-3)
    coarse = by_speed[by_speed["dt"] == 0.04]
    assert np.allclose(coarse["broken_fraction_diff"], 0.01, atol=0.003)
    assert np.all(coarse["broken_fraction_diff_se"] < 0.002)
    assert np.all(by_speed.loc[by_speed["dt"] == 0.02, "broken_fraction_diff"] == 0.0)
    assert np.all(by_speed["e_tilde"] == 0.3)
    assert sorted(thresholds["dt"]) == [0.02, 0.04]
    with pytest.raises(ValueError, match="single time step"):
        convergence(pd.DataFrame(rows)[lambda t: t["dt"] == 0.02], u=5e-3)


def test_shear_means_of_mu_skip_a_sample_without_pressure():
    """Where one sample's mu is NaN (its P <= 0) the mean is the other sample's, and the
    smoothed curve goes on past it."""
    strain = np.arange(5) * 0.01
    a = _run(strain, np.array([1.0, 2, 3, 4, 5]), np.arange(5.0))
    b = _run(strain, np.array([3.0, 2, 1, 0, 1]), np.arange(5.0))
    b["mu"].values[2] = np.nan
    m = A.shear_means([a, b])
    np.testing.assert_allclose(m.mu, [0.2, 0.2, 0.3, 0.2, 0.3])


def test_a_damaged_value_stops_at_the_first_reader(tmp_path):
    """A NaN in a collision's broken fraction, or late in a shear series, is refused by the
    table's reader naming the file, the variable and the index, never written as an empty
    cell; an e of a run that never separated (NaN the file declares, with its comment) is
    read as NaN."""
    from crush import io

    scalars = {k: ((), 0.1, {"units": "1", "long_name": k}) for k in A.SCALARS}
    scalars["end_reason"] = ((), "t_max", {"units": "1", "long_name": "how"})
    scalars["e"] = ((), np.nan, {"units": "1", "long_name": "e", "comment": "never ended"})
    ok = xr.Dataset(scalars)
    assert np.isnan(A.collision_row(ok)["e"])
    path = tmp_path / "run.nc"
    ok.assign(broken_fraction=((), np.nan, {"units": "1", "long_name": "f"})).to_netcdf(path)
    with xr.open_dataset(path) as damaged, pytest.raises(ValueError) as err:
        A.collision_row(damaged)
    assert str(path) in str(err.value) and "broken_fraction = nan" in str(err.value)
    with pytest.raises(ValueError, match="broken_fraction"):
        A.collision_table([path])  # the table of several runs stops at the damaged one
    strain = np.arange(6) * 0.01
    run = _run(strain, np.array([1.0, 2, 3, 4, 5, 6]), np.arange(6.0))
    run["k_bonded"].values[4] = np.inf
    with pytest.raises(ValueError, match=r"k_bonded\[4\] = inf is not finite"):
        A.shear_means([run])
    with pytest.raises(ValueError, match=r"shear_stress\[2\]"):
        io.require_finite(_run(strain, np.array([1.0, 2, np.nan, 4, 5, 6]), np.arange(6.0)),
                          ["shear_stress"], where="run")

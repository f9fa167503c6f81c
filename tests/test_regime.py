"""The regime study's analysis (crush.regime) on synthetic runs whose answer is known:
the flatness after the transient in each window pair, the late means, the disc fraction
from the box height, the inertial number with the intact and the fragment diameter, the
t intervals over samples and the rate spread at one pressure."""

import numpy as np
import pytest
import xarray as xr

from crush import regime as R
from crush.stats import t_quantile

WINDOWS = [[[0.2, 0.4], [0.8, 1.0]], [[0.3, 0.5], [0.6, 1.0]]]


def run(tau=lambda s: 1e-4 + 0 * s, rate_log10=-3.0, sample=0, P=2e-4, N=200, end=10.0,
        control="pressure", k_mean=lambda s: 200.0 - 10.0 * s, seed=0, noise=0.0):
    """A run sampled every 0.01 of strain: shear stress ``tau(strain)`` (plus ``noise``
    relative), P = P_yy = P, the box height falling 10 % over the run, ``k_mean(strain)``."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, end, int(round(end / 0.01)) + 1)
    L_y = 100.0 * (1.0 - 0.1 * s / end)
    series = {"strain": s, "shear_stress": tau(s) * (1 + noise * rng.normal(size=s.size)),
              "P": np.full(s.size, P), "P_yy": np.full(s.size, P), "L_y": L_y,
              "kinetic_energy": np.full(s.size, 0.01 * P * 100.0 * 90.0),
              "n_bond": np.linspace(1000, 800, s.size).round(),
              "k_mean": k_mean(s), "k_bonded": k_mean(s)}
    ds = xr.Dataset({k: ("t", v) for k, v in series.items()})
    for k, v in {"control": control, "N": N, "n_particles": 20, "L": 100.0,
                 "gamma_dot": 10.0**rate_log10, "D_particle": 19.0, "rho_particle": 1.2,
                 "P_target": P, "phi": 0.80}.items():
        ds[k] = v
    ds.attrs.update(rate_log10=rate_log10, sample=sample)
    return ds


def test_flat_and_falling_stress():
    """A constant stress has flatness 1 in every window pair; one falling linearly from 2
    to 1 over strain 10 has, for 2-4 against 8-10, (2 - 0.9) / (2 - 0.3) and for 3-5
    against 6-10, (2 - 0.8) / (2 - 0.4)."""
    flat = R.run_row(run(), WINDOWS, 5e-3)
    assert flat["flatness"] == pytest.approx(1.0) and flat["flatness_1"] == pytest.approx(1.0)
    assert (flat["window_early"], flat["window_late"]) == ("2-4", "8-10")
    falling = R.run_row(run(tau=lambda s: 1e-4 * (2.0 - 0.1 * s)), WINDOWS, 5e-3)
    assert falling["flatness"] == pytest.approx(1.1 / 1.7, rel=1e-3)
    assert falling["flatness_1"] == pytest.approx(1.2 / 1.6, rel=1e-3)


def test_late_means_and_the_two_numbers():
    """The late window's disc fraction follows the box height back from the end's phi;
    I_D = gamma_dot D sqrt(rho / P) and I_k uses D sqrt(<k> / N); the load number is
    P D / F0_n and the broken fraction is the end's."""
    row = R.run_row(run(), WINDOWS, 5e-3)
    s = np.linspace(8.0, 10.0, 201)
    phi = 0.80 * 0.90 / (1.0 - 0.01 * s)
    assert row["phi"] == pytest.approx(phi.mean(), rel=1e-9)
    assert row["I_D"] == pytest.approx(1e-3 * 19.0 * np.sqrt(1.2 / 2e-4))
    k = np.mean(200.0 - 10.0 * s)
    assert row["k_mean"] == pytest.approx(k)
    assert row["I_k"] == pytest.approx(row["I_D"] * np.sqrt(k / 200.0))
    assert row["load"] == pytest.approx(2e-4 * 19.0 / 5e-3)
    assert row["broken_fraction"] == pytest.approx(0.2)
    assert row["mu"] == pytest.approx(0.5)
    assert row["kinetic_share"] == pytest.approx(
        np.mean(0.01 * 90.0 / (100.0 * (1.0 - 0.01 * s))))
    whole = R.run_row(run(k_mean=lambda s: 200.0 + 0 * s), WINDOWS, 5e-3)
    assert whole["I_k"] == pytest.approx(whole["I_D"])


def test_refuses_what_it_cannot_read():
    with pytest.raises(ValueError, match="not pressure-controlled"):
        R.run_row(run(control="volume"), WINDOWS, 5e-3)
    damaged = run()
    damaged["shear_stress"][-50] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        R.run_row(damaged, WINDOWS, 5e-3)


def test_cells_over_samples_and_the_rate_spread():
    """Three samples per rate at one pressure: the cell's mean and t interval (two degrees
    of freedom); the slow rate's spread is 1, the fast one's is the ratio of the means; a
    cell of one sample takes its run's block error, with the t of the blocks."""
    runs = [run(tau=lambda s, a=a: a + 0 * s, rate_log10=-2.0, sample=k, noise=0.01, seed=k)
            for k, a in enumerate((3e-4, 3.3e-4, 2.7e-4))]
    runs += [run(tau=lambda s, a=a: a + 0 * s, rate_log10=-4.0, sample=k, noise=0.01,
                 seed=10 + k) for k, a in enumerate((1e-4, 1.1e-4, 0.9e-4))]
    runs.append(run(rate_log10=-3.0, noise=0.05, seed=20))
    table = R.run_table(runs, WINDOWS, 5e-3)
    cells = R.cell_table(table, len(WINDOWS)).set_index("rate_log10")
    fast = table[table.rate_log10 == -2.0]["tau"]
    assert cells.loc[-2.0, "n_samples"] == 3
    assert cells.loc[-2.0, "tau"] == pytest.approx(fast.mean())
    assert cells.loc[-2.0, "tau_ci"] == pytest.approx(
        t_quantile(2) * fast.std(ddof=1) / np.sqrt(3))
    assert cells.loc[-4.0, "rate_spread"] == 1.0
    assert cells.loc[-2.0, "rate_spread"] == pytest.approx(
        fast.mean() / table[table.rate_log10 == -4.0]["tau"].mean())
    one = table[table.rate_log10 == -3.0].iloc[0]
    assert cells.loc[-3.0, "tau_ci"] == pytest.approx(t_quantile(4) * one["tau_err"])
    assert set(cells.columns) <= set(R.CELL_UNITS) and set(table.columns) <= set(R.RUN_UNITS)

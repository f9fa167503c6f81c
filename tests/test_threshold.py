"""The threshold analysis (``crush.analysis.threshold``) on synthetic broken fractions
whose answer is known: a broken power law, a pure power law (no break), a step; the grid
dependence of V_c, the bound on V_f where M2 has no interior peak, the steepness of the
rise, and the energy estimates (docs/model.md, Threshold)."""

import numpy as np
import pandas as pd
import pytest

from crush import analysis as A

#: the reference campaign's speeds [d sqrt(k_n/m)]
GRID = np.array([0.004, 0.006, 0.008, 0.010, 0.012, 0.016, 0.024, 0.032])


def _table(curve, speeds=GRID, samples=3, noise=0.05, seed=0, m2=None, n=500, spread=0.0):
    """Runs with broken fraction ``curve(V)`` times lognormal noise and a factor
    ``exp(spread s)`` for sample s (a weaker pair of particles), and M2 ``m2(V, s)``."""
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(samples):
        for v in speeds:
            rows.append({"N": n, "b": 0.0, "V": float(v), "sample": s,
                         "broken_fraction": float(curve(v) * np.exp(spread * s
                                                                    + rng.normal(0, noise))),
                         "bonds_per_disc_initial": 1.74,
                         "M2": float(m2(v, s)) if m2 else 0.0})
    return pd.DataFrame(rows)


def _broken(v, v_c=1.0e-2, low=2.0, high=0.7):
    return float(np.exp(A.broken_power_law(np.log(v), np.log(v_c), np.log(0.05), low, high)))


def test_threshold_fit_recovers_known_threshold():
    """A broken power law (f ~ V^2 below V_c = 1.2e-2, ~ V^0.7 above) with 5 % noise on
    ten speeds, 3 samples: the break is detected, the fit recovers V_c within 10 % and the
    slopes within 0.2, with a finite error, and the energy estimates come out of N_bond/N."""
    thr = A.threshold(_table(lambda v: _broken(v, 1.2e-2), np.geomspace(3e-3, 8e-2, 10)),
                      u=5e-3, n_boot=50)
    row = thr.iloc[0]
    assert row["break_detected"] == 1 and row["break_p"] < A.BREAK_P
    assert row["V_c"] == pytest.approx(1.2e-2, rel=0.1)
    assert row["slope_below"] == pytest.approx(2.0, abs=0.2)
    assert row["slope_above"] == pytest.approx(0.7, abs=0.2)
    assert 0 < row["V_c_err"] < 3e-3
    assert row["V_c_err"] == pytest.approx(np.hypot(row["V_c_err_grid"],
                                                    row["V_c_err_samples"]))
    assert row["V_c_energy_estimate"] == pytest.approx(5e-3 * np.sqrt(4 * 1.74))
    assert row["V_c_energy_estimate_real_mass"] == pytest.approx(
        5e-3 * np.sqrt(4 * 1.74 / 1.48))


def test_curve_without_a_break_reports_no_threshold():
    """A pure power law V^1.3 with 10 % noise: the crossover fit alone would still return
    a V_c somewhere on the grid; the break test does not reject the single law, so the
    table gives no V_c and says why."""
    curve = lambda v: 0.05 * (v / 0.01) ** 1.3  # noqa: E731
    forced = A.fit_threshold(*_table(curve, noise=0.1)[["V", "broken_fraction"]].T.values)
    assert GRID[2] * (1 - 1e-9) <= forced[0] <= GRID[-3]  # a crossover exists for any data
    for seed in range(3):
        row = A.threshold(_table(curve, noise=0.1, seed=seed), u=5e-3, n_boot=20).iloc[0]
        assert row["break_detected"] == 0 and row["break_p"] >= A.BREAK_P, seed
        assert np.isnan(row["V_c"]) and np.isnan(row["V_c_err"])
        assert "no break" in row["method"]
        assert row["slope_single"] == pytest.approx(1.3, abs=0.15)


def test_a_weaker_pair_of_particles_shifts_the_curve_not_its_shape():
    """Two samples, one breaking 40 % more at every speed (the reference campaign's two
    pairs at N = 10^4 differ so): the offset is the sample's, not scatter about the curve.
    With an intercept per sample the bend of a broken law is detected at the noise of a
    single pair, and V_c comes out as without the offset; a pure power law with the same
    offset still shows no break."""
    broken = _table(lambda v: _broken(v, 1.0e-2, 2.0, 1.3), samples=2, noise=0.05,
                    spread=np.log(1.4), seed=4)
    row = A.threshold(broken, u=5e-3, n_boot=20).iloc[0]
    assert row["break_detected"] == 1 and row["V_c"] == pytest.approx(1.0e-2, rel=0.15)
    pooled = A.break_test(broken["V"], broken["broken_fraction"])  # one intercept
    assert pooled[0] < row["break_F"]
    straight = _table(lambda v: 0.05 * (v / 0.01) ** 1.6, samples=2, noise=0.05,
                      spread=np.log(1.4), seed=4)
    assert A.threshold(straight, u=5e-3, n_boot=20).iloc[0]["break_detected"] == 0


def test_each_branch_holds_three_speeds():
    """Data that bend between the second and third speed: the crossover cannot sit below
    the third speed (two points would fix the lower branch whatever the data)."""
    v_c, *_ = A.fit_threshold(GRID, [_broken(v, 0.007, 4.0, 1.0) for v in GRID])
    assert v_c >= GRID[2] * (1 - 1e-9)
    table = _table(lambda v: _broken(v, 0.007, 4.0, 1.0), noise=0.02)
    row = A.threshold(table, u=5e-3, n_boot=10).iloc[0]
    assert row["V_c"] == pytest.approx(GRID[2]) and row["V_c_at_edge"] == 1
    with pytest.raises(ValueError, match="5 or more speeds"):
        A.fit_threshold(GRID[:4], [_broken(v) for v in GRID[:4]])


def test_error_of_v_c_covers_a_dropped_grid_point():
    """The jackknife over speeds makes V_c's error cover how much V_c moves when one speed
    is dropped: the V_c of the grid without its lowest (or highest) speed lies within two
    errors of the full grid's, which the bootstrap over samples alone does not ensure (8 %
    noise: at 15 % a quadratic in ln V describes these eight speeds as well, and the break
    is not detected)."""
    table = _table(lambda v: _broken(v, 1.0e-2, 2.0, 0.7), noise=0.08, seed=3)
    row = A.threshold(table, u=5e-3, n_boot=50).iloc[0]
    assert row["break_detected"] == 1 and row["V_c_err_grid"] > 0
    for drop in (GRID[0], GRID[-1]):
        sub = table[table["V"] != drop]
        v_c = A.fit_threshold(sub["V"], sub["broken_fraction"], sub["sample"])[0]
        assert abs(v_c - row["V_c"]) < 2 * row["V_c_err"], drop


def test_error_of_a_group_ignores_the_other_groups():
    """A group's bootstrap error depends on its own runs: N = 10^4 alone and beside an
    N = 500 group (processed first) get the same V_c_err."""
    table = pd.concat([_table(lambda v: _broken(v), noise=0.05, seed=1, n=n)
                       for n in (500, 10_000)])
    both = A.threshold(table, u=5e-3, n_boot=30).set_index("N")
    alone = A.threshold(table[table["N"] == 10_000], u=5e-3, n_boot=30).set_index("N")
    assert both.loc[10_000, "V_c_err"] > 0
    assert both.loc[10_000, "V_c_err"] == alone.loc[10_000, "V_c_err"]


def test_threshold_with_too_few_speeds_says_so():
    """With fewer than 5 speeds that break bonds the table reports V_c = NaN and why."""
    rows = [{"N": 100, "b": 0.0, "V": v, "sample": s, "broken_fraction": 0.1 * v / 0.01,
             "bonds_per_disc_initial": 1.7} for v in (0.01, 0.03) for s in range(2)]
    thr = A.threshold(pd.DataFrame(rows), u=5e-3)
    assert np.isnan(thr.loc[0, "V_c"])
    assert "not fitted" in thr.loc[0, "method"]


def test_v_f_is_a_bound_where_m2_still_grows():
    """M2 that still grows at the top of the grid gives V_f > top speed, stated as a bound
    (``> 0.032``), never as the value 0.032; an interior peak gives a value inside the
    grid with its error."""
    rising = _table(_broken, m2=lambda v, s: 0.1 * v / 0.032)
    row = A.threshold(rising, u=5e-3, n_boot=20).iloc[0]
    assert np.isnan(row["V_f"]) and row["V_f_kind"] == "above"
    assert row["V_f_bound"] == pytest.approx(0.032) and row["V_f_text"] == "> 0.032"
    peaked = _table(_broken, m2=lambda v, s: 0.05 * np.exp(-np.log(v / 0.011) ** 2 / 0.05)
                    * (1 + 0.05 * s))
    row = A.threshold(peaked, u=5e-3, n_boot=20).iloc[0]
    assert row["V_f_kind"] == "value" and GRID[3] < row["V_f"] < GRID[5]
    assert row["V_f_text"].startswith(f"{row['V_f']:.3g} ± ")


def test_one_sample_crack_is_not_a_fragmentation_peak():
    """An M2 spike in one sample at one speed (one crack), a little M2 growing with V in the
    others: the mean peaks inside the grid, but the samples do not agree on it (the mean of
    a one-sample spike is its standard error), so it is passed over and the highest mean
    left, at the top speed, makes V_f a bound."""
    spike = _table(_broken, samples=2,
                   m2=lambda v, s: 0.1 if (s == 0 and v == 0.012) else 1e-4 * v / 0.032)
    row = A.threshold(spike, u=5e-3, n_boot=20).iloc[0]
    assert row["V_f_kind"] == "above" and np.isnan(row["V_f"])
    assert row["V_f_text"] == "> 0.032"


def test_one_sample_crack_is_not_a_peak_whatever_the_other_sample_holds():
    """The N = 10^4 case: one sample cracks at V = 0.010 (M2 = 0.085), the other holds a
    little more there (4e-5) than at the neighbouring speeds (1e-5, 3e-5), and both
    samples fragment at 0.024 (0.035 and 0.029, less at 0.032). The mean at 0.010 then
    stands above its neighbours by a hair more than its standard error (the mean of a
    one-sample spike is its standard error), which one standard error took for the peak;
    V_f is the peak both samples show, near 0.024."""
    background = {0.004: 6e-6, 0.006: 6e-6, 0.008: 1.1e-5, 0.010: 4e-5, 0.012: 3.1e-5,
                  0.016: 4e-5, 0.024: 0.032, 0.032: 0.018}

    def crack(v, s):
        if v == 0.010 and s == 0:
            return 0.085
        return background[v] * (1.1 if (v == 0.024 and s == 0) else 1.0)

    row = A.threshold(_table(_broken, samples=2, m2=crack), u=5e-3, n_boot=20).iloc[0]
    assert row["V_f_kind"] == "value" and GRID[5] < row["V_f"] < GRID[7]


def test_largest_local_slope_tells_a_step_from_a_power_law():
    """The steepest rise d ln f / d ln V: a power law V^1.3 gives 1.3 within its error on
    this grid; a step (f from 0.01 to 0.2 between 0.010 and 0.012) gives a slope far above
    it, beyond its error. V_90/V_10 gives 4.3 and 3.8 for V^1.0 and V^1.3 on this grid and
    cannot tell them apart; this metric can."""
    flat = A.seed_means(_table(lambda v: 0.05 * (v / 0.01) ** 1.3, noise=0.05),
                        ["broken_fraction"])
    slope, err, _ = A.max_local_slope(flat["V"], flat["broken_fraction"],
                                      flat["broken_fraction_se"])
    assert abs(slope - 1.3) < 3 * err + 0.3
    step = A.seed_means(_table(lambda v: 0.01 if v <= 0.010 else 0.2, noise=0.05),
                        ["broken_fraction"])
    s_step, e_step, v_mid = A.max_local_slope(step["V"], step["broken_fraction"],
                                              step["broken_fraction_se"])
    assert s_step > 10 and s_step - 3 * e_step > slope + 3 * err
    assert v_mid == pytest.approx(np.sqrt(0.010 * 0.012))


def test_energy_estimates_of_one_particle():
    """The bond energy of one particle, k_n u^2 N_bond, and the speed at which the initial
    kinetic energy M V^2 / 4 reaches it: with M = N m and with the discs' real mean mass
    (half of mass 1, half 1.96: 1.48 m), which is lower by sqrt(1.48)."""
    assert A.MEAN_DISC_MASS == pytest.approx(1.48)
    assert A.energy_estimate(8700, 5e-3) == pytest.approx(8700 * 2.5e-5)
    n, nb, u = 10_000, 1.74, 5e-3
    for mass in (1.0, A.MEAN_DISC_MASS):
        v = A.threshold_estimate(nb, u, mass)
        assert (n * mass) * v**2 / 4 == pytest.approx(A.energy_estimate(nb * n, u))
    assert A.threshold_estimate(nb, u) == pytest.approx(0.0132, abs=1e-4)
    assert A.threshold_estimate(nb, u, A.MEAN_DISC_MASS) == pytest.approx(0.0108, abs=1e-4)


def test_a_smooth_curvature_is_not_a_threshold():
    """A quadratic in ln V (a smooth bend, no crossover) with 3 % noise: a single power law
    is rejected, so a test against it alone would call this a break; against the smooth
    curvature the broken law gains nothing, and the table gives no V_c."""
    curve = lambda v: np.exp(np.log(0.05) + 1.6 * np.log(v / 0.01)  # noqa: E731
                             - 0.45 * np.log(v / 0.01) ** 2)
    table = _table(curve, noise=0.03, seed=2)
    row = A.threshold(table, u=5e-3, n_boot=10).iloc[0]
    assert row["break_p"] < A.BREAK_P  # curvature beats a straight line
    assert row["break_p_smooth"] >= A.BREAK_P and row["break_detected"] == 0
    assert np.isnan(row["V_c"]) and row["V_c_text"] == "no break"
    assert "quadratic" in row["method"]


def test_a_sharp_break_beats_the_smooth_curvature():
    """A broken power law, slope 3 below V_c = 0.011 and 0.5 above, 3 % noise: it beats
    both smooth laws, and V_c inside its search range is a value with an error."""
    table = _table(lambda v: _broken(v, 1.1e-2, 3.0, 0.5), noise=0.03, seed=5)
    row = A.threshold(table, u=5e-3, n_boot=20).iloc[0]
    assert row["break_p"] < A.BREAK_P and row["break_p_smooth"] < A.BREAK_P
    assert row["break_detected"] == 1 and row["V_c_at_edge"] == 0
    assert row["V_c"] == pytest.approx(1.1e-2, rel=0.1)
    value, err = row["V_c_text"].split(" ± ")
    assert float(value) == pytest.approx(row["V_c"], rel=1e-2) and float(err) > 0


def test_a_crossover_on_its_search_edge_is_a_bound():
    """Data that bend below the third speed put the crossover on the search range's lower
    edge: the table states a bound, with no symmetric error; adding two speeds below
    moves the edge, and the same curve then has its V_c inside the range."""
    curve = lambda v: _broken(v, 0.0055, 3.0, 0.8)  # noqa: E731
    row = A.threshold(_table(curve, noise=0.02), u=5e-3, n_boot=10).iloc[0]
    assert row["V_c_at_edge"] == 1 and row["V_c_search_low"] == pytest.approx(GRID[2])
    assert row["V_c_text"] == f"<= {GRID[2]:.3g}" and np.isnan(row["V_c_err"])
    wider = np.concatenate([[0.002, 0.003], GRID])
    row = A.threshold(_table(curve, speeds=wider, noise=0.02), u=5e-3, n_boot=10).iloc[0]
    assert row["V_c_at_edge"] == 0 and row["V_c"] == pytest.approx(0.0055, rel=0.15)
    assert "±" in row["V_c_text"]


def _ended(rows):
    cols = ["N", "b", "V", "sample", "end_reason", "V_n", "e", "e_tilde"]
    return pd.DataFrame(rows, columns=cols)


def test_restitution_table_keeps_stuck_runs_apart():
    """Settled (stuck) and separated runs at one speed are rows of their own, never
    averaged together; a run that reached t_max has no e; the t interval is for each
    class's own n."""
    t = _ended([(500, 0.0, 0.01, 0, "separated", 0.01, 0.20, 0.21),
                (500, 0.0, 0.01, 1, "separated", 0.01, 0.30, 0.29),
                (500, 0.0, 0.01, 2, "settled", 0.01, -0.01, -0.01),
                (500, 0.0, 0.02, 0, "t_max", 0.02, np.nan, np.nan)])
    r = A.restitution_table(t).set_index(["V", "end_class"])
    sep, stuck = r.loc[(0.01, "separated")], r.loc[(0.01, "settled")]
    assert sep["n_runs"] == 2 and sep["e"] == pytest.approx(0.25)
    assert sep["e_ci"] == pytest.approx(12.7062047 * 0.05, rel=1e-6)  # t for one dof
    assert stuck["n_runs"] == 1 and stuck["e"] == -0.01 and np.isnan(stuck["e_ci"])
    assert np.isnan(r.loc[(0.02, "t_max"), "e"])
    with pytest.raises(ValueError, match="end reason"):
        A.restitution_table(t.assign(end_reason="bounced"))


def test_b_pairs_compare_the_same_particles():
    """Three pairs of particles of different strength (factors 1, 2, 4 at every speed and
    b) where b = 0.6 breaks 0.7 times as much as b = 0 at the same speed: each pair's ratio
    is 0.7 exactly, so the paired interval is zero wide although the pairs' own fractions
    differ fourfold; at equal normal speed the b = 0 curve is read at V_n (within its
    speeds only)."""
    rows = []
    for s, strength in enumerate((1.0, 2.0, 4.0)):
        for v in GRID:
            for b, factor in ((0.0, 1.0), (0.6, 0.7)):
                rows.append({"N": 500, "b": b, "V": v, "sample": s, "V_n": v * (0.8 if b else 1.0),
                             "broken_fraction": factor * strength * 1e-2 * (v / 0.01) ** 2})
    p = A.b_pairs(pd.DataFrame(rows)).set_index(["compare", "V"], drop=False)
    at_v = p[p["compare"] == "V"]
    assert (at_v["n_pairs"] == 3).all()
    assert at_v["ratio"].to_numpy() == pytest.approx(0.7) and at_v["ln_ratio_ci"].max() < 1e-12
    at_vn = p[(p["compare"] == "V_n") & p["V"].notna()]
    assert at_vn["ratio"].to_numpy() == pytest.approx(0.7 / 0.8**2, rel=1e-9)
    assert GRID[0] not in set(at_vn["V"])  # V_n = 0.0032 lies below the b = 0 curve
    overall = p[(p["compare"] == "V") & p["V"].isna()].iloc[0]
    assert overall["n_pairs"] == 3 and overall["ratio"] == pytest.approx(0.7)

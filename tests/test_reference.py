"""The committed reference campaign (docs/reference/, from config/reference.yaml): every
table has its units file, the tables hold the rows the page cites, and the page's V_c(N)
table quotes the numbers of threshold_n.csv."""

import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "docs" / "reference"
CONFIG = yaml.safe_load((ROOT / "config" / "reference.yaml").read_text())


def table(name):
    return pd.read_csv(REF / f"{name}.csv")


@pytest.mark.parametrize("path", sorted([*REF.glob("*.csv"), *REF.glob("superseded/*.csv")]),
                         ids=lambda p: str(p.relative_to(REF)))
def test_every_table_has_its_units(path):
    if path.name.endswith(".units.csv"):
        return
    units = pd.read_csv(path.with_name(path.stem + ".units.csv"), keep_default_na=False)
    assert list(units["column"]) == list(pd.read_csv(path).columns)
    assert (units["units"] != "").all()


def test_threshold_against_n_has_every_size():
    t = table("threshold_n")
    sizes = sorted(CONFIG["threshold_n"]["N"] + [CONFIG["packing"]["N"]])
    assert sorted(t["N"]) == sizes
    for col in ("break_F", "break_p", "break_detected", "V_f_kind", "V_f_text",
                "max_local_slope", "max_local_slope_err", "V_c_energy_estimate",
                "V_c_energy_estimate_real_mass", "bonds_per_disc"):
        assert t[col].notna().all(), col
    # a crossover only where there is a break; V_f a value only where it is one
    assert (t["V_c"].notna() == (t["break_detected"] == 1)).all()
    assert (t["V_f"].notna() == (t["V_f_kind"] == "value")).all()


def test_collisions_are_the_grids_size():
    assert (table("collisions")["N"] == CONFIG["packing"]["N"]).all()


def test_progress_is_the_store_against_the_plan():
    """progress.csv is the campaign's state: a row for every run config/reference.yaml
    plans (collisions on the (b, V, sample) grid, shear runs on the (N, control, rate,
    sample) grid with Fig. 5's run, regime runs on each grid's (N, P, rate, sample)), each
    stored, to extend (a collision stored at a shorter t_max that it reached) or to run,
    as the store holds them now (no stored run twice or unplanned: campaign_progress
    refuses those); and the page states the counts."""
    import copy

    from crush.config import check
    from crush.reference import campaign_plan, campaign_progress

    cfg = check(copy.deepcopy(CONFIG))
    now = campaign_progress(REF, cfg)
    committed = pd.read_csv(REF / "progress.csv", keep_default_na=False)
    assert committed.equals(now), "progress.csv is not the store's state: run crush reference"
    assert len(now) == sum(len(v) for v in campaign_plan(cfg).values())
    counts = now["status"].value_counts()
    page = " ".join((REF / "README.md").read_text().split())
    assert (f"{len(now)} runs: {counts.get('stored', 0)} in the store, "
            f"{counts.get('to extend', 0)} to extend, {counts.get('to run', 0)} to run"
            in page)


def test_progress_refuses_a_store_that_is_not_the_configurations(tmp_path):
    """A stored run that the configuration does not plan, or one listed twice, is refused
    by name."""
    import copy
    import shutil

    from crush.config import check
    from crush.reference import campaign_progress

    cfg = check(copy.deepcopy(CONFIG))
    store = tmp_path / "store"
    store.mkdir()
    for name in ("collisions.csv", "shear.csv"):
        shutil.copyfile(REF / name, store / name)
    campaign_progress(store, cfg)
    c = pd.read_csv(store / "collisions.csv")
    pd.concat([c, c.iloc[:1]]).to_csv(store / "collisions.csv", index=False)
    with pytest.raises(ValueError, match="listed twice"):
        campaign_progress(store, cfg)
    c.assign(V=c["V"] + 1e-4).to_csv(store / "collisions.csv", index=False)
    with pytest.raises(ValueError, match="does not plan"):
        campaign_progress(store, cfg)


#: a row of the page's V_c(N) table: ``| N | V_c | F = .., p = .. | F = .., p = .. | V_f |
#: steepest slope | slope ratio | estimates |`` (the break test against a power law and
#: against a smooth bend)
ROW = re.compile(r"^\| (\d+) \| ([^|]+?) \| F = (-?[0-9.]+), p = ([0-9.]+) \| "
                 r"F = (-?[0-9.]+), p = ([0-9.]+) \| ([^|]+?) \| "
                 r"([0-9.]+) \+- ([0-9.]+) \| ([0-9.]+ \+- [0-9.]+|-) \| "
                 r"([0-9.]+) / ([0-9.]+) \|$", re.M)


def _close(text, value):
    return float(text) == pytest.approx(value, abs=0.6 * 10.0 ** -_decimals(text))


def test_page_quotes_the_tables():
    """Each row of the page's V_c(N) table matches threshold_n.csv to the digits printed:
    V_c with its error, a bound (on its search range's edge) or "no break", both break
    tests, V_f as the table states it (a value or a bound), the steepest slope and the
    slope ratio with errors, both energy estimates."""
    page = (REF / "README.md").read_text()
    t = table("threshold_n").set_index("N")
    rows = ROW.findall(page)
    assert sorted(int(r[0]) for r in rows) == sorted(t.index)
    for (n, v_c, f_stat, p, f_smooth, p_smooth, v_f, slope, slope_err, ratio, est,
         est_real) in rows:
        row = t.loc[int(n)]
        if row["break_detected"] and row["V_c_at_edge"]:
            kind, value = v_c.split()
            assert kind == row["V_c_text"].split()[0] and _close(value, row["V_c"])
        elif row["break_detected"]:
            value, err = v_c.split(" +- ")
            assert _close(value, row["V_c"]) and _close(err, row["V_c_err"])
        else:
            assert v_c == "no break" and ratio == "-"
        assert _close(f_stat, row["break_F"]) and _close(p, row["break_p"])
        assert _close(f_smooth, row["break_F_smooth"]) and _close(p_smooth,
                                                                  row["break_p_smooth"])
        assert v_f == row["V_f_text"]
        assert _close(slope, row["max_local_slope"]) and _close(slope_err,
                                                                row["max_local_slope_err"])
        if row["break_detected"]:
            value, err = ratio.split(" +- ")
            assert _close(value, row["slope_ratio"]) and _close(err, row["slope_ratio_err"])
        assert _close(est, row["V_c_energy_estimate"])
        assert _close(est_real, row["V_c_energy_estimate_real_mass"])


def _decimals(text):
    return len(text.split(".")[1]) if "." in text else 0


def test_job_times():
    times = table("job_times")
    assert {"rule", "job", "wall_s", "cpu_s"} <= set(times.columns)
    assert (times["wall_s"] >= 0).all()
    assert "collide" in set(times["rule"])


def test_earlier_shear_runs_the_page_quotes():
    """superseded/shear.csv, the one-sample runs of the earlier setup that the page's Figs. 5
    and 6 sections quote, holds Fig. 6's rates and Fig. 5's, each run to the configured
    strain, with the columns the page reads (stress and its block error, the particles'
    largest pieces)."""
    sh = table("superseded/shear")
    rates = sorted(set(CONFIG["shear"]["rates_log10"]) | {CONFIG["fig5"]["rate_log10"]})
    assert sorted(sh["rate_log10"]) == rates
    assert sh["strain_end"].to_numpy() == pytest.approx(CONFIG["shear"]["strain_end"], abs=1e-3)
    for col in ("shear_stress", "shear_stress_err", "P", "whole_particles",
                "largest_piece_min", "largest_piece_max"):
        assert sh[col].notna().all(), col


def test_series_end_where_the_runs_ended():
    """Every N = 500 and 2000 run has its reduced series; each ends at its run's end and
    says how, its last relative normal velocity gives the table's e~ (e~ = V.n(t_c)/V_n),
    and the page's count of ends (9 separated, 28 settled, 11 at t_max) is the series'."""
    import xarray as xr

    runs = table("threshold_n_runs")
    runs = runs[runs["N"] != CONFIG["packing"]["N"]]
    paths = sorted((REF / "series" / "threshold_n").glob("N*/*.nc"))
    assert len(paths) == len(runs)
    assert sum(p.stat().st_size for p in paths) < 4e6
    ends = {}
    for path in paths:
        with xr.open_dataset(path) as ds:
            n = int(path.parent.name[1:])
            row = runs[(runs["N"] == n) & (runs["V"] == float(ds.V))
                       & (runs["sample"] == int(ds.attrs["sample"]))].iloc[0]
            reason = ds.end_reason.item()
            assert reason == row["end_reason"]
            ends[reason] = ends.get(reason, 0) + 1
            if reason != "t_max":
                assert float(ds.t[-1]) == row["t_contact_end"]
                assert float(ds.v_n_largest[-1]) / float(ds.V_n) == pytest.approx(
                    row["e_tilde"], rel=1e-9)
            if reason == "separated":
                assert float(ds.v_n_largest[-1]) > 0 and row["e"] >= 0
    assert ends == {"separated": 9, "settled": 28, "t_max": 11}
    page = (REF / "README.md").read_text()
    assert "9 separated (all at V <= 0.008), 28\nsettled and 11 reached t_max" in page


def test_grid_series_end_where_the_runs_ended():
    """Every N = 10^4 run of the grid has its reduced series, which ends at the run's end
    and says how (the table's ``end_reason``); a run that ended before t_max gives the
    table's e~ from its last relative normal velocity; no head-on run that separated has
    e < 0; and the page's count of the grid's ends is the series'."""
    import xarray as xr

    grid = table("collisions")
    paths = sorted((REF / "series").glob("V*_b*_s*.nc"))
    assert len(paths) == len(grid)
    assert sum(p.stat().st_size for p in paths) < 4e6
    ends = {"separated": 0, "settled": 0, "t_max": 0}
    for path in paths:
        with xr.open_dataset(path) as ds:
            row = grid[(grid["V"] == float(ds.V)) & (grid["b"] == float(ds.b))
                       & (grid["sample"] == int(ds.attrs["sample"]))].iloc[0]
            reason = ds.end_reason.item()
            assert reason == row["end_reason"]
            ends[reason] += 1
            if reason != "t_max":
                assert float(ds.t[-1]) == row["t_contact_end"]
                assert float(ds.v_n_largest[-1]) / float(ds.V_n) == pytest.approx(
                    row["e_tilde"], rel=1e-9)
            if reason == "separated" and row["b"] == 0.0:
                assert row["e"] >= 0
    page = " ".join((REF / "README.md").read_text().split())
    assert (f"Of the {len(grid)} runs at N = 10^4, {ends['separated']} separated, "
            f"{ends['settled']} settled and {ends['t_max']} reached t_max") in page


def sensitivity_rows(t):
    """The page's rows for the sensitivity table ``t``: the threshold's (variants with
    collisions) and the shear's (variants with shear runs), to the digits printed."""
    vc, sh = [], []
    for _, r in t.iterrows():
        if r.n_collision_runs > 0:
            vc.append(f"| `{r.variant}` | {r.V_c:.4f} +- {r.V_c_err:.4f} | "
                      f"{r.max_local_slope:.2f} +- {r.max_local_slope_err:.2f} | "
                      f"{r.slope_ratio:.2f} +- {r.slope_ratio_err:.2f} |")
        if r.n_shear_samples > 0:
            sh.append(f"| `{r.variant}` | {r.control} | {r.flatness_slow:.2f} +- "
                      f"{r.flatness_slow_err:.2f} | {r.flatness_fast:.2f} +- "
                      f"{r.flatness_fast_err:.2f} | {r.rate_spread:.2f} +- "
                      f"{r.rate_spread_err:.2f} | {r.broken_fraction_slow:.3f} | "
                      f"{r.P_yy_late_fast:.2e} |")
    return vc, sh


def test_sensitivity_page_quotes_its_table():
    """docs/reference/sensitivity.md: the committed table has every variant of the
    default study, in its order, each reaching what its changes reach (collisions for
    physics, packing and collision keys, shear for physics, packing, shear keys and the
    control), and the page's two tables are its rows to the digits printed."""
    from crush.config import load_schema
    from crush.sensitivity import experiments

    t = table("sensitivity")
    variants = load_schema()["properties"]["sensitivity"]["properties"]["variants"]["default"]
    assert list(t["variant"]) == list(variants)
    for _, r in t.iterrows():
        reach = experiments(variants[r.variant])
        assert (r.n_collision_runs == 24) == ("collision" in reach), r.variant
        assert (r.n_shear_samples == 1) == ("shear" in reach), r.variant
    page = (REF / "sensitivity.md").read_text()
    vc, sh = sensitivity_rows(t)
    for line in vc + sh:
        assert line in page, line


def test_sensitivity_page_quotes_the_slowest_rate():
    """The paper's slowest rate for the default and the pressure variant
    (sensitivity_rates.csv: three rates, two variants): the page's row per variant to the
    digits printed, the slowest rate 10^-4.5 with its flatness, breakage, normal stress
    and the spread from the fastest rate."""
    t = table("sensitivity_rates")
    assert list(t["variant"]) == ["default", "pressure"]
    assert list(t["control"]) == ["volume", "pressure"]
    page = (REF / "sensitivity.md").read_text()
    for _, r in t.iterrows():
        line = (f"| `{r.variant}` | {r.control} | {r.flatness_slow:.2f} +- "
                f"{r.flatness_slow_err:.2f} | {r.broken_fraction_slow:.3f} | "
                f"{r.P_yy_late_slow:.2e} | {r.rate_spread:.2f} +- {r.rate_spread_err:.2f} |")
        assert line in page, line


def test_shear_store_holds_a_series_per_run():
    """Every row of shear.csv has its series in series/shear/ (and no series lacks its row),
    each run to the configured strain, its series ending where its row says."""
    import xarray as xr

    sh = table("shear")
    paths = sorted((REF / "series" / "shear").glob("N*/*/*.nc"))
    assert len(paths) == len(sh) > 0
    for path in paths:
        with xr.open_dataset(path) as ds:
            row = sh[(sh["N"] == int(ds.N)) & (sh["control"] == str(ds.control.values))
                     & (sh["rate_log10"] == float(ds.attrs["rate_log10"]))
                     & (sh["sample"] == int(ds.attrs["sample"]))]
            assert len(row) == 1, path
            assert float(ds.strain[-1]) == pytest.approx(row["strain_end"].iloc[0])
            assert float(ds.strain[-1]) == pytest.approx(CONFIG["shear"]["strain_end"],
                                                         abs=1e-3)


def flatness_rows(t):
    """The page's rows for shear_flatness.csv, to the digits printed."""
    return [f"| {r.N} | {r.control} | 10^{r.rate_log10:g} | {r.n_samples} | "
            f"{r.tau_early:.2e} ± {r.tau_early_err:.1e} | {r.tau_late:.2e} ± "
            f"{r.tau_late_err:.1e} | {r.flatness:.2f} ± {r.flatness_err:.2f} | "
            f"{r.mu_late:.2f} | {r.broken_fraction:.3f} |" for r in t.itertuples()]


def test_page_quotes_the_flatness_table():
    """The page's table of the complete campaign's shear so far is shear_flatness.csv."""
    page = (REF / "README.md").read_text()
    rows = flatness_rows(table("shear_flatness"))
    assert rows
    for row in rows:
        assert row in page, row



def test_page_quotes_the_flatness_after_the_transient():
    """The page's table of the flatness in the regime study's windows is shear_flatness.csv's,
    row by row, to the digits printed, with the windows it names."""
    page = (REF / "README.md").read_text()
    t = table("shear_flatness")
    assert (t["window_after_0"] == "2-4 against 8-10").all()
    assert (t["window_after_1"] == "3-5 against 6-10").all()
    for r in t.itertuples():
        row = (f"| {r.N} | {r.control} | 10^{r.rate_log10:g} | {r.n_samples} | "
               f"{r.flatness:.2f} ± {r.flatness_err:.2f} | {r.flatness_after_0:.2f} ± "
               f"{r.flatness_after_0_err:.2f} | {r.flatness_after_1:.2f} ± "
               f"{r.flatness_after_1_err:.2f} |")
        assert row in page, row


def test_page_quotes_the_energy_of_the_broken_bonds():
    """The page's table of the energy the broken bonds take at b = 0 is collisions.csv's
    mean over the pairs at every speed, to the digits printed."""
    page = (REF / "README.md").read_text()
    c = table("collisions")
    g = c[c["b"] == 0.0].groupby("V").agg(f=("broken_fraction", "mean"),
                                          share=("share_released_by_breaks", "mean"),
                                          n=("sample", "count"))
    assert g["share"].max() < 0.035  # the page's "3 % of E0 or less"
    for v, r in g.iterrows():
        row = f"| {v:g} | {int(r.n)} | {r.f:.4f} | {r.share:.4f} |"
        assert row in page, row


def regime_rows(cells):
    """The page's rows for regime_cells.csv, to the digits printed."""
    def ci(x):
        return "-" if pd.isna(x) else f"{x:.1g}"

    return [f"| {r.N} | {r.P_target:.3g} | {r.load:.2g} | 10^{r.rate_log10:g} | {r.n_samples} | "
            f"{r.tau:.3g} ± {ci(r.tau_ci)} | {r.mu:.2f} ± {ci(r.mu_ci)} | {r.phi:.3f} | "
            f"{r.I_D:.2g} | {r.I_k:.2g} | {r.broken_fraction:.3f} | {r.flatness:.2f} ± "
            f"{ci(r.flatness_ci)} | {r.flatness_1:.2f} ± {ci(r.flatness_1_ci)} | "
            f"{r.rate_spread:.2f} ± {ci(r.rate_spread_ci)} |" for r in cells.itertuples()]


def test_page_quotes_the_regime_table():
    """The page's table of the regime study is regime_cells.csv, every (N, P, rate) the
    store holds, to the digits printed; regime_cells.csv is the cells of regime.csv's runs
    (crush.regime.cell_table), and every run of regime.csv has its series."""
    import copy

    from crush.config import check
    from crush.regime import cell_table

    cfg = check(copy.deepcopy(CONFIG))
    runs, cells = table("regime"), table("regime_cells")
    again = cell_table(runs, len(cfg["regime"]["flatness_windows"]))
    pd.testing.assert_frame_equal(again, cells, check_dtype=False)
    for r in runs.itertuples():
        assert (REF / "series" / "regime" / f"N{r.N}" / f"P{r.P_target:g}"
                / f"rate1e{r.rate_log10:g}_s{r.sample}.nc").exists()
    page = (REF / "README.md").read_text()
    for row in regime_rows(cells):
        assert row in page, row


def test_page_quotes_the_paired_b_ratios_and_v_c():
    """The decisive tests' sentences on b and V_c are b_pairs.csv's and threshold.csv's:
    the paired ratios over all speeds with their intervals and n, and V_c at b = 0 as the
    table states it (a value with its error, or a bound)."""
    page = " ".join((REF / "README.md").read_text().split())
    p = table("b_pairs")
    overall = p[p["V"].isna()].set_index(["b", "compare"])
    six, six_n = overall.loc[(0.6, "V")], overall.loc[(0.6, "V_n")]
    three = overall.loc[(0.3, "V")]
    assert (f"f(0.6 D)/f(0) paired over all speeds is {six.ratio:.2f}, 95 % t interval "
            f"{six.ratio_low:.2g}-{six.ratio_high:.2g} ({six_n.ratio:.2f}, "
            f"{six_n.ratio_low:.2g}-{six_n.ratio_high:.2g}, at equal normal speed); "
            f"f(0.3 D)/f(0) {three.ratio:.2f} ({three.ratio_low:.2g}-{three.ratio_high:.2g}) "
            f"(`b_pairs.csv`, n = {int(six.n_pairs)})") in page
    t = table("threshold").set_index("b")
    assert f"V_c = {t.loc[0.0, 'V_c_text']} (`threshold.csv`)" in page

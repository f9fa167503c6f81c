"""The committed reference campaign (docs/reference/, from config/reference.yaml): every
table has its units file, the tables hold the rows the page reads, the series are the
runs', and the results page is the one its tables render (crush.dev.page)."""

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
    from crush.dev.reference import campaign_plan, campaign_progress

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
    from crush.dev.reference import campaign_progress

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


def test_job_times():
    times = table("job_times")
    assert {"rule", "job", "wall_s", "cpu_s"} <= set(times.columns)
    assert (times["wall_s"] >= 0).all()
    assert "collide" in set(times["rule"])


def test_series_end_where_the_runs_ended():
    """Every N = 500 and 2000 run has its reduced series; each ends at its run's end and
    says how, its last relative normal velocity gives the table's e~ (e~ = V.n(t_c)/V_n),
    and the counts of ends are the series'."""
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
    assert ends == runs["end_reason"].value_counts().to_dict()


def test_grid_series_end_where_the_runs_ended():
    """Every N = 10^4 run of the grid has its reduced series, which ends at the run's end
    and says how (the table's ``end_reason``); a run that ended before t_max gives the
    table's e~ from its last relative normal velocity; and the page's count of the grid's
    ends is the series'."""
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
    page = " ".join((REF / "README.md").read_text().split())
    assert (f"Of the {len(grid)} runs {ends['separated']} separated, "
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
    from crush.plan import experiments
    from crush.schema import load_schema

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


def test_regime_cells_are_the_runs_cells():
    """regime_cells.csv is the cells of regime.csv's runs (crush.regime.cell_table), and
    every run of regime.csv has its series."""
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




def test_page_is_rendered_from_the_store():
    """docs/reference/README.md is what crush.dev.page renders from the store's tables now, so
    that no number on it can differ from its table (run ``python -m crush.dev.reference
    results docs/reference --reanalyse`` after a change of the store or of the page's
    code)."""
    import copy

    from crush.config import check
    from crush.dev.page import render

    cfg = check(copy.deepcopy(CONFIG))
    assert render(REF, cfg) == (REF / "README.md").read_text(), \
        "docs/reference/README.md is not its tables' page: run crush reference --reanalyse"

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


@pytest.mark.parametrize("path", sorted(REF.glob("*.csv")), ids=lambda p: p.name)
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


def test_collisions_cover_the_grid():
    c = table("collisions")
    grid = sorted(CONFIG["collision"]["V"])
    assert (c["N"] == CONFIG["packing"]["N"]).all()
    assert sorted(c.loc[c["b"] == 0.0, "V"]) == sorted(grid * CONFIG["samples"])


#: a row of the page's V_c(N) table:
#: ``| N | V_c | F = .., p = .. | V_f | steepest slope | slope ratio | estimates |``
ROW = re.compile(r"^\| (\d+) \| ([^|]+?) \| F = ([0-9.]+), p = ([0-9.]+) \| ([^|]+?) \| "
                 r"([0-9.]+) \+- ([0-9.]+) \| ([0-9.]+ \+- [0-9.]+|-) \| "
                 r"([0-9.]+) / ([0-9.]+) \|$", re.M)


def _close(text, value):
    return float(text) == pytest.approx(value, abs=0.6 * 10.0 ** -_decimals(text))


def test_page_quotes_the_tables():
    """Each row of the page's V_c(N) table matches threshold_n.csv to the digits printed:
    V_c with its error or "no break", the break test, V_f as the table states it (a value
    or a bound), the steepest slope and the slope ratio with errors, both energy
    estimates."""
    page = (REF / "README.md").read_text()
    t = table("threshold_n").set_index("N")
    rows = ROW.findall(page)
    assert sorted(int(r[0]) for r in rows) == sorted(t.index)
    for n, v_c, f_stat, p, v_f, slope, slope_err, ratio, est, est_real in rows:
        row = t.loc[int(n)]
        if row["break_detected"]:
            value, err = v_c.split(" +- ")
            assert _close(value, row["V_c"]) and _close(err, row["V_c_err"])
        else:
            assert v_c == "no break" and ratio == "-"
        assert _close(f_stat, row["break_F"]) and _close(p, row["break_p"])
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


def test_shear_runs_reach_strain_10_at_every_rate():
    """shear.csv holds Fig. 6's rates and Fig. 5's, each run to the configured strain, with
    the columns the page reads (stress and its block error, the particles' largest pieces)."""
    sh = table("shear")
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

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
    for col in ("V_c", "V_c_err", "V_f", "V_f_err", "V_10", "V_90", "rise_ratio",
                "V_c_energy_estimate", "bonds_per_disc"):
        assert t[col].notna().all() or col.endswith("_err"), col


def test_collisions_cover_the_grid():
    c = table("collisions")
    grid = sorted(CONFIG["collision"]["V"])
    assert (c["N"] == CONFIG["packing"]["N"]).all()
    assert sorted(c.loc[c["b"] == 0.0, "V"]) == sorted(grid * CONFIG["samples"])


def test_page_quotes_the_tables():
    """Each row of the page's V_c(N) table (``| N | V_c | V_f | V_10 - V_90 | ...``)
    matches threshold_n.csv to the digits printed."""
    page = (REF / "README.md").read_text()
    t = table("threshold_n").set_index("N")
    rows = re.findall(r"^\| (\d+) \| ([0-9.]+) (?:\+- ([0-9.]+) )?\| ([0-9.]+) \|", page, re.M)
    assert sorted(int(n) for n, *_ in rows) == sorted(t.index)
    for n, v_c, _, v_f in rows:
        row = t.loc[int(n)]
        assert float(v_c) == pytest.approx(row["V_c"], abs=0.6 * 10.0 ** -_decimals(v_c))
        assert float(v_f) == pytest.approx(row["V_f"], abs=0.6 * 10.0 ** -_decimals(v_f))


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

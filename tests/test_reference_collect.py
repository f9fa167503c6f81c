"""``python -m crush.dev.reference``: adding a sitting's products to the store keeps the job
times of jobs the sitting did not redo and writes each collision's series at a reduced
cadence that still ends at the run's end; a table of another analysis is replaced, not
mixed; the store redrawn from what it holds gives the committed thresholds. (Two sittings
on the real workflow: tests/test_workflow.py.)"""

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from crush import packing as P
from crush.collision import run_collision
from crush.config import check
from crush.dev.reference import SERIES_SAMPLES, collect, merge_rows, series_dataset
from crush.io import read_dataset

ROOT = Path(__file__).resolve().parents[1]


def reference_config():
    cfg = yaml.safe_load((ROOT / "config" / "reference.yaml").read_text())
    check(cfg)
    return cfg


def _bench(path, seconds):
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"s": [seconds], "cpu_time": [seconds], "max_rss": [100.0]}).to_csv(
        path, sep="\t", index=False)


def test_collect_merges_job_times_and_reduces_series(tmp_path):
    particles = []
    for seed in (0, 1):
        relaxed, _ = P.relax(P.place(100, seed))
        particles.append((relaxed, P.detect_bonds(relaxed)))
    ds = run_collision(*particles[0], *particles[1], 0.02, 0.0, t_max=1500.0, sample_dt=0.5)
    results, out = tmp_path / "results", tmp_path / "out"
    (results / "collision").mkdir(parents=True)
    ds.to_netcdf(results / "collision" / "V0.02_b0_s0.nc")
    _bench(results / "benchmarks" / "collide" / "V0.02_b0_s0.tsv", 12.0)
    out.mkdir()
    pd.DataFrame({"rule": ["shear_run", "collide"], "job": ["x", "V0.02_b0_s0"],
                  "wall_s": [5.0, 99.0], "cpu_s": [5.0, 99.0], "max_rss_MB": [1.0, 1.0]}
                 ).to_csv(out / "job_times.csv", index=False)
    copied, missing = collect(results, out, reference_config())
    times = pd.read_csv(out / "job_times.csv").set_index("job")
    assert times.loc["x", "wall_s"] == 5.0  # kept: not rerun
    assert times.loc["V0.02_b0_s0", "wall_s"] == 12.0  # replaced by the new run
    assert "series/V0.02_b0_s0.nc" in copied and "collisions.csv" in copied
    assert "fig6.png" in missing  # no shear runs: not drawn
    assert pd.read_csv(out / "collisions.csv")["V"].tolist() == [0.02]
    reduced = read_dataset(out / "series" / "V0.02_b0_s0.nc")
    assert ds.sizes["t"] > SERIES_SAMPLES + 1 >= reduced.sizes["t"]
    assert float(reduced.t[-1]) == float(ds.t[-1])
    assert reduced.end_reason.item() == ds.end_reason.item()
    np.testing.assert_array_equal(reduced.break_time, ds.break_time)
    assert reduced.v_n_largest.attrs["reduced_units"] == "d sqrt(k_n/m)"
    assert series_dataset(ds, samples=10).sizes["t"] <= 11
    assert int(reduced.fragments_in_bin.sum()) == int(ds.fragments_in_bin.sum())


def test_merge_rows_replaces_a_run_made_again_and_never_mixes_analyses():
    old = pd.DataFrame({"N": [1, 1], "V": [0.1, 0.2], "x": [1.0, 2.0]})
    new = pd.DataFrame({"N": [1, 1], "V": [0.2, 0.3], "x": [5.0, 6.0]})
    merged, dropped = merge_rows(old, new, ("N", "V"))
    assert merged["V"].tolist() == [0.1, 0.2, 0.3] and merged["x"].tolist() == [1.0, 5.0, 6.0]
    assert dropped == 0
    other = old.rename(columns={"x": "y"})  # another analysis' columns
    merged, dropped = merge_rows(other, new, ("N", "V"))
    assert merged["V"].tolist() == [0.2, 0.3] and dropped == 2
    assert merge_rows(None, new, ("N", "V"))[0].equals(new)
    more = new.assign(y=[7.0, 8.0])  # an analysis that added a column keeps the old rows
    merged, dropped = merge_rows(old, more, ("N", "V"))
    assert dropped == 0 and merged["V"].tolist() == [0.1, 0.2, 0.3]
    assert np.isnan(merged["y"].iloc[0]) and merged["y"].tolist()[1:] == [7.0, 8.0]
    keyed = more.assign(control=["volume", "volume"])  # a new column that names a run
    assert merge_rows(old, keyed[["N", "control", "V", "x", "y"]], ("N", "control", "V"))[1] == 2


def test_rebuild_recomputes_the_committed_thresholds_from_the_store(tmp_path):
    """``--reanalyse`` on a copy of docs/reference/ rewrites the threshold tables from its
    per-run tables: the same sizes, the same thresholds as committed, the per-run rows
    unchanged, every threshold with its break test, and the figures drawn from tables."""
    from crush.dev.reference import rebuild

    out = tmp_path / "reference"
    shutil.copytree(ROOT / "docs" / "reference", out)
    cfg = reference_config()
    before = pd.read_csv(out / "collisions.csv")
    written, _ = rebuild(out, cfg)
    assert {"threshold.csv", "threshold_n.csv", "fig3.png", "fig_vc_n.png"} <= set(written)
    for name in ("threshold", "threshold_n"):
        pd.testing.assert_frame_equal(pd.read_csv(out / f"{name}.csv"),
                                      pd.read_csv(ROOT / "docs" / "reference" / f"{name}.csv"))
    per_n = pd.read_csv(out / "threshold_n.csv")
    assert sorted(per_n["N"]) == sorted(cfg["threshold_n"]["N"] + [cfg["packing"]["N"]])
    assert per_n["break_p"].notna().all()
    pd.testing.assert_frame_equal(pd.read_csv(out / "collisions.csv"), before)

"""Collect a run's products for the repository: ``python -m crush.reference RESULTS OUT``
copies the tables (CSV with their ``.units.csv``) and figures (PNG) that the run made from
``RESULTS`` (a workflow's ``results/``) into ``OUT`` (e.g. ``docs/reference/``) and writes
``OUT/job_times.csv`` (with ``job_times.units.csv``): the wall and CPU time of every job
from Snakemake's benchmark files, merged with the jobs ``OUT`` already lists (a job run
again replaces its row). It also writes, for every collision run of the grid, its time
series at a reduced cadence (``OUT/series/``: ``series_dataset``), a few hundred kB each,
so that the numbers a page reads off a run's course can be checked without the run.
Products the run has not made yet are listed, not invented; running it again after more of
the campaign has finished updates ``OUT``.
"""

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from .io import read_dataset, write_table

TABLES = ("collisions", "threshold", "threshold_n", "threshold_n_runs", "shear")
FIGURES = ("fig1", "fig2", "fig3", "fig4", "threshold", "fig5", "fig6", "fig_fragments",
           "fig_energy", "fig_vc_n")
JOB_UNITS = {"rule": "-", "job": "-", "wall_s": "s", "cpu_s": "s", "max_rss_MB": "MB"}
#: the time series of a collision that the reduced copy keeps
SERIES = ("n_bond", "contacts_between_bodies", "contacts_between_largest", "v_n_largest",
          "largest_com_x", "largest_com_y", "largest_com_vx", "largest_com_vy",
          "kinetic_energy", "bond_energy", "contact_energy", "energy_error")
#: the scalars it keeps
SERIES_SCALARS = ("N", "V", "b", "D", "dt", "V_n", "e", "e_tilde", "t_contact_start",
                  "t_contact_end", "end_reason", "end_window", "broken_fraction")
#: samples a reduced series keeps at most (plus the last)
SERIES_SAMPLES = 600


def job_times(results):
    """One row per job with a benchmark file under ``results/benchmarks``: the rule (the
    benchmark's folder), the job (its file name), wall and CPU time [s], peak memory [MB]."""
    rows = []
    root = Path(results) / "benchmarks"
    for path in sorted(root.rglob("*.tsv")):
        bench = pd.read_csv(path, sep="\t")
        rows.append({"rule": str(path.parent.relative_to(root)), "job": path.stem,
                     "wall_s": float(bench["s"].iloc[-1]),
                     "cpu_s": float(bench["cpu_time"].iloc[-1]),
                     "max_rss_MB": float(bench["max_rss"].iloc[-1])})
    return pd.DataFrame(rows, columns=list(JOB_UNITS))


def series_dataset(ds, samples=SERIES_SAMPLES):
    """A collision run's time series at a reduced cadence: every k-th sample (k such that
    at most ``samples`` remain) and the last one (the end of the run), the variables of
    ``SERIES`` with their attributes, the scalars of ``SERIES_SCALARS``, every broken
    bond's time, and the run's provenance attributes plus the cadence kept."""
    n = ds.sizes["t"]
    every = max(1, int(np.ceil(n / samples)))
    keep = np.unique(np.append(np.arange(0, n, every), n - 1))
    out = ds[[v for v in SERIES if v in ds]].isel(t=keep)
    for name in SERIES_SCALARS:
        if name in ds:
            out[name] = ds[name]
    out["break_time"] = ds["break_time"]
    out.encoding = {}
    out.attrs = {**ds.attrs, "reduced_cadence": f"every {every} samples of the run and its "
                 "last; scalars and break times complete"}
    return out


def job_rows(results, out):
    """``job_times(results)`` merged with the rows of ``out/job_times.csv``: a job both
    list takes the new row."""
    new = job_times(results)
    old_path = Path(out) / "job_times.csv"
    if not old_path.exists():
        return new
    old = pd.read_csv(old_path)
    key = set(zip(new["rule"], new["job"]))
    old = old[[(r, j) not in key for r, j in zip(old["rule"], old["job"])]]
    both = pd.concat([old, new], ignore_index=True)
    return both.sort_values(["rule", "job"]).reset_index(drop=True)[list(JOB_UNITS)]


def collect(results, out):
    """Copy the products of ``results`` into ``out``; returns ``(copied, missing)`` names."""
    results, out = Path(results), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    copied, missing = [], []
    for name in TABLES:
        src = results / "tables" / f"{name}.csv"
        if not src.exists():
            missing.append(f"tables/{name}.csv")
            continue
        shutil.copyfile(src, out / src.name)
        copied.append(src.name)
        units = src.with_name(f"{name}.units.csv")
        if units.exists():
            shutil.copyfile(units, out / units.name)
    for name in FIGURES:
        src = results / "figures" / f"{name}.png"
        if src.exists():
            shutil.copyfile(src, out / src.name)
            copied.append(src.name)
        else:
            missing.append(f"figures/{name}.png")
    write_table(job_rows(results, out), out / "job_times.csv", out / "job_times.units.csv",
                JOB_UNITS)
    copied.append("job_times.csv")
    runs = sorted((results / "collision").glob("*.nc"))
    if runs:
        (out / "series").mkdir(exist_ok=True)
    for path in runs:
        reduced = series_dataset(read_dataset(path))
        reduced.to_netcdf(out / "series" / path.name, engine="netcdf4",
                          encoding={v: {"zlib": True} for v in reduced.data_vars
                                    if reduced[v].dtype.kind in "fiu"})
        copied.append(f"series/{path.name}")
    return copied, missing


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m crush.reference", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="the workflow's results/ folder")
    ap.add_argument("out", help="where the products go (e.g. docs/reference)")
    args = ap.parse_args(argv)
    if not (Path(args.results) / "benchmarks").is_dir():
        ap.error(f"{args.results} has no benchmarks/: not a workflow's results folder")
    copied, missing = collect(args.results, args.out)
    print(f"copied {len(copied)}: {', '.join(copied)}")
    print(f"not made yet ({len(missing)}): {', '.join(missing) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

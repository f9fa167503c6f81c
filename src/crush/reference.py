"""Collect a run's products for the repository: ``python -m crush.reference RESULTS OUT``
copies the tables (CSV with their ``.units.csv``) and figures (PNG) that the run made from
``RESULTS`` (a workflow's ``results/``) into ``OUT`` (e.g. ``docs/reference/``) and writes
``OUT/job_times.csv`` (with ``job_times.units.csv``): the wall and CPU time of every job
from Snakemake's benchmark files, merged with the jobs ``OUT`` already lists (a job run
again replaces its row). It also writes, for every collision run of the grid, its time
series at a reduced cadence (``OUT/series/``: ``series_dataset``), some 40 kB each,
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
import yaml

from .config import check
from .io import read_dataset, write_table

TABLES = ("collisions", "threshold", "threshold_n", "threshold_n_runs", "shear",
          "shear_flatness", "convergence", "convergence_threshold")
FIGURES = ("fig1", "fig2", "fig3", "fig4", "threshold", "fig5", "fig6", "fig6_pressure",
           "fig_fragments", "fig_energy", "fig_vc_n")
JOB_UNITS = {"rule": "-", "job": "-", "wall_s": "s", "cpu_s": "s", "max_rss_MB": "MB"}
#: the time series of a collision that the reduced copy keeps
SERIES = ("n_bond", "contacts_between_bodies", "contacts_between_largest", "v_n_largest",
          "largest_com_x", "largest_com_y", "largest_com_vx", "largest_com_vy",
          "kinetic_energy", "bond_energy", "contact_energy", "energy_error")
#: the scalars it keeps
SERIES_SCALARS = ("N", "V", "b", "D", "dt", "V_n", "e", "e_tilde", "t_contact_start",
                  "t_contact_end", "end_reason", "end_window", "broken_fraction")
#: samples a reduced series keeps at most (plus the last)
SERIES_SAMPLES = 250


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
        write_series(read_dataset(path), out / "series" / path.name)
        copied.append(f"series/{path.name}")
    return copied, missing


def write_series(ds, path):
    """Write ``series_dataset(ds)`` to ``path``, as classic NetCDF (64-bit offsets): for a
    few hundred samples HDF5's own overhead would outweigh the data."""
    series_dataset(ds).to_netcdf(path, engine="netcdf4", format="NETCDF3_64BIT")


def reanalyse(out, config, threshold_n_runs=None):
    """Recompute the page's threshold tables and the figures drawn from tables alone from
    the per-run tables in ``out`` (for an analysis that changed while the runs did not):
    ``threshold.csv`` from ``collisions.csv``; ``threshold_n.csv`` from the b = 0 rows of
    ``collisions.csv`` and ``threshold_n_runs`` (collision NetCDF files of the other sizes,
    whose rows replace those of ``threshold_n_runs.csv``); ``fig3``, ``threshold``,
    ``fig_vc_n``, ``fig_energy`` and ``fig_fragments`` (without the pooled mass
    distribution, which needs the runs), and ``fig4`` from the threshold_n runs where they
    carry the end of each collision; and those runs' series at a reduced cadence
    (``OUT/series/threshold_n/N<N>/``). ``config``: the campaign's config, checked
    (``crush.config.check``). Returns the names written."""
    import matplotlib

    matplotlib.use("Agg")
    from . import analysis as A
    from . import figures as F
    out, cfg = Path(out), config
    u = cfg["packing"]["u"]
    grid = pd.read_csv(out / "collisions.csv")
    thresholds = A.threshold(grid, u)
    thresholds[["tau", "tau_err", "tau_runs"]] = np.nan, np.nan, 0
    write_table(thresholds, out / "threshold.csv", out / "threshold.units.csv",
                A.THRESHOLD_UNITS)
    if threshold_n_runs:
        others = A.collision_table(threshold_n_runs)
        for path in map(Path, threshold_n_runs):  # their series: OUT/series/threshold_n/N../
            folder = out / "series" / "threshold_n" / path.parent.name
            folder.mkdir(parents=True, exist_ok=True)
            write_series(read_dataset(path), folder / path.name)
    else:
        others = pd.read_csv(out / "threshold_n_runs.csv")
        others = others[others["N"] != int(grid["N"].iloc[0])]
    b = cfg["threshold_n"]["b"]
    runs = pd.concat([grid[np.isclose(grid["b"], b)], others], ignore_index=True)
    per_n = A.threshold_n(runs, u, b)
    write_table(per_n, out / "threshold_n.csv", out / "threshold_n.units.csv",
                A.THRESHOLD_UNITS, "-")
    write_table(runs, out / "threshold_n_runs.csv", out / "threshold_n_runs.units.csv",
                A.UNITS, "-")
    figures = {"fig3": lambda: F.fig3(grid, thresholds),
               "threshold": lambda: F.threshold_figure(grid, thresholds),
               "fig_vc_n": lambda: F.fig_vc_n(runs, per_n),
               "fig_energy": lambda: F.fig_energy(grid, u, cfg["physics"]["k_n"]),
               "fig_fragments": lambda: F.fig_fragments(grid, thresholds, {})}
    if "end_reason" in others:  # runs made under the end rule: Fig. 4 at their sizes
        from .params import ContactLaw

        e_n = ContactLaw(**cfg["physics"]).restitution(1.0, 1.0)
        figures["fig4"] = lambda: F.fig4(others, e_n)
    for name, draw in figures.items():
        fig = draw()
        fig.savefig(out / f"{name}.png", dpi=150)
    return ["threshold.csv", "threshold_n.csv", "threshold_n_runs.csv",
            *(f"{name}.png" for name in figures)]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m crush.reference", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="the workflow's results/ folder")
    ap.add_argument("out", help="where the products go (e.g. docs/reference)")
    ap.add_argument("--reanalyse", action="store_true",
                    help="recompute the threshold tables and the figures drawn from tables "
                         "from the per-run tables already in OUT (collisions.csv, "
                         "threshold_n_runs.csv), taking the threshold_n runs under "
                         "RESULTS/threshold_n/ where there are any; copy nothing else")
    ap.add_argument("--config", default="config/reference.yaml",
                    help="the campaign's config for --reanalyse (default %(default)s)")
    args = ap.parse_args(argv)
    if args.reanalyse:
        cfg = yaml.safe_load(Path(args.config).read_text())
        check(cfg)
        runs = sorted((Path(args.results) / "threshold_n").glob("N*/*.nc"))
        written = reanalyse(args.out, cfg, [str(p) for p in runs] or None)
        print(f"rewrote {len(written)}: {', '.join(written)}")
        return 0
    if not (Path(args.results) / "benchmarks").is_dir():
        ap.error(f"{args.results} has no benchmarks/: not a workflow's results folder")
    copied, missing = collect(args.results, args.out)
    print(f"copied {len(copied)}: {', '.join(copied)}")
    print(f"not made yet ({len(missing)}): {', '.join(missing) or 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

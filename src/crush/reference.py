"""Collect a run's products for the repository: ``python -m crush.reference RESULTS OUT``
copies the tables (CSV with their ``.units.csv``) and figures (PNG) that the run made from
``RESULTS`` (a workflow's ``results/``) into ``OUT`` (e.g. ``docs/reference/``) and writes
``OUT/job_times.csv`` (with ``job_times.units.csv``): the wall and CPU time of every job
from Snakemake's benchmark files. Products the run has not made yet are listed, not
invented; running it again after more of the campaign has finished updates ``OUT``.
"""

import argparse
import shutil
import sys
from pathlib import Path

import pandas as pd

from .io import write_table

TABLES = ("collisions", "threshold", "threshold_n", "threshold_n_runs", "shear")
FIGURES = ("fig1", "fig2", "fig3", "fig4", "threshold", "fig5", "fig6", "fig_fragments",
           "fig_energy", "fig_vc_n")
JOB_UNITS = {"rule": "-", "job": "-", "wall_s": "s", "cpu_s": "s", "max_rss_MB": "MB"}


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
    write_table(job_times(results), out / "job_times.csv", out / "job_times.units.csv",
                JOB_UNITS)
    copied.append("job_times.csv")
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

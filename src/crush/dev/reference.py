"""The reference campaign's store: ``python -m crush.dev.reference RESULTS OUT`` adds what one
sitting of the campaign finished (a workflow's ``RESULTS``, e.g. ``results/``) to ``OUT``
(e.g. ``docs/reference/``), where it is committed, and redraws every table and figure of
``OUT`` from all that ``OUT`` then holds. The campaign is larger than a sitting and a
sitting keeps nothing but what is committed, so ``OUT`` is made to grow:

- one row per finished run, computed from its NetCDF file by the analysis of this code
  (``RUN_TABLES``: the collisions of the grid, of the threshold against N, the shear
  runs); a run finished again replaces its row, the others stay. A table whose columns
  differ from this analysis' (other than by columns added since: its rows get NaN there)
  is replaced, not mixed with new rows: it moves, with the figures drawn from it, to
  ``OUT/superseded/``;
- each run's series: a collision's at a reduced cadence (``series_dataset``, some 40 kB,
  with its fragment-mass bins), a shear run's every sample without the per-disc
  variables (``shear_series_dataset``, some 100 kB), under ``OUT/series/``;
- the tables the workflow makes of a whole study in one piece (``WHOLE_TABLES``) and the
  figures of one run (``RUN_FIGURES``), copied when the sitting made them;
- ``OUT/job_times.csv``: every job's wall and CPU time from Snakemake's benchmark files,
  merged with the jobs already listed.

Then ``rebuild`` recomputes the thresholds, the flatness table and the figures from the
store alone, so that each names every run finished so far; ``--reanalyse`` does only that
(for an analysis that changed while the runs did not). Products with no runs yet are
listed, not invented. Last, ``OUT/progress.csv`` (every planned run, stored or not) and
the results page ``OUT/README.md`` (``crush.dev.page``) are written from the store.
"""

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..cli_checks import plain
from ..config import check
from ..io import read_dataset, stamp_checksum, write_table
from ..plan import as_list
from .page import write as write_page

#: the store's per-run tables and the columns that name a run in each
RUN_TABLES = {"collisions": ("N", "b", "V", "sample"),
              "threshold_n_runs": ("N", "b", "V", "sample"),
              "shear": ("N", "control", "rate_log10", "sample"),
              "regime": ("N", "P_target", "rate_log10", "sample")}
#: the figures drawn from each per-run table: a table replaced by another analysis' takes
#: them along to ``superseded/``
DRAWN_FROM = {"collisions": ("fig2", "fig3", "fig4", "threshold", "fig_fragments",
                             "fig_energy"),
              "threshold_n_runs": ("fig_vc_n",),
              "shear": ("fig6", "fig6_pressure"),
              "regime": ("fig6_regime", "regime_map")}
#: tables the workflow makes of a whole study in one piece (the time-step study)
WHOLE_TABLES = ("convergence", "convergence_threshold")
#: figures of a single run
RUN_FIGURES = ("fig1", "fig5")
JOB_UNITS = {"rule": "-", "job": "-", "wall_s": "s", "cpu_s": "s", "max_rss_MB": "MB"}
#: the time series of a collision that the reduced copy keeps
SERIES = ("n_bond", "contacts_between_bodies", "contacts_between_largest", "v_n_largest",
          "largest_com_x", "largest_com_y", "largest_com_vx", "largest_com_vy",
          "kinetic_energy", "bond_energy", "contact_energy", "energy_error")
#: the scalars it keeps, and the fragment-mass bins of its end (the exponent tau)
SERIES_SCALARS = ("N", "V", "b", "D", "dt", "V_n", "e", "e_tilde", "t_contact_start",
                  "t_contact_end", "end_reason", "end_window", "broken_fraction",
                  "mass_bin_lower", "mass_bin_upper", "fragments_in_bin")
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
    ``SERIES`` with their attributes, the scalars and mass bins of ``SERIES_SCALARS``,
    every broken bond's time, and the run's provenance attributes plus the cadence kept."""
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
                 "last; scalars, mass bins and break times complete"}
    return out


def shear_series_dataset(ds):
    """A shear run without its per-disc variables: every sample of its series (dimension
    ``t``), its scalars and its provenance attributes. What Fig. 6 and the flatness table
    read; the row of ``shear.csv`` (which reads the last snapshot's pieces) is made from the
    whole run."""
    keep = [name for name, var in ds.data_vars.items() if set(var.dims) <= {"t"}]
    out = ds[keep]
    out.encoding = {}
    out.attrs = {**ds.attrs, "reduced_cadence": "every sample; per-disc variables and "
                 "snapshots left out"}
    return out


def write_series(ds, path):
    """Write a reduced copy ``ds`` to ``path``, as classic NetCDF (64-bit offsets): for a
    few hundred samples HDF5's own overhead would outweigh the data."""
    path.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path, engine="netcdf4", format="NETCDF3_64BIT")
    stamp_checksum(path)  # its own data's, not the whole run's it was reduced from


def merge_rows(old, new, key):
    """The rows of ``new`` and those of ``old`` (None: none) that ``new`` does not replace,
    sorted by ``key`` (the columns naming a run). Returns ``(table, dropped)``: ``dropped``
    counts the rows of ``old`` left out because its columns are not ``new``'s (another
    analysis: its rows are not mixed with these). An analysis that only added columns, none
    of them in ``key``, keeps the old rows, with NaN in the columns they were not analysed
    for."""
    if old is None or old.empty:
        return new.reset_index(drop=True), 0
    added = [c for c in new.columns if c not in old.columns]
    if (any(c in added for c in key)  # an old table that cannot even name its runs
            or [c for c in new.columns if c not in added] != list(old.columns)):
        return new.reset_index(drop=True), len(old)
    old = old.reindex(columns=new.columns)
    ids = set(map(tuple, new[list(key)].astype(str).to_numpy()))
    kept = old[[tuple(r) not in ids for r in old[list(key)].astype(str).to_numpy()]]
    both = pd.concat([kept, new], ignore_index=True)
    return both.sort_values(list(key)).reset_index(drop=True), 0


def job_rows(results, out):
    """``job_times(results)`` merged with the rows of ``out/job_times.csv``: a job both
    list takes the new row."""
    old_path = Path(out) / "job_times.csv"
    old = pd.read_csv(old_path) if old_path.exists() else None
    return merge_rows(old, job_times(results), ("rule", "job"))[0]


def supersede(out, table):
    """Move the per-run table ``table`` of ``out`` (with its units) and the figures drawn
    from it (``DRAWN_FROM``) to ``out/superseded/``, where a page can still quote them.
    Returns the names moved."""
    out = Path(out)
    (out / "superseded").mkdir(exist_ok=True)
    moved = []
    for name in (f"{table}.csv", f"{table}.units.csv",
                 *(f"{fig}.png" for fig in DRAWN_FROM[table])):
        if (out / name).exists():
            shutil.move(out / name, out / "superseded" / name)
            moved.append(f"superseded/{name}")
    return moved


def _runs(results):
    """The finished runs of a sitting, by store table: ``{table: [paths]}``."""
    results = Path(results)
    return {"collisions": sorted((results / "collision").glob("*.nc")),
            "threshold_n_runs": sorted((results / "threshold_n").glob("N*/*.nc")),
            "shear": sorted((results / "shear" / "runs").glob("N*/*/*.nc")),
            "regime": sorted((results / "regime" / "runs").glob("N*/P*/*.nc"))}


def _series_path(out, table, path):
    """Where the store keeps a run's series: ``series/<name>`` for the grid,
    ``series/threshold_n/N<N>/<name>``, ``series/shear/N<N>/<control>/<name>``,
    ``series/regime/N<N>/P<P>/<name>``."""
    series = Path(out) / "series"
    if table == "collisions":
        return series / path.name
    if table == "threshold_n_runs":
        return series / "threshold_n" / path.parent.name / path.name
    return series / table / path.parent.parent.name / path.parent.name / path.name


def collect(results, out, config):
    """Add the finished products of ``results`` to the store ``out`` (module docstring) and
    redraw ``out`` from it (``rebuild``). Returns ``(written, missing)`` names."""
    from .. import analysis as A
    from .. import regime as R

    results, out = Path(results), Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def regime_rows(paths):
        return R.run_table([read_dataset(p) for p in paths],
                           config["regime"]["flatness_windows"], config["physics"]["F0_n"])

    make = {"collisions": (A.collision_table, A.UNITS, series_dataset),
            "threshold_n_runs": (A.collision_table, A.UNITS, series_dataset),
            "shear": (A.shear_table, A.SHEAR_UNITS, shear_series_dataset),
            "regime": (regime_rows, R.RUN_UNITS, shear_series_dataset)}
    for table, paths in _runs(results).items():
        if not paths:
            continue
        rows, units, reduce = make[table]
        target = out / f"{table}.csv"
        old = pd.read_csv(target) if target.exists() else None
        merged, dropped = merge_rows(old, rows(paths), RUN_TABLES[table])
        if dropped:
            written += supersede(out, table)
            print(f"{target}: {dropped} rows of another analysis replaced; the table and its "
                  "figures kept in superseded/")
        write_table(merged, target, out / f"{table}.units.csv", units, "-")
        written.append(target.name)
        for path in paths:
            dest = _series_path(out, table, path)
            write_series(reduce(read_dataset(path)), dest)
            written.append(str(dest.relative_to(out)))
    for name in WHOLE_TABLES:
        src = results / "tables" / f"{name}.csv"
        if src.exists():
            for part in (src, src.with_name(f"{name}.units.csv")):
                shutil.copyfile(part, out / part.name)
            written.append(src.name)
    for name in RUN_FIGURES:
        src = results / "figures" / f"{name}.png"
        if src.exists():
            shutil.copyfile(src, out / src.name)
            written.append(src.name)
    write_table(job_rows(results, out), out / "job_times.csv", out / "job_times.units.csv",
                JOB_UNITS)
    written.append("job_times.csv")
    drawn, missing = rebuild(out, config)
    return written + drawn, missing


def write_progress(out, config):
    """``campaign_progress`` as ``OUT/progress.csv``; returns the counts per status."""
    progress = campaign_progress(out, config)
    write_table(progress, Path(out) / "progress.csv", Path(out) / "progress.units.csv",
                PROGRESS_UNITS)
    return progress["status"].value_counts().reindex(STATUSES, fill_value=0)


#: units of the campaign's progress table
PROGRESS_UNITS = {"table": "-", "run": "-", "status": "-"}
#: what ``campaign_progress`` says of a planned run: in the store as planned; in the store
#: but made to a shorter t_max than planned and stopped there (its run is to be made again
#: to the planned one: the first part comes out bit for bit the same); not in the store
STATUSES = ("stored", "to extend", "to run")


def campaign_plan(config):
    """Every run ``config`` (checked) plans, by store table: ``{"collisions": {(b, V,
    sample)}, "threshold_n_runs": {(N, b, V, sample)} (the sizes other than the grid's),
    "shear": {(N, control, rate_log10, sample)} (Fig. 5's run with them),
    "regime": {(N, P, rate_log10, sample)}}``."""
    from itertools import product

    from ..plan import regime_runs, shear_samples

    col, sh, fig5, tn = (config["collision"], config["shear"], config["fig5"],
                         config["threshold_n"])
    shear = {(N, control, rate, sample)
             for N, control, rate in product(sh["N"], sh["controls"], sh["rates_log10"])
             for sample in range(shear_samples(sh, N, control))}
    shear.add((fig5["N"], fig5["control"], fig5["rate_log10"], fig5["sample"]))
    return {"collisions": set(product(col["b"], col["V"], range(config["samples"]))),
            "threshold_n_runs": set(product(tn["N"], [tn["b"]], col["V"],
                                            range(tn["samples"]))),
            "shear": shear,
            "regime": {(n, p, lg, s) for n, p, lg, s, _ in regime_runs(config["regime"])}}


def _stored_runs(out):
    """The runs the store ``out`` holds, by table: ``{table: [key, ...]}`` (duplicates
    kept, so that a run listed twice shows)."""
    keys = {**RUN_TABLES, "collisions": ("b", "V", "sample")}
    stored = {}
    for table, cols in keys.items():
        path = Path(out) / f"{table}.csv"
        t = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=list(cols))
        if table == "threshold_n_runs" and len(t):  # the grid's own rows, kept beside them
            t = t[t["N"] != int(pd.read_csv(Path(out) / "collisions.csv")["N"].iloc[0])]
        stored[table] = [tuple(r) for r in t[list(cols)].itertuples(index=False)]
    return stored


def _short_collisions(out, t_max):
    """Collision runs of the store that reached a t_max [D/V] shorter than ``t_max``: their
    (b, V, sample), from the runs' series."""
    short = set()
    for path in sorted((Path(out) / "series").glob("V*_b*_s*.nc")):
        ds = read_dataset(path)
        if (str(ds.end_reason.item()) == "t_max"
                and float(ds.attrs["config.collision.t_max_D_over_V"]) < t_max):
            short.add((float(ds.b), float(ds.V), int(ds.attrs["sample"])))
    return short


def _key_text(key):
    return " ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in key)


def campaign_progress(out, config):
    """The campaign's progress: a row per planned run (``campaign_plan``) with its
    ``STATUSES`` in the store ``out``, by table and key (``run``: the key's values in the
    plan's order). A stored run that the plan does not hold, or one stored twice, is an
    error: the store would not be this configuration's."""
    plan, stored = campaign_plan(config), _stored_runs(out)
    short = _short_collisions(out, config["collision"]["t_max_D_over_V"])
    rows = []
    for table, planned in plan.items():
        have = stored[table]
        twice = sorted({k for k in have if have.count(k) > 1})
        extra = sorted(set(have) - planned)
        if twice or extra:
            raise ValueError(f"the store's {table}.csv: runs listed twice {twice}, runs the "
                             f"configuration does not plan {extra}")
        for key in sorted(planned):
            status = ("to run" if key not in have
                      else "to extend" if table == "collisions" and key in short
                      else "stored")
            rows.append({"table": table, "run": _key_text(key), "status": status})
    return pd.DataFrame(rows, columns=list(PROGRESS_UNITS))


def _store_series(out, pattern):
    return [read_dataset(p) for p in sorted((Path(out) / "series").glob(pattern))]


def rebuild(out, config):
    """Recompute, from the store ``out`` alone, the tables derived from its runs and the
    figures: ``threshold.csv`` (V_c, V_f per b from ``collisions.csv``, the mass exponent
    from the grid's series), ``threshold_n.csv`` and ``threshold_n_runs.csv`` (the b of
    ``threshold_n`` at the grid's N with the stored runs of the other sizes),
    ``shear_flatness.csv`` (from the shear series that reach
    ``plan.MIN_FLATNESS_STRAIN``), ``restitution.csv`` and ``b_pairs.csv`` (Fig. 4 by
    end class, the impact parameters paired by sample), ``regime_cells.csv`` (from
    ``regime.csv``), Figs. 2, 3, 4, 6 (both controls), the threshold, fragment, energy and
    V_c(N) figures, Fig. 6 at a set pressure and the regime map. ``config``: the campaign's, checked
    (``crush.config.check``). Returns ``(written, missing)`` names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .. import analysis as A
    from .. import figures as F
    from .. import regime as R
    from ..params import ContactLaw
    from ..plan import MIN_FLATNESS_STRAIN
    from ..sensitivity import FLATNESS_UNITS, flatness_table

    out, cfg = Path(out), config
    u = cfg["packing"]["u"]
    e_n = ContactLaw(**cfg["physics"]).restitution(1.0, 1.0)
    tables, figures, missing = [], {}, []
    grid = pd.read_csv(out / "collisions.csv") if (out / "collisions.csv").exists() else None
    if grid is not None:
        series = _store_series(out, "*.nc")
        binned = [ds for ds in series if "fragments_in_bin" in ds]  # older copies: no bins
        thresholds = A.add_mass_exponents(A.threshold(grid, u), binned)
        write_table(thresholds, out / "threshold.csv", out / "threshold.units.csv",
                    A.THRESHOLD_UNITS)
        tables.append("threshold.csv")
        speeds, bs = set(as_list(cfg["fig2"]["V"])), set(as_list(cfg["fig2"]["b"]))
        fig2_runs = [ds for ds in series if float(ds.V) in speeds and float(ds.b) in bs]
        figures.update({
            "fig3": lambda: F.fig3(grid, thresholds),
            "threshold": lambda: F.threshold_figure(grid, thresholds),
            "fig_energy": lambda: F.fig_energy(grid, u, cfg["physics"]["k_n"]),
            "fig_fragments": lambda: F.fig_fragments(grid, thresholds,
                                                     A.mass_exponents(binned, thresholds))})
        if fig2_runs:
            figures["fig2"] = lambda: F.fig2(fig2_runs)
        if "end_reason" in grid:  # runs analysed with the end rule
            figures["fig4"] = lambda: F.fig4(grid, e_n)
            write_table(A.restitution_table(grid), out / "restitution.csv",
                        out / "restitution.units.csv", A.RESTITUTION_UNITS)
            tables.append("restitution.csv")
        if "sample" in grid:  # pairs are the same particles at every b
            write_table(A.b_pairs(grid), out / "b_pairs.csv", out / "b_pairs.units.csv",
                        A.B_PAIRS_UNITS)
            tables.append("b_pairs.csv")
    others_path = out / "threshold_n_runs.csv"
    if grid is not None and others_path.exists():
        others = pd.read_csv(others_path)
        others = others[others["N"] != int(grid["N"].iloc[0])]
        b = cfg["threshold_n"]["b"]
        runs = pd.concat([grid[np.isclose(grid["b"], b)], others], ignore_index=True)
        per_n = A.threshold_n(runs, u, b)
        write_table(per_n, out / "threshold_n.csv", out / "threshold_n.units.csv",
                    A.THRESHOLD_UNITS, "-")
        write_table(runs, others_path, out / "threshold_n_runs.units.csv", A.UNITS, "-")
        tables += ["threshold_n.csv", "threshold_n_runs.csv"]
        figures["fig_vc_n"] = lambda: F.fig_vc_n(runs, per_n)
        if "fig4" not in figures and "end_reason" in others:
            figures["fig4"] = lambda: F.fig4(others, e_n)
    sizes, rates = set(as_list(cfg["fig6"]["N"])), set(as_list(cfg["fig6"]["rates_log10"]))
    shear = [ds for ds in _store_series(out, "shear/N*/*/*.nc")
             if int(ds.N) in sizes and float(ds.attrs["rate_log10"]) in rates]
    smooth = cfg["fig6"]["smooth_strain"]
    for name, control in (("fig6", "volume"), ("fig6_pressure", "pressure")):
        held = [ds for ds in shear if str(ds.control.values) == control]
        if held:
            figures[name] = lambda held=held: F.fig6(A.runs_by_size(held), smooth)
    long_runs = [ds for ds in shear if float(ds.strain[-1]) >= MIN_FLATNESS_STRAIN]
    if long_runs:
        write_table(flatness_table(long_runs, cfg["regime"]["flatness_windows"]),
                    out / "shear_flatness.csv",
                    out / "shear_flatness.units.csv", FLATNESS_UNITS)
        tables.append("shear_flatness.csv")
    else:
        missing.append("shear_flatness.csv")
    if (out / "regime.csv").exists():
        windows = cfg["regime"]["flatness_windows"]
        cells = R.cell_table(pd.read_csv(out / "regime.csv"), len(windows))
        write_table(cells, out / "regime_cells.csv", out / "regime_cells.units.csv",
                    R.CELL_UNITS)
        tables.append("regime_cells.csv")
        regime_runs = _store_series(out, "regime/N*/P*/*.nc")
        F0_n = cfg["physics"]["F0_n"]
        figures["fig6_regime"] = lambda: F.fig6_regime(regime_runs, smooth, F0_n)
        figures["regime_map"] = lambda: F.regime_map(cells)
    for name in ("fig2", "fig3", "fig4", "threshold", "fig6", "fig6_pressure",
                 "fig_fragments", "fig_energy", "fig_vc_n", "fig6_regime", "regime_map"):
        if name not in figures:
            missing.append(f"{name}.png")
            continue
        fig = figures[name]()
        fig.savefig(out / f"{name}.png", dpi=150)
        plt.close(fig)
        tables.append(f"{name}.png")
    return tables, missing


def main(argv=None, prog="python -m crush.dev.reference"):
    ap = argparse.ArgumentParser(prog=prog, description=plain(__doc__),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results", help="the workflow's results/ folder of one sitting")
    ap.add_argument("out", help="the store (e.g. docs/reference)")
    ap.add_argument("--reanalyse", action="store_true",
                    help="only redraw OUT's derived tables and figures from what it holds "
                         "(RESULTS is not read)")
    ap.add_argument("--config", default="config/reference.yaml",
                    help="the campaign's config (default %(default)s)")
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(args.config).read_text())
    check(cfg)
    if args.reanalyse:
        written, missing = rebuild(args.out, cfg)
    else:
        if not (Path(args.results) / "benchmarks").is_dir():
            ap.error(f"{args.results} has no benchmarks/: not a workflow's results folder")
        written, missing = collect(args.results, args.out, cfg)
    counts = write_progress(args.out, cfg)
    page = write_page(args.out, cfg)
    print(f"wrote {len(written)}: {', '.join(written)}, progress.csv, {page.name}")
    print(f"no runs for ({len(missing)}): {', '.join(missing) or 'none'}")
    print("the campaign's runs: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())

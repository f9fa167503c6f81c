"""The Snakemake workflow: which jobs each target runs (dry runs), the linter, config
validation before any job runs, a real end-to-end run of config/test.yaml, and which jobs a
config change reruns.

Snakemake runs as a subprocess on a copy of the workflow (Snakefile, workflow/, config/) in
a temporary directory, so that results/ of the checkout never enters a test.
"""

import ast
import copy
import json
import re
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from crush.datasets import REDUCED_UNITS
from crush.plan import particle_diameter

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_FILES = ("Snakefile", "workflow", "config")
# The end-to-end run belongs in the default suite while it takes about a minute (24 s on
# an idle 2-core machine with Numba's cache warm; compiling the kernels from cold adds about
# a minute). Over the budget it warns: the time depends on the machine, so the test holds
# config/test.yaml to its size instead (E2E_MAX_PARTICLE_STEPS).
E2E_BUDGET_S = 120
#: the most disc-steps config/test.yaml's collisions may ask for (t_max, both particles):
#: 1.1e8 now; a config that grows past it has stopped being tiny
E2E_MAX_PARTICLE_STEPS = 2.5e8


def copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    for name in WORKFLOW_FILES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def snakemake(cwd, *args, timeout=600):
    """Run Snakemake (the interpreter's own) in ``cwd``; returns the CompletedProcess with
    stdout and stderr merged into ``.stdout``."""
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *map(str, args)],
        cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=timeout,
    )


def job_counts(output: str) -> dict:
    """The 'Job stats' table of a Snakemake run or dry run: {rule: jobs}; {} if there is
    nothing to do."""
    lines = output.splitlines()
    if "Job stats:" not in lines:
        return {}
    counts = {}
    for line in lines[lines.index("Job stats:") + 3:]:
        name, n = line.split()
        if name == "total":
            assert int(n) == sum(counts.values())
            return counts
        counts[name] = int(n)
    raise AssertionError("unterminated job stats table:\n" + output)


def load_config(name):
    """A shipped config with the schema's defaults filled in (as the workflow sees it)."""
    from crush.config import check

    with open(ROOT / "config" / name) as fh:
        return check(yaml.safe_load(fh))


def label(x):
    return f"{x:g}"


def shear_jobs(cfg, target):
    """Jobs of the shear rules that ``target`` (fig5, fig6, fig6_pressure, shear_table,
    all) needs: one run per (N, control, rate, sample) with the samples of that N and
    control, the volume-controlled runs a matched pressure-controlled run reads, one setup
    per (N, sample) of those runs, M particles per setup."""
    sh, fig5, fig6 = cfg["shear"], cfg["fig5"], cfg["fig6"]
    given = {(e["N"], e["control"]): e["samples"] for e in sh["samples_by"]}

    def grid(sizes, controls, rates):
        return {(n, c, r, k) for n in sizes for c in controls for r in rates
                for k in range(given.get((n, c), sh["samples"]))}

    fig5_run = {(fig5["N"], fig5["control"], fig5["rate_log10"], fig5["sample"])}
    sizes6 = fig6["N"] if isinstance(fig6["N"], list) else [fig6["N"]]
    reg = cfg.get("regime", {})
    regime = set()  # the regime study's runs: (N, P, rate, sample), from the shear setups
    if target == "regime" or (target == "all" and reg.get("in_all") and reg.get("grids")):
        regime = {(g["N"], p, lg, k) for g in reg["grids"] for p in g["P"]
                  for lg in g["rates_log10"] for k in range(g["samples"])}
    if target == "regime":
        runs = set()
    elif target == "fig5":
        runs = fig5_run
    elif target in ("fig6", "fig6_pressure"):
        runs = grid(sizes6, ["volume" if target == "fig6" else "pressure"], fig6["rates_log10"])
    else:
        runs = grid(sh["N"], sh["controls"], sh["rates_log10"]) | fig5_run
    partners = set()  # the volume-controlled runs whose P_yy the pressure runs hold
    if sh["pressure_target"] == "volume_runs":
        partners = {v for (n, c, r, _) in runs if c == "pressure"
                    for v in grid([n], ["volume"], [r])}
    # where that window ends before the runs, every volume-controlled run is its head
    # (a job of its own) and the rest, and the pressure-controlled runs read the heads
    split = (sh["pressure_target"] == "volume_runs"
             and {"volume", "pressure"} <= set(sh["controls"])
             and sh["pressure_window"][1] + sh["sample_strain"] < sh["strain_end"])
    heads = (partners | {v for v in runs if v[1] == "volume"}) if split else set()
    runs = runs if split else runs | partners
    setups = {(n, k) for (n, _, _, k) in runs | heads | regime}
    jobs = {"grain": sh["M"] * len(setups), "shear_setup": len(setups),
            **({"shear_run": len(runs)} if runs else {}),
            **({"shear_head": len(heads)} if heads else {})}
    if regime:
        jobs.update(regime_run=len(regime), regime_table=1, fig6_regime=1, regime_map=1)
    if target in ("fig5", "fig6", "fig6_pressure", "regime"):
        return {**jobs, target: 1}
    jobs["shear_table"] = 1
    if target == "all":
        jobs.update(fig5=1, fig6=1, fig6_pressure=1)
        if sh["strain_end"] >= 1.5:  # the flatness table reads the last third past strain 1
            jobs["shear_flatness"] = 1
    return jobs


def expected_jobs(cfg, target):
    """Jobs per rule that ``target`` needs from scratch, computed from the config."""
    if target in ("fig5", "fig6", "fig6_pressure", "shear_table", "regime"):
        return shear_jobs(cfg, target)
    if target == "movie_shear":
        return {"grain": cfg["shear"]["M"], "shear_setup": 1, "movie_shear_run": 1,
                "movie_shear": 1}
    if target == "movie_collision":
        return {"place": 2, "relax": 2, "bond": 2, "movie_collision_run": 1,
                "movie_collision": 1}
    s = cfg["samples"]
    grid = len(cfg["collision"]["V"]) * len(cfg["collision"]["b"]) * s
    packings = {"place": 2 * s, "relax": 2 * s, "bond": 2 * s}
    tables = {"collision_table": 1, "threshold_table": 1}
    if target == "fig1":  # one run: the packings of seeds 2s and 2s + 1
        return {"place": 2, "relax": 2, "bond": 2, "collide": 1, "fig1": 1}
    if target == "fig2":
        b2 = cfg["fig2"]["b"] if isinstance(cfg["fig2"]["b"], list) else [cfg["fig2"]["b"]]
        return {**packings, "collide": len(cfg["fig2"]["V"]) * len(b2) * s, "fig2": 1}
    if target == "fig3":
        return {**packings, "collide": grid, **tables, "fig3": 1}
    if target == "fig4":
        return {**packings, "collide": grid, "collision_table": 1, "fig4": 1}
    if target == "threshold":
        return {**packings, "collide": grid, **tables, "threshold": 1}
    if target == "fig_fragments":
        return {**packings, "collide": grid, **tables, "fig_fragments": 1}
    if target == "fig_energy":
        return {**packings, "collide": grid, "collision_table": 1, "fig_energy": 1}
    ablation = {"collide_other_reading": grid, "criterion_table": 1, "fig3_criterion": 1}
    if target == "ablation":
        return {**packings, "collide": grid, **ablation, "ablation": 1}
    assert target == "all"
    on_grid = (label(cfg["fig1"]["V"]) in map(label, cfg["collision"]["V"])
               and label(cfg["fig1"]["b"]) in map(label, cfg["collision"]["b"]))
    movies = {"movie_collision_run": 1, "movie_collision": 1, "movie_shear_run": 1,
              "movie_shear": 1} if cfg.get("movies", {}).get("in_all", True) else {}
    tn = cfg.get("threshold_n", {})
    if tn.get("N"):
        s_n = tn["samples"]
        movies.update(grain_n=2 * s_n * len(tn["N"]), fig_vc_n=1, threshold_n_table=1,
                      collide_n=len(tn["N"]) * len(cfg["collision"]["V"]) * s_n)
    return {**packings, "collide": grid + (0 if on_grid else 1), **tables, "fig1": 1,
            "fig2": 1, "fig3": 1,
            "fig4": 1, "threshold": 1, "fig_fragments": 1, "fig_energy": 1, **movies,
            "break_table": 1, "precursor_table": 1, "fig_breaks": 1, "fig_precursors": 1,
            "fig_grain_stress": 1,
            **(ablation if cfg.get("criterion_ablation") else {}),
            **shear_jobs(cfg, "all"), "all": 1}


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A copy of the workflow with no results: for dry runs."""
    return copy_workflow(tmp_path_factory.mktemp("clean"))


# --- dry runs -------------------------------------------------------------------------

TARGETS = ["all", "fig1", "fig2", "fig3", "fig4", "threshold", "fig5", "fig6", "fig6_pressure",
           "shear_table",
           "fig_fragments", "fig_energy", "ablation", "movie_collision", "movie_shear", "regime"]


@pytest.mark.parametrize("target", TARGETS)
@pytest.mark.parametrize("config_name", ["config.yaml", "test.yaml"])
def test_dry_run_jobs(clean, config_name, target):
    cfg = load_config(config_name)
    args = ["-n", target] + (["--configfile", f"config/{config_name}"]
                             if config_name != "config.yaml" else [])
    out = snakemake(clean, *args)
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == expected_jobs(cfg, target)


#: the shear section of config/test.yaml changed as the reference campaign changes it: more
#: volume-controlled samples at one N, a second N, pressure runs matched to the volume runs
MATCHED = {"shear": {"N": [160, 200], "samples_by": [{"N": 160, "control": "volume",
                                                      "samples": 2}],
                     "pressure_target": "volume_runs", "pressure_window": [0.01, 0.04]},
           "fig6": {"N": [160, 200]}}


@pytest.mark.parametrize("target", ["all", "fig6", "fig6_pressure", "shear_table"])
def test_dry_run_jobs_with_samples_by_and_matched_pressure(clean, tmp_path, target):
    """Samples per (N, control), Fig. 6 over two sizes, and pressure-controlled runs that
    read every volume-controlled run of their N and rate (fig6_pressure alone plans those)."""
    path = tmp_path / "matched.yaml"
    path.write_text(yaml.safe_dump(MATCHED))
    with open(ROOT / "config" / "test.yaml") as fh:
        cfg = yaml.safe_load(fh)
    for section, keys in MATCHED.items():
        cfg[section].update(keys)
    from crush.config import check

    cfg = check(cfg)
    out = snakemake(clean, "-n", target, "--configfile", "config/test.yaml", str(path))
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == expected_jobs(cfg, target)
    if target == "fig6_pressure":  # per rate: N = 160, 1 pressure run on the heads of 2
        jobs = job_counts(out.stdout)  # volume runs; N = 200: 1 on 1, never the whole runs
        assert jobs["shear_run"] == 2 * (1 + 1) and jobs["shear_head"] == 2 * (2 + 1)


def sensitivity_jobs(cfg):
    """Jobs of the target `sensitivity` from scratch: particles per rest length in use,
    collisions of the variants that reach them, one shear setup and run per rate and
    sample for those that reach the shear."""
    from crush.plan import experiments

    sens, sh = cfg["sensitivity"], cfg["shear"]
    variants = sens["variants"]
    rests = {v.get("packing", {}).get("rest_length", cfg["packing"]["rest_length"])
             for v in variants.values()}
    reach = [experiments(v) for v in variants.values()]
    n_coll = sum("collision" in r for r in reach)
    n_shear = sum("shear" in r for r in reach)
    grains = len(rests) * (2 * sens["samples"] + sh["M"] * sens["shear_samples"])
    return {"sens_grain": grains,
            "sens_collide": n_coll * len(sens["V"]) * sens["samples"],
            "sens_shear_setup": n_shear * sens["shear_samples"],
            "sens_shear_run": n_shear * sens["shear_samples"] * len(sens["rates_log10"]),
            "sensitivity_table": 1, "fig_sensitivity": 1, "sensitivity": 1}


@pytest.mark.parametrize("config_name", ["config.yaml", "test.yaml"])
def test_sensitivity_dry_run(clean, config_name):
    """The target `sensitivity` plans every variant on the same seeds: the default and the
    variants that change the physics run both experiments, a collision-only or shear-only
    change runs one, and particles are made once per rest length."""
    cfg = load_config(config_name)
    args = ["-n", "sensitivity"] + (["--configfile", f"config/{config_name}"]
                                    if config_name != "config.yaml" else [])
    out = snakemake(clean, *args)
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == sensitivity_jobs(cfg)


def test_bad_sensitivity_variant_is_refused_before_any_job(clean, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"sensitivity": {"variants": {
        "default": {}, "fast": {"collision": {"dt": 0.5}}}}}))
    out = snakemake(clean, "-n", "sensitivity", "--configfile", str(path))
    assert out.returncode != 0
    assert "sensitivity variant 'fast'" in out.stdout and "collision.dt" in out.stdout


def test_default_target_is_all(clean):
    out = snakemake(clean, "-n")
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == expected_jobs(load_config("config.yaml"), "all")


#: the rules that run the engine (the tables, figures and targets do not)
ENGINE_RULES = re.compile(r"(place|relax|bond|grain|grain_n|sens_grain|.*collide.*|"
                          r".*shear_setup|shear_head|.*shear_run|regime_run|movie_.*_run)$")


@pytest.mark.parametrize("config_name", ["config.yaml", "paper.yaml", "reference.yaml"])
def test_job_estimate_is_near_a_dry_runs_count(clean, config_name):
    """crush.plan.job_estimate, which the configuration's size check reads, against the
    engine jobs of a dry run of every target together: within a factor 1.5 either way
    (it counts each study's packings as its own where the workflow shares equal files)."""
    from crush.plan import job_estimate

    out = snakemake(clean, "-n", "all", "sensitivity", "convergence", "ablation", "regime",
                    "--configfile", f"config/{config_name}")
    assert out.returncode == 0, out.stdout
    engine = sum(n for rule, n in job_counts(out.stdout).items() if ENGINE_RULES.match(rule))
    estimate = job_estimate(load_config(config_name))
    assert engine / 1.5 <= estimate <= 1.5 * engine, (estimate, engine)


def test_validation_and_the_run_grid_import_no_engine():
    """Validating a configuration and planning its runs (crush.config, crush.plan: all that
    workflow/rules/common.smk imports) loads neither Numba nor the engine, so the job graph
    is built without compiling a kernel."""
    code = ("import sys, yaml; from crush import plan; from crush.config import check, "
            "variant_config; check(yaml.safe_load(open('config/reference.yaml'))); "
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('crush.')))")
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, check=True)
    loaded = ast.literal_eval(res.stdout)
    assert "numba" not in loaded and "crush.engine" not in loaded, loaded
    assert not [m for m in loaded if m.startswith("crush.kernels.") and m != "crush.kernels.state"]
    common = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    assert set(re.findall(r"^from (crush\.\w+) import", common, re.M)) == {"crush.config",
                                                                        "crush.plan"}


def test_paper_config_dry_run(clean):
    """The paper's scale plans on a laptop: 10 samples, 12 speeds, 3 impact parameters."""
    cfg = load_config("paper.yaml")
    t0 = time.perf_counter()
    out = snakemake(clean, "-n", "--configfile", "config/paper.yaml")
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == expected_jobs(cfg, "all")
    assert cfg["packing"]["N"] == 10_000 and cfg["samples"] == 10
    assert label(cfg["fig1"]["V"]) == "0.032" and cfg["fig1"]["b"] == 0.6
    assert time.perf_counter() - t0 < 60


def test_reference_config_dry_run(clean):
    """The reference campaign plans the paper's study at its scale (docs/reference/): the
    collisions of N = 10^4 at the three b on 10 speeds, five samples, the Fig. 1 case among
    them, the same speeds at N = 500 and 2000, shear of 20 particles to strain 10 at the
    three rates, N = 500 with three samples at fixed volume and one at the matched normal
    stress, N = 1000 with one of each, Fig. 5's run, the flatness table, and the regime
    study's runs at one pressure per grid."""
    cfg = load_config("reference.yaml")
    out = snakemake(clean, "-n", "--configfile", "config/reference.yaml")
    assert out.returncode == 0, out.stdout
    jobs = job_counts(out.stdout)
    assert jobs == expected_jobs(cfg, "all")
    # ten speeds (two below the first campaign's), three b, five pairs of particles; the
    # threshold against N on the same speeds
    assert jobs["collide"] == 150 and jobs["collide_n"] == 60
    # one pressure at every rate (N = 500) and the regime map (N = 200)
    assert jobs["regime_run"] == 3 * 3 + 2 * 3 + 4 * 3 * 2 + 1
    assert jobs["shear_run"] == 3 * (3 + 1) + 3 * (1 + 1) + 1
    assert jobs["shear_setup"] == 4 + 2  # and N = 200's two samples for the map
    assert jobs["shear_head"] == 3 * 3 + 3 * 1 + 1  # every volume-controlled run's first strain
    assert jobs["shear_flatness"] == 1
    assert "movie_collision" not in jobs and "collide_other_reading" not in jobs
    assert cfg["packing"]["N"] == 10_000 and cfg["shear"]["strain_end"] == 10.0


def test_convergence_dry_run(clean):
    """The time-step study plans every (dt, V, sample) of its section on the threshold_n
    particles, the same samples at every dt, and one table."""
    cfg = load_config("reference.yaml")["convergence"]
    out = snakemake(clean, "-n", "convergence", "--configfile", "config/reference.yaml")
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == {
        "grain_n": 2 * cfg["samples"],
        "collide_dt": len(cfg["dt"]) * len(cfg["V"]) * cfg["samples"],
        "convergence_table": 1, "convergence": 1}


def test_lint_reports_nothing(clean):
    out = snakemake(clean, "--lint")
    assert out.returncode == 0, out.stdout
    assert "Lints for" not in out.stdout, out.stdout
    assert "good condition" in out.stdout, out.stdout


# --- config validation ----------------------------------------------------------------

def test_bad_config_stops_before_any_job(clean, tmp_path):
    """A bad config stops the workflow before any job, naming the key (every check is
    unit-tested on crush.config in tests/test_config.py)."""
    path = tmp_path / "override.yaml"
    path.write_text(yaml.safe_dump({"fig2": {"V": [0.07]}, "shear": {"dt": 0.1}}))
    out = snakemake(clean, "-n", "--configfile", "config/config.yaml", path)
    assert out.returncode != 0, out.stdout
    assert "invalid configuration" in out.stdout, out.stdout
    assert "fig2.V" in out.stdout and "shear.dt" in out.stdout, out.stdout
    assert "Job stats" not in out.stdout
    assert not (clean / "results").exists()


@pytest.mark.parametrize("text, keys", [
    ("packing: {u: .inf}\nshear: {phi_start: .nan}\n", ["packing.u", "shear.phi_start"]),
    ("samples: 1000000\n", ["jobs, more than"]),  # a job graph of hours
    ("packing: {N: 1000000000}\n", ["the largest job: "]),
], ids=["nan-inf", "jobs", "memory"])
def test_nonfinite_and_oversized_configs_stop_at_once(clean, tmp_path, text, keys):
    path = tmp_path / "override.yaml"
    path.write_text(text)
    out = snakemake(clean, "-n", "--configfile", "config/config.yaml", path, timeout=120)
    assert out.returncode != 0 and "invalid configuration" in out.stdout, out.stdout
    for key in keys:
        assert key in out.stdout, out.stdout
    assert "Job stats" not in out.stdout
    assert not (clean / "results").exists()


def test_numbers_written_without_a_dot_are_numbers(clean):
    """YAML 1.1 reads 6e-3 as a string, --config hands nested values over as strings: the
    workflow reads both as the numbers the schema asks for."""
    out = snakemake(clean, "-n", "fig1", "--config", "packing={u: 6e-3}")
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout)["bond"] == 2


# --- the real thing: config/test.yaml end to end ---------------------------------------


@pytest.fixture(scope="module")
def e2e(tmp_path_factory):
    """A full run of config/test.yaml on 2 cores in a fresh copy: (directory, config,
    output, seconds)."""
    work = copy_workflow(tmp_path_factory.mktemp("e2e"))
    t0 = time.perf_counter()
    out = snakemake(work, "--cores", "2", "--configfile", "config/test.yaml")
    seconds = time.perf_counter() - t0
    assert out.returncode == 0, out.stdout
    return work, load_config("test.yaml"), out.stdout, seconds


def test_e2e_runs_every_job_in_budget(e2e):
    work, cfg, out, seconds = e2e
    assert job_counts(out) == expected_jobs(cfg, "all")
    if seconds > E2E_BUDGET_S:
        warnings.warn(f"end-to-end run of config/test.yaml took {seconds:.0f} s "
                      f"(budget {E2E_BUDGET_S} s; a slow or busy machine, or a cold Numba "
                      f"cache?)")
    col, n = cfg["collision"], cfg["packing"]["N"]
    d_big = particle_diameter(n, cfg["packing"]["phi"])
    steps = sum(2 * n * col["t_max_D_over_V"] * d_big / v / col["dt"]
                for v, _, _ in grid(cfg))
    assert steps < E2E_MAX_PARTICLE_STEPS, f"config/test.yaml asks for {steps:.3g} disc-steps"


def grid(cfg):
    return [(v, b, s) for v in cfg["collision"]["V"] for b in cfg["collision"]["b"]
            for s in range(cfg["samples"])]


def test_e2e_targets_exist(e2e):
    work, cfg, _, _ = e2e
    res = work / "results"
    for name in ("fig1", "fig2", "fig3", "fig4", "threshold", "fig5", "fig6", "fig6_pressure",
                 "fig_fragments", "fig_energy", "fig3_criterion", "fig_breaks", "fig_precursors",
                 "fig_grain_stress"):
        for ext in ("png", "pdf"):
            path = res / "figures" / f"{name}.{ext}"
            assert path.stat().st_size > 1000, path
    for name in ("collision", "shear"):
        gif = (res / "movies" / f"{name}.gif").read_bytes()
        assert gif[:6] == b"GIF89a" and gif.count(b"\x21\xf9\x04") >= cfg["movies"]["frames"]
    for name in ("collisions", "threshold", "shear", "criterion", "breaks", "precursors"):
        assert (res / "tables" / f"{name}.csv").exists()
        assert (res / "tables" / f"{name}.units.csv").exists()
        assert (res / "tables" / f"{name}.html").exists()
    breaks = pd.read_csv(res / "tables" / "breaks.csv")
    assert set(breaks.study) == {"collision", "shear"} and breaks.n_breaks.sum() > 0
    assert breaks.tension_share.dropna().between(0, 1).all()
    assert set(pd.read_csv(res / "tables" / "precursors.csv").event) <= {"fail", "first"}
    for seed in range(2 * cfg["samples"]):
        for stage in ("place", "relax", "bond"):
            assert (res / stage / f"seed{seed}.nc").exists()
            assert (res / "logs" / stage / f"seed{seed}.log").exists()
            assert (res / "benchmarks" / stage / f"seed{seed}.tsv").exists()
    for v, b, s in grid(cfg):
        name = f"V{label(v)}_b{label(b)}_s{s}"
        assert (res / "collision" / f"{name}.nc").exists()
        assert (res / "benchmarks" / "collide" / f"{name}.tsv").exists()
        log = (res / "logs" / "collide" / f"{name}.log").read_text()
        # the engine ran on the job's threads: NUMBA_NUM_THREADS came from {threads}
        assert "threads 1, numba threads 1" in log, log


def test_e2e_netcdf_units_and_provenance(e2e):
    work, cfg, _, _ = e2e
    files = sorted((work / "results").rglob("*.nc"))
    sh = cfg["shear"]
    volume_runs = sum(c == "volume" for (_, c, _, _) in shear_grid(cfg))
    shear_files = (len(sh["N"]) * sh["samples"] * (sh["M"] + 1) + len(shear_grid(cfg))
                   + volume_runs)  # and a head of every volume-controlled run
    movies = 2  # the runs that record the movies' frames
    assert len(files) == (3 * 2 * cfg["samples"] + 2 * len(grid(cfg)) + shear_files
                          + movies)  # the collision grid twice: both readings of eq. 1
    for path in files:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            for name, var in ds.variables.items():
                attrs = {**var.encoding, **var.attrs}
                assert attrs.get("units"), f"{path.name}: {name} has no units"
                assert attrs.get("long_name"), f"{path.name}: {name} has no long_name"
            for key in ("Conventions", "source", "history", "seed", "date_created"):
                assert key in ds.attrs, f"{path.name}: no {key}"
            assert "git" in ds.attrs["source"]
            if "shear" in path.parts or path.name.startswith("shear_"):  # movies/shear_*
                assert ds.attrs["config.packing.N"] in cfg["shear"]["N"]
            else:
                assert ds.attrs["config.packing.N"] == cfg["packing"]["N"]
                assert ds.attrs["config.packing.phi"] == cfg["packing"]["phi"]
    # a collision file: its own run in config.*, the history of both bodies before it
    v, b, s = cfg["fig1"]["V"], cfg["fig1"]["b"], cfg["fig1"]["sample"]
    path = work / "results" / "collision" / f"V{label(v)}_b{label(b)}_s{s}.nc"
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert ds.attrs["config.collision.V"] == v
        assert ds.attrs["config.collision.b"] == b
        assert ds.attrs["config.collision.dt"] == cfg["collision"]["dt"]
        assert ds.attrs["config.physics.mu"] == cfg["physics"]["mu"]
        assert (ds.attrs["seed_a"], ds.attrs["seed_b"]) == (2 * s, 2 * s + 1)
        history = ds.attrs["history"].splitlines()
        for stage in ("place", "relax", "bond"):
            for seed in (2 * s, 2 * s + 1):
                assert sum(f"{stage}: seed {seed}," in line for line in history) == 1
        assert "collide:" in history[-1]
        # the Fig. 1 run snapshots at t = 0 and at t_snapshot d/V
        t_snap = cfg["fig1"]["t_snapshot_d_over_V"] / v
        assert ds["snapshot_time"].values == pytest.approx([0.0, t_snap],
                                                           abs=cfg["collision"]["dt"])
        assert float(ds.V) == v and float(ds.b) == b


def cf_errors(path, out):
    """The CF 1.8 errors (high priority) the IOOS compliance checker finds in ``path``."""
    checker = Path(sys.executable).with_name("compliance-checker")
    subprocess.run([str(checker), "--test=cf:1.8", "--format=json_new", "-o", str(out),
                    str(path)], capture_output=True, text=True, timeout=300)
    report = json.loads(out.read_text())[str(path)]["cf:1.8"]
    return [m for item in report["high_priorities"] for m in item["msgs"]]


def test_e2e_outputs_pass_the_cf_checker(e2e, tmp_path):
    """One output of every stage that writes NetCDF passes CF 1.8 with no errors: int32
    integers, no fill value on coordinates, UDUNITS-valid units (the reduced unit in
    ``reduced_units``)."""
    work, _, _, _ = e2e
    res = work / "results"
    stages = ["place", "relax", "bond", "collision", "shear/grains", "shear/setup",
              "shear/heads", "shear/runs", "ablation/collision", "movies"]
    for k, stage in enumerate(stages):
        path = sorted((res / stage).rglob("*.nc"))[0]
        assert cf_errors(path, tmp_path / f"{k}.json") == [], path
        with xr.open_dataset(path, engine="netcdf4") as ds:
            for name, var in ds.variables.items():
                assert var.attrs["units"] == "1", (path.name, name)
                assert var.attrs["reduced_units"] in REDUCED_UNITS, (path.name, name)


def shear_grid(cfg):
    """Every shear run: (N, control, rate, sample), Fig. 5's included."""
    sh, fig5 = cfg["shear"], cfg["fig5"]
    runs = {(n, c, r, k) for n in sh["N"] for c in sh["controls"] for r in sh["rates_log10"]
            for k in range(sh["samples"])}
    return runs | {(fig5["N"], fig5["control"], fig5["rate_log10"], fig5["sample"])}


def shear_path(work, n, rate, sample, control="volume"):
    return (work / "results" / "shear" / "runs" / f"N{n}" / control
            / f"rate1e{rate:g}_s{sample}.nc")


def test_e2e_shear_run_provenance_and_series(e2e):
    """A shear run: its config (setup and run keys), the history of its M particles and
    the setup, the series with units, the snapshots Fig. 5 needs."""
    work, cfg, _, _ = e2e
    sh, fig5 = cfg["shear"], cfg["fig5"]
    path = shear_path(work, fig5["N"], fig5["rate_log10"], fig5["sample"])
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert ds.attrs["config.shear.pressure"] == sh["pressure"]
        assert ds.attrs["config.shear.control"] == "volume"
        assert ds.attrs["config.shear.rate_log10"] == fig5["rate_log10"]
        assert ds.attrs["config.shear.strain_end"] == sh["strain_end"]
        history = ds.attrs["history"].splitlines()
        seeds = range(sh["seed_base"], sh["seed_base"] + sh["M"])
        assert all(sum(f"grain: seed {seed}," in line for line in history) == 1 for seed in seeds)
        # made as its head and the rest (config/test.yaml's pressure runs hold the volume
        # runs' P_yy over a window that ends before them)
        assert "shear_setup:" in history[-3] and "shear_head:" in history[-2]
        assert "shear_run:" in history[-1] and "extended from results/shear/heads/" in history[-1]
        assert float(ds.gamma_dot) == pytest.approx(10 ** fig5["rate_log10"], rel=1e-12)
        assert float(ds.strain[0]) == 0.0 and float(ds.strain[-1]) >= sh["strain_end"]
        assert ds.P_xy.attrs["reduced_units"] == "k_n"
        assert "symmetric part" in ds.shear_stress.attrs["long_name"]
        for name in ("mu", "inertial", "k_bonded", "L_y", "P_yx"):
            assert np.all(np.isfinite(ds[name].values[1:])), name
        assert ds["snapshot_strain"].values == pytest.approx(sh["snapshot_strains"], abs=1e-3)
        assert int(ds.n_particles) == sh["M"] and ds.sizes["disc"] == sh["M"] * fig5["N"]
        assert np.all(np.diff(ds.n_bond.values) <= 0)  # bonds only break


def test_e2e_pressure_run_holds_the_volume_runs_normal_stress(e2e):
    """With shear.pressure_target volume_runs a pressure-controlled run holds the mean
    P_yy of its volume-controlled partners over the window (not the setup's pressure),
    records its error, and names them in its history."""
    from crush.shear import matched_pressure

    work, cfg, _, _ = e2e
    sh = cfg["shear"]
    assert sh["pressure_target"] == "volume_runs"
    n, rate = sh["N"][0], sh["rates_log10"][0]
    partners = [xr.load_dataset(shear_path(work, n, rate, k)) for k in range(sh["samples"])]
    P_yy, err = matched_pressure(partners, sh["pressure_window"])
    with xr.open_dataset(shear_path(work, n, rate, 0, "pressure"), engine="netcdf4") as ds:
        assert float(ds.P_target) == P_yy != sh["pressure"]
        assert float(ds.P_target_err) == err and ds.P_target_err.attrs["reduced_units"] == "k_n"
        assert ds.attrs["config.shear.pressure"] == P_yy
        assert list(np.atleast_1d(ds.attrs["config.shear.pressure_window"])) == \
            sh["pressure_window"]
        history = ds.attrs["history"].splitlines()
        # its partners' heads (the window ends before the runs), then the run
        assert "shear_head:" in history[-2] and "shear_run:" in history[-1]
    table = pd.read_csv(work / "results" / "tables" / "shear.csv")
    volume = table[table.control == "volume"]
    assert volume.P_target_err.isna().all() and volume.P_target.isna().all()


def test_e2e_regime_runs_hold_their_grids_pressure_from_the_shear_setups(e2e):
    """Target regime on the e2e workspace makes only its own runs (the shear setups and
    particles are there already), each pressure-controlled at its grid's P from the shear
    setup of its N and sample (the same box and bonds at the start as the shear runs),
    and its tables (a row per run and per (N, P, rate), the slowest rate's spread 1) and
    figures."""
    work, cfg, _, _ = e2e
    out = snakemake(work, "--cores", "2", "regime", "--configfile", "config/test.yaml")
    assert out.returncode == 0, out.stdout
    grid = cfg["regime"]["grids"][0]
    made = job_counts(out.stdout)
    assert made["regime_run"] == len(grid["P"]) * len(grid["rates_log10"]) * grid["samples"]
    assert "shear_setup" not in made and "grain" not in made
    n, sh = grid["N"], cfg["shear"]
    with xr.open_dataset(shear_path(work, n, sh["rates_log10"][0], 0)) as volume:
        L0, bonds0 = float(volume.L_y[0]), int(volume.n_bond[0])
    for p in grid["P"]:
        for lg in grid["rates_log10"]:
            path = (work / "results" / "regime" / "runs" / f"N{n}" / f"P{label(p)}"
                    / f"rate1e{lg:g}_s0.nc")
            with xr.open_dataset(path, engine="netcdf4") as ds:
                assert str(ds.control.values) == "pressure"
                assert float(ds.P_target) == p and float(ds.P_setup) == sh["pressure"]
                assert ds.attrs["config.shear.pressure_target"] == "regime"
                assert float(ds.L_y[0]) == L0 and int(ds.n_bond[0]) == bonds0
                assert float(ds.strain[-1]) == pytest.approx(grid["strain_end"], abs=1e-3)
    tables = work / "results" / "tables"
    runs = pd.read_csv(tables / "regime.csv")
    cells = pd.read_csv(tables / "regime_cells.csv")
    assert len(runs) == len(cells) == len(grid["P"]) * len(grid["rates_log10"])
    slowest = cells[cells.rate_log10 == min(grid["rates_log10"])]
    assert (slowest.rate_spread == 1.0).all()
    assert (cells.load > 0).all() and cells.flatness.notna().all()
    for name in ("fig6_regime", "regime_map"):
        assert (work / "results" / "figures" / f"{name}.png").stat().st_size > 10_000


def test_e2e_heads_are_the_volume_runs_first_strain(e2e):
    """A volume-controlled run's head (rule shear_head, to one sample past the pressure
    window) holds the run's samples up to there bit for bit, its last sample (off the
    sampling grid) past the window, so that the P_yy the pressure runs read from it is
    the run's; the run itself is the run made at once
    (test_e2e_command_line_runs_are_the_workflows)."""
    from crush.plan import head_strain
    from crush.shear import matched_pressure

    work, cfg, _, _ = e2e
    sh = cfg["shear"]
    strain = head_strain(sh["pressure_window"], sh["sample_strain"], sh["strain_end"])
    assert strain is not None and sh["pressure_window"][1] < strain < sh["strain_end"]
    for rate in sh["rates_log10"]:
        path = (work / "results" / "shear" / "heads" / f"N{sh['N'][0]}"
                / f"rate1e{rate:g}_s0.nc")
        head = xr.load_dataset(path, engine="netcdf4")
        run = xr.load_dataset(shear_path(work, sh["N"][0], rate, 0), engine="netcdf4")
        assert float(head.strain[-1]) >= strain > float(head.strain[-2])
        assert float(head.strain[-2]) > sh["pressure_window"][1]
        on_grid = head.isel(t=slice(0, -1))
        assert on_grid.sizes["t"] < run.sizes["t"]
        shared = [name for name in on_grid.data_vars if "t" in on_grid[name].dims]
        assert {"P_yy", "shear_stress", "n_bond", "L_y"} <= set(shared)
        xr.testing.assert_equal(on_grid[shared],
                                run[shared].isel(t=slice(0, on_grid.sizes["t"])))
        assert matched_pressure([head], sh["pressure_window"]) == \
            matched_pressure([run], sh["pressure_window"])
        assert f"to strain {strain:g}" in head.attrs["history"].splitlines()[-1]


def test_e2e_shear_run_resumes_after_interruption(e2e, tmp_path):
    """Kill a shear run (the whole Snakemake process group) once it has written a
    checkpoint; the same rule started again resumes there and writes the same series and
    snapshots as the run that was never stopped."""
    import os
    import signal

    done, cfg, _, _ = e2e
    work = tmp_path / "interrupted"  # a copy: the other e2e tests see the e2e run as it was
    shutil.copytree(done, work, symlinks=True)
    sh = cfg["shear"]
    n, rate = sh["N"][0], sh["rates_log10"][-1]
    override = tmp_path / "long.yaml"
    override.write_text(yaml.safe_dump({"shear": {**sh, "strain_end": 1.0,
                                                  "snapshot_strains": [0.0, 1.0],
                                                  "checkpoint_minutes": 1e-4},
                                        "fig5": {**cfg["fig5"], "strains": [0.0, 1.0]}}))
    target = shear_path(work, n, rate, 0).relative_to(work)
    args = [sys.executable, "-m", "snakemake", "--cores", "2", target, "--configfile",
            "config/test.yaml", override]
    ckpt = (work / "results" / "checkpoints" / "shear" / "runs" / f"N{n}" / "volume"
            / f"rate1e{rate:g}_s0.ckpt")
    proc = subprocess.Popen(args, cwd=work, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.perf_counter() + 120
        while not ckpt.exists() and proc.poll() is None and time.perf_counter() < deadline:
            time.sleep(0.02)
        assert ckpt.exists(), "no checkpoint appeared"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert not (work / target).exists()
    snakemake(work, "--unlock", "--configfile", "config/test.yaml", override)
    out = snakemake(work, "--cores", "2", target, "--configfile", "config/test.yaml", override)
    assert out.returncode == 0, out.stdout
    log = (work / "results" / "logs" / "shear" / "runs" / f"N{n}_volume_rate1e{rate:g}_s0.log")
    assert "resuming from" in log.read_text()
    assert not ckpt.exists()
    resumed = xr.load_dataset(work / target, engine="netcdf4")
    assert "resumed from a checkpoint" in resumed.attrs["history"]
    # the same run, never stopped, in a fresh copy that shares the setup
    fresh = copy_workflow(tmp_path / "fresh")
    shutil.copytree(work / "results" / "shear" / "setup", fresh / "results" / "shear" / "setup")
    shutil.copytree(work / "results" / "shear" / "grains",
                    fresh / "results" / "shear" / "grains")
    out = snakemake(fresh, "--cores", "2", target, "--rerun-triggers", "mtime",
                    "--configfile", "config/test.yaml", override)
    assert out.returncode == 0, out.stdout
    whole = xr.load_dataset(fresh / target, engine="netcdf4")
    assert "resumed" not in whole.attrs["history"]
    xr.testing.assert_equal(resumed, whole)


def test_e2e_tables(e2e):
    work, cfg, _, _ = e2e
    table = pd.read_csv(work / "results" / "tables" / "collisions.csv")
    runs = sorted(zip(table["V"], table["b"], table["sample"]))
    assert runs == sorted(grid(cfg))
    assert (table["N"] == cfg["packing"]["N"]).all()
    assert (table["seed_a"] == 2 * table["sample"]).all()
    assert (table["seed_b"] == 2 * table["sample"] + 1).all()
    thresholds = pd.read_csv(work / "results" / "tables" / "threshold.csv")
    assert sorted(thresholds["b"]) == sorted(cfg["collision"]["b"])
    shear = pd.read_csv(work / "results" / "tables" / "shear.csv")
    sh = cfg["shear"]
    fig5 = (cfg["fig5"]["N"], cfg["fig5"]["rate_log10"], cfg["fig5"]["sample"])
    assert sorted(zip(shear["N"], shear["control"], shear["rate_log10"], shear["sample"])) == \
        sorted({(n, c, r, k) for n in sh["N"] for c in sh["controls"] for r in sh["rates_log10"]
                for k in range(sh["samples"])} | {(fig5[0], "volume", *fig5[1:])})
    assert (shear["P_setup"] == sh["pressure"]).all() and (shear["M"] == sh["M"]).all()
    assert (abs(shear["P_settled"] / sh["pressure"] - 1) <= sh["settle_tolerance"]).all()
    pressure = shear[shear["control"] == "pressure"]  # at the volume runs' P_yy (matched)
    assert (pressure["P_target"] != sh["pressure"]).all() and (pressure["P_target"] > 0).all()
    assert pressure["P_target_err"].notna().all()
    assert shear["pieces_strain"].to_numpy() == pytest.approx(sh["snapshot_strains"][-1], abs=1e-3)
    assert ((shear["largest_piece_min"] <= shear["largest_piece_median"])
            & (shear["largest_piece_median"] <= shear["largest_piece_max"])
            & (shear["largest_piece_max"] <= 1.0)).all()
    assert (shear["whole_particles"] <= sh["M"]).all()
    for col in ("V_f", "tau", "M2", "energy_closing_error"):
        assert col in (thresholds if col in ("V_f", "tau") else table), col
    assert (table["energy_closing_error"].abs() < 1e-2).all()
    criterion = pd.read_csv(work / "results" / "tables" / "criterion.csv")
    assert sorted(zip(criterion["reading"], criterion["b"])) == sorted(
        (r, b) for r in ("spring forces", "total forces") for b in cfg["collision"]["b"])
    for name, frame in (("collisions", table), ("threshold", thresholds), ("shear", shear),
                        ("criterion", criterion)):
        units = pd.read_csv(work / "results" / "tables" / f"{name}.units.csv",
                            keep_default_na=False)
        assert list(units["column"]) == list(frame.columns)
        assert (units["units"] != "").all(), units


def test_e2e_store_grows_over_sittings_and_redraws_what_the_workflow_draws(e2e, tmp_path):
    """The reference store (crush.dev.reference) filled in two sittings, the first with half of
    the runs: after the second it holds the workflow's own per-run tables row for row and
    its threshold table (mass exponent included, from the reduced series); the first
    sitting's rows stay when a later sitting has not made them again; a table of an
    earlier analysis moves to superseded/ with its figure; Fig. 6's data from the shear
    series are the runs' own."""
    from crush.analysis import shear_means
    from crush.dev.reference import collect

    work, cfg, _, _ = e2e
    res, out = work / "results", tmp_path / "store"
    first = tmp_path / "first"
    shutil.copytree(res, first, ignore=shutil.ignore_patterns("*_b0.6_*", "pressure"))
    out.mkdir()  # a store holding an earlier analysis' shear table and its Fig. 6
    pd.DataFrame({"N": [160], "rate_log10": [-2.0], "sample": [0]}).to_csv(
        out / "shear.csv", index=False)
    (out / "fig6.png").write_bytes(b"an earlier Fig. 6")
    collect(first, out, cfg)
    assert (out / "superseded" / "fig6.png").read_bytes() == b"an earlier Fig. 6"
    assert list(pd.read_csv(out / "superseded" / "shear.csv")) == ["N", "rate_log10", "sample"]
    half = pd.read_csv(out / "collisions.csv")
    assert set(half["b"]) == {0.0} and len(half) == len(grid(cfg)) // 2
    assert set(pd.read_csv(out / "shear.csv")["control"]) == {"volume"}
    _, missing = collect(res, out, cfg)
    tables = res / "tables"
    for name in ("collisions", "shear"):
        store, own = pd.read_csv(out / f"{name}.csv"), pd.read_csv(tables / f"{name}.csv")
        key = ["N", "b", "V", "sample"] if name == "collisions" else [
            "N", "control", "rate_log10", "sample"]
        pd.testing.assert_frame_equal(store.sort_values(key).reset_index(drop=True),
                                      own.sort_values(key).reset_index(drop=True))
    pd.testing.assert_frame_equal(pd.read_csv(out / "threshold.csv"),
                                  pd.read_csv(tables / "threshold.csv"))
    assert (out / "fig2.png").exists() and (out / "fig6_pressure.png").exists()
    assert "shear_flatness.csv" in missing  # these runs end before the flatness's window
    collect(first, out, cfg)  # an earlier sitting's results again: nothing is lost
    assert len(pd.read_csv(out / "collisions.csv")) == len(grid(cfg))
    run = res / "shear" / "runs" / "N160" / "pressure" / "rate1e-2_s0.nc"
    series = out / "series" / "shear" / "N160" / "pressure" / run.name
    with xr.open_dataset(run) as whole, xr.open_dataset(series) as kept:
        assert "diameter" not in kept and kept.sizes["t"] == whole.sizes["t"]
        pd.testing.assert_frame_equal(shear_means([kept], 0.01), shear_means([whole], 0.01))


def test_e2e_command_line_runs_are_the_workflows(e2e, tmp_path):
    """``crush collide`` on the workflow's particles and ``crush setup`` on its grains with
    the test configuration file (``--config``), and ``crush shear`` on its setup with that
    file's values as flags give the workflow's runs: the same data, bit for bit (only the
    provenance differs); a run extended with ``crush shear --restart`` from the end state
    the workflow keeps is the run made to the larger strain at once."""
    work, cfg, _, _ = e2e
    res = work / "results"
    sh = cfg["shear"]

    def crush(*args):
        out = subprocess.run([sys.executable, "-m", "crush", *map(str, args)],
                             capture_output=True, text=True, timeout=900)
        assert out.returncode == 0, out.stdout + out.stderr
        return out.stdout

    # the collision with the configuration file, the shear run with its values as flags
    crush("collide", res / "bond" / "seed0.nc", res / "bond" / "seed1.nc", "--V", "0.01",
          "--b", "0", "--config", work / "config" / "test.yaml", "-o", tmp_path / "collision.nc")
    grains = [res / "shear" / "grains" / "N160" / f"seed{sh['seed_base'] + k}.nc"
              for k in range(sh["M"])]
    crush("setup", *grains, "--seed", "0", "--config", work / "config" / "test.yaml",
          "-o", tmp_path / "setup.nc")
    crush("shear", res / "shear" / "setup" / "N160_s0.nc", "--rate-log10", "-2",
          "--strain", sh["strain_end"], "--sample-strain", sh["sample_strain"],
          "--snapshot-strains", *sh["snapshot_strains"], "--dt", sh["dt"],
          "-o", tmp_path / "shear.nc")
    for mine, theirs in (("collision.nc", res / "collision" / "V0.01_b0_s0.nc"),
                         ("setup.nc", res / "shear" / "setup" / "N160_s0.nc"),
                         ("shear.nc", res / "shear" / "runs" / "N160" / "volume" /
                          "rate1e-2_s0.nc")):
        with xr.open_dataset(tmp_path / mine) as a, xr.open_dataset(theirs) as b:
            xr.testing.assert_equal(a, b)
    # the workflow's run extended from its end state to twice its strain is the run made
    # to that strain at once (its end, at strain 0.05, lies off the sampling grid)
    longer = ["--strain", 2 * sh["strain_end"], "--sample-strain", sh["sample_strain"],
              "--snapshot-strains", *sh["snapshot_strains"], "--dt", sh["dt"]]
    setup = res / "shear" / "setup" / "N160_s0.nc"
    end = res / "shear" / "ends" / "N160" / "volume" / "rate1e-2_s0.ckpt"
    crush("shear", setup, "--rate-log10", "-2", *longer, "-o", tmp_path / "long.nc")
    crush("shear", setup, "--rate-log10", "-2", *longer, "--restart", end,
          "-o", tmp_path / "extended.nc")
    with xr.open_dataset(tmp_path / "long.nc") as a, \
            xr.open_dataset(tmp_path / "extended.nc") as b:
        xr.testing.assert_equal(a, b)
        assert float(b.strain[-1]) >= 2 * sh["strain_end"]
    bad = subprocess.run([sys.executable, "-m", "crush", "shear", str(setup), "--rate-log10",
                          "-2.5", "--restart", str(end), "-o", str(tmp_path / "x.nc")],
                         capture_output=True, text=True, timeout=900)
    assert bad.returncode == 2 and "argument --restart" in bad.stderr


def test_e2e_export_rules_write_what_the_viewers_read(e2e):
    """The export rules on the Fig. 1 run (two snapshots) and on a shear run: one extended
    XYZ file (ase.io reads a frame per snapshot; a shear frame has the box) and a VTK file
    per snapshot (meshio reads its discs and bonds)."""
    import ase.io
    import meshio

    work, cfg, _, _ = e2e
    fig1 = f"collision/V{cfg['fig1']['V']:g}_b{cfg['fig1']['b']:g}_s{cfg['fig1']['sample']}"
    sheared = "shear/runs/N160/volume/rate1e-2_s0"
    targets = [f"results/export/{fig1}.xyz", f"results/export/{fig1}_vtk",
               f"results/export/{sheared}.xyz"]
    out = snakemake(work, *targets, "--cores", "2", "--configfile", "config/test.yaml")
    assert out.returncode == 0, out.stdout
    with xr.open_dataset(work / "results" / f"{fig1}.nc") as run:
        n, snaps = run.sizes["disc"], run.sizes["snapshot"]
        bonds = run.snap_n_bond.values
    images = ase.io.read(work / targets[0], index=":")
    assert len(images) == snaps == 2 and len(images[0]) == n
    for k in range(snaps):
        mesh = meshio.read(work / targets[1] / f"snapshot_{k}.vtu")
        assert len(mesh.points) == n and len(mesh.cells_dict["line"]) == bonds[k]
    frames = ase.io.read(work / targets[2], index=":")
    assert frames[0].pbc[:2].all() and frames[0].cell[0, 0] > 0


def test_e2e_second_run_has_nothing_to_do(e2e):
    work, _, _, _ = e2e
    out = snakemake(work, "-n", "--configfile", "config/test.yaml")
    assert out.returncode == 0, out.stdout
    assert job_counts(out.stdout) == {}
    assert "Nothing to be done" in out.stdout, out.stdout


def test_e2e_changing_u_reruns_bonds_and_after_not_packings(e2e, tmp_path):
    work, cfg, _, _ = e2e
    path = tmp_path / "u.yaml"
    path.write_text(yaml.safe_dump({"packing": {"u": 2 * cfg["packing"]["u"]}}))
    out = snakemake(work, "-n", "--configfile", "config/test.yaml", path)
    assert out.returncode == 0, out.stdout
    expected = expected_jobs(cfg, "all")
    del expected["place"], expected["relax"]
    assert job_counts(out.stdout) == expected


def test_e2e_adding_a_speed_runs_only_the_new_runs(e2e, tmp_path):
    work, cfg, _, _ = e2e
    speeds = sorted(cfg["collision"]["V"] + [0.02])
    assert len(speeds) == len(set(speeds)) == len(cfg["collision"]["V"]) + 1
    path = tmp_path / "V.yaml"
    path.write_text(yaml.safe_dump({"collision": {**cfg["collision"], "V": speeds}}))
    out = snakemake(work, "-n", "--configfile", "config/test.yaml", path)
    assert out.returncode == 0, out.stdout
    new_runs = len(cfg["collision"]["b"]) * cfg["samples"]
    assert job_counts(out.stdout) == {
        "collide": new_runs, "collide_other_reading": new_runs, "collision_table": 1,
        "threshold_table": 1, "fig3": 1, "fig4": 1, "threshold": 1, "fig_fragments": 1,
        "fig_energy": 1, "criterion_table": 1, "fig3_criterion": 1, "break_table": 1,
        "precursor_table": 1, "fig_breaks": 1, "all": 1}


def test_e2e_changing_fig1_time_reruns_only_its_run(e2e, tmp_path):
    work, cfg, _, _ = e2e
    fig1 = copy.deepcopy(cfg["fig1"])
    fig1["t_snapshot_d_over_V"] /= 2
    path = tmp_path / "fig1.yaml"
    path.write_text(yaml.safe_dump({"fig1": fig1}))
    out = snakemake(work, "-n", "--configfile", "config/test.yaml", path)
    assert out.returncode == 0, out.stdout
    # fig2 (b = 0) does not plot the b = 0.6 run; the other reading's run has no snapshots
    assert job_counts(out.stdout) == {
        "collide": 1, "collision_table": 1, "threshold_table": 1, "fig1": 1, "fig3": 1,
        "fig4": 1, "threshold": 1, "fig_fragments": 1, "fig_energy": 1, "criterion_table": 1,
        "fig3_criterion": 1, "movie_collision_run": 1, "movie_collision": 1, "break_table": 1,
        "precursor_table": 1, "fig_breaks": 1, "all": 1}


def test_e2e_report(e2e):
    work, cfg, _, _ = e2e
    out = snakemake(work, "--configfile", "config/test.yaml",
                    "--report", "results/report.html")
    assert out.returncode == 0, out.stdout
    html = (work / "results" / "report.html").read_text(errors="replace")
    for name in ("fig1.png", "fig2.png", "fig3.png", "fig4.png", "threshold.png",
                 "fig5.png", "fig6.png", "collisions.html", "threshold.html", "shear.html",
                 "breaks.html", "precursors.html", "collision.html", "fig_grain_stress.png"):
        assert name in html, name
    table = (work / "results" / "tables" / "collisions.html").read_text()
    assert "<table>" in table and "[sqrt(m/k_n)]" in table  # the units under the names
    movie = (work / "results" / "movies" / "collision.html").read_text()
    assert "data:image/gif;base64," in movie
    assert "ERROR/" not in out.stdout, out.stdout  # captions are valid reStructuredText


#: the rules that run a simulation (or make particles), the jobs a cluster runs; every other
#: rule reads finished runs into a table, a figure or a target and runs where Snakemake runs
COMPUTE_RULES = {"bond", "place", "relax", "grain", "grain_n", "collide", "collide_dt",
                 "collide_n", "collide_other_reading", "shear_setup", "shear_head",
                 "shear_run", "regime_run", "movie_collision_run", "movie_shear_run",
                 "sens_grain", "sens_collide", "sens_shear_setup", "sens_shear_run"}


def test_every_rule_but_the_simulations_is_local():
    """On a cluster only the simulations go to the scheduler: every rule of the workflow
    that is not one of them (tables, figures, targets) is in the Snakefile's localrules,
    so that a table does not wait in a queue, and a new table rule left out fails here."""
    import re

    rules = set()
    for path in (ROOT / "workflow" / "rules").glob("*.smk"):
        text = path.read_text()
        rules |= set(re.findall(r"^rule (\w+):", text, re.M))
        rules |= set(re.findall(r"^use rule \w+ as (\w+)", text, re.M))
    block = re.search(r"^localrules:\n((?:    \w+,\n)+)", (ROOT / "Snakefile").read_text(),
                      re.M)
    local = set(re.findall(r"(\w+),", block.group(1)))
    assert COMPUTE_RULES <= rules, COMPUTE_RULES - rules
    assert local <= rules | {"all"}, local - rules
    assert rules - COMPUTE_RULES == local - {"all"}, (rules - COMPUTE_RULES) ^ (local - {"all"})

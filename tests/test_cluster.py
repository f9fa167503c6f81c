"""The SLURM profile (profiles/slurm, docs/workflow.md "On a SLURM cluster"): a dry run of its
command for config/test.yaml, which needs snakemake-executor-plugin-slurm (environment.txt)
but no cluster. It checks what the jobs would ask for: the threads the profile sets, capped
by its max-threads, and the packing chain of each seed grouped into one job. The profile
itself holds no placeholder and no account (the user edits no tracked file) and asks squeue,
not sacct, for the jobs' state (sacct fails on a cluster without accounting).

Snakemake runs as a subprocess on a copy of the workflow in a temporary directory, so that
results/ of the checkout does not decide which jobs the dry run lists.
"""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "profiles" / "slurm" / "config.yaml"
# SLURM's commands, each replaced by one that fails at once: the dry run must not depend on
# a SLURM this machine may have (the plugin runs `scontrol show config` on import, which
# waits 10 s for a controller that is not running) nor ever reach one.
SLURM_COMMANDS = ("sbatch", "srun", "scancel", "squeue", "sacct", "sacctmgr", "sshare",
                  "sinfo", "scontrol")

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
    reason="snakemake-executor-plugin-slurm is not installed (pip install -r environment.txt)",
)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    dest = tmp_path_factory.mktemp("cluster")
    for name in ("Snakefile", "workflow", "config", "profiles"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    stubs = dest / "no-slurm"
    stubs.mkdir()
    for name in SLURM_COMMANDS:
        (stubs / name).write_text("#!/bin/sh\nexit 1\n")
        (stubs / name).chmod(0o755)
    return dest


def dry_run(cwd, *extra):
    """The command of docs/workflow.md for config/test.yaml as a dry run. A dry run caps every job's
    threads at --cores (1 by default), a cluster run does not: many cores here, so that the
    threads listed are those sbatch would be asked for."""
    env = {**os.environ, "PATH": f"{cwd / 'no-slurm'}{os.pathsep}{os.environ['PATH']}"}
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "-n", "--cores", "64",
         "--workflow-profile", "profiles/slurm", "--configfile", "config/test.yaml",
         *extra],
        cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stdout
    return res.stdout


def jobs(output):
    """[group or None, rule, wildcards, threads] of every job a dry run lists."""
    found = []
    group = None
    for line in output.splitlines():
        head = re.match(r"\[[^\]]+\] Group job (\w+)", line)
        rule = re.match(r"(\s*)(?:local)?rule (\w+):$", line)
        field = re.match(r"\s+(wildcards|threads): (.*)$", line)
        if head:
            group = head[1]
        elif rule:
            if not rule[1]:  # not indented: not in a group job
                group = None
            found.append([group, rule[2], "", 1])
        elif field and found:
            found[-1][2 if field[1] == "wildcards" else 3] = (
                field[2] if field[1] == "wildcards" else int(field[2]))
    return found


def test_profile_needs_no_edit_and_no_accounting():
    text = PROFILE.read_text()
    profile = yaml.safe_load(text)
    assert not re.search(r"<[^>\n]*>", text), "a placeholder in the tracked profile"
    assert "slurm_account" not in profile.get("default-resources", {})
    assert "slurm_partition" not in profile.get("default-resources", {})
    assert profile["slurm-status-command"] == "squeue"
    assert profile["executor"] == "slurm"


def test_dry_run_groups_and_threads(workdir):
    profile = yaml.safe_load(PROFILE.read_text())
    cap = profile["max-threads"]
    assert cap == 2  # fits every node: a job asking for more cores than any has pends
    listed = jobs(dry_run(workdir))
    by_rule = {}
    for group, rule, wildcards, threads in listed:
        by_rule.setdefault(rule, []).append((group, wildcards, threads))

    # every rule the profile gives threads, capped by max-threads; the others on 1
    for rule, runs in by_rule.items():
        want = min(profile["set-threads"].get(rule, 1), cap)
        assert {t for _, _, t in runs} == {want}, (rule, runs)
    assert {t for _, _, t in by_rule["collide"]} == {2}
    assert {t for _, _, t in by_rule["relax"]} == {2}

    # place -> relax -> bond of each seed in one group job; nothing else grouped
    seeds = {f"seed={s}" for s in range(4)}  # config/test.yaml: samples 2
    for rule in ("place", "relax", "bond"):
        assert {(g, w) for g, w, _ in by_rule[rule]} == {("packing", s) for s in seeds}
    assert sum(1 for line in listed if line[0] == "packing") == 12
    assert all(g is None for g, rule, _, _ in listed if rule not in ("place", "relax", "bond"))


def test_dry_run_more_threads_on_bigger_nodes(workdir):
    """docs/workflow.md: on nodes of 8 cores or more, --max-threads 8."""
    listed = jobs(dry_run(workdir, "--max-threads", "8"))
    threads = {}
    for _, rule, _, t in listed:
        threads.setdefault(rule, set()).add(t)
    assert threads["collide"] == {8}
    assert threads["shear_run"] == {8}
    assert threads["collide_other_reading"] == {8}
    assert threads["relax"] == {2}
    assert threads["place"] == {1}

"""Style is checked with the tests, so the README's test command covers it: the linter
(ruff, rules in pyproject.toml) on the package, tests and scripts, and the Snakemake
formatter (snakefmt) on the rules. Both come from environment.txt."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _run(*args):
    return subprocess.run([str(BIN / args[0]), *args[1:]], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)


def test_ruff_is_clean():
    res = _run("ruff", "check", "src", "tests", "workflow/scripts")
    assert res.returncode == 0, res.stdout + res.stderr


def test_snakefmt_is_clean():
    res = _run("snakefmt", "--check", "Snakefile", "workflow/rules")
    assert res.returncode == 0, res.stdout + res.stderr

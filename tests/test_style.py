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


def test_licence_and_citation_agree_with_the_package():
    """LICENSE is the MIT licence that CITATION.cff and pyproject.toml name, and the
    citation's version is the package's (a release that forgets one fails here)."""
    import tomllib

    import yaml

    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert (ROOT / "LICENSE").read_text().splitlines()[0] == "MIT License"
    assert cff["license"] == "MIT" and project["license"] == {"file": "LICENSE"}
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["version"] == project["version"]
    assert all(k in cff for k in ("message", "title", "authors"))
    paper = cff["references"][0]
    assert [a["family-names"] for a in paper["authors"]] == ["Ishikawa", "Takada"]

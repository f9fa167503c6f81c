"""The speed the docs state is one set of figures: the README's Speed sentence and
validation.md's default run quote docs/performance.md's current table, so that a new
measurement changes them together or fails here."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PERF = (ROOT / "docs" / "performance.md").read_text()

#: a bonded row of performance.md's current table: N, crush on 1 and 2 threads, LAMMPS,
#: the two ratios
BONDED = re.compile(r"^\| bonded \| ([0-9 ]+) \| ([0-9.e]+) \| ([0-9.e]+) \| ([0-9.e]+) \| "
                    r"([0-9.]+)x, ([0-9.]+)x \|$", re.M)
#: the default pipeline's sentence of performance.md
PIPELINE = re.compile(r"([0-9.]+) s of wall time, (\d+) jobs")


def flat(text):
    return " ".join(text.split())


def current_figures():
    rows = BONDED.findall(PERF)
    assert len(rows) == 2, "performance.md's current table has a bonded row per size"
    one_thread = sorted(float(r[1]) for r in rows)
    ratios = sorted(float(r[4]) for r in rows)
    for n, crush_1, _, lammps, ratio, _ in rows:  # the ratio is the table's own rates'
        assert abs(float(crush_1) / float(lammps) - float(ratio)) < 0.01, n
    wall, jobs = PIPELINE.search(flat(PERF)).groups()
    return one_thread, ratios, wall, jobs


def test_readme_quotes_the_current_table():
    one_thread, ratios, wall, _ = current_figures()
    readme = flat((ROOT / "README.md").read_text())
    assert f"{ratios[0]:.2f}x-{ratios[1]:.2f}x LAMMPS per thread" in readme
    assert f"{one_thread[0]:.2e}-{one_thread[1]:.2e} particle-steps/s".replace(
        "e+0", "e") in readme
    assert f"default pipeline took {wall} s" in readme


def test_validation_quotes_the_default_pipeline():
    _, _, wall, jobs = current_figures()
    validation = flat((ROOT / "docs" / "validation.md").read_text())
    assert f"{wall} s of wall time, {jobs} jobs" in validation

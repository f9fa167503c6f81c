"""Progress lines that do not lie (crush.progress): the quantity a run is measured in, a
time left that never goes below zero and says when it is a bound, and a line whenever
Numba compiles a kernel (the minutes a cold cache costs would otherwise look like a hang)."""

import io

import numba
import numba.core.event

from crush.progress import Progress, report_compilation


def _lines(progress, reports):
    for t, n_bond in reports:
        progress(t, n_bond, force=True)
    return progress.stream.getvalue().splitlines()


def test_a_shear_run_reports_its_strain_and_never_a_negative_time_left():
    p = Progress(100.0, 1.0, label="rate", stream=io.StringIO(), every_s=0.0,
                 measure=("strain", "", lambda t: 0.01 * t))
    lines = _lines(p, [(0.0, 10), (50.0, 9), (100.0000001, 8)])
    assert "rate: strain = 0.5 / 1, " in lines[1] and "N_bond = 9" in lines[1]
    assert lines[-1].endswith(", ~0 s left") and "-0" not in lines[-1]
    p.done(100.0, 8)
    assert p.stream.getvalue().splitlines()[-1].startswith("rate: finished at strain = 1 in ")


def test_a_run_that_may_end_early_gives_its_time_left_as_a_bound():
    p = Progress(10.0, 0.5, label="V=0.01", stream=io.StringIO(), every_s=0.0,
                 may_end_early=True)
    lines = _lines(p, [(0.0, 5), (2.0, 5)])
    assert "V=0.01: t = 2 / 10 sqrt(m/k_n)" in lines[1] and "at most ~" in lines[1]


def test_compilation_is_reported_once_per_kernel_and_not_for_a_compiled_one():
    out = io.StringIO()
    listener = report_compilation(out)

    @numba.njit
    def twice(x):
        return 2 * x

    try:
        assert twice(2) == 4 and twice(3) == 6
    finally:
        numba.core.event.unregister("numba:compile", listener)
    lines = [line for line in out.getvalue().splitlines() if "twice" in line]
    assert len(lines) == 1 and "compiling " in lines[0]

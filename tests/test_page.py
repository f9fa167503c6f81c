"""The results page's rules (crush.dev.page): how a number is printed, and how a verdict is
taken from the tables, on the cases where a naive rule gives the wrong verdict (an
interval too wide to tell, a run still in contact at t_max, a settled run's e, a store
that lacks a table)."""

import copy
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from crush.config import check
from crush.dev import page

ROOT = Path(__file__).resolve().parents[1]
CONFIG = check(yaml.safe_load((ROOT / "config" / "reference.yaml").read_text()))
E_N = 0.043


def test_numbers_are_printed_to_their_error():
    assert page.pm(1.23998, 0.02249) == "1.240 ± 0.022"
    assert page.pm(0.9, 3.9) == "0.9 ± 3.9"
    assert page.pm(2.4478e-4, 2.8e-6) == "(2.448 ± 0.028)e-4"
    assert page.pm(0.5, float("nan")) == "0.5 (n = 1)"
    assert page.round2(5912.3) == "5900" and page.round2(0.01234) == "0.012"


def test_sign_test_needs_five_runs_of_one_sign():
    assert page.sign_test([True] * 5) == pytest.approx(1 / 32)
    assert page.sign_test([True] * 4 + [False]) == pytest.approx(6 / 32)
    assert page.sign_verdict([True] * 5) == page.AGREES
    assert page.sign_verdict([True] * 4) == page.OPEN  # p = 1/16
    assert page.sign_verdict([False] * 6) == page.DISAGREES
    assert page.sign_verdict([]) == page.OPEN


def test_almost_constant_needs_its_whole_interval():
    """A ratio is almost constant only with its whole interval inside 1 +- TOLERANCE, not
    for an interval that merely holds 1 (0.9 ± 3.9 holds 1 and tells nothing), and not
    constant only with the interval wholly outside."""
    tol = page.TOLERANCE
    assert page.constant(1.0, tol / 2) is True
    assert page.constant(0.9, 3.9) is None
    assert page.constant(1 - tol - 0.01, 0.005) is False
    assert page.constant(1.24, 0.02) is False
    assert page.constant(1.0, float("nan")) is None


def cells(rows):
    keys = ("N", "P_target", "rate_log10", "load", "flatness", "flatness_ci",
            "rate_spread", "rate_spread_ci", "broken_fraction", "I_D")
    return pd.DataFrame([dict(zip(keys, r)) for r in rows])


def test_the_three_shear_statements_per_pressure():
    """At one (N, P), the slowest rate's flatness and breakage and every faster rate's
    spread decide; one faster rate outside the tolerance makes it rate dependent even if
    another is inside; an interval across the edge leaves it undecided."""
    good = cells([(500, 1e-4, -4.5, 0.6, 1.0, 0.03, 1.0, 0.0, 0.05, 0.01),
                  (500, 1e-4, -3.5, 0.6, 1.0, 0.03, 1.02, 0.03, 0.2, 0.1)])
    c = page.cell_claims(good)[0]
    assert c["flat"] is True and c["same"] is True and c["little"]
    mixed = cells([(500, 1e-4, -4.5, 0.6, 1.0, 0.03, 1.0, 0.0, 0.3, 0.01),
                   (500, 1e-4, -3.5, 0.6, 1.0, 0.03, 1.02, 0.03, 0.4, 0.1),
                   (500, 1e-4, -2.5, 0.6, 1.0, 0.03, 1.24, 0.02, 0.9, 1.0)])
    c = page.cell_claims(mixed)[0]
    assert c["same"] is False and not c["little"]
    wide = cells([(500, 1e-4, -4.5, 0.6, 0.92, 0.05, 1.0, 0.0, 0.3, 0.01),
                  (500, 1e-4, -3.5, 0.6, 1.0, 0.03, 1.0, 0.5, 0.4, 0.1)])
    c = page.cell_claims(wide)[0]
    assert c["flat"] is None and c["same"] is None


def collisions(rows):
    keys = ("b", "V", "sample", "V_n", "e", "e_tilde", "end_reason")
    return pd.DataFrame([dict(zip(keys, r)) for r in rows])


def restitution_lines(runs, v_c=0.008):
    th = pd.DataFrame({"b": [0.0], "V_c": [v_c]})
    return "\n".join(page.restitution_block({"collisions": runs, "threshold": th}, E_N))


def test_restitution_verdicts_count_only_separated_runs():
    """e > e_n at low speed by the sign test over separated runs; a settled run's e (the
    settling rule's closing speed) neither helps nor hurts; e~ above V_c is undecided while
    a run above V_c is still in contact at t_max, however the separated runs look."""
    low = [(0.0, 0.004, s, 0.004, 0.2, 0.2, "separated") for s in range(5)]
    settled = [(0.0, 0.006, s, 0.006, -0.02, -0.02, "settled") for s in range(5)]
    high = [(0.0, V, s, V, 10 * V + 0.01 * s, 10 * V + 0.01 * s, "separated")
            for V in (0.012, 0.016, 0.024) for s in range(2)]
    text = restitution_lines(collisions(low + settled + high))
    assert "**e > e_n at low speed: agrees.**" in text
    assert "**e~ rises above V_c: agrees.**" in text
    stuck = [(0.0, 0.032, 0, 0.032, np.nan, np.nan, "t_max")]
    text = restitution_lines(collisions(low + settled + high + stuck))
    assert "**e~ rises above V_c: not decided.**" in text and "V = 0.032" in text
    text = restitution_lines(collisions(low[:4] + settled))
    assert "**e > e_n at low speed: not decided.**" in text


def test_e_tilde_rise_is_a_slope_per_b_above_the_threshold():
    """e~ rises above V_c where, at each b, the slope of e~ against V_n over the separated
    runs above V_c is above zero with its whole interval: a b whose e~ falls disagrees, a
    b with one speed above V_c leaves the claim open, and runs below V_c (however low
    their e~) do not make a flat curve above it rise."""
    low = [(b, 0.004, s, 0.004, 0.2, 0.01, "separated") for b in (0.0, 0.6) for s in range(3)]
    rise = [(0.6, V, s, V, -0.1, 20 * V + 0.01 * s, "separated")
            for V in (0.012, 0.016, 0.024) for s in range(2)]
    flat = [(0.0, V, s, V, 0.1, 0.3 + 0.02 * (-1) ** s, "separated")
            for V in (0.012, 0.016, 0.024) for s in range(2)]
    text = restitution_lines(collisions(low + rise + flat))
    assert "**e~ rises above V_c: not decided.**" in text and "b = 0.6: slope" in text
    fall = [(0.0, V, s, V, 0.1, 0.5 - 10 * V + 0.01 * s, "separated")
            for V in (0.012, 0.016, 0.024) for s in range(2)]
    assert "**e~ rises above V_c: not decided.**" in restitution_lines(
        collisions(low + rise + fall))
    assert "**e~ rises above V_c: disagrees.**" in restitution_lines(collisions(low + fall))
    one_speed = [(0.6, 0.016, s, 0.016, -0.1, 0.4, "separated") for s in range(5)]
    text = restitution_lines(collisions(low + one_speed))
    assert "**e~ rises above V_c: not decided.**" in text and "no slope" in text


def test_oblique_rebound_below_zero_needs_the_sign_test():
    """e < 0 at high speed for an oblique impact: five separated runs below zero agree,
    five above disagree, and a head-on run does not count."""
    base = [(b, 0.004, s, 0.004, 0.2, 0.2, "separated") for b in (0.0, 0.6) for s in range(5)]
    neg = [(0.6, 0.016, s, 0.0128, -0.05, 0.1, "separated") for s in range(5)]
    head = [(0.0, 0.016, s, 0.016, 0.02, 0.02, "separated") for s in range(5)]
    text = restitution_lines(collisions(base + neg + head))
    assert "**e < 0 at high speed, oblique: agrees.**" in text
    pos = [(0.6, 0.016, s, 0.0128, 0.05, 0.1, "separated") for s in range(5)]
    text = restitution_lines(collisions(base + pos + head))
    assert "**e < 0 at high speed, oblique: disagrees.**" in text


def test_a_store_without_a_table_says_so(tmp_path):
    """A block whose table the store does not hold yet is rendered as not decided and
    names the missing table; the page still renders."""
    ref = ROOT / "docs" / "reference"
    for name in ("collisions", "threshold", "threshold_n", "b_pairs", "progress"):
        (tmp_path / f"{name}.csv").write_bytes((ref / f"{name}.csv").read_bytes())
    text = " ".join(page.render(tmp_path, copy.deepcopy(CONFIG)).split())
    assert "**Fig. 6: the shear stress: not decided.** Not in the store yet:" in text
    assert "`regime_cells.csv`, `shear_flatness.csv`" in text
    assert "**N_bond/N: agrees.**" in text

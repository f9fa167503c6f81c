"""The reference campaign's results page, rendered from its store.

``render(out, config)`` reads the tables of the store ``out`` (e.g. ``docs/reference/``)
and returns its page, ``out/README.md``: for each of the paper's claims, in the paper's
order, what the paper states, the figure, our number with its error and n, and a verdict
(agrees, disagrees, not decided) taken by a rule stated beside it; then the results
beyond the paper and how the campaign was run. ``python -m crush.dev.reference`` writes it
after every collection, and ``tests/test_reference.py`` renders it again and compares it
with the committed page, so that a number on the page cannot differ from its table.

The rules (docs/model.md sections 6 and 7b): errors are 95 % t intervals over the n
samples (particle pairs, shear samples; ``crush.stats``) unless a line says otherwise; a
claim is decided only by intervals that exclude the alternative; a run still in contact at
its t_max carries no e and leaves a claim about it undecided; a value on the edge of its
search range is a bound.
"""

import math
import textwrap
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis import PAPER_VC_ESTIMATE, PAPER_VC_SEEN, WHOLE_FRACTION
from ..params import ContactLaw
from ..regime import QUASI_STATIC_I
from ..stats import CONFIDENCE, n_text, slope_interval

#: the paper's bonds per disc before a collision
PAPER_BONDS_PER_DISC = 1.7
#: "almost constant": a ratio of two shear stresses within this fraction of 1, its whole
#: interval inside (the flatness, late over early; the rate spread, a faster rate's late
#: stress over the slowest rate's); "not constant": the interval wholly outside. The paper's
#: stress "hardly changes" while its mean fragment size changes by orders of magnitude
TOLERANCE = 0.10
#: "almost no breakage": fewer than this fraction of the bonds broken by the run's end
LITTLE_BREAKAGE = 0.10
#: uneven ("mixed") breakage: some particle keeps ``WHOLE_FRACTION`` of its mass while
#: another keeps less than this; even breakage: the largest pieces of all particles lie
#: within ``EVEN_SPREAD`` of each other
BROKEN_PIECE = 0.5
EVEN_SPREAD = 0.1
#: the one-sided p below which a sign test over runs decides a claim about their sign
SIGN_P = 0.05
#: the premise of the paper's energy estimate, K = U at V_c, is taken to hold if the
#: broken bonds take at least this share of the initial energy at some speed
ESTIMATE_PREMISE_SHARE = 0.5

AGREES, DISAGREES, OPEN = "agrees", "disagrees", "not decided"

#: the store's files, as the page lists them
FILES = (
    ("`collisions.csv`", "the N = 10^4 collisions, a row per run (end, e, e~, fragments, "
     "energy budget)"),
    ("`threshold.csv`, `threshold_n.csv`, `threshold_n_runs.csv`", "V_c, its break tests "
     "and V_f per b at N = 10^4; the same against N, and the N = 500 and 2000 runs"),
    ("`restitution.csv`, `b_pairs.csv`", "Fig. 4 by end class; the impact parameters "
     "compared pair by pair of particles"),
    ("`shear.csv`, `shear_flatness.csv`", "the shear runs at fixed volume and at their "
     "partners' normal stress, a row per run and per (N, control, rate)"),
    ("`regime.csv`, `regime_cells.csv`", "shear at one normal stress at every rate: a row "
     "per run and per (N, P, rate)"),
    ("`convergence.csv`, `convergence_threshold.csv`", "the time-step study"),
    ("`sensitivity.md` and its tables", "the choices the paper leaves open, switched one "
     "at a time"),
    ("`series/`", "each run's time series (NetCDF, units in every variable)"),
    ("`job_times.csv`, `progress.csv`", "every job's wall and CPU time; every planned run, "
     "stored or not"),
)


def files_block():
    return (["## The files", "", "| file | what |", "| --- | --- |"]
            + [f"| {name} | {what} |" for name, what in FILES]
            + ["", "Every table has its units in `<table>.units.csv`, and every series its "
               "source (config, seed, code version) in its attributes."])


# --- numbers as the page prints them ---------------------------------------------------

def num(x, digits=3):
    """``x`` to ``digits`` significant digits ("-" for NaN)."""
    return "-" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def pm(x, half):
    """``x ± half`` with ``half`` to two significant digits and ``x`` to the same place,
    small values with a common power of ten, ``(2.45 ± 0.03)e-4``; ``x (n = 1)`` where the
    half width is NaN (one sample)."""
    if not np.isfinite(half):
        return f"{num(x)} (n = 1)"
    if x != 0.0 and abs(x) < 1e-3:
        power = math.floor(math.log10(abs(x)))
        return f"({pm(x / 10.0 ** power, half / 10.0 ** power)})e{power}"
    if half == 0.0:
        return f"{num(x)} ± 0"
    place = max(1 - math.floor(math.log10(abs(half))), 0)
    return f"{x:.{place}f} ± {half:.{place}f}"


def interval(lo, hi):
    return f"{num(lo, 2)}-{num(hi, 2)}"


def round2(x):
    """``x`` to two significant digits, written plainly (``5900``, ``0.012``)."""
    return f"{float(f'{x:.2g}'):g}"


def share(x):
    return f"{x:.1%}" if x < 0.1 else f"{x:.0%}"


def rate_text(rate_log10):
    return f"10^{rate_log10:g}"


def verdict(subject, word, why):
    """A claim's verdict line: ``**subject: word.** why.``"""
    return f"**{subject}: {word}.** {why}."


def sign_test(signs):
    """One-sided sign test: the probability of at least as many True among ``signs`` if
    each were True with probability 1/2."""
    n, k = len(signs), int(np.count_nonzero(signs))
    return sum(math.comb(n, j) for j in range(k, n + 1)) / 2.0 ** n


def sign_verdict(signs):
    """AGREES where the True signs are significant (``SIGN_P``), DISAGREES where the False
    ones are, else OPEN."""
    signs = np.asarray(signs, dtype=bool)
    if len(signs) and sign_test(signs) < SIGN_P:
        return AGREES
    if len(signs) and sign_test(~signs) < SIGN_P:
        return DISAGREES
    return OPEN


def overall(words):
    return words[0] if words and len(set(words)) == 1 else OPEN


def side(lo, hi, value):
    """Where ``value`` lies against the interval [lo, hi]: -1 above it (the interval lies
    below), +1 below it, 0 inside (or an interval not known)."""
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return 0
    return -1 if hi < value else 1 if lo > value else 0


# --- the store ---------------------------------------------------------------------------

def _read(out, name):
    path = Path(out) / f"{name}.csv"
    return pd.read_csv(path) if path.exists() else None


def load(out):
    """The store's tables the page reads, by name (None where a table is missing)."""
    names = ("collisions", "threshold", "threshold_n", "restitution", "b_pairs", "shear",
             "shear_flatness", "regime_cells", "convergence_threshold", "job_times",
             "progress")
    return {name: _read(out, name) for name in names}


# --- the paper's claims -----------------------------------------------------------------

def bonds_block(t):
    c, tn = t["collisions"], t["threshold_n"]
    first = c.drop_duplicates("sample")
    per_pair = ", ".join(num(x, 4) for x in first["bonds_per_disc_initial"])
    ours = float(first["bonds_per_disc_initial"].mean())
    others = "; ".join(f"{num(r.bonds_per_disc, 4)} at N = {r.N}"
                       for r in tn.itertuples() if r.N != int(c["N"].iloc[0]))
    word = AGREES if round(ours, 1) == PAPER_BONDS_PER_DISC else DISAGREES
    return [
        "### Bonds per disc",
        "",
        f"The paper: N_bond/N ≈ {PAPER_BONDS_PER_DISC:g} before a collision. Here: "
        f"{num(ours, 4)} at N = 10^4 (the {len(first)} pairs' particles: {per_pair}); "
        f"{others}.",
        "",
        verdict("N_bond/N", word, "Rounded to the paper's one decimal"),
    ]


def bonds_left_block(t):
    c, pairs = t["collisions"], t["b_pairs"]
    g = c.groupby(["b", "V"])["broken_fraction"]
    f, n = g.mean().unstack("b"), g.count()
    rising = all(np.all(np.diff(f[b].dropna().to_numpy()) > 0) for b in f.columns)
    lines = [
        "### Figs. 2 and 3: fewer bonds left at larger V and at smaller b",
        "",
        "The paper: the faster the impact and the smaller the impact parameter b, the "
        "fewer bonds are left after it. Here (`fig2.png`, `fig3.png`; the mean broken "
        f"fraction over the pairs of particles, n = {n_text(n)}):",
        "",
        "![Fig. 3](fig3.png)",
        "",
        "| V [d sqrt(k_n/m)] | " + " | ".join(f"b = {b:g} D" for b in f.columns) + " |",
        "| --- |" + " --- |" * len(f.columns),
    ]
    lines += [f"| {v:g} | " + " | ".join(num(f.loc[v, b]) for b in f.columns) + " |"
              for v in f.index]
    per_b = pairs[pairs["V"].isna()].set_index(["b", "compare"])
    words, texts = [], []
    for b in sorted(per_b.index.get_level_values("b").unique()):
        at_v, at_vn = per_b.loc[(b, "V")], per_b.loc[(b, "V_n")]
        s = side(at_v.ratio_low, at_v.ratio_high, 1.0)
        words.append(AGREES if s < 0 else DISAGREES if s > 0 else OPEN)
        texts.append(f"f({b:g} D)/f(0) = {at_v.ratio:.2f} "
                     f"({interval(at_v.ratio_low, at_v.ratio_high)}) at equal V, "
                     f"{at_vn.ratio:.2f} ({interval(at_vn.ratio_low, at_vn.ratio_high)}) at "
                     "equal normal speed")
    n_pairs = int(per_b["n_pairs"].min())
    word = overall(words)
    lines += [
        "",
        "Pair by pair of particles (the same pairs at every b; `b_pairs.csv`: the mean over "
        "the speeds of each pair's ln(f_b/f_0), with its t interval over the "
        f"n = {n_pairs} pairs; the normal speed is V_n = V sqrt(1 - (b/D)^2)): "
        + "; ".join(texts) + ".",
        "",
        verdict("Larger V", AGREES if rising else DISAGREES,
                "The mean broken fraction rises with V at every b" if rising else
                "The mean broken fraction does not rise with V at every b"),
        "",
        verdict("Smaller b", word,
                f"Every ratio's interval lies below 1 (n = {n_pairs} pairs)" if word == AGREES
                else f"A ratio's interval lies above 1 (n = {n_pairs} pairs)"
                if word == DISAGREES else
                f"The ratios' intervals hold 1 with n = {n_pairs} pairs; the pairs still to "
                "run decide it"),
    ]
    return lines


def _test_text(F, p):
    return f"F = {F:.3g}, p = {p:.2g}"


def _head(th):
    return th.loc[th["b"].idxmin()]


def threshold_block(t):
    th, c = t["threshold"], t["collisions"]
    lines = [
        f"### Fig. 3: a threshold V_c ≈ {PAPER_VC_SEEN:g}, and the energy estimate",
        "",
        f"The paper: the broken fraction changes sharply at V_c ≈ {PAPER_VC_SEEN:g} "
        "d sqrt(k_n/m), which an energy balance explains: the impact's kinetic energy, "
        "K ~ (1/2)(M/2)V^2 with M ~ N m, equal to the energy of all the bonds, "
        f"U ~ k_n u^2 d^2 N_bond, gives V_c ~ {PAPER_VC_ESTIMATE:g}. Here "
        "(`threshold.csv`, `threshold.png`): a threshold is a broken power law in ln f "
        "against ln V that beats both a single power law and a smooth bend (a quadratic "
        "in ln V, one parameter fewer), each at p < 0.05 against 400 draws of the simpler "
        "law (p = 0.0025 is the smallest they resolve); V_c's error is one standard error "
        "(the grid's jackknife and the pairs' bootstrap); a crossover on the edge of its "
        "search range is a bound.",
        "",
        "| b [D] | pairs | speeds | V_c [d sqrt(k_n/m)] | against a power law | against a "
        "smooth bend | steepest d ln f / d ln V | threshold |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in th.itertuples():
        lines.append(f"| {r.b:g} | {r.n_samples} | {r.n_speeds} | {r.V_c_text} | "
                     f"{_test_text(r.break_F, r.break_p)} | "
                     f"{_test_text(r.break_F_smooth, r.break_p_smooth)} | "
                     f"{pm(r.max_local_slope, r.max_local_slope_err)} | "
                     f"{'yes' if r.break_detected else 'no'} |")
    found = th[th["break_detected"] == 1]
    if len(found) == len(th):
        word, why = AGREES, "A threshold at every b"
    elif len(found) == 0:
        word, why = DISAGREES, "At no b does a threshold beat a smooth rise"
    else:
        word = OPEN
        why = (f"A threshold at b = {', '.join(f'{b:g}' for b in found['b'])} D only, with "
               f"n = {int(th['n_samples'].min())} pairs; elsewhere a smooth bend describes "
               "the rise as well")
    head = _head(th)
    if np.isfinite(head["V_c"]) and np.isfinite(head["V_c_err"]):
        z = (PAPER_VC_SEEN - head["V_c"]) / head["V_c_err"]
        why += (f"; head-on V_c = {head['V_c_text']}, {abs(z):.1f} standard errors "
                f"{'below' if z > 0 else 'above'} the paper's {PAPER_VC_SEEN:g}")
    head_on = c[c["b"] == head["b"]]
    released = head_on.groupby("V")["share_released_by_breaks"].mean()
    premise = released.max() >= ESTIMATE_PREMISE_SHARE
    lines += [
        "",
        verdict("A threshold", word, why),
        "",
        f"The estimate with the measured N_bond/N gives {num(head['V_c_energy_estimate'])} "
        f"(M ~ N m, the paper's) and {num(head['V_c_energy_estimate_real_mass'])} (the "
        "discs' real mean mass). Its premise, that the impact's energy goes into the "
        "bonds, is measured by the energy budget: head-on, the broken bonds release "
        f"{share(released.min())}-{share(released.max())} of the initial energy E0 (mean "
        "over the pairs at each speed; `share_released_by_breaks`), the rest goes to the "
        "dashpots, to sliding and to motion (`fig_energy.png`).",
        "",
        verdict("The energy estimate", AGREES if premise else DISAGREES,
                ("The broken bonds take most of the impact's energy" if premise else
                 f"The broken bonds take at most {share(released.max())} of the impact's "
                 "energy, so V_c lying near the estimate is a coincidence of scale, not "
                 "the estimate's mechanism")),
    ]
    return lines


def restitution_block(t, e_n):
    c, th = t["collisions"], t["threshold"]
    sep = c[c["end_reason"] == "separated"]
    head = _head(th)
    v_c = head["V_c"] if np.isfinite(head["V_c"]) else PAPER_VC_SEEN
    counts = c["end_reason"].value_counts()
    lines = [
        "### Fig. 4: the restitution coefficients e and e~",
        "",
        f"The paper (10 samples): at low speed the macroscopic e exceeds the discs' e_n = "
        f"{e_n:.2g}; at high speed e turns negative, as the line of centres n(t) turns "
        "during a long contact, and e~, taken along n(t), lies in [0, 1]; above the "
        "threshold, where the particles break, e~ rises. Here (`fig4.png`, "
        "`restitution.csv`, against the normal speed V_n as in the paper): a collision "
        "ends separated (its largest fragments apart and moving apart), settled (at rest "
        "on each other: its e is the closing speed the settling rule leaves, not a "
        "rebound) or at t_max (no e); only separated runs carry the paper's e. Of the "
        f"{len(c)} runs {counts.get('separated', 0)} separated, "
        f"{counts.get('settled', 0)} settled and {counts.get('t_max', 0)} reached t_max. "
        f"Low and high speed are V_n below and above V_c = {v_c:.3g} "
        f"({'head-on, measured' if np.isfinite(head['V_c']) else 'the paper'}); a claim "
        f"on the sign of e is decided by a sign test over the runs (one-sided p < "
        f"{SIGN_P:g}, so five runs at least).",
        "",
        "![Fig. 4](fig4.png)",
        "",
        "| b [D] | separated runs at low speed | e > e_n | at high speed | e < 0 |",
        "| --- | --- | --- | --- | --- |",
    ]
    low_words, high_words = [], []
    for b, grp in sep.groupby("b"):
        low, high = grp[grp["V_n"] <= v_c], grp[grp["V_n"] > v_c]
        low_words.append(sign_verdict(low["e"] > e_n))
        if b > 0:
            high_words.append(sign_verdict(high["e"] < 0))
        lines.append(
            f"| {b:g} | {len(low)}, e = {_range(low['e'])} | "
            f"{int((low['e'] > e_n).sum())} of {len(low)} | {len(high)}, e = "
            f"{_range(high['e'])} | {int((high['e'] < 0).sum())} of {len(high)}"
            + ("" if b > 0 else " (head-on)") + " |")
    lines += ["", verdict("e > e_n at low speed", overall(low_words),
                          "By the sign test at every b" if overall(low_words) != OPEN
                          else "The sign test does not decide at every b"),
              "", verdict("e < 0 at high speed, oblique", overall(high_words),
                          "By the sign test at every oblique b"
                          if overall(high_words) != OPEN else
                          "Too few separated runs at high speed with n = "
                          f"{c['sample'].nunique()} pairs for the sign test at every "
                          "oblique b")]
    outside = sep[(sep["e_tilde"] < 0) | (sep["e_tilde"] > 1)]
    lines += ["", verdict("e~ in [0, 1]", AGREES if len(outside) == 0 else DISAGREES,
                          f"The {len(sep)} separated runs have e~ between "
                          f"{sep['e_tilde'].min():.2f} and {sep['e_tilde'].max():.2f}; "
                          f"{len(outside)} outside")]
    words, parts = [], []
    short = _to_extend(t.get("progress"))
    for b, grp in c[c["V_n"] > v_c].groupby("b"):
        above = grp[grp["end_reason"] == "separated"]
        stuck = grp[grp["end_reason"] == "t_max"]
        slope, half, n = slope_interval(above["V_n"], above["e_tilde"])
        text = (f"b = {b:g}: " + (f"slope {pm(slope, half)}" if np.isfinite(half) else
                                  "no slope") + f" over {n} separated runs")
        if len(stuck):
            left = sum((r.b, r.V, r.sample) in short for r in stuck.itertuples())
            word = OPEN
            text += (f", {len(stuck)} still in contact at t_max (V = "
                     + ", ".join(f"{v:g}" for v in sorted(stuck["V"].unique()))
                     + (f"; {left} of them to run on to the planned t_max)" if left else
                        "; a longer t_max would decide it)"))
        elif not np.isfinite(half):
            word = OPEN
            text += " (three at two speeds at least decide it)"
        else:
            word = AGREES if slope - half > 0 else DISAGREES if slope + half < 0 else OPEN
        words.append(word)
        parts.append(f"{text}: {word}")
    word = overall(words)
    why = ("Per b, the least-squares slope of e~ against V_n over the separated runs above "
           f"V_c (in 1 / (d sqrt(k_n/m)), {CONFIDENCE:.0%} t interval; it rises where the "
           "whole interval is above zero): " + ("; ".join(parts) if parts else
                                                 "no run above V_c"))
    lines += ["", verdict("e~ rises above V_c", word, why)]
    return lines


def _to_extend(progress):
    """The collisions (b, V, sample) that ``progress`` lists as to extend (stored to a
    shorter t_max than planned)."""
    if progress is None:
        return set()
    rows = progress[(progress["table"] == "collisions") & (progress["status"] == "to extend")]
    return {tuple(float(x) if k < 2 else int(x) for k, x in enumerate(run.split()))
            for run in rows["run"]}


def _range(x):
    if len(x) == 0:
        return "-"
    lo, hi = float(np.min(x)), float(np.max(x))
    return f"{lo:.2f}" if lo == hi else f"{lo:.2f} to {hi:.2f}"


def fragments_block(t, fig5_rate):
    sh = t["shear"]
    fast = sh["rate_log10"].max()
    lines = [
        "### Fig. 5: uneven breakage at a slow rate, even at a fast one",
        "",
        f"The paper (Fig. 5, {rate_text(fig5_rate)}, to strain 10): at a slow rate some "
        "particles break while others do not; at a fast rate all break alike. Here "
        "(`fig5.png`, `shear.csv`, 20 particles of N = 500 and of 1000, at strain 10; "
        "fixed volume, and the fixed normal stress of the volume runs' early mean): a "
        f"particle is whole while its largest piece keeps {WHOLE_FRACTION:.0%} of its "
        f"mass; breakage is uneven where a whole particle and one whose largest piece "
        f"keeps under {BROKEN_PIECE:.0%} share a run, even where all largest pieces lie "
        f"within {EVEN_SPREAD:.0%} of each other.",
        "",
        "![Fig. 5](fig5.png)",
        "",
        "| N | control | rate | samples | whole particles | largest piece: lowest | "
        "highest | breakage |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    counts = {}
    order = sh.sort_values(["N", "control", "rate_log10"])
    for (N, control, rate), grp in order.groupby(["N", "control", "rate_log10"], sort=False):
        runs = []
        for r in grp.sort_values("sample").itertuples():
            mixed = r.whole_particles >= 1 and r.largest_piece_min < BROKEN_PIECE
            even = r.largest_piece_max - r.largest_piece_min < EVEN_SPREAD
            runs.append("uneven" if mixed else "even" if even else "neither")
        counts.setdefault(rate, []).extend(runs)
        lines.append(f"| {N} | {control} | {rate_text(rate)} | {len(grp)} | "
                     + ", ".join(str(w) for w in grp.sort_values("sample")["whole_particles"])
                     + f" | {grp['largest_piece_min'].min():.3f} | "
                     f"{grp['largest_piece_max'].max():.3f} | {', '.join(runs)} |")
    slow = [k for rate, runs in counts.items() if rate <= fig5_rate for k in runs]
    fast_runs = counts.get(fast, [])
    slow_ok = bool(slow) and set(slow) == {"uneven"}
    fast_ok = bool(fast_runs) and set(fast_runs) == {"even"}
    word = AGREES if slow_ok and fast_ok else DISAGREES if slow and fast_runs else OPEN
    lines += ["", verdict("Uneven slow, even fast", word,
                          f"Uneven in {slow.count('uneven')} of {len(slow)} runs at "
                          f"{rate_text(fig5_rate)} and slower, even in "
                          f"{fast_runs.count('even')} of {len(fast_runs)} at "
                          f"{rate_text(fast)}")]
    return lines


def constant(ratio, half):
    """Whether a stress ratio is almost constant (``TOLERANCE``): True with its whole
    interval inside 1 +- TOLERANCE, False with it wholly outside, None (not decided) for
    an interval across an edge or not known."""
    if not np.isfinite(half):
        return None
    lo, hi = ratio - half, ratio + half
    if lo >= 1 - TOLERANCE and hi <= 1 + TOLERANCE:
        return True
    if hi < 1 - TOLERANCE or lo > 1 + TOLERANCE:
        return False
    return None  # across an edge


def cell_claims(cells):
    """Per (N, P) of the regime study, at its slowest rate run so far, the paper's three
    shear statements: the stress flat after the transient, nearly the same at every
    faster rate (``constant``: True, False or None), little breakage
    (``LITTLE_BREAKAGE``): a list of dicts, one per (N, P)."""
    rows = []
    for (N, P), grp in cells.groupby(["N", "P_target"]):
        grp = grp.sort_values("rate_log10")
        slow, faster = grp.iloc[0], grp.iloc[1:]
        same = [constant(r.rate_spread, r.rate_spread_ci) for r in faster.itertuples()]
        rows.append({"N": N, "P": P, "load": slow.load, "slowest": slow.rate_log10,
                     "rates": len(grp), "flat": constant(slow.flatness, slow.flatness_ci),
                     "same": (None if not same or None in same and False not in same
                              else all(same)),
                     "little": bool(slow.broken_fraction < LITTLE_BREAKAGE),
                     "broken": slow.broken_fraction, "I_D": slow.I_D})
    return rows


def _yes(x):
    return "-" if x is None else "yes" if x else "no"


def shear_block(t, progress):
    cells, flat = t["regime_cells"], t["shear_flatness"]
    lines = [
        "### Fig. 6: a shear stress flat in <k>, nearly the same at every rate, and little "
        "breakage at the slowest rate",
        "",
        "The paper (Fig. 6, rates 10^-2.5, 10^-3.5 and 10^-4.5): apart from the start the "
        "shear stress is almost constant and hardly depends on the mean fragment size "
        "<k>; the faster the rate, the further <k> falls; at a slow rate hardly any "
        "particle breaks; the shear stress hardly changes with the rate. It states "
        "neither its packing fraction nor its pressure. Here the statements are tested "
        "at one normal stress P_yy held at every rate (the regime study: "
        "`regime_cells.csv`, `fig6_regime.png`, `regime_map.png`). <k> is the mean size "
        "of the fragments of the discs that had a bond at the start (docs/model.md "
        "section 7). The flatness is the late stress over that after the start's "
        "transient (strain 2-4 against 8-10 of 10, or of the run's strain; `regime.csv` "
        "also has 3-5 against 6-10); the rate spread is the late stress over that of the "
        "slowest rate at the same N and P. I_D = gamma_dot D sqrt(rho/P) with D the "
        "intact particle, I_k with the current mean fragment. One sample's interval is "
        "its block error times the t of 5 blocks.",
        "",
        "![Fig. 6 at one normal stress](fig6_regime.png)",
        "",
        "| N | P_yy [k_n] | P D / F0_n | rate | n | tau late [k_n] | mu | disc fraction | "
        "I_D | I_k | <k> at the end | broken | flatness | rate spread |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in cells.itertuples():
        spread = ("1" if r.rate_log10 == r.slowest_rate_log10
                  else pm(r.rate_spread, r.rate_spread_ci))
        lines.append(f"| {r.N} | {r.P_target:.3g} | {r.load:.2g} | {rate_text(r.rate_log10)}"
                     f" | {r.n_samples} | {pm(r.tau, r.tau_ci)} | {pm(r.mu, r.mu_ci)} | "
                     f"{r.phi:.3f} | {r.I_D:.2g} | {r.I_k:.2g} | {r.k_bonded_end:.3g} | "
                     f"{r.broken_fraction:.3f} | {pm(r.flatness, r.flatness_ci)} | {spread} |")
    claims = cell_claims(cells)
    lines += [
        "",
        "Per (N, P) at its slowest rate run so far: flat (the flatness interval inside "
        f"{1 - TOLERANCE:g}-{1 + TOLERANCE:g}; no: wholly outside; -: across an edge), "
        "rate independent (every faster rate's spread inside it), little breakage (under "
        f"{LITTLE_BREAKAGE:.0%} of the bonds broken):",
        "",
        "| N | P_yy [k_n] | P D / F0_n | slowest rate | rates | flat | rate independent | "
        "little breakage |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in claims:
        lines.append(f"| {r['N']} | {r['P']:.3g} | {r['load']:.2g} | "
                     f"{rate_text(r['slowest'])} | {r['rates']} | {_yes(r['flat'])} | "
                     f"{_yes(r['same'])} | {_yes(r['little'])} |")
    together = [r for r in claims if r["flat"] is True and r["same"] is True
                and r["little"]]
    k_falls = all(np.all(np.diff(g.sort_values("rate_log10")["k_bonded_end"].to_numpy()) < 0)
                  for _, g in cells.groupby(["N", "P_target"]) if len(g) > 1)
    left = int(((progress["table"] == "regime") & (progress["status"] != "stored")).sum())
    if len(together):
        word = AGREES
        why = "All three hold at " + ", ".join(f"N = {r['N']}, P D / F0_n = {r['load']:.2g}"
                                               for r in together)
    elif left:
        word = OPEN
        why = (f"No (N, P) holds all three so far; {left} runs of the regime study, the "
               "slowest rates among them, are still to run")
    else:
        word, why = DISAGREES, "No (N, P) of the regime study holds all three"
    lines += ["", verdict("<k> and the rate", AGREES if k_falls else DISAGREES,
                          "At every (N, P), <k> ends " + ("smaller" if k_falls else
                                                          "not always smaller")
                          + " the faster the rate"),
              "", verdict("The three statements together", word, why)]
    # can the paper's rates be quasi-static for grains that survive?
    slowest = min(-4.5, float(cells["rate_log10"].min()))
    need = [r["load"] * (r["I_D"] * 10.0 ** (slowest - r["slowest"]) / QUASI_STATIC_I) ** 2
            for r in claims]
    hardest = max(claims, key=lambda r: r["load"])
    lines += ["", f"Quasi-static flow (I_D < {QUASI_STATIC_I:g}) at the paper's slowest "
              f"rate, {rate_text(slowest)}, would need a load number P D / F0_n of "
              f"{round2(min(need))}-{round2(max(need))} (each (N, P)'s slowest I_D "
              "scaled as I ∝ gamma_dot / sqrt(P)), where at the map's highest, "
              f"{hardest['load']:.2g}, {hardest['broken']:.0%} of the bonds already break "
              f"at {rate_text(hardest['slowest'])}: at the paper's rates a packing of "
              "grains that survive is inertial.", "", "![The regime map](regime_map.png)"]
    vol, prs = flat[flat["control"] == "volume"], flat[flat["control"] == "pressure"]
    fast = prs[prs["rate_log10"] == prs["rate_log10"].max()]
    lines += [
        "",
        "**What the fixed-volume runs show is the box's** (`shear_flatness.csv`, "
        "`fig6.png`, `fig6_pressure.png`; errors one standard error, over three samples "
        "at N = 500 at fixed volume, else the run's block error). After the transient "
        "(strain 2-4 against 8-10) the stress at fixed volume keeps "
        f"{vol['flatness_after_0'].min():.2f}-{vol['flatness_after_0'].max():.2f} of its "
        "value and at the volume runs' normal stress "
        f"{prs['flatness_after_0'].min():.2f}-{prs['flatness_after_0'].max():.2f}: the "
        "fall at fixed volume is the box's, which cannot shrink as the grains crush. The "
        "pressure-controlled runs there each hold their own rate's pressure, so their "
        "rate dependence (the late stress at "
        f"{rate_text(fast['rate_log10'].iloc[0])} "
        f"{fast['tau_late_over_slowest'].min():.1f}-"
        f"{fast['tau_late_over_slowest'].max():.1f} times that at the slowest rate) is "
        "the pressures'.",
    ]
    return lines


# --- beyond the paper -------------------------------------------------------------------

def size_block(t):
    tn, th = t["threshold_n"], t["threshold"]
    lines = [
        "### The threshold against the particle size",
        "",
        "b = 0 (`threshold_n.csv`, `fig_vc_n.png`; V_f, the speed where the second "
        "moment of the fragment masses M2 peaks, a value or a bound):",
        "",
        "| N | pairs | V_c | against a power law | against a smooth bend | steepest "
        "d ln f / d ln V | V_f | energy estimate (M ~ N m / real mass) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in tn.itertuples():
        lines.append(f"| {r.N} | {r.n_samples} | {r.V_c_text} | "
                     f"{_test_text(r.break_F, r.break_p)} | "
                     f"{_test_text(r.break_F_smooth, r.break_p_smooth)} | "
                     f"{pm(r.max_local_slope, r.max_local_slope_err)} | {r.V_f_text} | "
                     f"{num(r.V_c_energy_estimate)} / {num(r.V_c_energy_estimate_real_mass)} |")
    head = th.loc[th["b"].idxmin()]
    if np.isfinite(head["tau"]):
        lines += ["", f"Above V_f the fragment masses fall as m^-tau with tau = "
                  f"{pm(head['tau'], head['tau_err'])} (one standard error; "
                  "`fig_fragments.png`)."]
    return lines


def energy_block(t):
    c = t["collisions"]
    head_on = c[c["b"] == c["b"].min()]
    shares = [("share_dissipated_normal", "the normal dashpots"),
              ("share_dissipated_tangential", "the tangential dashpots"),
              ("share_dissipated_sliding", "Coulomb sliding"),
              ("share_released_by_breaks", "the bonds that break"),
              ("share_kinetic_com", "the bodies' motion at the end")]
    text = ", ".join(f"{name} {share(head_on[col].min())}-{share(head_on[col].max())}"
                     for col, name in shares)
    oblique = c[c["b"] == c["b"].max()]
    return [
        "### Where the impact's energy goes",
        "",
        f"Head-on, over the {len(head_on)} runs (`collisions.csv`, `fig_energy.png`; "
        f"shares of the initial energy E0): {text}. At b = {c['b'].max():g} D the bodies "
        f"leave with {share(oblique['share_kinetic_com'].min())}-"
        f"{share(oblique['share_kinetic_com'].max())}. The channels close to "
        f"{c['energy_closing_error'].abs().max():.1e} of E0 or better in every run.",
    ]


def timestep_block(t):
    conv = t["convergence_threshold"]
    text = "; ".join(f"dt = {r.dt:g}: " + (f"V_c = {pm(r.V_c, r.V_c_err)}"
                                            if r.break_detected else "no break")
                     for r in conv.sort_values("dt").itertuples())
    return ["### The time step", "",
            f"N = {int(conv['N'].iloc[0])}, {int(conv['n_samples'].iloc[0])} samples "
            f"(`convergence.csv`, `convergence_threshold.csv`, docs/validation.md; V_c's error one "
            f"standard error): {text}."]


def cost_block(t):
    jobs = t["job_times"]
    by = jobs.groupby("rule")["cpu_s"].agg(["count", "sum"])
    by = by.sort_values("sum", ascending=False)
    lines = [
        "## How the campaign ran",
        "",
        "On a 2-core machine, one thread per job, in sittings of about three hours, by "
        "target: e.g. `snakemake --cores 2 --configfile config/reference.yaml regime`, "
        "then `python -m crush.dev.reference results docs/reference` adds what finished to "
        "this folder and renders this page. Every job's times are in `job_times.csv`; by "
        f"rule ({len(jobs)} jobs, {jobs['cpu_s'].sum() / 3600:.1f} h of CPU; rules under "
        "0.01 h left out):",
        "",
        "| rule | jobs | CPU [h] |",
        "| --- | --- | --- |",
    ]
    lines += [f"| {name} | {int(r['count'])} | {r['sum'] / 3600:.2f} |"
              for name, r in by.iterrows() if r["sum"] >= 36.0]
    return lines


# --- the page -----------------------------------------------------------------------------

def wrap(lines, width=90):
    """Prose lines wrapped to ``width``; tables, headings, images and comments as they are."""
    kept = ("|", "#", "![", "<!--")
    out = []
    for line in lines:
        if not line or line.startswith(kept):
            out.append(line)
        else:
            out += textwrap.wrap(line, width, break_long_words=False,
                                 break_on_hyphens=False)
    return out


#: the page's blocks: a title for a block that cannot be drawn yet, the tables it reads,
#: and how it is drawn from the tables ``t``, the config and the progress table
CLAIMS = (
    ("Bonds per disc", ("collisions", "threshold_n"), lambda t, c: bonds_block(t)),
    ("Figs. 2 and 3: the bonds left", ("collisions", "b_pairs"),
     lambda t, c: bonds_left_block(t)),
    ("Fig. 3: the threshold", ("collisions", "threshold"), lambda t, c: threshold_block(t)),
    ("Fig. 4: the restitution coefficients", ("collisions", "threshold"),
     lambda t, c: restitution_block(t, ContactLaw(**c["physics"]).restitution(1.0, 1.0))),
    ("Fig. 5: breakage by rate", ("shear",),
     lambda t, c: fragments_block(t, float(c["fig5"]["rate_log10"]))),
    ("Fig. 6: the shear stress", ("regime_cells", "shear_flatness", "progress"),
     lambda t, c: shear_block(t, t["progress"])),
)
BEYOND = (
    ("The threshold against the particle size", ("threshold_n", "threshold"),
     lambda t, c: size_block(t)),
    ("Where the impact's energy goes", ("collisions",), lambda t, c: energy_block(t)),
    ("The time step", ("convergence_threshold",), lambda t, c: timestep_block(t)),
)


def _blocks(blocks, t, config):
    lines = []
    for title, needs, draw in blocks:
        missing = [f"`{name}.csv`" for name in needs if t[name] is None]
        if missing:
            lines += [f"### {title}", "", f"**{title}: {OPEN}.** Not in the store yet: "
                      f"{', '.join(missing)}.", ""]
        else:
            lines += draw(t, config) + [""]
    return lines


def render(out, config):
    """The results page of the store ``out`` (a str, markdown) for the campaign's checked
    ``config``; a block whose tables the store does not hold yet says so."""
    t = load(out)
    if t["progress"] is not None:
        counts = t["progress"]["status"].value_counts()
        state = (f"Its state (`progress.csv`): {len(t['progress'])} runs: "
                 f"{counts.get('stored', 0)} in the store, {counts.get('to extend', 0)} to "
                 f"extend, {counts.get('to run', 0)} to run.")
    else:
        state = "Its state is not in the store yet (`progress.csv`)."
    lines = [
        "# The reference campaign: the paper at its own scale",
        "",
        "<!-- Rendered from this folder's tables by `python -m crush.dev.reference` "
        "(crush.dev.page); do not edit by hand. -->",
        "",
        "`config/reference.yaml` is the paper's study at its scale: collisions of two "
        "particles of N = 10^4 discs at three impact parameters b on a grid of speeds V, "
        "the threshold against N, and shear of 20 particles of N = 500 and 1000 to strain "
        "10 at the paper's three rates, with the runs that decide what the paper leaves "
        f"open (shear at one normal stress at every rate, a regime map at N = 200). {state}"
        " Every number below is from this folder's tables. Errors are "
        f"{CONFIDENCE:.0%} t intervals over the n samples unless a line says otherwise; "
        "units are those of docs/model.md (d, m, k_n). A verdict is *not decided* where "
        "the runs in the store cannot decide it, with the runs that would.",
        "",
        "## The paper's claims",
        "",
    ]
    lines += _blocks(CLAIMS, t, config)
    lines += ["## Beyond the paper", ""]
    lines += _blocks(BEYOND, t, config)
    lines += ["The choices the paper leaves open, switched one at a time, are in "
              "`sensitivity.md`.", ""] + files_block() + [""]
    if t["job_times"] is not None:
        lines += cost_block(t)
    return "\n".join(wrap(lines)).rstrip("\n") + "\n"


def write(out, config):
    """Render the page of ``out`` into ``out/README.md``; returns its path."""
    path = Path(out) / "README.md"
    path.write_text(render(out, config))
    return path

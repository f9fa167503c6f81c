"""One function per figure: tidy data in, a matplotlib Figure out (the caller saves it).

Axis labels carry the paper's symbols and units; ensemble means carry standard errors.
"""

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from .analysis import WHOLE_FRACTION, exponent_bins, seed_means, shear_means  # noqa: E402
from .observables import (  # noqa: E402
    bonded_mean_size,
    break_modes,
    bursts,
    largest_piece_by_body,
)
from .params import disc_mass  # noqa: E402
from .regime import QUASI_STATIC_I  # noqa: E402
from .stats import CONFIDENCE, n_text  # noqa: E402

#: type sizes for a figure read at one column's width: nothing below 8 pt
plt.rcParams.update({"font.size": 9, "legend.fontsize": 8, "axes.titlesize": 9,
                     "axes.labelsize": 9, "figure.titlesize": 10})

#: the paper's symbols in mathtext, one place for each
SYM = {"V": r"$V^*$", "t": r"$t^* = t\sqrt{k_n/m}$", "Vn": r"$V_n^*$", "e": r"$e$",
       "et": r"$\tilde{e}$",
       "Nbond": r"$N_\mathrm{bond}/N$",
       "broken": r"$(N_\mathrm{bond}^\mathrm{ini} - N_\mathrm{bond}^\mathrm{fin})"
                 r"/N_\mathrm{bond}^\mathrm{ini}$",
       "tau": r"$\tau^* = -(P_{xy} + P_{yx})/(2 k_n)$", "mu": r"$\mu = \tau/P$",
       "gd": r"$\dot\gamma^*$", "M2": r"$M_2$", "Vc": r"$V_c$", "Vf": r"$V_f$",
       "time": r"$\sqrt{m/k_n}$", "k": r"$\langle k \rangle$"}


def label_problems(fig):
    """What a drawn figure lacks, as lines (empty: none): every panel with data has an x
    and a y label (its own, or that of a panel sharing the axis), text in each legend it
    shows, and no label or title reading ``nan`` or ``None``. The workflow refuses to save a
    figure with a problem (``workflow/scripts/figure.py``)."""
    problems = []
    panels = [ax for ax in fig.axes if ax.has_data() and ax.get_label() != "<colorbar>"]
    for k, ax in enumerate(panels):
        name = f"panel {k + 1}" + (f" ({ax.get_title()!r})" if ax.get_title() else "")
        for axis, get, shared in (("x", "get_xlabel", ax.get_shared_x_axes()),
                                  ("y", "get_ylabel", ax.get_shared_y_axes())):
            if not any(getattr(other, get)().strip() for other in shared.get_siblings(ax)):
                problems.append(f"{name}: no {axis} label")
        legend = ax.get_legend()
        if legend is not None and not any(t.get_text().strip() for t in legend.get_texts()):
            problems.append(f"{name}: an empty legend")
    texts = [t.get_text() for ax in fig.axes for t in (ax.xaxis.label, ax.yaxis.label,
                                                        ax.title)]
    texts += [fig._suptitle.get_text()] if fig._suptitle is not None else []
    problems += [f"a label reads {t!r}" for t in texts
                 if any(w in t.split() for w in ("nan", "None", "nan,", "None,"))]
    return problems


def rate_text(lg):
    """A shear rate as the figures write it: rate_text(-2.5) reads gamma_dot* = 10^-2.5."""
    return rf"$\dot\gamma^* = 10^{{{lg:g}}}$"


BODY_COLOURS = ("#6baed6", "#fdae6b")  # A, B: intact discs
BROKEN_COLOURS = ("#08306b", "#a63603")  # A, B: discs that lost a bond


#: tick values of a logarithmic axis, 1-2-5 in every decade, and 1-2-3-5 for an axis of
#: about one decade, where 1-2-5 leaves two or three ticks (denser ones collide on a
#: narrow panel)
LOG_TICKS = [m * 10.0**e for e in range(-6, 5) for m in (1, 2, 5)]
DENSE_LOG_TICKS = [m * 10.0**e for e in range(-6, 5) for m in (1, 2, 3, 5)]


def plain_log_axis(ax, axis="x", min_ticks=4):
    """Log scale on ``axis`` with plain labels at 1-2-5 ticks inside the data range (at
    1-2-3-5 where 1-2-5 gives fewer than ``min_ticks``) and no minor labels
    (matplotlib's minor labels overlap on a range of one or two decades)."""
    getattr(ax, f"set_{axis}scale")("log")
    lo, hi = getattr(ax, f"get_{axis}lim")()
    along = getattr(ax, f"{axis}axis")
    along.set_minor_formatter(matplotlib.ticker.NullFormatter())
    along.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ticks = [t for t in LOG_TICKS if lo <= t <= hi]
    if len(ticks) < min_ticks:
        ticks = [t for t in DENSE_LOG_TICKS if lo <= t <= hi]
    getattr(ax, f"set_{axis}ticks")(ticks)
    getattr(ax, f"set_{axis}lim")(lo, hi)


def draw_discs(ax, x, y, d, colours):
    """Discs to scale (diameters ``d`` in data units) on ``ax``."""
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=np.column_stack([x, y]),
                             offset_transform=ax.transData, facecolors=colours,
                             edgecolors="none")
    ax.add_collection(coll)
    pad = 0.6 * d.max()
    ax.set_xlim(x.min() - pad, x.max() + pad)
    ax.set_ylim(y.min() - pad, y.max() + pad)
    ax.set_aspect("equal")


def touching_fragments(x, y, d, labels, slack=0.1):
    """Pairs ``(a, b)``, a < b, of fragment labels whose discs touch in the picture: two
    discs of different fragments closer than their mean diameter plus ``slack`` [d] (no
    periodic images: what the eye sees side by side)."""
    x, y, d = (np.asarray(v, dtype=float) for v in (x, y, d))
    labels = np.asarray(labels)
    cell = float(d.max()) + slack
    cx, cy = np.floor(x / cell).astype(np.int64), np.floor(y / cell).astype(np.int64)
    width = int(cy.max() - cy.min()) + 3
    key = cx * width + (cy - cy.min())
    order = np.argsort(key, kind="stable")
    ordered = key[order]
    pairs = []
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            target = key + dx * width + dy
            lo = np.searchsorted(ordered, target, "left")
            count = np.searchsorted(ordered, target, "right") - lo
            i = np.repeat(np.arange(x.size), count)
            start = np.repeat(lo, count)
            step = np.arange(i.size) - np.repeat(np.cumsum(count) - count, count)
            j = order[start + step]
            near = (np.hypot(x[i] - x[j], y[i] - y[j]) < 0.5 * (d[i] + d[j]) + slack)
            keep = near & (labels[i] < labels[j])
            pairs.append(np.column_stack([labels[i][keep], labels[j][keep]]))
    return np.unique(np.concatenate(pairs), axis=0)


def fragment_colours(labels, sizes, x=None, y=None, d=None):
    """A colour per disc from its fragment label: lone discs (size 1) light grey, the
    other fragments from the 18 non-grey colours of tab20. Given the discs' positions
    and diameters, touching fragments get different colours (greedy, largest fragment
    first: of the colours none of its coloured neighbours has, the one given to the
    fewest fragments so far, so that all 18 are used), else a fixed shuffled order by
    label (a movie's frames keep their colours)."""
    palette = plt.get_cmap("tab20")(np.delete(np.arange(20), [14, 15]))
    palette = palette[np.random.default_rng(0).permutation(len(palette))]
    index = np.asarray(labels) % len(palette)
    if x is not None:
        neighbours = {}
        for a, b in touching_fragments(x, y, d, labels):
            neighbours.setdefault(int(a), set()).add(int(b))
            neighbours.setdefault(int(b), set()).add(int(a))
        chosen, used = {}, np.zeros(len(palette), dtype=np.int64)
        for f in np.argsort(-np.asarray(sizes), kind="stable"):
            taken = {chosen[n] for n in neighbours.get(int(f), ()) if n in chosen}
            free = [c for c in range(len(palette)) if c not in taken]
            c = min(free, key=lambda c: used[c]) if free else int(f) % len(palette)
            chosen[int(f)] = c
            used[c] += 1
        index = np.array([chosen[int(f)] for f in range(len(sizes))])[labels]
    colours = palette[index]
    colours[np.asarray(sizes)[labels] == 1] = (0.82, 0.82, 0.82, 1.0)
    return colours


def fig1(ds):
    """Snapshots of the two bodies (discs to scale), coloured by body; discs that have lost
    at least one bond are drawn dark."""
    n_snap = ds.sizes["snapshot"]
    fig, axes = plt.subplots(1, n_snap, figsize=(5.0 * n_snap, 4.6), squeeze=False)
    d = ds["diameter"].values
    body = ds["body"].values.astype(int)
    for k, ax in enumerate(axes[0]):
        lost = ds["bonds_lost"].values[k] > 0
        colours = np.where(lost[:, None], np.array(BROKEN_COLOURS)[body][:, None],
                           np.array(BODY_COLOURS)[body][:, None])[:, 0]
        draw_discs(ax, ds["snap_x"].values[k], ds["snap_y"].values[k], d, list(colours))
        t = float(ds["snapshot_time"][k])
        ax.set_title(f"({'ab'[k] if k < 2 else k}) t = {t:.0f} {SYM['time']} = "
                     f"{t * float(ds.V):.0f} d/V")
        ax.set_xlabel("x [d]")
        ax.set_ylabel("y [d]")
    # one window for every panel (the snapshots' common bounds): panels of one height, with
    # a margin so that no body or debris touches the frame
    x, y = ds["snap_x"].values, ds["snap_y"].values
    pad = max(0.6 * d.max(), 0.05 * max(np.ptp(x), np.ptp(y)))
    for ax in axes[0]:
        ax.set_xlim(x.min() - pad, x.max() + pad)
        ax.set_ylim(y.min() - pad, y.max() + pad)
    from matplotlib.patches import Patch

    key = [Patch(color=c, label=f"{body}, {state}")
           for body, intact, lost in zip("AB", BODY_COLOURS, BROKEN_COLOURS)
           for c, state in ((intact, "intact"), (lost, "lost a bond"))]
    fig.legend(handles=key, loc="lower center", ncol=4, frameon=False)
    fig.suptitle(f"N = {int(ds.N)}, {SYM['V']} = {float(ds.V):.3g}, b = {float(ds.b):.2g} D")
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return fig


def fig2(datasets):
    """N_bond/N against t* for several V* (mean over samples), one panel per b."""
    groups = {}
    for ds in datasets:
        groups.setdefault(float(ds.b), {}).setdefault(float(ds.V), []).append(ds)
    bs = sorted(groups)
    fig, axes = plt.subplots(1, len(bs), figsize=(5.0 * len(bs), 4.0), squeeze=False,
                             sharex=True, sharey=True)
    cmap = plt.get_cmap("viridis")
    for ax, b in zip(axes[0], bs):
        speeds = sorted(groups[b])
        for k, v in enumerate(speeds):
            runs = groups[b][v]
            t_end = max(float(r.t[-1]) for r in runs)
            grid = np.linspace(0.0, t_end, 400)
            # a run that stopped early keeps its final bond count
            curves = [np.interp(grid, r.t.values, r.n_bond.values / (2 * int(r.N)))
                      for r in runs]
            colour = cmap(k / max(1, len(speeds) - 1))
            ax.plot(grid, np.mean(curves, axis=0), color=colour, label=f"{SYM['V']} = {v:.3g}")
            if len(curves) > 1:
                ax.fill_between(grid, np.min(curves, axis=0), np.max(curves, axis=0),
                                color=colour, alpha=0.25, lw=0)
        ax.set_xlabel(SYM["t"])
        ax.set_title(f"b = {b:.2g} D (mean of {len(runs)} samples; band: their range)")
        ax.legend()
    axes[0][0].set_ylabel(SYM["Nbond"])
    fig.tight_layout()
    return fig


def vc_text(row):
    """V_c of a threshold row as the figures state it: ``V_c = 0.0101 +- 0.0012``, or why
    there is none (no break, or too few speeds)."""
    if np.isfinite(row["V_c"]):
        if row.get("V_c_at_edge", 0):
            return f"{SYM['Vc']} {row['V_c_text'].split()[0]} {row['V_c']:.3g} (search edge)"
        return f"{SYM['Vc']} = {row['V_c']:.3g} ± {np.nan_to_num(row['V_c_err']):.2g}"
    if np.isfinite(row.get("break_p", np.nan)):
        return (f"no break (p = {row['break_p']:.2g}; {row.get('break_p_smooth', np.nan):.2g} "
                "against a smooth bend)")
    return f"{SYM['Vc']} not fitted (too few speeds)"


def ci_text(means, column="broken_fraction", cut=False):
    """What the figures' error bars are: a t interval over the samples, with their n (and,
    with ``cut``, that bars beyond the axes are cut: ``points_limits``)."""
    return (f"bars: {CONFIDENCE:.0%} t interval over n = {n_text(means[f'{column}_count'])} "
            "samples"
            + (", cut at the axes" if cut else ""))


def points_limits(ax, values, floor=None, pad=0.08):
    """The y limits of ``ax`` from the runs' own values, padded by ``pad`` of their range
    and from ``floor`` where given: the t interval of two samples (t = 12.7) would
    otherwise flatten the data. Bars beyond them are cut at the axes, which the figure
    says (``ci_text(..., cut=True)``)."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return
    lo, hi = float(v.min()), float(v.max())
    span = (hi - lo) or abs(hi) or 1.0
    lo, hi = lo - pad * span, hi + pad * span
    ax.set_ylim(lo if floor is None else max(lo, floor), hi)


def offset(V, k, count, step=0.03):
    """Speeds ``V`` of the k-th of ``count`` curves moved by a small factor on a log axis,
    so that curves at the same speeds do not hide each other's bars."""
    return np.asarray(V, dtype=np.float64) * np.exp(step * (k - 0.5 * (count - 1)))


def fig3(table, thresholds):
    """Broken fraction against V* for each b (mean and t interval over samples, the b
    slightly apart on the V axis so that their bars show), the energy estimate (dashed),
    the paper's seen threshold (dash-dotted) and each b's measured V_c (shaded: +- its
    standard error; a line where it is a bound)."""
    means = seed_means(table)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = plt.subplots(figsize=(6.0, 5.6), layout="constrained")
    groups = list(means.groupby("b"))
    for k, (b, grp) in enumerate(groups):
        ax.errorbar(offset(grp["V"], k, len(groups)), grp["broken_fraction"],
                    yerr=grp["broken_fraction_ci"], marker="o", ms=4, capsize=3,
                    color=colours[k % len(colours)], label=f"b = {b:.2g} D")
        row = thresholds[np.isclose(thresholds["b"], b)]
        if len(row) and np.isfinite(row["V_c"].iloc[0]):
            row = row.iloc[0]
            err = np.nan_to_num(row["V_c_err"])
            c = colours[k % len(colours)]
            ax.axvspan(row["V_c"] - err, row["V_c"] + err, color=c, alpha=0.15, lw=0,
                       zorder=0, label=f"measured, b = {b:.2g} D: {vc_text(row)}")
            if err == 0.0:
                ax.axvline(row["V_c"], color=c, lw=1.5, zorder=0)
    none = [f"{b:.2g}" for b in thresholds["b"] if not np.isfinite(
        thresholds.loc[np.isclose(thresholds["b"], b), "V_c"].iloc[0])]
    if none:
        ax.plot([], [], " ", label=f"no threshold at b = {', '.join(none)} D")
    est = float(thresholds["V_c_energy_estimate"].mean())
    ax.axvline(est, ls="--", color="k", label=f"energy estimate {est:.3g}")
    seen = float(thresholds["V_c_paper_seen"].iloc[0])
    ax.axvline(seen, ls="-.", color="0.4", label=f"paper, seen {seen:.2g}")
    plain_log_axis(ax)
    points_limits(ax, table["broken_fraction"], floor=0.0)
    ax.set_xlabel(SYM["V"])
    ax.set_ylabel(SYM["broken"])
    ax.set_title(ci_text(means, cut=True))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8,
              frameon=False)
    return fig


def fig3_criterion(table, thresholds):
    """Fig. 3 under both readings of eq. 1: the broken fraction against V* for each b
    (means and standard errors over samples), the total-force reading solid, the
    spring-only reading dashed, each reading's V_c marked on the axis, and the energy
    estimate (dashed black). ``table`` and ``thresholds`` carry a ``reading`` column."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles = {"total forces": ("-", "o"), "spring forces": ("--", "s")}
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for reading, runs in table.groupby("reading"):
        ls, marker = styles.get(reading, (":", "^"))
        for k, (b, grp) in enumerate(seed_means(runs).groupby("b")):
            row = thresholds[(thresholds["reading"] == reading)
                             & np.isclose(thresholds["b"], b)].iloc[0]
            ax.errorbar(grp["V"], grp["broken_fraction"], yerr=grp["broken_fraction_ci"],
                        ls=ls, marker=marker, ms=4, capsize=3, color=colours[k],
                        mfc="white" if ls == "--" else colours[k],
                        label=f"{reading}, b = {b:.2g} D: {vc_text(row)}")
            if np.isfinite(row["V_c"]):
                ax.plot([row["V_c"]], [0.0], marker="v" if ls == "-" else "1", ms=9,
                        color=colours[k], clip_on=False)
    est = float(thresholds["V_c_energy_estimate"].mean())
    ax.axvline(est, ls="--", color="k", lw=0.8, label=f"energy estimate {est:.3g}")
    plain_log_axis(ax)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel(SYM["V"])
    ax.set_ylabel(SYM["broken"])
    ax.set_title("eq. 1 on the total forces (solid) or the spring forces (dashed)",
                 fontsize=9)
    ax.legend()
    fig.tight_layout()
    return fig


def fig_vc_n(table, thresholds):
    """The threshold against N: (a) the broken fraction against V* for each N (means and
    t intervals over samples) with V_c(N) marked; (b) V_c and V_f against N with
    their errors, beside the energy estimate (which does not depend on N) and the paper's
    values."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(10.5, 5.6), layout="constrained")
    thresholds = thresholds.sort_values("N")
    groups = list(seed_means(table).groupby("N"))
    for k, (n, grp) in enumerate(groups):
        c = colours[k % len(colours)]
        row = thresholds[thresholds["N"] == n].iloc[0]
        ax_a.errorbar(offset(grp["V"], k, len(groups)), grp["broken_fraction"],
                      yerr=grp["broken_fraction_ci"],
                      marker="o", ms=4, capsize=3, color=c,
                      label=f"N = {n}: {vc_text(row)}, steepest slope "
                            f"{row['max_local_slope']:.2g} ± "
                            f"{np.nan_to_num(row['max_local_slope_err']):.2g}")
        if np.isfinite(row["V_c"]):
            ax_a.axvline(row["V_c"], color=c, lw=0.8, ls=":")
    est = thresholds["V_c_energy_estimate"]
    ax_a.axvline(float(est.mean()), ls="--", color="k", label=f"energy estimate "
                 f"{float(est.mean()):.3g}")
    plain_log_axis(ax_a)
    points_limits(ax_a, table["broken_fraction"], floor=0.0)
    ax_a.set_xlabel(SYM["V"])
    ax_a.set_ylabel(SYM["broken"])
    ax_a.set_title(f"(a) broken fraction, b = {float(table['b'].iloc[0]):.2g} D; "
                   f"{ci_text(seed_means(table), cut=True)}", fontsize=9)
    ax_a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=8, frameon=False)
    value = thresholds[thresholds["V_c_at_edge"] == 0]
    ax_b.errorbar(value["N"], value["V_c"], yerr=value["V_c_err"].fillna(0), ls="none",
                  marker="o", capsize=3, color="C0",
                  label=f"{SYM['Vc']} (broken fraction; bar: one standard error)")
    ax_b.errorbar(thresholds["N"], thresholds["V_f"], yerr=thresholds["V_f_err"].fillna(0),
                  ls="none", marker="s", capsize=3, color="C1",
                  label=f"{SYM['Vf']} (peak of {SYM['M2']}; bar: one standard error)")
    # a bound is an arrow from the edge of the searched range, never a point with a bar
    arrow = {"arrowstyle": "-|>", "lw": 1.2, "mutation_scale": 12}
    edge = thresholds[thresholds["V_c_at_edge"] == 1]
    bound = thresholds[thresholds["V_f_kind"] == "above"]
    span = float(np.nanmax([thresholds["V_f_bound"].max(), thresholds["V_f"].max(),
                            thresholds["V_c"].max(), 0.02]))
    for rows, y, sign, c, name in (
            (edge, "V_c", -1.0, "C0", f"{SYM['Vc']} at or below the lowest crossover "
                                      "searched (a bound)"),
            (bound, "V_f_bound", 1.0, "C1", f"{SYM['Vf']} above the top speed ({SYM['M2']} "
                                            "still grows; a bound)")):
        for _, r in rows.iterrows():
            ax_b.annotate("", xy=(r["N"], r[y] + sign * 0.12 * span), xytext=(r["N"], r[y]),
                          arrowprops={**arrow, "color": c})
        if len(rows):
            ax_b.plot(rows["N"], rows[y], ls="none", marker="_", ms=14, mew=2, color=c,
                      label=name)
    ax_b.plot(thresholds["N"], est, "k--",
              label=r"energy estimate $u\sqrt{4 N_\mathrm{bond}/N}$, $M \sim N m$")
    ax_b.plot(thresholds["N"], thresholds["V_c_energy_estimate_real_mass"], "k:",
              label="energy estimate, real mass")
    ax_b.axhline(float(thresholds["V_c_paper_seen"].iloc[0]), color="0.5", ls="-.",
                 label="paper, seen")
    ax_b.set_xscale("log")
    ax_b.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax_b.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax_b.set_xticks(sorted(thresholds["N"].unique()))
    ax_b.set_xlabel("N (constituent discs per particle)")
    ax_b.set_ylabel(f"speed {SYM['V']}")
    ax_b.set_title("(b) thresholds against N", fontsize=9)
    ax_b.set_ylim(0.0, 1.2 * span)
    ax_b.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=8, frameon=False)
    return fig


#: Fig. 4's marker for each way a collision ends (``observables.end_state``)
END_MARKERS = {"separated": "o", "settled": "s"}


def fig4(table, e_n):
    """(a) e and (b) e~ against V_n* for each b: every run that ended, by how
    (``analysis.END_CLASSES``): separated (circles; their mean, a line with its t interval
    over the runs) and settled, the bodies stuck on each other (open squares, each run as
    measured and never averaged with the separated ones: its e is the closing speed the
    settling rule leaves, not a rebound); dashed at e_n. Runs that reached t_max without
    ending have no e, e~; the figure counts them. Several N in ``table``: a curve per
    (N, b)."""
    ended = table[table["end_reason"] != "t_max"]
    separated = ended[ended["end_reason"] == "separated"]
    means = seed_means(separated)
    counts = table["end_reason"].value_counts()
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.4))
    fig.text(0.5, 0.005, f"{len(table)} runs: {counts.get('separated', 0)} separated (the "
             f"lines: their mean, bars a {CONFIDENCE:.0%} t interval over the runs at each "
             f"speed, cut at the axes),\n{counts.get('settled', 0)} settled (stuck; not "
             f"averaged), {counts.get('t_max', 0)} reached t_max without ending (no "
             f"{SYM['e']}, {SYM['et']})", ha="center", va="bottom", fontsize=8)
    several_n = table["N"].nunique() > 1
    groups = sorted({(n, b) for n, b in zip(ended["N"], ended["b"])})
    for name, ax, label in ((("e"), axes[0], f"(a) {SYM['e']}"),
                             ("e_tilde", axes[1], f"(b) {SYM['et']}")):
        for k, (n, b) in enumerate(groups):
            c = colours[k % len(colours)]
            grp = means[(means["N"] == n) & np.isclose(means["b"], b)]
            ax.errorbar(grp["V_n"], grp[name], yerr=grp[name + "_ci"], color=c, capsize=3,
                        label=(f"N = {n}, " if several_n else "") + f"b = {b:.2g} D")
            for reason, marker in END_MARKERS.items():
                runs = ended[(ended["N"] == n) & np.isclose(ended["b"], b)
                             & (ended["end_reason"] == reason)]
                ax.plot(runs["V_n"], runs[name], ls="none", marker=marker, ms=4, color=c,
                        mfc="white" if reason == "settled" else c, alpha=0.8)
        for reason, marker in END_MARKERS.items():
            ax.plot([], [], ls="none", marker=marker, color="0.3",
                    mfc="white" if reason == "settled" else "0.3",
                    label=f"a run, {reason}" + (" (stuck)" if reason == "settled" else ""))
        ax.axhline(e_n, ls="--", color="k", label=f"$e_n$ = {e_n:.3g}")
        ax.axhline(0.0, color="0.6", lw=0.5)
        plain_log_axis(ax)
        points_limits(ax, np.append(ended[name].to_numpy(), e_n), pad=0.12)
        ax.set_xlabel(SYM["Vn"])
        ax.set_ylabel(label[4:])
        ax.set_title(label)
        ax.legend()
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return fig


def threshold_figure(table, thresholds):
    """Every run's broken fraction against V* (log-log) with the fitted broken power law
    and V_c per b, beside the energy estimate and the paper's values (the numbers of
    threshold.csv)."""
    from .analysis import broken_power_law

    fig, ax = plt.subplots(figsize=(6.4, 5.6), layout="constrained")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    v_grid = np.geomspace(table["V"].min(), table["V"].max(), 200)
    for k, row in thresholds.reset_index(drop=True).iterrows():
        c = colours[k % len(colours)]
        runs = table[(table["b"] == row["b"]) & (table["N"] == row["N"])]
        ax.plot(runs["V"], runs["broken_fraction"], "o", color=c, alpha=0.5, ms=4,
                label=None if np.isfinite(row["V_c"]) else f"b = {row['b']:.2g} D: "
                f"{vc_text(row)}")
        if not np.isfinite(row["V_c"]):
            continue
        fit = broken_power_law(np.log(v_grid), np.log(row["V_c"]),
                               np.log(row["broken_fraction_at_V_c"]), row["slope_below"],
                               row["slope_above"])
        ax.plot(v_grid, np.exp(fit), color=c,
                label=f"b = {row['b']:.2g} D: {vc_text(row)} (slopes "
                      f"{row['slope_below']:.2g}, {row['slope_above']:.2g}; p = "
                      f"{row['break_p']:.2g}, {row['break_p_smooth']:.2g} smooth)")
        ax.axvline(row["V_c"], color=c, lw=0.8, ls=":")
    est = float(thresholds["V_c_energy_estimate"].mean())
    ax.axvline(est, ls="--", color="k", label=f"energy estimate {est:.3g}")
    ax.axvline(float(thresholds["V_c_paper_seen"].iloc[0]), ls="-.", color="0.4",
               label=f"paper, seen {float(thresholds['V_c_paper_seen'].iloc[0]):.2g}")
    plain_log_axis(ax)
    ax.set_yscale("log")
    ax.set_xlabel(SYM["V"])
    ax.set_ylabel(SYM["broken"])
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=8, frameon=False)
    return fig


def fig_fragments(table, thresholds, exponents):
    """The fragmentation transition: against V* for each b (means and standard errors over
    samples), (a) the largest and second-largest fragment's mass fraction, (b) the second
    moment M2 of the fragment masses without the largest, with V_f at its peak (solid),
    V_c from the broken fraction (dotted) and the energy estimate (dashed), (c) the
    shattering degree; (d) the pooled fragment-mass distributions of the runs above V_f
    with the fitted power law (``exponents`` from ``analysis.mass_exponents``)."""
    # the mass in single discs beyond that of the lowest speed (the discs the factory never
    # bonded, single from the start, and the few the slowest impact frees), pair by pair
    # (a table without samples: the mean of the lowest speed's runs, per b)
    keys = ["b", "sample"] if "sample" in table else ["b"]
    at_lowest = table[table["V"] == table.groupby(keys)["V"].transform("min")]
    base = at_lowest.groupby(keys)["shattering"].mean().rename("shattering_base")
    table = table.merge(base.reset_index(), on=keys, how="left")
    table["shattering_freed"] = table["shattering"] - table["shattering_base"]
    cols = ["largest_fraction", "second_fraction", "M2", "shattering_freed"]
    means = seed_means(table, cols)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.6))
    (ax_a, ax_b), (ax_c, ax_d) = axes
    est = float(thresholds["V_c_energy_estimate"].mean())
    for k, (b, grp) in enumerate(means.groupby("b")):
        c = colours[k % len(colours)]
        kw = dict(marker="o", capsize=3, color=c, ms=4)
        ax_a.errorbar(grp["V"], grp["largest_fraction"], yerr=grp["largest_fraction_ci"],
                      label=f"largest, b = {b:.2g} D", **kw)
        ax_a.errorbar(grp["V"], grp["second_fraction"], yerr=grp["second_fraction_ci"],
                      ls="--", mfc="white", label=f"second, b = {b:.2g} D", **kw)
        row = thresholds[np.isclose(thresholds["b"], b)].iloc[0]
        ax_b.errorbar(grp["V"], grp["M2"], yerr=grp["M2_ci"],
                      label=f"b = {b:.2g} D: {SYM['Vf']} {row['V_f_text']}"
                            + (f", {vc_text(row)}" if np.isfinite(row["V_c"]) else ""),
                      **kw)
        if np.isfinite(row["V_f"]):
            err = np.nan_to_num(row["V_f_err"])
            ax_b.axvspan(row["V_f"] - err, row["V_f"] + err, color=c, alpha=0.12, lw=0,
                         zorder=0, label=f"{SYM['Vf']} ± one standard error, b = {b:.2g} D")
        if np.isfinite(row["V_c"]):
            ax_b.axvline(row["V_c"], color=c, lw=1.0, ls=":")
        ax_c.errorbar(grp["V"], grp["shattering_freed"], yerr=grp["shattering_freed_ci"],
                      label=f"b = {b:.2g} D", **kw)
        dist, tau, tau_err, v_f, n_runs = exponents.get(float(b), (None,) * 5)
        if dist is not None:
            seen = dist[dist["count"] > 0]
            ax_d.plot(seen["m"], seen["n"], "o", color=c, ms=4)
            m_fit = exponent_bins(dist)["m"]
            if np.isfinite(tau) and len(m_fit):
                ref = seen.loc[m_fit.index[0], "n"] * (m_fit / m_fit.iloc[0]) ** -tau
                ax_d.plot(m_fit, ref, color=c,
                          label=f"b = {b:.2g} D, V* > {v_f:.2g} ({n_runs} runs): "
                                rf"$\tau$ = {tau:.2f} ± {tau_err:.2f}")
    ax_b.axvline(est, ls="--", color="k", label=f"energy estimate {est:.3g}")
    for ax, name, col in (
            (ax_a, "(a) mass fraction of the largest fragments",
             ["largest_fraction", "second_fraction"]),
            (ax_b, r"(b) $M_2 = \sum (m_f/M)^2$, largest left out", ["M2"]),
            (ax_c, "(c) mass in single discs, beyond the lowest speed's (never bonded)",
             ["shattering_freed"])):
        plain_log_axis(ax)
        points_limits(ax, np.concatenate([table[c].to_numpy() for c in col]), floor=0.0)
        ax.set_xlabel(SYM["V"])
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=7)
    ax_a.set_ylabel("m / M")
    ax_b.set_ylabel(SYM["M2"])
    ax_c.set_ylabel("mass fraction")
    ax_d.set_xscale("log")
    ax_d.set_yscale("log")
    ax_d.set_xlabel("fragment mass m [m]")
    ax_d.set_ylabel("n(m) [fragments per body per m]")
    ax_d.set_title(f"(d) fragment masses above {SYM['Vf']}, largest left out")
    if ax_d.lines:
        ax_d.legend()
    else:
        ax_d.text(0.5, 0.5, f"no run above {SYM['Vf']}:\n{SYM['Vf']} not resolved or only bounded",
                  transform=ax_d.transAxes, ha="center", va="center", fontsize=9)
    fig.suptitle(f"fragments at the end of the collisions; panels (a)-(c) "
                 f"{ci_text(means, 'M2', cut=True)}")
    fig.tight_layout()
    return fig


#: channels of the energy budget in the order they are stacked, with their labels
ENERGY_CHANNELS = (("share_kinetic_com", "kinetic, centres of mass"),
                   ("share_kinetic_internal", "kinetic, internal"),
                   ("share_elastic", "elastic (bonds, contacts)"),
                   ("share_dissipated_normal", "normal dashpots"),
                   ("share_dissipated_tangential", "tangential dashpots"),
                   ("share_dissipated_sliding", "Coulomb sliding"),
                   ("share_released_by_breaks", "released by broken bonds"))


def fig_energy(table, u, k_n=1.0):
    """Where the energy of a collision goes: (top) the share of the initial energy in each
    channel at the end of the run against V*, one panel per b (means over samples), with
    the closing error; (bottom) the initial kinetic energy and the energy released by
    broken bonds [k_n d^2] against V*, beside the paper's estimate U_bonds = k_n u^2 d^2
    N_bond of the energy one particle's bonds hold and the two speeds at which E0 reaches
    it: with the paper's M ~ N m and with the discs' real mean mass."""
    from .analysis import MEAN_DISC_MASS, energy_estimate, threshold_estimate

    names = [c for c, _ in ENERGY_CHANNELS]
    means = seed_means(table, names + ["energy_closing_error", "energy_initial",
                                       "n_bond_initial"])
    released = table.assign(released=table["share_released_by_breaks"]
                            * table["energy_initial"])
    released = seed_means(released, ["released"])
    bs = sorted(means["b"].unique())
    fig = plt.figure(figsize=(4.0 * len(bs) + 2.2, 8.0))
    grid = fig.add_gridspec(2, len(bs), height_ratios=[1.0, 0.9])
    colours = plt.get_cmap("tab10")(np.arange(len(names)))
    for k, b in enumerate(bs):  # the same share on every panel: one y axis
        ax = fig.add_subplot(grid[0, k], sharey=fig.axes[0] if k else None)
        grp = means[means["b"] == b].sort_values("V")
        ax.stackplot(grp["V"], *[grp[c].clip(lower=0.0) for c in names], colors=colours,
                     labels=[lab for _, lab in ENERGY_CHANNELS], alpha=0.9)
        worst = float(np.max(np.abs(grp["energy_closing_error"])))
        n = n_text(grp["energy_initial_count"])
        ax.set_title(f"b = {b:.2g} D, mean of n = {n} pairs\n(closing error <= {worst:.1e})",
                     fontsize=9)
        ax.set_ylim(0.0, 1.0)
        if grp["V"].nunique() > 1:  # one speed: matplotlib's own limits around it
            ax.set_xlim(grp["V"].min(), grp["V"].max())
        plain_log_axis(ax)
        ax.set_xlabel(SYM["V"])
        if k == 0:
            ax.set_ylabel("share of the initial energy at the end")
    handles, labels = fig.axes[0].get_legend_handles_labels()
    fig.axes[-1].legend(handles[::-1], labels[::-1], loc="upper left",
                        bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    ax = fig.add_subplot(grid[1, :])
    for k, b in enumerate(bs):
        grp = means[means["b"] == b].sort_values("V")
        rel = released[released["b"] == b].sort_values("V")
        c = plt.rcParams["axes.prop_cycle"].by_key()["color"][k]
        ax.errorbar(offset(rel["V"], k, len(bs)), rel["released"], yerr=rel["released_ci"],
                    marker="o", color=c, capsize=3, ms=4,
                    label=f"released by broken bonds, b = {b:.2g} D")
        if k == 0:
            ax.plot(grp["V"], grp["energy_initial"], "k-", lw=1.0,
                    label=r"initial kinetic energy $E_0$")
    # n_bond_initial counts the bonds of both particles; the estimate is one particle's
    u_bonds = float(np.mean(energy_estimate(means["n_bond_initial"] / 2.0, u, k_n)))
    ax.axhline(u_bonds, ls="--", color="k",
               label=rf"$U_\mathrm{{bonds}} = k_n u^2 d^2 N_\mathrm{{bond}}$ of one particle "
                     f"= {u_bonds:.3g} (u = {u:g})")
    nb = float(np.mean(table["bonds_per_disc_initial"]))
    for mass, ls, name in ((1.0, "-.", "paper's M ~ N m"),
                           (MEAN_DISC_MASS, ":", f"real mass M = {MEAN_DISC_MASS:.2f} N m")):
        v_est = float(threshold_estimate(nb, u, mass))
        ax.axvline(v_est, ls=ls, color="0.3",
                   label=rf"$E_0 = U_\mathrm{{bonds}}$ at $V^*$ = {v_est:.3g} ({name})")
    plain_log_axis(ax)
    ax.set_yscale("log")
    shown = np.concatenate([released["released"].to_numpy(), means["energy_initial"].to_numpy(),
                            [u_bonds]])
    shown = shown[np.isfinite(shown) & (shown > 0)]
    ax.set_ylim(0.5 * shown.min(), 2.0 * shown.max())
    ax.set_xlabel(SYM["V"])
    ax.set_ylabel(r"energy [$k_n d^2$]")
    ax.set_title(f"bars: {CONFIDENCE:.0%} t interval over n = "
                 f"{n_text(released['released_count'])} pairs, cut at the axes", fontsize=9)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    fig.tight_layout()
    return fig



def _snapshot_index(ds, strain):
    strains = ds["snapshot_strain"].values
    k = int(np.argmin(np.abs(strains - strain)))
    if abs(strains[k] - strain) > 1e-6 * max(1.0, strain):
        raise ValueError(f"no snapshot at strain {strain:g} (have {strains.tolist()})")
    return k


def fig5(ds, strains):
    """Snapshots of a shear run at ``strains``: discs to scale in the periodic box,
    coloured by fragment (lone discs grey), the shear direction marked by the arrows at
    the top and bottom boundaries (the image above moves to +x); each panel gives the
    range of the particles' largest pieces and how many are whole (``WHOLE_FRACTION``)."""
    side = float(ds.L)
    d = ds["diameter"].values
    fig, axes = plt.subplots(1, len(strains), figsize=(5.2 * len(strains), 5.4), squeeze=False)
    for n, (ax, strain) in enumerate(zip(axes[0], strains)):
        k = _snapshot_index(ds, strain)
        labels = ds["fragment"].values[k].astype(np.int64)
        sizes = np.bincount(labels)
        x, y = ds["snap_x"].values[k], ds["snap_y"].values[k]
        draw_discs(ax, x, y, d, fragment_colours(labels, sizes, x, y, d))
        ax.plot([0, side, side, 0, 0], [0, 0, side, side, 0], color="k", lw=0.8)
        for y, sign in ((side, 1.0), (0.0, -1.0)):
            ax.annotate("", xy=(0.5 * side + sign * 0.2 * side, y + sign * 0.04 * side),
                        xytext=(0.5 * side - sign * 0.2 * side, y + sign * 0.04 * side),
                        arrowprops={"arrowstyle": "->", "lw": 1.5}, annotation_clip=False)
        ax.set_xlim(-0.02 * side, 1.02 * side)
        ax.set_ylim(-0.09 * side, 1.09 * side)
        largest = largest_piece_by_body(labels, disc_mass(d), ds["body"].values)
        k_bonded = bonded_mean_size(labels.size, sizes.size, int(ds.n_unbonded))
        ax.set_title(f"({'abcdefgh'[n]}) strain {float(ds.snapshot_strain[k]):.3g}: "
                     f"{sizes.size} fragments, {SYM['k']} = {k_bonded:.3g} (bonded discs)\n"
                     f"largest piece {largest.min():.2f}-{largest.max():.2f} of a particle's "
                     f"mass, {np.count_nonzero(largest >= WHOLE_FRACTION)} of {largest.size} "
                     "whole", fontsize=10)
        ax.set_xlabel("x [d]")
        ax.set_ylabel("y [d]")
    fig.suptitle(f"M = {int(ds.n_particles)} particles of N = {int(ds.N)}, "
                 f"{rate_text(float(ds.attrs['rate_log10']))}, $\\phi_M$ = "
                 f"{float(ds.phi_M):.3g}\ncolour: fragment, touching ones told apart "
                 "(grey: lone discs); arrows: shear direction", fontsize=10)
    fig.tight_layout()
    return fig


#: line styles of Fig. 6's sizes N, in increasing N
SIZE_STYLES = ("-", "--", ":", "-.")


def arrow_points(x, y, count=4, gap=0.06):
    """Where to draw ``count`` arrows along the curve ``(x, y)`` (both on log axes): pairs
    ``(i, j)`` of sample indices, tail and head, at equal shares of the curve's length as
    drawn (each axis scaled to the curve's own decades), a head left out if it lies within
    ``gap`` of an earlier one (a curve that doubles back would pile them up)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.flatnonzero((x > 0) & (y > 0) & np.isfinite(x) & np.isfinite(y))
    if ok.size < 3:
        return []
    u, v = np.log10(x[ok]), np.log10(y[ok])
    u = (u - u.min()) / max(np.ptp(u), 1e-12)
    v = (v - v.min()) / max(np.ptp(v), 1e-12)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(u), np.diff(v)))])
    heads, out = [], []
    for f in (np.arange(count) + 0.5) / count:
        i = min(int(np.searchsorted(s, f * s[-1])), ok.size - 2)
        j = min(int(np.searchsorted(s, s[i] + 0.02 * s[-1])), ok.size - 1)
        j = max(j, i + 1)
        if all(np.hypot(u[j] - a, v[j] - b) >= gap for a, b in heads):
            heads.append((u[j], v[j]))
            out.append((int(ok[i]), int(ok[j])))
    return out


def stress_against_k(ax, runs, smooth_strain, colour, style, name):
    """One curve of Fig. 6 on ``ax``: the shear stress against the mean fragment size of
    the bonded discs, mean over the ``runs`` (samples of one condition, ``shear_means``),
    a band of one standard error over them where there are two or more (drawn in ln tau,
    tau exp(+-err/tau), so that on the log axis it neither plunges to zero nor hides the
    curve), a dot at strain 0 and arrows along time; its legend entry is ``name`` with the
    number of samples and the strain reached. Returns the means (``shear_means``)."""
    m = shear_means(runs, smooth_strain)
    n_s = int(m.n_samples[0])
    ax.plot(m.k_bonded, m.shear_stress, color=colour, ls=style, lw=1.2,
            label=f"{name} ({n_s} sample{'s' if n_s != 1 else ''}, to strain "
                  f"{m.strain.iloc[-1]:.3g})")
    if n_s > 1:
        spread = np.exp(m.shear_stress_err / m.shear_stress)
        ax.fill_between(m.k_bonded, m.shear_stress / spread, m.shear_stress * spread,
                        color=colour, alpha=0.2, lw=0)
    ax.plot(m.k_bonded.iloc[0], m.shear_stress.iloc[0], "o", color=colour, ms=4)
    for i, j in arrow_points(m.k_bonded, m.shear_stress, gap=0.12):
        ax.annotate("", xy=(m.k_bonded.iloc[j], m.shear_stress.iloc[j]),
                    xytext=(m.k_bonded.iloc[i], m.shear_stress.iloc[i]),
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.2,
                                "mutation_scale": 14})
    return m


def fig6(runs_by_size, smooth_strain):
    """Shear stress tau = -(P_xy + P_yx)/2 (P compression positive, so tau > 0 is the
    stress the material resists shear with) against the mean fragment size of the bonded
    discs, mean over samples, one curve per rate (colour) and N (line style), arrows
    along time, a band of one standard error over the samples where there are two or
    more; beside it the friction ratio mu = tau / P (with its band) and the inertial
    number I against strain. ``runs_by_size``: {N: {log10 rate: [datasets]}}, one
    control (``crush.analysis.runs_by_size``)."""
    fig, (ax, ax_mu, ax_i) = plt.subplots(1, 3, figsize=(14.0, 5.2), layout="constrained",
                                          gridspec_kw={"width_ratios": [1.4, 1, 1]})
    every = [ds for by_rate in runs_by_size.values() for runs in by_rate.values()
             for ds in runs]
    controls = {str(ds.control.values) for ds in every}
    unbonded = {}
    for ds in every:
        unbonded.setdefault(int(ds.N), set()).add(int(ds.n_unbonded))
    unbonded_text = "; ".join(
        f"N = {n}: " + (f"{min(c)}-{max(c)}" if len(c) > 1 else f"{min(c)}")
        for n, c in sorted(unbonded.items()))
    several = any(len(runs) > 1 for by_rate in runs_by_size.values()
                  for runs in by_rate.values())
    held = "pressure" in controls
    rates = sorted({lg for by_rate in runs_by_size.values() for lg in by_rate}, reverse=True)
    if len(runs_by_size) > len(SIZE_STYLES):
        raise ValueError(f"fig6: at most {len(SIZE_STYLES)} sizes N, got {sorted(runs_by_size)}")
    for style, (N, by_rate) in zip(SIZE_STYLES, sorted(runs_by_size.items())):
        size = f"N = {N}, " if len(runs_by_size) > 1 else ""
        for lg, runs in sorted(by_rate.items(), reverse=True):
            target = (f", $P_{{yy}}$ = {float(runs[0].P_target):.2g} $k_n$" if held
                      and "P_target" in runs[0] else "")
            m = stress_against_k(ax, runs, smooth_strain, f"C{rates.index(lg)}", style,
                                 f"{size}{rate_text(lg)}{target}")
            colour = f"C{rates.index(lg)}"
            if int(m.n_samples[0]) > 1:
                ax_mu.fill_between(m.strain, m.mu - m.mu_err, m.mu + m.mu_err,
                                   color=colour, alpha=0.2, lw=0)
            first = style == SIZE_STYLES[0]  # the rates' legend once, from the first N
            ax_mu.plot(m.strain, m.mu, color=colour, ls=style, lw=1.0,
                       label=rf"$10^{{{lg:g}}}$" if first else None)
            ax_i.plot(m.strain, m.inertial, color=colour, ls=style, lw=1.0)
    plain_log_axis(ax)
    ax.set_yscale("log")  # the rates' stresses differ by decades
    ax.set_xlabel(f"mean fragment size of the bonded discs {SYM['k']} [discs]")
    ax.set_ylabel(f"shear stress {SYM['tau']}")
    bands = ("bands: ±1 standard error over samples" if several
             else "one sample per curve, no band")
    ax.set_title(f"{' / '.join(sorted(controls))} control; dots: strain 0, arrows: time, "
                 f"{bands}\nnever-bonded discs left out of {SYM['k']} (per setup): "
                 f"{unbonded_text}", fontsize=9)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=8,
              frameon=False)  # below the axes: over them it hides a curve
    ax_mu.set_xlabel(r"strain $\dot\gamma t$ [1]")
    ax_mu.set_ylabel(f"friction ratio {SYM['mu']} [1]")
    styles = {"-": "solid", "--": "dashed", ":": "dotted", "-.": "dash-dot"}
    key = ", ".join(f"{styles[st]} N = {n}" for st, n in zip(SIZE_STYLES, sorted(runs_by_size)))
    ax_mu.set_title(r"$\mu$ against strain" + (f" ({key})" if len(runs_by_size) > 1 else ""),
                    fontsize=9)
    ax_mu.legend(title=SYM["gd"])
    ax_i.axhline(QUASI_STATIC_I, color="0.4", ls=":", lw=1.0)
    ax_i.text(0.02, QUASI_STATIC_I * 1.3, "quasi-static below", fontsize=8, color="0.3",
              transform=ax_i.get_yaxis_transform())
    ax_i.set_yscale("log")
    lo, hi = ax_i.get_ylim()
    ax_i.set_ylim(min(lo, 0.3 * QUASI_STATIC_I), hi)
    plain_log_axis(ax_i, "y")
    ax_i.set_xlabel(r"strain $\dot\gamma t$ [1]")
    ax_i.set_ylabel(r"inertial number $I = \dot\gamma D \sqrt{\rho/P}$, D the intact particle")
    ax_i.set_title(r"$I$ against strain")
    return fig


def runs_by_pressure(datasets):
    """Regime runs grouped by (N, P_target), then by rate: ``{(N, P): {log10 rate:
    [datasets]}}``."""
    cells = {}
    for ds in datasets:
        key = (int(ds.N), float(ds.P_target))
        cells.setdefault(key, {}).setdefault(float(ds.attrs["rate_log10"]), []).append(ds)
    return dict(sorted(cells.items()))


def fig6_regime(datasets, smooth_strain, F0_n):
    """Fig. 6 at a set normal stress: a panel per (N, P_yy) of the regime study, the shear
    stress against the mean fragment size of the bonded discs at each rate of that
    pressure (``stress_against_k``); ``F0_n`` [k_n d] for the load number in the titles."""
    cells = runs_by_pressure(datasets)
    if not cells:
        raise ValueError("fig6_regime: no runs")
    rates = sorted({lg for by_rate in cells.values() for lg in by_rate}, reverse=True)
    ncols = min(3, len(cells))
    nrows = -(-len(cells) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.8 * ncols, 4.6 * nrows),
                             layout="constrained", squeeze=False)
    for ax, ((N, P), by_rate) in zip(axes.flat, cells.items()):
        D = float(next(iter(by_rate.values()))[0].D_particle)
        for lg, runs in sorted(by_rate.items(), reverse=True):
            stress_against_k(ax, runs, smooth_strain, f"C{rates.index(lg)}", "-",
                             rate_text(lg))
        plain_log_axis(ax)
        ax.set_yscale("log")
        ax.set_title(f"N = {N}, $P_{{yy}}$ = {P:.3g} $k_n$ ($P D / F_0^n$ = "
                     f"{P * D / F0_n:.2g})")
        ax.set_xlabel(f"{SYM['k']} of the bonded discs [discs]")
        ax.set_ylabel(f"shear stress {SYM['tau']}")
        ax.legend(loc="lower left", frameon=False)
    for ax in axes.flat[len(cells):]:
        ax.set_visible(False)
    fig.suptitle("Fig. 6 at one normal stress for every rate\n(dots: strain 0; arrows: "
                 "time; bands: ±1 standard error over samples)")
    return fig


def regime_map(cells):
    """The regime map from the regime study's cells (``crush.regime.cell_table``): where
    each (N, P, rate) lies in (I_D, P D / F0_n) coloured by its flatness; the flatness
    and mu against I_D; the broken fraction against the load number; error bars the
    t intervals over the samples (``*_ci``; the block error's for one sample)."""
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 8.6), layout="constrained")
    (ax_map, ax_flat), (ax_mu, ax_broken) = axes
    markers = dict(zip(sorted(cells.N.unique()), "osD^v"))
    rates = sorted(cells.rate_log10.unique(), reverse=True)
    # whole decades of the load number, so that one cell or a narrow range still reads
    norm = matplotlib.colors.LogNorm(10.0 ** np.floor(np.log10(cells.load.min())),
                                     10.0 ** np.ceil(np.log10(cells.load.max()) + 1e-9))
    flat_norm = matplotlib.colors.TwoSlopeNorm(1.0, min(0.4, cells.flatness.min()),
                                               max(1.2, cells.flatness.max()))
    for n, g in cells.groupby("N"):
        mk = markers[n]
        sc = ax_map.scatter(g.I_D, g.load, c=g.flatness, cmap="coolwarm_r", norm=flat_norm,
                            marker=mk, s=60, edgecolors="k", linewidths=0.5,
                            label=f"N = {n}")
        for ax, col in ((ax_flat, "flatness"), (ax_mu, "mu")):
            for _, r in g.iterrows():
                ax.errorbar(r.I_D, r[col], yerr=np.nan_to_num(r[f"{col}_ci"]),
                            fmt=mk, ms=5, color=matplotlib.cm.viridis(norm(r.load)),
                            ecolor="0.5", elinewidth=0.8, capsize=2)
        for lg in rates:
            h = g[g.rate_log10 == lg].sort_values("load")
            f, ci = h.broken_fraction.to_numpy(), np.nan_to_num(h.broken_fraction_ci.to_numpy())
            ax_broken.errorbar(h.load, f,  # a fraction: its bars cut at 0 and 1
                               yerr=[np.minimum(ci, f), np.minimum(ci, 1.0 - f)], fmt=mk + "-",
                               ms=5, color=f"C{rates.index(lg)}", lw=0.8, capsize=2,
                               label=f"N = {n}, {rate_text(lg)}")
    fig.colorbar(sc, ax=ax_map, location="top", shrink=0.8,
                 label="colour: flatness, late over early shear stress [1]")
    ax_map.axvline(QUASI_STATIC_I, color="0.5", ls=":", lw=1)
    ax_map.text(QUASI_STATIC_I, 0.98, " quasi-static below", transform=ax_map.get_xaxis_transform(),
                fontsize=8, va="top", color="0.4")
    ax_map.axhline(1.0, color="0.5", ls="--", lw=0.8)
    ax_map.set_xscale("log")
    plain_log_axis(ax_map, "y", min_ticks=2)
    ax_map.set_xlabel(r"inertial number $I_D = \dot\gamma D \sqrt{\rho/P}$ (late) [1]")
    ax_map.set_ylabel(r"load number $P_{yy} D / F_0^n$ [1]")
    ax_map.legend(loc="center left")  # below the quasi-static line's text, left of the runs
    ax_flat.axhline(1.0, color="0.5", ls="--", lw=0.8)
    for ax, name in ((ax_flat, "flatness, late over early shear stress [1]"),
                     (ax_mu, f"friction ratio {SYM['mu']} (late) [1]")):
        ax.set_xscale("log")
        ax.set_xlabel(r"inertial number $I_D$ (late) [1]")
        ax.set_ylabel(name)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=ax_flat,
                 label=r"colour: load number $P_{yy} D / F_0^n$ [1]")
    ax_flat.set_title("flatness against I (bars: t interval over samples)")
    ax_mu.set_title(r"$\mu(I)$ (colour: load number, as above)")
    ax_broken.set_xscale("log")
    ax_broken.set_xlabel(r"load number $P_{yy} D / F_0^n$ [1]")
    ax_broken.set_ylabel("broken fraction of the bonds at the end [1]")
    ax_broken.set_title("breakage against the load number (bars cut at 0 and 1)")
    ax_broken.set_ylim(-0.03, 1.03)
    ax_broken.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=7)
    return fig


#: the panels of the sensitivity figure: column, its error column (or None), axis label
SENSITIVITY_PANELS = (
    ("V_c", "V_c_err", "collisions: V_c [d sqrt(k_n/m)]"),
    ("slope_ratio", "slope_ratio_err", "collisions: slope ratio above/below V_c [1]"),
    ("max_local_slope", "max_local_slope_err", "collisions: largest d ln f / d ln V [1]"),
    ("flatness_fast", "flatness_fast_err", "shear: flatness at {fast} [1]"),
    ("flatness_slow", "flatness_slow_err", "shear: flatness at {slow} [1]"),
    ("rate_spread", "rate_spread_err", "shear: rate spread, {fast} / {slow} [1]"),
    ("broken_fraction_slow", None, "shear: broken fraction at {slow} [1]"),
)


def _one(table, column):
    """The one value a column holds over the rows that have it (the variants share their
    sizes and rates)."""
    values = sorted(set(table[column].dropna()))
    if len(values) != 1:
        raise ValueError(f"fig_sensitivity: the variants' {column} differ: {values}")
    return values[0]


def fig_sensitivity(table):
    """Every variant of the sensitivity table (``crush.sensitivity``) against the default:
    one panel per finding, variants on the vertical axis, the default's value and error
    as a grey band; a variant that does not run an experiment has no point in its panels
    (the side text says so); the sizes, samples, strain and rates in the title."""
    collided, sheared = table[table["n_collision_runs"] > 0], table[table["n_shear_samples"] > 0]
    fast = rate_text(_one(sheared, "rate_fast_log10")) if len(sheared) else "-"
    slow = rate_text(_one(sheared, "rate_slow_log10")) if len(sheared) else "-"
    fig, axes = plt.subplots(2, 4, figsize=(15.0, 7.0), sharey=True)  # a row per variant
    names = list(table["variant"])
    y = np.arange(len(names))[::-1]
    base = table[table["variant"] == "default"]
    for ax, (col, err, label) in zip(axes.flat, SENSITIVITY_PANELS):
        vals = table[col].to_numpy(dtype=float)
        errs = table[err].to_numpy(dtype=float) if err else np.zeros(len(vals))
        ok = np.isfinite(vals)
        ax.errorbar(vals[ok], y[ok], xerr=np.nan_to_num(errs[ok]), fmt="o", color="C0",
                    capsize=3, ms=4)
        if len(base) and np.isfinite(base[col].iloc[0]):
            v0 = float(base[col].iloc[0])
            e0 = float(base[err].iloc[0]) if err else 0.0
            ax.axvspan(v0 - e0, v0 + e0, color="0.85", zorder=0)
            ax.axvline(v0, color="0.5", lw=0.8, zorder=0)
        if col in ("flatness_fast", "flatness_slow", "rate_spread"):
            ax.axvline(1.0, color="C3", lw=0.8, ls="--")  # the paper's finding
        ax.set_yticks(y)
        ax.set_yticklabels(names, fontsize=8)
        ax.tick_params(axis="y", labelleft=True)
        ax.set_xlabel(label.format(fast=fast, slow=slow), fontsize=8)
        ax.tick_params(axis="x", labelsize=8)
        ax.ticklabel_format(axis="x", useOffset=False)
        lo, hi = ax.get_xlim()
        if hi - lo < 1e-9 * max(abs(hi), 1e-300):  # all equal: a visible range around them
            ax.set_xlim(lo * 0.9, hi * 1.1)
    for ax in axes[:, 0]:
        ax.set_ylabel("variant")
    axes.flat[-1].axis("off")
    axes.flat[-1].text(0.0, 0.5, "grey: the default\nwithin its error\n\n"
                       "red dashed: the paper's\nreading (flat stress,\nrate independent)\n\n"
                       "bars: one standard error\n(V_c: jackknife and bootstrap;\n"
                       "shear: one sample's\nblock error)\n\n"
                       "no point: the variant does\nnot run that experiment", fontsize=9,
                       va="center")
    sizes = []
    if len(collided):
        sizes.append(f"collisions: N = {int(_one(collided, 'N_collision'))}, "
                     f"{int(_one(collided, 'n_collision_runs'))} runs per variant")
    if len(sheared):
        n = int(_one(sheared, "n_shear_samples"))
        sizes.append(f"shear: particles of N = {int(_one(sheared, 'N_shear'))}, {n} "
                     f"sample{'s' if n != 1 else ''}, to strain "
                     f"{sheared['strain_end'].max():.3g}, at {fast} and {slow}")
    fig.suptitle("Sensitivity of the threshold (Fig. 3) and of the shear stress (Fig. 6) "
                 "to the choices the paper leaves open\n" + "; ".join(sizes), fontsize=10)
    fig.tight_layout()
    return fig


def _ccdf(ax, values, colour, label):
    """The complementary cumulative distribution P(X >= x) of ``values`` as steps."""
    v = np.sort(np.asarray(values, dtype=float))
    v = v[v > 0]
    if v.size == 0:
        return
    ax.step(v, 1.0 - np.arange(v.size) / v.size, where="post", color=colour, label=label)


def fig_breaks(collisions, shear, window):
    """How the bonds break. (a) the share of breaks mainly in tension (-F_n/F0_n >=
    |F_t|/F0_t) against V* per b, collisions (mean over samples); (b) the same against the
    shear rate per control; (c) burst sizes and (d) waits between bursts (``window``
    [sqrt(m/k_n)]), pooled per study and rate, as P(X >= x), with the fitted power law
    (dashed) where it holds (``crush.grain_breaks.power_law``)."""
    from .grain_breaks import power_law

    def tension(ds):
        return break_modes(ds.break_normal.values, ds.break_tangential.values)[1]

    fig, axes = plt.subplots(1, 4, figsize=(16.0, 4.2), layout="constrained")
    ax_v, ax_r, ax_s, ax_w = axes
    rows = pd.DataFrame([{"V": float(ds.V), "b": float(ds.b), "share": tension(ds)}
                         for ds in collisions if ds.sizes["break"]])
    for k, (b, grp) in enumerate(rows.groupby("b") if len(rows) else []):
        m = grp.groupby("V")["share"].agg(["mean", "sem"]).reset_index()
        ax_v.errorbar(m["V"], m["mean"], yerr=m["sem"].fillna(0), marker="o", capsize=3,
                      color=f"C{k}", label=f"b = {b:.2g} D")
    if len(rows):
        plain_log_axis(ax_v)
    ax_v.set_ylim(-0.02, 1.02)
    ax_v.set_xlabel(SYM["V"])
    ax_v.set_ylabel("share of breaks mainly in tension [1]")
    ax_v.set_title("(a) collisions", fontsize=10)
    ax_v.legend(fontsize=8)
    srows = pd.DataFrame([{"rate": float(ds.attrs["rate_log10"]),
                           "control": str(ds.control.values), "share": tension(ds)}
                          for ds in shear if ds.sizes["break"]])
    for k, (control, grp) in enumerate(srows.groupby("control") if len(srows) else []):
        m = grp.groupby("rate")["share"].agg(["mean", "sem"]).reset_index()
        ax_r.errorbar(m["rate"], m["mean"], yerr=m["sem"].fillna(0), marker="s", capsize=3,
                      color=f"C{k + 3}", label=f"{control} control")
    ax_r.set_ylim(-0.02, 1.02)
    ax_r.set_xlabel(r"$\log_{10}\dot\gamma^*$")
    ax_r.set_ylabel("share of breaks mainly in tension [1]")
    ax_r.set_title("(b) shear", fontsize=10)
    ax_r.legend(fontsize=8)
    pools = [("collisions", collisions)]
    for lg in sorted({float(ds.attrs["rate_log10"]) for ds in shear}, reverse=True):
        pools.append((f"shear {rate_text(lg)}",
                      [ds for ds in shear if float(ds.attrs["rate_log10"]) == lg]))
    for k, (name, runs) in enumerate(pools):
        sizes, waits = [], []
        for ds in runs:
            s, w = bursts(ds.break_time.values, window)
            sizes.append(s)
            waits.append(w)
        sizes = np.concatenate(sizes) if sizes else np.zeros(0)
        waits = np.concatenate(waits) if waits else np.zeros(0)
        for ax, values, discrete in ((ax_s, sizes, True), (ax_w, waits, False)):
            fit = power_law(values, discrete)
            note = (rf", $\alpha$ = {fit['alpha']:.2f}" if fit["verdict"] == "holds"
                    else f", power law: {fit['verdict']}")
            _ccdf(ax, values, f"C{k}", f"{name} ({len(values)}{note})")
            if fit["verdict"] == "holds":
                v = np.sort(values[values >= fit["s_min"]])
                share = fit["n_tail"] / len(values)
                ax.plot(v, share * (v / fit["s_min"]) ** (1.0 - fit["alpha"]), ls="--",
                        color=f"C{k}", lw=1.0)
    for ax, what, unit in ((ax_s, "burst size", "[breaks]"),
                           (ax_w, "wait between bursts", r"[$\sqrt{m/k_n}$]")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"{what} {unit}")
        ax.set_ylabel(r"$P(X \geq x)$ [1]")
        ax.legend(fontsize=7)
    ax_s.set_title(rf"(c) bursts: breaks within {window:g} $\sqrt{{m/k_n}}$ of each other",
                   fontsize=10)
    ax_w.set_title("(d) quiet times between bursts", fontsize=10)
    return fig


def fig_precursors(shear, mass_loss, window, lags):
    """Does a grain warn before it fails? For the shear runs at fixed volume, per rate: the
    mean over the grains of (a) the largest shear stress of the grain's largest piece,
    relative to its value at the start of the window, (b) the largest eq. 1 load of its
    bonds and (c) its breaks per unit strain, against the strain to its failure (its
    largest piece first below ``1 - mass_loss`` of its mass), with a band of one
    standard error over the grains."""
    from .grain_breaks import aligned_histories, precursor_means

    fig, (ax_t, ax_l, ax_b) = plt.subplots(1, 3, figsize=(14.0, 4.4), layout="constrained")
    lag = np.linspace(-window, 0.0, lags)
    controls = sorted({str(ds.control.values) for ds in shear})
    control = "volume" if "volume" in controls else controls[0]
    runs = [ds for ds in shear if str(ds.control.values) == control]
    drawn = 0
    for k, lg in enumerate(sorted({float(ds.attrs["rate_log10"]) for ds in runs}, reverse=True)):
        mine = [ds for ds in runs if float(ds.attrs["rate_log10"]) == lg]
        hist = aligned_histories(mine, mass_loss, lag, "strain")
        if hist.empty:
            continue
        drawn += 1
        start = hist[hist.lag == lag[0]].set_index(["run", "grain"])["piece_tau"]
        rel = hist.join(start.rename("tau0"), on=["run", "grain"])
        rel = rel.assign(piece_tau=rel.piece_tau / rel.tau0)
        m = precursor_means(rel)
        n = int(hist.groupby(["run", "grain"]).ngroups)
        for ax, name in ((ax_t, "piece_tau"), (ax_l, "piece_load"), (ax_b, "break_rate")):
            ax.plot(m.index, m[name], color=f"C{k}", label=f"{rate_text(lg)} ({n} grains)")
            ax.fill_between(m.index, m[name] - m[f"{name}_err"].fillna(0),
                            m[name] + m[f"{name}_err"].fillna(0), color=f"C{k}", alpha=0.2,
                            lw=0)
    for ax in (ax_t, ax_l, ax_b):
        ax.set_xlabel(r"strain to the grain's failure $\dot\gamma (t - t_f)$ [1]")
        ax.axvline(0.0, color="0.5", lw=0.8)
    ax_t.set_ylabel(r"$\tau$ of the grain / its value at the window's start [1]")
    ax_l.set_ylabel(r"largest bond load $-F_n/F_{0n} + |F_t|/F_{0t}$ [1]")
    ax_b.set_ylabel("breaks of the grain per unit strain [1]")
    ax_t.set_title(f"(a) shear stress ({control} control)", fontsize=10)
    ax_l.set_title("(b) the bonds' nearness to eq. 1", fontsize=10)
    ax_b.set_title(f"(c) break rate; failure: {1 - mass_loss:.0%} of the mass left",
                   fontsize=10)
    if drawn:
        ax_t.legend(fontsize=8)
    else:  # say why the panels are empty
        for ax in (ax_t, ax_l, ax_b):
            ax.text(0.5, 0.5, f"no grain failed (lost {mass_loss:.0%} of its mass)\nin the "
                    f"{len(runs)} runs at {control} control", transform=ax.transAxes,
                    ha="center", va="center", fontsize=9, color="0.4")
    return fig


def fig_grain_stress(ds, mass_loss):
    """A grain before and after its first large break, like a photoelastic picture: the
    discs around the first grain of the run that fails between two snapshots (its
    largest piece first below ``1 - mass_loss`` of its mass) and lies inside the box at
    both (not wrapped across its periodic boundaries), coloured by each disc's
    largest shear stress (log scale), at the snapshot before and after; the grain's own
    discs drawn opaque, the others faded."""
    from matplotlib.colors import LogNorm

    from .grain_breaks import failure_times

    _, fail = failure_times(ds, mass_loss)
    strains = ds["snapshot_strain"].values
    fail_strain = fail * float(ds.gamma_dot)
    side = float(ds.L)
    body = ds["body"].values

    def whole_in_box(k, snap):
        """The grain's discs lie within half the box of each other (not wrapped across a
        periodic boundary, where a zoom on their mean would miss them)."""
        x, y = ds["snap_x"].values[snap][body == k], ds["snap_y"].values[snap][body == k]
        return np.ptp(x) < 0.5 * side and np.ptp(y) < 0.5 * side

    pick = None
    for k in np.argsort(fail_strain):
        if not np.isfinite(fail_strain[k]):
            break
        after = np.flatnonzero(strains >= fail_strain[k])
        if (after.size and after[0] > 0 and whole_in_box(k, after[0] - 1)
                and whole_in_box(k, after[0])):
            pick = (int(k), int(after[0]) - 1, int(after[0]))
            break
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 5.2), layout="constrained")
    if pick is None:
        for ax in axes:
            ax.text(0.5, 0.5, "no grain fails between two snapshots of this run\n"
                    "without straddling the periodic boundaries",
                    ha="center", va="center", transform=ax.transAxes)
            ax.set_axis_off()
        return fig
    grain, before, after = pick
    mine = body == grain
    d = ds["diameter"].values
    tau = ds["snap_tau"].values[[before, after]]
    positive = tau[tau > 0]
    norm = LogNorm(vmin=np.percentile(positive, 5), vmax=np.percentile(positive, 99.5))
    cmap = plt.get_cmap("inferno")
    x0, y0 = ds["snap_x"].values[before][mine], ds["snap_y"].values[before][mine]
    span = 0.75 * max(np.ptp(x0), np.ptp(y0), 10.0)
    for ax, k, name in zip(axes, (before, after), ("before", "after")):
        x, y = ds["snap_x"].values[k], ds["snap_y"].values[k]
        cx = np.average(x[mine], weights=d[mine] ** 2)
        cy = np.average(y[mine], weights=d[mine] ** 2)
        near = (np.abs(x - cx) < span) & (np.abs(y - cy) < span)
        colours = cmap(norm(np.clip(ds["snap_tau"].values[k], norm.vmin, None)))
        colours[~mine, 3] = 0.25
        draw_discs(ax, x[near], y[near], d[near], colours[near])
        ax.set_xlim(cx - span, cx + span)
        ax.set_ylim(cy - span, cy + span)
        ax.set_xlabel("x [d]")
        ax.set_ylabel("y [d]")
        left = largest_piece_by_body(ds["fragment"].values[k].astype(np.int64),
                                     disc_mass(d), ds["body"].values)[grain]
        ax.set_title(f"{name}: strain {strains[k]:.3g}, largest piece {left:.2f} of its mass",
                     fontsize=10)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.8,
                 label=r"largest shear stress of the disc $\tau_i$ [$k_n$]")
    fig.suptitle(f"grain {grain} of M = {int(ds.n_particles)} (N = {int(ds.N)}), "
                 f"{rate_text(float(ds.attrs['rate_log10']))}: it fails (under "
                 f"{1 - mass_loss:.0%} of its mass left) at strain {fail_strain[grain]:.3g}; "
                 "other grains faded", fontsize=10)
    return fig

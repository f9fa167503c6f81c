"""The figures' helpers on hand-built cases: fragments that touch told apart by colour, arrows
along a curve that doubles back not piled up, enough ticks on a log axis of one decade; the
check that every panel is labelled, and the figures drawn from the committed store's
tables passing it (those drawn from runs pass it in the workflow's end-to-end run)."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from crush import figures  # noqa: E402


def _tiles(rows=6, cols=6):
    """Fragments of 2 x 2 unit discs on a square grid of tiles, each tile touching its four
    neighbours; the labels run so that label mod 18 repeats on neighbouring tiles."""
    x, y, labels = [], [], []
    for r in range(rows):
        for c in range(cols):
            for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
                x.append(2 * c + dx)
                y.append(2 * r + dy)
                labels.append(r * cols + c)
    return np.array(x, float), np.array(y, float), np.ones(len(x)), np.array(labels)


def test_touching_fragments_are_exactly_the_neighbouring_tiles():
    x, y, d, labels = _tiles()
    pairs = {tuple(p) for p in figures.touching_fragments(x, y, d, labels)}
    want = set()
    for r in range(6):
        for c in range(6):
            f = r * 6 + c
            if c < 5:
                want.add((f, f + 1))
            if r < 5:
                want.add((f, f + 6))
            # diagonal tiles meet at a corner 2**0.5 d apart: not touching
    assert pairs == want


def test_touching_fragments_get_different_colours_and_lone_discs_grey():
    x, y, d, labels = _tiles()
    x, y, d = np.append(x, 40.0), np.append(y, 40.0), np.append(d, 1.0)
    labels = np.append(labels, 36)  # a lone disc far away
    sizes = np.bincount(labels)
    plain = figures.fragment_colours(labels, sizes)
    told = figures.fragment_colours(labels, sizes, x, y, d)
    first = {int(f): told[np.flatnonzero(labels == f)[0]] for f in np.unique(labels)}
    for a, b in figures.touching_fragments(x, y, d, labels):
        assert not np.allclose(first[int(a)], first[int(b)]), (a, b)
    assert np.allclose(told[-1], (0.82, 0.82, 0.82, 1.0))
    assert len({tuple(c) for c in told[:-1]}) > 8  # the palette is used, not two colours
    # without positions, colour by label: tiles 0 and 18 share a colour (the case above
    # would fail if positions were ignored)
    assert np.allclose(plain[labels == 0][0], plain[labels == 18][0])


def test_arrows_along_a_curve_that_lingers_do_not_pile_up():
    """A curve out along a line, then a long jitter about its end (as a run whose fragment
    size has stopped changing): most of its drawn length lies in the jitter, where equal
    shares of length would put the arrows on top of each other; the heads kept lie at
    least ``gap`` apart. Along a straight curve: all four, tails before heads, in order."""
    out = np.logspace(0, 2, 200)
    k = np.arange(300)
    x = np.concatenate([out, 100 * (1 + 0.05 * np.sin(k))])
    y = np.concatenate([np.logspace(-4, -3, 200), 1e-3 * (1 + 0.05 * np.cos(1.3 * k))])
    pts = figures.arrow_points(x, y, count=4, gap=0.06)
    u, v = np.log10(x), np.log10(y)
    u, v = (u - u.min()) / np.ptp(u), (v - v.min()) / np.ptp(v)
    heads = [(u[j], v[j]) for _, j in pts]
    gaps = [np.hypot(a[0] - b[0], a[1] - b[1]) for n, a in enumerate(heads) for b in heads[:n]]
    assert 1 <= len(pts) < 4 and min(gaps, default=1.0) >= 0.06
    straight = figures.arrow_points(out, np.logspace(-4, -3, 200), count=4)
    assert len(straight) == 4 and all(i < j for i, j in straight)
    assert [i for i, _ in straight] == sorted(i for i, _ in straight)
    assert figures.arrow_points([1.0, 2.0], [1.0, 2.0]) == []  # too short to point along


def test_a_log_axis_of_one_decade_has_enough_distinct_ticks():
    fig, ax = plt.subplots()
    ax.plot([0.004, 0.032], [0, 1])
    figures.plain_log_axis(ax)
    ticks = [t for t in ax.get_xticks() if 0.004 <= t <= 0.032]
    assert len(ticks) >= 4
    labels = [f"{t:g}" for t in ticks]
    assert len(set(labels)) == len(labels)
    ax.set_xlim(1, 1000)
    figures.plain_log_axis(ax)
    assert list(ax.get_xticks()) == [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000]
    plt.close(fig)


def test_label_problems_names_what_a_reader_would_miss():
    """A panel with data but no axis label, an empty legend and a title reading nan are
    named; a panel sharing its y axis with a labelled one needs no label of its own, and a
    colour bar is no panel."""
    fig, (a, b) = plt.subplots(1, 2, sharey=True)
    for ax in (a, b):
        ax.plot([0, 1], [0, 1])
        ax.set_xlabel("V* [1]")
    a.set_ylabel("f [1]")
    fig.colorbar(b.scatter([0, 1], [0, 1], c=[0, 1]), ax=b)
    assert figures.label_problems(fig) == []
    b.set_xlabel("")
    b.legend([], [])
    b.set_title("e = nan")
    problems = figures.label_problems(fig)
    assert any("no x label" in p for p in problems)
    assert any("empty legend" in p for p in problems)
    assert any("reads 'e = nan'" in p for p in problems)
    plt.close("all")


def test_the_stores_figures_have_labelled_panels():
    """Every figure drawn from tables, from the committed campaign's own (docs/reference):
    each panel with data has both axis labels, no empty legend, no nan in a label."""
    ref = Path(__file__).resolve().parents[1] / "docs" / "reference"
    grid = pd.read_csv(ref / "collisions.csv")
    th = pd.read_csv(ref / "threshold.csv")
    sens = pd.read_csv(ref / "sensitivity.csv")
    if "rate_fast_log10" not in sens:  # a table written before the columns existed
        sens = sens.assign(rate_fast_log10=-2.5, rate_slow_log10=-3.5)
    drawn = {"fig3": figures.fig3(grid, th), "threshold": figures.threshold_figure(grid, th),
             "fig4": figures.fig4(grid, 0.043),
             "fig_energy": figures.fig_energy(grid, 0.005),
             "fig_vc_n": figures.fig_vc_n(pd.read_csv(ref / "threshold_n_runs.csv"),
                                          pd.read_csv(ref / "threshold_n.csv")),
             "regime_map": figures.regime_map(pd.read_csv(ref / "regime_cells.csv")),
             "fig_sensitivity": figures.fig_sensitivity(sens)}
    for name, fig in drawn.items():
        assert figures.label_problems(fig) == [], name
    plt.close("all")

"""Rules fig1 ... fig6, fig6_pressure, threshold, fig_fragments, fig_energy, fig3_criterion,
fig_vc_n, fig_sensitivity, fig_breaks, fig_precursors, fig_grain_stress, fig6_regime,
regime_map: draw the figure
(crush.figures), check that every panel is labelled (figures.label_problems) and save it
as png (dpi 150, for the report) and pdf."""

from crush.job_start import start

start(snakemake)

import pandas as pd  # noqa: E402

from crush import figures  # noqa: E402
from crush.analysis import mass_exponents, runs_by_size  # noqa: E402
from crush.io import read_dataset  # noqa: E402
from crush.params import ContactLaw  # noqa: E402

inp, params = snakemake.input, snakemake.params


def shear_runs():
    """The input's shear runs grouped by N and rate, as Fig. 6 takes them."""
    return runs_by_size(read_dataset(path) for path in inp.runs)



#: rule -> how it draws its figure from the rule's inputs and params
DRAW = {
    "fig1": lambda: figures.fig1(read_dataset(inp.run)),
    "fig2": lambda: figures.fig2([read_dataset(path) for path in inp.runs]),
    "fig3": lambda: figures.fig3(pd.read_csv(inp.table), pd.read_csv(inp.thresholds)),
    "fig4": lambda: figures.fig4(pd.read_csv(inp.table),
                                 ContactLaw(**params.physics).restitution(1.0, 1.0)),
    "threshold": lambda: figures.threshold_figure(pd.read_csv(inp.table),
                                                  pd.read_csv(inp.thresholds)),
    "fig5": lambda: figures.fig5(read_dataset(inp.run), params.strains),
    "fig6": lambda: figures.fig6(shear_runs(), params.smooth_strain),
    "fig6_pressure": lambda: figures.fig6(shear_runs(), params.smooth_strain),
    "fig_fragments": lambda: figures.fig_fragments(
        pd.read_csv(inp.table), pd.read_csv(inp.thresholds),
        mass_exponents([read_dataset(path) for path in inp.runs], pd.read_csv(inp.thresholds))),
    "fig3_criterion": lambda: figures.fig3_criterion(pd.read_csv(inp.table),
                                                     pd.read_csv(inp.thresholds)),
    "fig_vc_n": lambda: figures.fig_vc_n(pd.read_csv(inp.table), pd.read_csv(inp.thresholds)),
    "fig_energy": lambda: figures.fig_energy(pd.read_csv(inp.table), params.u, params.k_n),
    "fig6_regime": lambda: figures.fig6_regime([read_dataset(path) for path in inp.runs],
                                               params.smooth_strain, params.F0_n),
    "regime_map": lambda: figures.regime_map(pd.read_csv(inp.cells)),
    "fig_sensitivity": lambda: figures.fig_sensitivity(pd.read_csv(inp.table)),
    "fig_breaks": lambda: figures.fig_breaks([read_dataset(p) for p in inp.collisions],
                                             [read_dataset(p) for p in inp.shear],
                                             params.grains["burst_window"]),
    "fig_precursors": lambda: figures.fig_precursors(
        [read_dataset(p) for p in inp.shear], params.grains["mass_loss"],
        params.grains["window_strain"], params.grains["lags"]),
    "fig_grain_stress": lambda: figures.fig_grain_stress(read_dataset(inp.run),
                                                         params.grains["mass_loss"]),
}

fig = DRAW[snakemake.rule]()
problems = figures.label_problems(fig)
if problems:  # a figure a reader cannot read is not saved
    raise ValueError(f"{snakemake.rule}: " + "; ".join(problems))
fig.savefig(snakemake.output.png, dpi=150)
fig.savefig(snakemake.output.pdf, metadata={"CreationDate": None})
print(f"{snakemake.rule}: wrote {snakemake.output.png} and {snakemake.output.pdf}")

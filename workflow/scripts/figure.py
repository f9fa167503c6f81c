"""Rules fig1 ... fig6 and threshold: draw the figure of the rule (crush.figures) and save
it as png (dpi 150, for the report) and pdf."""

import os
import sys

os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)  # before numba is imported
os.environ["MPLBACKEND"] = "Agg"
sys.stdout = sys.stderr = open(snakemake.log[0], "w", buffering=1)

import pandas as pd  # noqa: E402

from crush import figures  # noqa: E402
from crush.io import read_dataset  # noqa: E402
from crush.params import ContactLaw  # noqa: E402

inp, rule = snakemake.input, snakemake.rule
if rule == "fig1":
    fig = figures.fig1(read_dataset(inp.run))
elif rule == "fig2":
    fig = figures.fig2([read_dataset(path) for path in inp.runs])
elif rule == "fig3":
    fig = figures.fig3(pd.read_csv(inp.table), pd.read_csv(inp.thresholds))
elif rule == "fig4":
    e_n = ContactLaw(**snakemake.params.physics).restitution(1.0, 1.0)
    fig = figures.fig4(pd.read_csv(inp.table), e_n)
elif rule == "threshold":
    fig = figures.threshold_figure(pd.read_csv(inp.table), pd.read_csv(inp.thresholds))
elif rule == "fig5":
    fig = figures.fig5(read_dataset(inp.run), snakemake.params.strains)
elif rule == "fig6":
    by_rate = {}
    for path in inp.runs:
        ds = read_dataset(path)
        by_rate.setdefault(float(ds.attrs["rate_log10"]), []).append(ds)
    fig = figures.fig6(by_rate, snakemake.params.smooth_strain)
else:
    raise ValueError(f"no figure for rule {rule!r}")

fig.savefig(snakemake.output.png, dpi=150)
fig.savefig(snakemake.output.pdf, metadata={"CreationDate": None})
print(f"{rule}: wrote {snakemake.output.png} and {snakemake.output.pdf}")

"""Rules break_table and precursor_table: the catalogue of breaks of every collision and
shear run reduced to a row per run (crush.grain_breaks.break_row: modes, bursts, their power
laws), and the precursors of the grains' failure and first break (crush.grain_breaks: each
quantity's rise over the window before the event, per study, control and rate)."""

from crush.job_start import start

start(snakemake)

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from crush import grain_breaks  # noqa: E402
from crush.io import read_dataset, write_table  # noqa: E402

cfg = snakemake.params.grains
collisions = [read_dataset(path) for path in snakemake.input.collisions]
shear = [read_dataset(path) for path in snakemake.input.shear]

if snakemake.rule == "break_table":
    rows = []
    for ds in collisions:
        rows.append({"study": "collision", "N": int(ds.N),
                     "V": float(ds.V), "b": float(ds.b), "sample": int(ds.attrs["sample"]),
                     "control": "", "rate_log10": np.nan,
                     **grain_breaks.break_row(ds, cfg["burst_window"])})
    for ds in shear:
        rows.append({"study": "shear", "N": int(ds.N), "V": np.nan, "b": np.nan,
                     "sample": int(ds.attrs["sample"]), "control": str(ds.control.values),
                     "rate_log10": float(ds.attrs["rate_log10"]),
                     **grain_breaks.break_row(ds, cfg["burst_window"])})
    units = {"study": "1", "N": "1", "V": "d sqrt(k_n/m)", "b": "D", "sample": "1",
             "control": "1", "rate_log10": "1", **grain_breaks.BREAK_UNITS}
    table = pd.DataFrame(rows)
else:
    frames = []
    groups = [("collision", "", np.nan, collisions, "D/V", cfg["window_D_over_V"])]
    for control in sorted({str(ds.control.values) for ds in shear}):
        for lg in sorted({float(ds.attrs["rate_log10"]) for ds in shear}, reverse=True):
            mine = [ds for ds in shear if str(ds.control.values) == control
                    and float(ds.attrs["rate_log10"]) == lg]
            groups.append(("shear", control, lg, mine, "strain", cfg["window_strain"]))
    for study, control, lg, runs, unit, window in groups:
        lag = np.linspace(-window, 0.0, cfg["lags"])
        for event in ("fail", "first"):
            hist = grain_breaks.aligned_histories(runs, cfg["mass_loss"], lag, unit, event)
            verdicts = grain_breaks.precursor_verdicts(hist)
            if verdicts.empty:
                continue
            frames.append(verdicts.assign(study=study, control=control, rate_log10=lg,
                                          event=event, window=window, lag_unit=unit))
    table = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(
        columns=["quantity", "n_grains", "early", "late", "rise", "rise_err", "precursor",
                 "study", "control", "rate_log10", "event", "window", "lag_unit"])
    table["unit"] = [grain_breaks.PRECURSOR_UNITS[q].replace("lag", unit) for q, unit in
                     zip(table["quantity"], table["lag_unit"])]
    lead = ["study", "control", "rate_log10", "event", "window", "lag_unit", "quantity", "unit"]
    table = table[lead + [c for c in table.columns if c not in lead]]
    units = {"study": "1", "control": "1", "rate_log10": "1", "event": "1",
             "window": "lag_unit", "lag_unit": "1", "quantity": "1", "unit": "1",
             "n_grains": "1", "early": "unit", "late": "unit", "rise": "unit",
             "rise_err": "unit", "precursor": "1"}
write_table(table, snakemake.output.table, snakemake.output.units, units,
            html=snakemake.output.html)
print(f"{snakemake.rule}: {len(table)} rows")

"""Tables and derived numbers of the collision study (tidy pandas tables).

* ``collision_table``: one row per collision run, from the runs' NetCDF files;
* ``seed_means``: mean and standard error over samples per (N, b, V);
* ``threshold``: the breakage threshold V_c per impact parameter, with an uncertainty,
  beside the energy estimate ``V_c ~ u sqrt(4 N_bond/N)`` and the paper's values.

Threshold method: the broken fraction f(V) rises from ~0 to a plateau around V_c. For each
b we fit ``f = f_max / (1 + exp(-(ln V - ln V_c) / w))`` (a logistic in ln V) to every run
by least squares (grid over ln V_c and w, f_max solved exactly for each), so V_c is the
speed of the steepest rise, where f reaches half its plateau. The uncertainty is the
standard deviation of V_c over bootstrap resamples of the samples (seeds).
"""

import numpy as np
import pandas as pd
import xarray as xr

PAPER_VC_SEEN = 1.0e-2  #: threshold seen in the paper's Fig. 3 [d sqrt(k_n/m)]
PAPER_VC_ESTIMATE = 1.3e-2  #: the paper's energy estimate [d sqrt(k_n/m)]

SCALARS = ["N", "V", "b", "n_bond_initial", "n_bond_final", "broken_fraction",
           "bonds_per_disc_initial", "V_n", "e", "e_tilde", "t_contact_start",
           "t_contact_end", "energy_initial", "energy_final", "reached_t_max", "touched"]

#: units of the table columns (also written next to the CSV by the workflow)
UNITS = {"N": "1", "V": "d sqrt(k_n/m)", "b": "D", "sample": "1", "seed_a": "1",
         "seed_b": "1", "n_bond_initial": "1", "n_bond_final": "1", "broken_fraction": "1",
         "bonds_per_disc_initial": "1", "V_n": "d sqrt(k_n/m)", "e": "1", "e_tilde": "1",
         "t_contact_start": "sqrt(m/k_n)", "t_contact_end": "sqrt(m/k_n)",
         "energy_initial": "k_n d^2", "energy_final": "k_n d^2", "reached_t_max": "1",
         "touched": "1"}


def collision_row(ds: xr.Dataset):
    """The scalars of one collision run as a dict (one table row)."""
    row = {k: ds[k].item() for k in SCALARS}
    for k in ("sample", "seed_a", "seed_b"):
        if k in ds.attrs:
            row[k] = int(ds.attrs[k])
    if "sample" not in row and "seed" in ds.attrs:
        row["sample"] = int(ds.attrs["seed"])
    return row


def collision_table(paths):
    """One row per collision run (NetCDF files from ``crush.collision``), sorted by
    N, b, V, sample."""
    rows = []
    for path in paths:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            rows.append(collision_row(ds))
    table = pd.DataFrame(rows)
    first = [c for c in ("N", "b", "V", "sample", "seed_a", "seed_b") if c in table]
    table = table[first + [c for c in table.columns if c not in first]]
    return table.sort_values(first[:4]).reset_index(drop=True)


def seed_means(table, columns=("broken_fraction", "e", "e_tilde", "V_n")):
    """Mean, standard error (``<col>_se``; NaN for one sample) and count per (N, b, V)."""
    g = table.groupby(["N", "b", "V"])
    out = g[list(columns)].mean()
    se = g[list(columns)].sem()
    out = out.join(se.add_suffix("_se")).join(g.size().rename("n_samples"))
    return out.reset_index()


def logistic(lnv, ln_vc, width, f_max):
    return f_max / (1.0 + np.exp(-(lnv - ln_vc) / width))


def fit_threshold(v, f, grid_vc=None, grid_w=None):
    """Least-squares logistic fit in ln V (see module docstring); returns
    ``(V_c, width, f_max)``."""
    lnv = np.log(np.asarray(v, float))
    f = np.asarray(f, float)
    if grid_vc is None:
        grid_vc = np.linspace(lnv.min() - 0.5, lnv.max() + 0.5, 400)
    if grid_w is None:
        grid_w = np.geomspace(0.02, 2.0, 120)
    best = (np.inf, np.nan, np.nan, np.nan)
    for w in grid_w:
        s = 1.0 / (1.0 + np.exp(-(lnv[None, :] - grid_vc[:, None]) / w))  # (vc, run)
        denom = np.sum(s * s, axis=1)
        f_max = np.where(denom > 0, np.sum(s * f[None, :], axis=1) / np.where(denom > 0, denom, 1), 0)
        f_max = np.clip(f_max, 0.0, 1.0)
        cost = np.sum((f[None, :] - f_max[:, None] * s) ** 2, axis=1)
        k = int(np.argmin(cost))
        if cost[k] < best[0]:
            best = (cost[k], grid_vc[k], w, f_max[k])
    return float(np.exp(best[1])), float(best[2]), float(best[3])


def threshold(table, u, n_boot=200, seed=0):
    """V_c per impact parameter b (rows), with bootstrap uncertainty over samples, the
    energy estimate from the measured N_bond/N, and the paper's values."""
    rng = np.random.default_rng(seed)
    rows = []
    for (n, b), grp in table.groupby(["N", "b"]):
        v_c, width, f_max = fit_threshold(grp["V"], grp["broken_fraction"])
        samples = grp["sample"].unique() if "sample" in grp else np.arange(len(grp))
        boot = []
        for _ in range(n_boot if len(samples) > 1 else 0):
            pick = rng.choice(samples, size=len(samples), replace=True)
            sub = pd.concat([grp[grp["sample"] == s] for s in pick])
            boot.append(fit_threshold(sub["V"], sub["broken_fraction"])[0])
        nb = float(grp["bonds_per_disc_initial"].mean())
        rows.append({
            "N": int(n), "b": float(b), "n_samples": len(samples),
            "V_c": v_c, "V_c_err": float(np.std(boot)) if boot else float("nan"),
            "logistic_width": width, "broken_fraction_plateau": f_max,
            "bonds_per_disc": nb, "V_c_energy_estimate": float(u * np.sqrt(4.0 * nb)),
            "V_c_paper_seen": PAPER_VC_SEEN, "V_c_paper_estimate": PAPER_VC_ESTIMATE,
            "method": "logistic fit of broken fraction in ln V; err: bootstrap over samples",
        })
    return pd.DataFrame(rows)


THRESHOLD_UNITS = {"N": "1", "b": "D", "n_samples": "1", "V_c": "d sqrt(k_n/m)",
                   "V_c_err": "d sqrt(k_n/m)", "logistic_width": "1 (in ln V)",
                   "broken_fraction_plateau": "1", "bonds_per_disc": "1",
                   "V_c_energy_estimate": "d sqrt(k_n/m)", "V_c_paper_seen": "d sqrt(k_n/m)",
                   "V_c_paper_estimate": "d sqrt(k_n/m)", "method": "-"}

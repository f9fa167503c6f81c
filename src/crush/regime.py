"""Shear at a set normal stress: the regime study (config section ``regime``;
docs/model.md, section 7b).

Every run of a grid holds the same P_yy at every rate, so that a change between rates is
the rate's alone. Two numbers should govern a run:

* the **inertial number** ``I = gamma_dot D sqrt(rho / P)``, the time a grain takes to
  rearrange under the pressure over the time of the shear (quasi-static for I below
  ~1e-3, inertial above ~0.1); ``I_D`` with D the intact particle's diameter, ``I_k``
  with the diameter of the current mean fragment, ``D_k = D sqrt(<k> / N)`` (a fragment
  of <k> discs at the particle's own packing fraction; ``D_k = D`` while the particles
  are whole);
* the **load number** ``P D / F0_n``, the force a grain takes from the pressure across
  its diameter against the strength of one bond (how hard a grain is pressed against its
  bonds).

Per run (``run_table``) every window of strain of ``windows`` (pairs of (early, late)
windows as fractions of the run's strain) gives the block mean of the shear stress and
its error, and the flatness, late over early; the late window of the first pair gives the
run's tau, mu, P_yy, P, disc fraction, kinetic share, <k> and I; the broken fraction and
<k> are also taken at the end. Per (N, P, rate) over the samples (``cell_table``): the mean
of each with its t interval (``crush.stats``; n samples, the run's own block error for n =
1), and the **rate spread**, the late tau over that of the slowest rate at the same N and
P (1: rate independent).
"""

import numpy as np
import pandas as pd

from .io import require_finite
from .observables import block_mean, window_mean
from .sensitivity import AFTER_WINDOWS, ratio
from .stats import BLOCKS, CONFIDENCE, t_interval, t_quantile

#: the inertial number below which a shear flow is taken to be quasi-static
QUASI_STATIC_I = 1e-3

#: the columns a window pair adds per run: the early and late tau, their errors, flatness
WINDOW_COLUMNS = ("tau_early", "tau_early_err", "tau_late", "tau_late_err", "flatness",
                  "flatness_err")

#: units of the per-run table's columns (reduced units, docs/model.md section 1)
RUN_UNITS = {"N": "1", "M": "1", "P_target": "k_n", "rate_log10": "1",
             "gamma_dot": "sqrt(k_n/m)", "sample": "1", "strain_end": "1", "D": "d",
             "load": "1", "window_early": "1", "window_late": "1", "tau": "k_n",
             "tau_err": "k_n", "mu": "1", "mu_err": "1", "P_yy": "k_n", "P_yy_err": "k_n",
             "P": "k_n", "phi": "1", "kinetic_share": "1", "k_mean": "1", "I_D": "1",
             "I_k": "1", "broken_fraction": "1", "k_mean_end": "1", "k_bonded_end": "1"}

#: units of the per-(N, P, rate) table's columns
CELL_UNITS = {"N": "1", "P_target": "k_n", "rate_log10": "1", "n_samples": "1",
              "load": "1", "confidence": "1", "rate_spread": "1", "rate_spread_ci": "1",
              "slowest_rate_log10": "1"}

#: the quantities a cell reports as a mean with its interval (``<name>`` and
#: ``<name>_ci``, the half width of the interval)
CELL_MEANS = ("tau", "mu", "P_yy", "phi", "kinetic_share", "k_mean", "I_D", "I_k",
              "broken_fraction", "k_bonded_end")


def window_columns(k):
    """The per-run columns of window pair ``k`` (0: the table's flatness)."""
    return [c if k == 0 else f"{c}_{k}" for c in WINDOW_COLUMNS]


for _k in range(AFTER_WINDOWS):
    RUN_UNITS.update(dict(zip(window_columns(_k), ("k_n", "k_n", "k_n", "k_n", "1", "1"))))
    CELL_UNITS.update({f"flatness{'' if _k == 0 else f'_{_k}'}": "1",
                       f"flatness{'' if _k == 0 else f'_{_k}'}_ci": "1"})
for _name in CELL_MEANS:
    CELL_UNITS.update({_name: RUN_UNITS[_name], f"{_name}_ci": RUN_UNITS[_name]})
UNITS = {**RUN_UNITS, **CELL_UNITS}


def load_number(P, D, F0_n):
    """``P D / F0_n`` [1]: P [k_n], D [d], F0_n [k_n d]."""
    return P * D / F0_n


def fragment_diameter(D, k_mean, N):
    """Diameter [d] of a fragment of ``k_mean`` discs of a particle of N discs and
    diameter D [d], at the particle's packing fraction: ``D sqrt(k_mean / N)``."""
    return D * np.sqrt(np.asarray(k_mean, dtype=np.float64) / N)


def disc_fraction(ds):
    """Area fraction of the discs over the run [1]: the end's ``phi`` carried back by the
    box height (the box's width is fixed)."""
    return float(ds.phi) * float(ds.L_y[-1]) / ds.L_y.values


#: the series of a run that its row reads (each must be finite, ``io.require_finite``)
RUN_SERIES = ("strain", "shear_stress", "P", "P_yy", "L_y", "k_mean", "k_bonded",
              "kinetic_energy", "n_bond")


def run_row(ds, windows, F0_n):
    """One run of the regime study (a dataset of ``crush.shear.run_shear``, whole or as
    the store's series) as a dict: module docstring. ``windows``: ``[[early, late],
    ...]``, each a (lo, hi) pair of fractions of the run's strain; ``F0_n`` [k_n d]."""
    if str(ds.control.values) != "pressure":
        raise ValueError("regime.run_row: the run is not pressure-controlled (a regime "
                         "run holds a set P_yy)")
    require_finite(ds, RUN_SERIES)
    end = float(ds.strain[-1])
    N, D = int(ds.N), float(ds.D_particle)
    P_target = float(ds.P_target)
    row = {"N": N, "M": int(ds.n_particles), "P_target": P_target,
           "rate_log10": float(ds.attrs["rate_log10"]), "gamma_dot": float(ds.gamma_dot),
           "sample": int(ds.attrs["sample"]), "strain_end": end, "D": D,
           "load": load_number(P_target, D, F0_n)}
    for k, (early, late) in enumerate(windows):
        e = window_mean(ds, "shear_stress", early[0] * end, early[1] * end)
        l_ = window_mean(ds, "shear_stress", late[0] * end, late[1] * end)
        row.update(zip(window_columns(k), (*e, *l_, *ratio(l_, e))))
        if k == 0:
            row["window_early"] = f"{early[0] * end:.3g}-{early[1] * end:.3g}"
            row["window_late"] = f"{late[0] * end:.3g}-{late[1] * end:.3g}"
            lo, hi = late[0] * end, late[1] * end
    s = ds.strain.values
    late = (s >= lo) & (s <= hi)
    tau, tau_err = row["tau_late"], row["tau_late_err"]
    P, P_err = block_mean(ds.P.values[late])
    P_yy, P_yy_err = block_mean(ds.P_yy.values[late])
    mu, mu_err = ratio((tau, tau_err), (P, P_err))
    area = float(ds.L) * ds.L_y.values[late]
    k_mean = float(np.mean(ds.k_mean.values[late]))
    rho = float(ds.rho_particle)
    n0 = int(ds.n_bond[0])
    row.update({"tau": tau, "tau_err": tau_err, "mu": mu, "mu_err": mu_err,
                "P_yy": P_yy, "P_yy_err": P_yy_err, "P": P,
                "phi": float(np.mean(disc_fraction(ds)[late])),
                "kinetic_share": float(np.mean(ds.kinetic_energy.values[late]
                                               / (ds.P.values[late] * area))),
                "k_mean": k_mean,
                "I_D": float(ds.gamma_dot) * D * np.sqrt(rho / P) if P > 0 else np.nan,
                "I_k": (float(ds.gamma_dot) * float(fragment_diameter(D, k_mean, N))
                        * np.sqrt(rho / P)) if P > 0 else np.nan,
                "broken_fraction": (n0 - int(ds.n_bond[-1])) / n0,
                "k_mean_end": float(ds.k_mean[-1]), "k_bonded_end": float(ds.k_bonded[-1])})
    return row


def run_table(datasets, windows, F0_n):
    """``run_row`` of every run, sorted by N, P, rate (fastest first) and sample."""
    rows = [run_row(ds, windows, F0_n) for ds in datasets]
    if not rows:
        raise ValueError("regime.run_table: no runs")
    table = pd.DataFrame(rows)
    return table.sort_values(["N", "P_target", "rate_log10", "sample"],
                             ascending=[True, True, False, True]).reset_index(drop=True)


def _mean_ci(values, errors):
    """Mean over samples with the half width of its t interval; for one sample its own
    block error times the t quantile of the block means' BLOCKS - 1 degrees of freedom."""
    mean, half, n = t_interval(values)
    if n == 1:
        half = t_quantile(BLOCKS - 1) * float(errors[0]) if errors is not None else np.nan
    return mean, half


def cell_table(runs, n_windows=1):
    """Per (N, P, rate) of a ``run_table``: n, the load number, every ``CELL_MEANS``
    quantity and the flatness of each of ``n_windows`` window pairs as the mean over the
    samples with the half width of its ``CONFIDENCE`` t interval (``<name>_ci``), and the
    rate spread against the slowest rate of the same N and P (the ratio of the mean late
    shear stresses, its interval from the two intervals combined as independent)."""
    rows = []
    for (n, p, lg), g in runs.groupby(["N", "P_target", "rate_log10"], sort=True):
        row = {"N": int(n), "P_target": float(p), "rate_log10": float(lg),
               "n_samples": len(g), "load": float(g["load"].iloc[0]),
               "confidence": CONFIDENCE}
        for name in CELL_MEANS:
            err = g.get(f"{name}_err")
            row[name], row[f"{name}_ci"] = _mean_ci(g[name].values,
                                                   None if err is None else err.values)
        for k in range(n_windows):
            flat, flat_err = window_columns(k)[4:]
            row[flat], row[f"{flat}_ci"] = _mean_ci(g[flat].values, g[flat_err].values)
        rows.append(row)
    cells = pd.DataFrame(rows)
    spread, spread_ci, slowest = [], [], []
    for _, row in cells.iterrows():
        same = cells[(cells.N == row.N) & (cells.P_target == row.P_target)]
        ref = same.loc[same.rate_log10.idxmin()]
        r, r_ci = ratio((row.tau, row.tau_ci), (ref.tau, ref.tau_ci))
        spread.append(r)
        spread_ci.append(r_ci if row.rate_log10 != ref.rate_log10 else 0.0)
        slowest.append(float(ref.rate_log10))
    cells["rate_spread"], cells["rate_spread_ci"] = spread, spread_ci
    cells["slowest_rate_log10"] = slowest
    return cells.sort_values(["N", "P_target", "rate_log10"],
                             ascending=[True, True, False]).reset_index(drop=True)

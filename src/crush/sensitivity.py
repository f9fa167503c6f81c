"""How much each choice the paper leaves open moves its two findings (docs/model.md,
section 8): the collision threshold of Fig. 3 and the flat, rate-independent shear stress
of Fig. 6.

A variant is the project's configuration with a few keys changed (config section
``sensitivity.variants``: physics, packing, collision or shear keys, the schema's own, and
``control``, what the shear holds: volume or pressure, by default the first of
shear.controls), run on the same seeds as the default. Per variant:

* **collisions** (when the variant touches physics, packing or collision keys, and the
  default): V_c with its error, the largest local slope d ln f / d ln V with its error
  and the slope ratio above/below V_c (the sharpness of the rise), from
  ``crush.analysis.threshold`` over the variant's speed grid at b = sensitivity.b;
* **shear** (when the variant touches physics, packing or shear keys, and the default):
  for every rate the mean shear stress tau over the last third of the strain and over
  strain 0.2-1, with block errors averaged over the samples; the **flatness**, their ratio
  (1 for a stress that stays where it was at strain 1, as the paper reports; < 1 for a
  stress that falls); the **rate spread**, tau of the fastest over tau of the slowest rate
  over the last third (1: rate independent); the broken fraction of the slowest rate
  at the end; and the normal stress P_yy over the last third at both ends of the rates
  (under pressure control, how closely the box held its target).
"""


import numpy as np
import pandas as pd

from .analysis import collision_table, runs_by_rate, threshold
from .observables import sample_mean, window_mean
from .plan import EARLY_STRAIN, MIN_FLATNESS_STRAIN

UNITS = {"variant": "1", "changes": "1", "N_collision": "1", "n_collision_runs": "1",
         "V_c": "d sqrt(k_n/m)", "V_c_err": "d sqrt(k_n/m)", "break_detected": "1",
         "max_local_slope": "1", "max_local_slope_err": "1", "slope_ratio": "1",
         "slope_ratio_err": "1", "N_shear": "1", "control": "1", "strain_end": "1",
         "n_shear_samples": "1", "rate_fast_log10": "1", "rate_slow_log10": "1",
         "flatness_fast": "1", "flatness_fast_err": "1",
         "flatness_slow": "1", "flatness_slow_err": "1", "rate_spread": "1",
         "rate_spread_err": "1", "broken_fraction_slow": "1", "tau_late_fast": "k_n",
         "tau_late_slow": "k_n", "mu_late_slow": "1", "P_yy_late_fast": "k_n",
         "P_yy_late_slow": "k_n"}


def describe(overrides):
    """The variant's changes as ``section.key = value`` text ("-" for the default)."""
    parts = [f"control = {keys}" if sec == "control" else
             "; ".join(f"{sec}.{k} = {v}" for k, v in keys.items())
             for sec, keys in overrides.items()]
    return "; ".join(parts) or "-"


def ratio(a, b):
    """a/b of two (value, error) pairs, errors propagated to first order."""
    r = a[0] / b[0]
    return r, abs(r) * float(np.hypot(a[1] / a[0], b[1] / b[0]))


def stress_windows(runs_by_rate):
    """The shear stress of one set of shear runs ``{log10 rate: [datasets]}`` in the
    early window (``EARLY_STRAIN``) and over the last third of the strain that every run
    reaches, per rate: ``(strain_end, {log10 rate: {tau_early, tau_late, flatness,
    P_late, P_yy_late, broken_fraction}})``, each a (value, error) pair over the samples
    (``observables.sample_mean``; the broken fraction at the end, a plain mean); the
    flatness is tau_late / tau_early."""
    strain_end = min(float(ds.strain[-1]) for runs in runs_by_rate.values() for ds in runs)
    if strain_end < MIN_FLATNESS_STRAIN:
        raise ValueError(f"the shear runs end at strain {strain_end:g}: the flatness needs "
                         f"a last third beyond strain {EARLY_STRAIN[1]:g}")
    late = (2.0 * strain_end / 3.0, strain_end)
    out = {}
    for lg, runs in sorted(runs_by_rate.items()):
        def mean(name, window):
            return sample_mean([window_mean(ds, name, *window) for ds in runs])

        early, tau = mean("shear_stress", EARLY_STRAIN), mean("shear_stress", late)
        out[lg] = {"tau_early": early, "tau_late": tau, "flatness": ratio(tau, early),
                   "P_late": mean("P", late), "P_yy_late": mean("P_yy", late),
                   "broken_fraction": float(np.mean(
                       [1.0 - float(ds.n_bond[-1]) / float(ds.n_bond[0]) for ds in runs]))}
    return strain_end, out


def shear_summary(runs_by_rate):
    """Flatness per rate, rate spread and the slowest rate's breakage (module docstring)
    of one variant's shear runs ``{log10 rate: [datasets]}``."""
    strain_end, per = stress_windows(runs_by_rate)
    out = {"strain_end": strain_end}
    for lg, w in per.items():
        out[lg] = w["flatness"]
    rates = sorted(per)
    slow, fast = rates[0], rates[-1]
    out["rate_spread"] = ratio(per[fast]["tau_late"], per[slow]["tau_late"])
    out["tau_late_fast"], out["tau_late_slow"] = per[fast]["tau_late"][0], per[slow]["tau_late"][0]
    # mu of the means (a sample's P can be ~0)
    out["mu_late_slow"] = per[slow]["tau_late"][0] / per[slow]["P_late"][0]
    for name, lg in (("fast", fast), ("slow", slow)):  # the controlled stress, held or not
        out[f"P_yy_late_{name}"] = per[lg]["P_yy_late"][0]
    out["broken_fraction_slow"] = per[slow]["broken_fraction"]
    out["n_samples"] = min(len(runs) for runs in runs_by_rate.values())
    out["control"] = str(runs_by_rate[slow][0].control.values)
    out["N"] = int(runs_by_rate[slow][0].N)
    out["fast"], out["slow"] = fast, slow
    return out


#: units of the flatness table's columns
FLATNESS_UNITS = {"N": "1", "control": "1", "rate_log10": "1", "n_samples": "1",
                  "strain_end": "1", "tau_early": "k_n", "tau_early_err": "k_n",
                  "tau_late": "k_n", "tau_late_err": "k_n", "flatness": "1",
                  "flatness_err": "1", "tau_late_over_slowest": "1",
                  "tau_late_over_slowest_err": "1", "P_late": "k_n", "P_late_err": "k_n",
                  "mu_late": "1", "broken_fraction": "1"}
#: the flatness table's columns without windows after the transient
FLATNESS_BASE = list(FLATNESS_UNITS)
#: window pairs after the transient that the flatness and regime tables carry (the
#: schema's most for regime.flatness_windows)
AFTER_WINDOWS = 4
for _k in range(AFTER_WINDOWS):
    FLATNESS_UNITS.update({f"window_after_{_k}": "1", f"flatness_after_{_k}": "1",
                           f"flatness_after_{_k}_err": "1"})


def flatness_table(runs, windows=()):
    """Fig. 6's finding with its error, one row per (N, control, rate) of the shear runs
    ``runs`` (datasets): the shear stress early (strain 0.2-1) and over the last third,
    their ratio (the flatness: 1 for the paper's flat stress), the late stress over that
    of the slowest rate at the same N and control (1: rate independent), P and mu = tau/P
    of the late means, and the mean broken fraction at the end; errors over the samples
    (``observables.sample_mean``: their scatter, or their own block errors if larger).
    ``windows``: (early, late) strain windows as fractions of the group's strain (the
    regime study's, ``regime.flatness_windows``), whose flatness after the start's
    transient is added per pair k (``flatness_after_<k>``, its error and its
    ``window_after_<k>``; up to ``AFTER_WINDOWS`` pairs)."""
    groups = {}
    for ds in runs:
        groups.setdefault((int(ds.N), str(ds.control.values)), []).append(ds)
    rows = []
    for (n, control), group in sorted(groups.items()):
        by_rate = runs_by_rate(group)
        strain_end, per = stress_windows(by_rate)
        slowest = per[min(per)]["tau_late"]
        for lg in sorted(per, reverse=True):
            w = per[lg]
            spread = ratio(w["tau_late"], slowest)
            row = {
                "N": n, "control": control, "rate_log10": lg, "n_samples": len(by_rate[lg]),
                "strain_end": strain_end, "tau_early": w["tau_early"][0],
                "tau_early_err": w["tau_early"][1], "tau_late": w["tau_late"][0],
                "tau_late_err": w["tau_late"][1], "flatness": w["flatness"][0],
                "flatness_err": w["flatness"][1], "tau_late_over_slowest": spread[0],
                "tau_late_over_slowest_err": spread[1], "P_late": w["P_late"][0],
                "P_late_err": w["P_late"][1], "mu_late": w["tau_late"][0] / w["P_late"][0],
                "broken_fraction": w["broken_fraction"]}
            for k, (early, late) in enumerate(list(windows)[:AFTER_WINDOWS]):
                def mean(window):
                    lo, hi = window[0] * strain_end, window[1] * strain_end
                    return sample_mean([window_mean(ds, "shear_stress", lo, hi)
                                        for ds in by_rate[lg]])
                flat = ratio(mean(late), mean(early))
                row.update({f"window_after_{k}": f"{early[0] * strain_end:.3g}-"
                            f"{early[1] * strain_end:.3g} against {late[0] * strain_end:.3g}-"
                            f"{late[1] * strain_end:.3g}",
                            f"flatness_after_{k}": flat[0], f"flatness_after_{k}_err": flat[1]})
            rows.append(row)
    after = [f"{c}_{k}" if c == "window_after" else c.replace("_k", f"_{k}")
             for k in range(min(len(windows), AFTER_WINDOWS))
             for c in ("window_after", "flatness_after_k", "flatness_after_k_err")]
    return pd.DataFrame(rows, columns=[*FLATNESS_BASE, *after])


def variant_row(name, overrides, collision_paths, shear_runs, u):
    """One row of the sensitivity table (``UNITS``); NaN where the variant does not reach
    an experiment."""
    row = {k: float("nan") for k in UNITS}
    row.update(variant=name, changes=describe(overrides), N_collision=0,
               n_collision_runs=len(collision_paths), break_detected=0, N_shear=0,
               control="", n_shear_samples=0)
    if collision_paths:
        th = threshold(collision_table(collision_paths), u).iloc[0]
        row.update(N_collision=int(th.N), V_c=float(th.V_c), V_c_err=float(th.V_c_err),
                   break_detected=int(th.break_detected),
                   max_local_slope=float(th.max_local_slope),
                   max_local_slope_err=float(th.max_local_slope_err),
                   slope_ratio=float(th.slope_ratio), slope_ratio_err=float(th.slope_ratio_err))
    if shear_runs:
        sh = shear_summary(shear_runs)
        row.update(N_shear=sh["N"], control=sh["control"], strain_end=sh["strain_end"],
                   n_shear_samples=sh["n_samples"], rate_fast_log10=sh["fast"],
                   rate_slow_log10=sh["slow"],
                   flatness_fast=sh[sh["fast"]][0], flatness_fast_err=sh[sh["fast"]][1],
                   flatness_slow=sh[sh["slow"]][0], flatness_slow_err=sh[sh["slow"]][1],
                   rate_spread=sh["rate_spread"][0], rate_spread_err=sh["rate_spread"][1],
                   broken_fraction_slow=sh["broken_fraction_slow"],
                   tau_late_fast=sh["tau_late_fast"], tau_late_slow=sh["tau_late_slow"],
                   mu_late_slow=sh["mu_late_slow"], P_yy_late_fast=sh["P_yy_late_fast"],
                   P_yy_late_slow=sh["P_yy_late_slow"])
    return row


def sensitivity_table(rows):
    """The table of ``variant_row``s, the default first, columns in ``UNITS`` order."""
    table = pd.DataFrame(rows)[list(UNITS)]
    order = np.argsort(table["variant"].ne("default").to_numpy(), kind="stable")
    return table.iloc[order].reset_index(drop=True)

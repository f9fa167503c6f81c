"""Inside the grains: how bonds break (modes, bursts) and whether a grain warns before it
crushes (precursors), from a run's catalogue of breaks and its series of piece stresses.

Definitions (``docs/model.md``, "Inside the grains"):

- a **burst** is a run of breaks each within ``window`` of the one before (``bursts``); its
  size is its number of breaks, and the wait is the quiet time before the next one;
- a **power law** ``p(s) ~ s^-alpha`` for s >= s_min is fitted by maximum likelihood
  (Clauset, Shalizi & Newman, SIAM Rev. 51, 661, 2009: s_min the value that minimises the
  Kolmogorov-Smirnov distance between the data above it and the fit) and compared with
  an exponential tail above the same s_min by their log-likelihood ratio R and its
  significance p (Vuong's test): a power law "holds" where R > 0 with p < 0.1, fails
  where R < 0 with p < 0.1, and is undecided otherwise, or where fewer than
  ``MIN_TAIL`` values lie above s_min or they span less than a decade;
- a grain **fails** when its largest piece first holds less than ``1 - mass_loss`` of its
  mass; its **first break** is the first break of a bond of it in the catalogue;
- a **precursor** is a quantity whose mean over the grains rises between the start and the
  end of the window before failure by more than three standard errors of the difference.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .observables import break_modes, bursts

#: fewest values above s_min for a power-law fit to be judged at all
MIN_TAIL = 50
#: significance of the log-likelihood ratio for a verdict
VERDICT_P = 0.1


def _ks_discrete(tail, alpha, s_min):
    """KS distance between the discrete values ``tail`` >= s_min and the discrete power law
    of exponent ``alpha`` above s_min (continuous approximation of the CDF)."""
    s = np.sort(tail)
    u = np.unique(s)  # compare P(S <= u) at each value, ties counted together
    emp = np.searchsorted(s, u, side="right") / s.size
    model = 1.0 - ((u + 0.5) / (s_min - 0.5)) ** (1.0 - alpha)
    return float(np.max(np.abs(emp - model)))


def _alpha(tail, s_min, discrete):
    """Maximum-likelihood exponent of a power law above ``s_min``."""
    base = (s_min - 0.5) if discrete else s_min
    return 1.0 + tail.size / float(np.sum(np.log(tail / base)))


def _ks_continuous(tail, alpha, x_min):
    x = np.sort(tail)
    emp = np.arange(1, x.size + 1) / x.size
    model = 1.0 - (x / x_min) ** (1.0 - alpha)
    return float(np.max(np.abs(emp - model)))


def _vuong(tail, alpha, x_min, discrete):
    """Log-likelihood ratio R (power law over exponential above ``x_min``, per value
    summed) and its two-sided significance p."""
    base = (x_min - 0.5) if discrete else x_min
    log_pl = np.log(alpha - 1.0) - np.log(base) - alpha * np.log(tail / base)
    shift = tail - x_min
    lam = 1.0 / max(float(np.mean(shift)), 1e-300)
    log_exp = np.log(lam) - lam * shift
    diff = log_pl - log_exp
    R = float(np.sum(diff))
    sd = float(np.std(diff))
    if sd == 0.0:
        return R, 1.0
    z = R / (sd * math.sqrt(tail.size))
    return R, math.erfc(abs(z) / math.sqrt(2.0))


def power_law(values, discrete):
    """The power-law fit of ``values`` (burst sizes if ``discrete``, else waits), as a dict:
    ``alpha`` [1], ``s_min`` (same unit as the values), ``n_tail``, ``ks`` (KS distance),
    ``R``, ``p`` and ``verdict`` ("holds", "fails", "undecided", or "too few" where fewer
    than ``MIN_TAIL`` values lie above every candidate s_min, or the tail spans less than
    a decade). NaN where there is no fit."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v) & (v > 0)]
    out = {"alpha": np.nan, "s_min": np.nan, "n_tail": 0, "ks": np.nan, "R": np.nan,
           "p": np.nan, "verdict": "too few"}
    best = None
    for s_min in np.unique(v):
        tail = v[v >= s_min]
        if tail.size < MIN_TAIL:
            break
        if tail.max() < 10.0 * s_min:
            continue
        alpha = _alpha(tail, s_min, discrete)
        ks = (_ks_discrete(tail, alpha, s_min) if discrete
              else _ks_continuous(tail, alpha, s_min))
        if best is None or ks < best[0]:
            best = (ks, s_min, alpha, tail)
    if best is None:
        return out
    ks, s_min, alpha, tail = best
    R, p = _vuong(tail, alpha, s_min, discrete)
    verdict = "undecided"
    if p < VERDICT_P:
        verdict = "holds" if R > 0 else "fails"
    out.update(alpha=float(alpha), s_min=float(s_min), n_tail=int(tail.size), ks=ks, R=R,
               p=p, verdict=verdict)
    return out


def break_row(ds, window):
    """The catalogue of one run reduced to a row: breaks, the share broken mainly in
    tension (-F_n/F0_n >= |F_t|/F0_t), the median stretch at breaking of the tensile and
    of the shear breaks, bursts at ``window`` [sqrt(m/k_n)] and their power laws."""
    normal = ds["break_normal"].values
    tangential = ds["break_tangential"].values
    times = ds["break_time"].values
    tensile = normal >= tangential  # mainly tensile (observables.break_modes)
    sizes, waits = bursts(times, window)
    fit_s, fit_w = power_law(sizes, True), power_law(waits, False)
    return {"n_breaks": int(times.size),
            "tension_share": break_modes(normal, tangential)[1],
            "stretch_tensile": float(np.median(ds["break_stretch"].values[tensile]))
            if tensile.any() else np.nan,
            "stretch_shear": float(np.median(ds["break_stretch"].values[~tensile]))
            if (~tensile).any() else np.nan,
            "burst_window": float(window), "n_bursts": int(sizes.size),
            "burst_max": int(sizes.max()) if sizes.size else 0,
            "burst_mean": float(sizes.mean()) if sizes.size else np.nan,
            **{f"burst_{k}": v for k, v in fit_s.items()},
            **{f"wait_{k}": v for k, v in fit_w.items()}}


#: units of ``break_row``'s columns
BREAK_UNITS = {"n_breaks": "1", "tension_share": "1", "stretch_tensile": "d",
               "stretch_shear": "d", "burst_window": "sqrt(m/k_n)", "n_bursts": "1",
               "burst_max": "1", "burst_mean": "1", "burst_alpha": "1", "burst_s_min": "1",
               "burst_n_tail": "1", "burst_ks": "1", "burst_R": "1", "burst_p": "1",
               "burst_verdict": "1", "wait_alpha": "1", "wait_s_min": "sqrt(m/k_n)",
               "wait_n_tail": "1", "wait_ks": "1", "wait_R": "1", "wait_p": "1",
               "wait_verdict": "1"}


def failure_times(ds, mass_loss):
    """For each particle of a run: the time [sqrt(m/k_n)] of its first break (NaN if none)
    and of its failure, the first sample at which its largest piece holds less than
    ``1 - mass_loss`` of its mass (NaN if it never does)."""
    frac = ds["piece_fraction"].values  # (t, body_id)
    t = ds["t"].values
    n = frac.shape[1]
    fail = np.full(n, np.nan)
    for k in range(n):
        below = np.flatnonzero(frac[:, k] < 1.0 - mass_loss)
        if below.size:
            fail[k] = t[below[0]]
    first = np.full(n, np.nan)
    body, bt = ds["break_body"].values, ds["break_time"].values
    for k in range(n):
        mine = bt[body == k]
        if mine.size:
            first[k] = mine.min()
    return first, fail


#: the quantities followed up to failure: series name, what it is
PRECURSOR_QUANTITIES = (("piece_P", "pressure of the grain"),
                        ("piece_tau", "largest shear stress of the grain"),
                        ("piece_load", "largest eq. 1 load of its bonds"))
#: their units, and the break rate's (breaks of the grain per unit of lag)
PRECURSOR_UNITS = {"piece_P": "k_n", "piece_tau": "k_n", "piece_load": "1",
                   "break_rate": "1/lag"}


def aligned_histories(runs, mass_loss, lag, unit, event="fail"):
    """Each grain's series before its failure (``event="fail"``) or its first break
    (``"first"``), aligned on that moment: a DataFrame with one row per (run, grain, lag)
    for the ``lag`` grid (<= 0, in ``unit`` of each run: "strain" for a shear run, the
    rate times time, or "D/V" for a collision, V t / D), the ``PRECURSOR_QUANTITIES``
    interpolated to it, and the grain's breaks per unit lag in each lag bin, counting the
    breaks strictly before the event. Grains whose event comes before the window has
    passed contribute only the lags they have."""
    rows = []
    lag = np.asarray(lag, dtype=float)
    step = float(np.diff(lag).mean()) if lag.size > 1 else 1.0
    edges = np.concatenate([lag - 0.5 * step, [lag[-1] + 0.5 * step]])
    for r, ds in enumerate(runs):
        scale = _lag_scale(ds, unit)
        t = ds["t"].values
        first, fail = failure_times(ds, mass_loss)
        when = fail if event == "fail" else first
        for k in np.flatnonzero(np.isfinite(when)):
            at = (t - when[k]) * scale
            mine = ds["break_body"].values == k
            before = (ds["break_time"].values[mine] - when[k]) * scale
            # breaks strictly before the event: the first break is not its own precursor
            rate = np.histogram(before[before < 0], bins=edges)[0] / step
            known = (lag >= at.min()) & (lag <= at.max())
            row = {"run": r, "grain": int(k), "lag": lag, "known": known,
                   "break_rate": np.where(known, rate, np.nan)}
            for name, _ in PRECURSOR_QUANTITIES:
                row[name] = np.where(known, np.interp(lag, at, ds[name].values[:, k]), np.nan)
            rows.append(pd.DataFrame({key: val for key, val in row.items()
                                      if key not in ("run", "grain")})
                        .assign(run=r, grain=int(k)))
    if not rows:
        return pd.DataFrame(columns=["run", "grain", "lag", "known", "break_rate",
                                     *(n for n, _ in PRECURSOR_QUANTITIES)])
    return pd.concat(rows, ignore_index=True)


def _lag_scale(ds, unit):
    """What turns a run's time [sqrt(m/k_n)] into the lag unit."""
    if unit == "strain":
        return float(ds["gamma_dot"])
    if unit == "D/V":
        return float(ds["V"]) / float(ds["D"])
    raise ValueError(f"lag unit {unit!r}: strain or D/V")


def precursor_means(histories):
    """Mean over the grains of each quantity at each lag, with its standard error and the
    number of grains: a DataFrame indexed by lag."""
    names = [n for n, _ in PRECURSOR_QUANTITIES] + ["break_rate"]
    out = {}
    for lag, grp in histories.groupby("lag"):
        row = {}
        for n in names:
            v = grp[n].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            row[n] = v.mean() if v.size else np.nan
            row[f"{n}_err"] = v.std(ddof=1) / np.sqrt(v.size) if v.size > 1 else np.nan
        row["n_grains"] = int(grp["known"].sum())
        out[lag] = row
    return pd.DataFrame.from_dict(out, orient="index").rename_axis("lag")


def precursor_verdicts(histories, share=0.2):
    """For each quantity: its mean over the grains in the first and in the last ``share``
    of the window before the event, per grain first (so each grain counts once), the rise
    and its standard error, and whether it is a precursor (a rise beyond three errors)."""
    lags = np.sort(histories["lag"].unique())
    if lags.size < 2:
        return pd.DataFrame()
    span = lags[-1] - lags[0]
    early = histories["lag"] <= lags[0] + share * span
    late = histories["lag"] >= lags[-1] - share * span
    rows = []
    for n in [q for q, _ in PRECURSOR_QUANTITIES] + ["break_rate"]:
        per = histories.assign(early=early, late=late)
        a = per[per.early].groupby(["run", "grain"])[n].mean()
        b = per[per.late].groupby(["run", "grain"])[n].mean()
        both = pd.concat([a.rename("early"), b.rename("late")], axis=1).dropna()
        if len(both) < 2:
            rows.append({"quantity": n, "n_grains": len(both), "early": np.nan,
                         "late": np.nan, "rise": np.nan, "rise_err": np.nan,
                         "precursor": False})
            continue
        d = both["late"] - both["early"]
        err = float(d.std(ddof=1) / np.sqrt(len(d)))
        rows.append({"quantity": n, "n_grains": len(both), "early": float(both.early.mean()),
                     "late": float(both.late.mean()), "rise": float(d.mean()),
                     "rise_err": err, "precursor": bool(d.mean() > 3.0 * err)})
    return pd.DataFrame(rows)

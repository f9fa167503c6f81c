"""Tables and derived numbers of the collision and shear studies (tidy pandas tables).

* ``collision_table``: one row per collision run, from the runs' NetCDF files;
* ``seed_means``: mean and standard error over samples per (N, b, V);
* ``threshold``: the breakage threshold V_c per impact parameter, with an uncertainty,
  beside the energy estimate ``V_c ~ u sqrt(4 N_bond/N)`` and the paper's values, and the
  fragmentation speed V_f, where the second moment M2 of the fragment masses (largest
  left out) peaks (``fragment_peak``);
* ``mass_distribution``, ``fit_mass_exponent``, ``mass_exponents``: the fragment-mass
  distribution above V_f and the exponent tau of ``n(m) ~ m^-tau``;
* ``threshold_n``, ``rise_width``: V_c and V_f against N, and how wide the rise of the
  broken fraction is (the speeds at 10 % and 90 % of its change);
* ``energy_estimate``: the paper's bond energy ``U_bonds = k_n u^2 d^2 N_bond``;
* ``shear_table``: one row per shear run; ``shear_means``: time series averaged over
  samples per rate (Fig. 6).

Threshold method: below the threshold the broken fraction grows like the kinetic energy,
f ~ V^2 (each broken bond costs about the same energy), above it much more slowly as the
particles run out of bonds to break. For each b we fit a broken power law to every run
with f > 0, continuous at V_c: ``ln f = c + a (ln V - ln V_c)`` below V_c and
``c + a' (ln V - ln V_c)`` above (least squares; V_c on a grid, c, a, a' solved exactly for
each), so V_c is the crossover speed where the growth of f slows down. A logistic fit in
ln V (the first method tried) puts V_c at the midpoint of a plateau that a N = 500 particle
does not reach within V <= 0.08, so its V_c followed the top of the V grid; the crossover does
not. The uncertainty is the standard deviation of V_c over bootstrap resamples of the
samples (seeds).
"""

import numpy as np
import pandas as pd
import xarray as xr

from .observables import block_mean, largest_piece_by_body
from .params import disc_mass

PAPER_VC_SEEN = 1.0e-2  #: threshold seen in the paper's Fig. 3 [d sqrt(k_n/m)]
PAPER_VC_ESTIMATE = 1.3e-2  #: the paper's energy estimate [d sqrt(k_n/m)]
MIN_SPEEDS = 4  #: speeds with broken bonds that the threshold fit needs

#: the channels of a collision's energy budget, as shares of the initial energy at the end
SHARES = ["share_kinetic_com", "share_kinetic_internal", "share_elastic",
          "share_dissipated_normal", "share_dissipated_tangential",
          "share_dissipated_sliding", "share_released_by_breaks"]
FRAGMENTS = ["n_fragments", "largest_fraction", "second_fraction", "M2", "shattering"]
SCALARS = ["N", "V", "b", "n_bond_initial", "n_bond_final", "broken_fraction",
           "bonds_per_disc_initial", "V_n", "e", "e_tilde", "t_contact_start",
           "t_contact_end", "energy_initial", "energy_final", "reached_t_max", "touched",
           "in_contact_at_end", *FRAGMENTS, *SHARES, "energy_closing_error"]

#: units of the table columns (also written next to the CSV by the workflow)
UNITS = {"N": "1", "V": "d sqrt(k_n/m)", "b": "D", "sample": "1", "seed_a": "1",
         "seed_b": "1", "n_bond_initial": "1", "n_bond_final": "1", "broken_fraction": "1",
         "bonds_per_disc_initial": "1", "V_n": "d sqrt(k_n/m)", "e": "1", "e_tilde": "1",
         "t_contact_start": "sqrt(m/k_n)", "t_contact_end": "sqrt(m/k_n)",
         "energy_initial": "k_n d^2", "energy_final": "k_n d^2", "reached_t_max": "1",
         "touched": "1", "in_contact_at_end": "1",
         **{k: "1" for k in FRAGMENTS + SHARES}, "energy_closing_error": "1"}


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


def energy_estimate(n_bond, u, k_n=1.0):
    """The paper's estimate of the energy the bonds hold, ``U_bonds = k_n u^2 d^2
    N_bond`` [k_n d^2] (d = 1): a bond breaks at a stretch of about u d."""
    return k_n * u * u * np.asarray(n_bond, dtype=np.float64)


#: the two readings of eq. 1 by ``ContactLaw.spring_only``
READINGS = {False: "total forces", True: "spring forces"}


def reading_name(spring_only):
    """Name of the reading of eq. 1 (``READINGS``): on the total forces (the paper's) or on
    the spring forces alone."""
    return READINGS[bool(spring_only)]


def seed_means(table, columns=("broken_fraction", "e", "e_tilde", "V_n")):
    """Mean, standard error (``<col>_se``; NaN for one sample) and number of defined
    values (``<col>_count``) of each column per (N, b, V), over the runs where it is
    defined (NaN values, e.g. e of a run still in contact at its end, are left out), and
    the number of runs ``n_samples``."""
    g = table.groupby(["N", "b", "V"])
    cols = list(columns)
    out = g[cols].mean().join(g[cols].sem().add_suffix("_se"))
    out = out.join(g[cols].count().add_suffix("_count")).join(g.size().rename("n_samples"))
    return out.reset_index()


def broken_power_law(lnv, ln_vc, c, a_low, a_high):
    """``ln f`` of the broken power law (see module docstring) at ``lnv = ln V``."""
    x = lnv - ln_vc
    return c + np.where(x < 0, a_low * x, a_high * x)


def fit_threshold(v, f, n_grid=400):
    """Least-squares broken power law in (ln V, ln f) over the runs with f > 0; returns
    ``(V_c, a_low, a_high, c)``. The crossover is searched between the second-lowest and
    second-highest speeds so that each branch has data."""
    v, f = np.asarray(v, float), np.asarray(f, float)
    keep = f > 0
    lnv, lnf = np.log(v[keep]), np.log(f[keep])
    speeds = np.unique(lnv)
    if speeds.size < MIN_SPEEDS:
        raise ValueError(f"the threshold fit needs runs at {MIN_SPEEDS} or more speeds "
                         "with f > 0")
    best = (np.inf, np.nan, np.nan, np.nan, np.nan)
    for ln_vc in np.linspace(speeds[1], speeds[-2], n_grid):
        x = lnv - ln_vc
        design = np.column_stack([np.ones_like(x), np.minimum(x, 0.0), np.maximum(x, 0.0)])
        coef, *_ = np.linalg.lstsq(design, lnf, rcond=None)
        cost = float(np.sum((design @ coef - lnf) ** 2))
        if cost < best[0]:
            best = (cost, ln_vc, coef[1], coef[2], coef[0])
    return float(np.exp(best[1])), float(best[2]), float(best[3]), float(best[4])


def fragment_peak(v, m2):
    """The fragmentation speed V_f: where the sample mean of ``M2`` (the second moment of
    the fragment masses without the largest) peaks against ``v``; refined by the parabola
    in ln V through the highest mean and its two neighbours when it is not at the end of
    the grid (then the grid point itself). NaN if M2 is zero everywhere."""
    means = pd.Series(np.asarray(m2, float)).groupby(np.asarray(v, float)).mean()
    if not (means > 0).any():
        return float("nan")
    lnv, y = np.log(means.index.values), means.values
    k = int(np.argmax(y))
    if 0 < k < y.size - 1:
        a, b, _ = np.polyfit(lnv[k - 1:k + 2], y[k - 1:k + 2], 2)
        if a < 0:
            return float(np.exp(np.clip(-b / (2 * a), lnv[k - 1], lnv[k + 1])))
    return float(np.exp(lnv[k]))


def threshold(table, u, n_boot=200, seed=0):
    """V_c per impact parameter b (rows), with bootstrap uncertainty over samples, the
    fragmentation speed V_f (``fragment_peak``) with its bootstrap uncertainty, the energy
    estimate from the measured N_bond/N, and the paper's values. Each (N, b) draws its
    resamples from its own generator seeded with ``seed``, so that its errors depend on its
    runs alone, not on which other groups share the table."""
    rows = []
    for (n, b), grp in table.groupby(["N", "b"]):
        rng = np.random.default_rng(seed)
        samples = grp["sample"].unique() if "sample" in grp else np.arange(len(grp))
        nb = float(grp["bonds_per_disc_initial"].mean())
        n_speeds = grp.loc[grp["broken_fraction"] > 0, "V"].nunique()
        fit = n_speeds >= MIN_SPEEDS
        boots = [pd.concat([grp[grp["sample"] == s]
                            for s in rng.choice(samples, size=len(samples), replace=True)])
                 for _ in range(n_boot if len(samples) > 1 else 0)]

        def spread(values):
            return float(np.std(values)) if values else float("nan")

        v_f = fragment_peak(grp["V"], grp["M2"]) if "M2" in grp else float("nan")
        row = {"N": int(n), "b": float(b), "n_samples": len(samples)}
        if fit:
            v_c, a_low, a_high, c = fit_threshold(grp["V"], grp["broken_fraction"])
            row.update(V_c=v_c,
                       V_c_err=spread([fit_threshold(x["V"], x["broken_fraction"])[0]
                                       for x in boots]),
                       slope_below=a_low, slope_above=a_high,
                       broken_fraction_at_V_c=float(np.exp(c)))
        else:
            # too few speeds for the fit: say so in the table rather than guess
            row.update(V_c=np.nan, V_c_err=np.nan, slope_below=np.nan, slope_above=np.nan,
                       broken_fraction_at_V_c=np.nan)
        vf_boot = [fragment_peak(x["V"], x["M2"]) for x in boots] if "M2" in grp else []
        row.update(V_f=v_f, V_f_err=spread([x for x in vf_boot if np.isfinite(x)]),
                   bonds_per_disc=nb, V_c_energy_estimate=float(u * np.sqrt(4.0 * nb)),
                   V_c_paper_seen=PAPER_VC_SEEN, V_c_paper_estimate=PAPER_VC_ESTIMATE)
        row["method"] = ("crossover of a broken power law fitted to ln f vs ln V; V_f: peak "
                         "of the mean M2; err: bootstrap over samples" if fit else
                         f"V_c not fitted: {n_speeds} speeds with f > 0, the broken power "
                         f"law needs {MIN_SPEEDS}; V_f: peak of the mean M2")
        rows.append(row)
    return pd.DataFrame(rows)


def mass_distribution(runs):
    """Pooled fragment-mass distribution of collision runs (datasets of one N): the
    fragments in each mass bin, each body's largest left out, summed over the runs, as a
    DataFrame of ``m_lower, m_upper, m`` (geometric bin centre) [m], ``count`` and the
    density ``n = count / (runs * 2 bodies * bin width)`` [1/m]."""
    if not runs:
        raise ValueError("mass_distribution: no runs")
    n_bins = min(ds.sizes["mass_bin"] for ds in runs)
    lower = runs[0].mass_bin_lower.values[:n_bins]
    upper = runs[0].mass_bin_upper.values[:n_bins]
    count = np.sum([ds.fragments_in_bin.values[:n_bins] for ds in runs], axis=0)
    return pd.DataFrame({"m_lower": lower, "m_upper": upper, "m": np.sqrt(lower * upper),
                         "count": count,
                         "n": count / (2 * len(runs) * (upper - lower))})


#: smallest fragment mass [m] of the power-law fit: two small discs (below it the
#: bidisperse single discs, masses 1 and 1.96, make the distribution lumpy)
EXPONENT_M_MIN = 2.0


def exponent_bins(dist, m_min=EXPONENT_M_MIN):
    """The bins of ``dist`` (``mass_distribution``) that the power-law fit uses: from
    ``m_min`` [m] up (the bin edge 10^0.3 counts as 2), with at least one fragment."""
    return dist[(dist["m_lower"] >= m_min * 0.99) & (dist["count"] > 0)]


def fit_mass_exponent(dist, m_min=EXPONENT_M_MIN):
    """Exponent tau of ``n(m) ~ m^-tau`` and its standard error: weighted least squares of
    ln n on ln m over the bins from ``m_min`` [m] with at least one fragment (weights
    count, Poisson errors of ln n), the error from the fit's covariance scaled by the
    reduced chi^2 when it exceeds 1. Returns ``(tau, tau_err, bins used)``; NaN with
    fewer than 3 bins."""
    use = exponent_bins(dist, m_min)
    if len(use) < 3:
        return float("nan"), float("nan"), len(use)
    x, y, w = np.log(use["m"].values), np.log(use["n"].values), use["count"].values
    design = np.column_stack([np.ones_like(x), x])
    cov = np.linalg.inv(design.T @ (design * w[:, None]))
    coef = cov @ design.T @ (w * y)
    chi2 = float(np.sum(w * (y - design @ coef) ** 2)) / max(1, len(use) - 2)
    return float(-coef[1]), float(np.sqrt(cov[1, 1] * max(1.0, chi2))), len(use)


def rise_width(v, f, lo=0.1, hi=0.9):
    """Where the mean broken fraction ``f`` against ``v`` rises: the speeds at which it
    first reaches ``lo`` and ``hi`` of its change from the slowest to the fastest speed
    (linear in ln V between grid points), as ``(V_lo, V_hi)``; NaN where it does not."""
    means = pd.Series(np.asarray(f, float)).groupby(np.asarray(v, float)).mean()
    lnv, y = np.log(means.index.values), means.values
    out = []
    for level in (lo, hi):
        target = y[0] + level * (y[-1] - y[0])
        above = np.flatnonzero(y >= target) if y[-1] > y[0] else np.array([], int)
        k = int(above[0]) if above.size else -1
        if k < 0:
            out.append(float("nan"))
        elif k == 0:
            out.append(float(np.exp(lnv[0])))
        else:
            w = (target - y[k - 1]) / (y[k] - y[k - 1])
            out.append(float(np.exp(lnv[k - 1] + w * (lnv[k] - lnv[k - 1]))))
    return tuple(out)


def threshold_n(table, u, b=0.0):
    """The threshold against N at impact parameter ``b``: ``threshold`` per N plus the
    rise of the broken fraction, ``V_10`` and ``V_90`` (``rise_width``) and their ratio."""
    sub = table[np.isclose(table["b"], b)]
    out = threshold(sub, u)
    widths = {int(n): rise_width(g["V"], g["broken_fraction"]) for n, g in sub.groupby("N")}
    out["V_10"] = [widths[int(n)][0] for n in out["N"]]
    out["V_90"] = [widths[int(n)][1] for n in out["N"]]
    out["rise_ratio"] = out["V_90"] / out["V_10"]
    return out


def mass_exponents(runs, thresholds):
    """Per impact parameter: the pooled fragment-mass distribution of the runs faster than
    V_f (``mass_distribution``) and its exponent (``fit_mass_exponent``). ``runs``:
    collision datasets; returns a dict ``b -> (dist, tau, tau_err, V_f, n_runs)``, with
    ``dist`` None where no run is faster than V_f."""
    out = {}
    for _, row in thresholds.iterrows():
        b, v_f = float(row["b"]), float(row["V_f"])
        above = [ds for ds in runs if np.isclose(float(ds.b), b) and int(ds.N) == row["N"]
                 and np.isfinite(v_f) and float(ds.V) > v_f]
        if not above:
            out[b] = (None, float("nan"), float("nan"), v_f, 0)
            continue
        dist = mass_distribution(above)
        tau, tau_err, _ = fit_mass_exponent(dist)
        out[b] = (dist, tau, tau_err, v_f, len(above))
    return out


def add_mass_exponents(thresholds, runs):
    """``thresholds`` with the columns ``tau``, ``tau_err`` (fragment-mass exponent above
    V_f, ``mass_exponents``) and ``tau_runs`` (runs pooled)."""
    found = mass_exponents(runs, thresholds)
    out = thresholds.copy()
    out["tau"] = [found[float(b)][1] for b in out["b"]]
    out["tau_err"] = [found[float(b)][2] for b in out["b"]]
    out["tau_runs"] = [found[float(b)][4] for b in out["b"]]
    return out


THRESHOLD_UNITS = {"N": "1", "b": "D", "n_samples": "1", "V_c": "d sqrt(k_n/m)",
                   "V_c_err": "d sqrt(k_n/m)", "V_f": "d sqrt(k_n/m)",
                   "V_f_err": "d sqrt(k_n/m)", "slope_below": "1", "slope_above": "1",
                   "broken_fraction_at_V_c": "1", "bonds_per_disc": "1",
                   "V_c_energy_estimate": "d sqrt(k_n/m)", "V_c_paper_seen": "d sqrt(k_n/m)",
                   "V_c_paper_estimate": "d sqrt(k_n/m)", "method": "-", "tau": "1",
                   "tau_err": "1", "tau_runs": "1", "V_10": "d sqrt(k_n/m)",
                   "V_90": "d sqrt(k_n/m)", "rise_ratio": "1"}


#: units of the shear table's columns
SHEAR_UNITS = {"N": "1", "M": "1", "rate_log10": "1", "gamma_dot": "sqrt(k_n/m)",
               "sample": "1", "L": "d", "phi_M": "1", "P_settled": "k_n",
               "bonds_initial": "1", "n_bond_start": "1", "n_bond_end": "1",
               "broken_fraction": "1", "k_mean_start": "1", "k_mean_end": "1",
               "k_mass_start": "1", "k_mass_end": "1", "strain_end": "1",
               "shear_stress": "k_n", "shear_stress_err": "k_n", "P": "k_n",
               "P_err": "k_n", "pieces_strain": "1", "whole_particles": "1",
               "largest_piece_min": "1", "largest_piece_median": "1",
               "largest_piece_max": "1"}

#: a sheared particle counts as whole while its largest piece keeps this share of its mass
WHOLE_FRACTION = 0.9


def shear_row(ds: xr.Dataset):
    """The scalars of one shear run (``crush.shear.run_shear``) as a dict. Stress means
    are over the second half of the run in strain; shear stress = -P_xy (P compression
    positive). How each particle broke is read from the last snapshot (at strain
    ``pieces_strain``): the mass fraction of its largest piece (``largest_piece_*``: the
    least, the median and the most over the particles) and the number of particles whose
    largest piece keeps at least ``WHOLE_FRACTION`` of their mass (``whole_particles``)."""
    late = ds.strain.values >= 0.5 * float(ds.strain[-1])
    largest = largest_piece_by_body(ds.fragment.values[-1].astype(np.int64),
                                    disc_mass(ds.diameter.values), ds.body.values)
    tau, tau_err = block_mean(-ds.P_xy.values[late])
    p, p_err = block_mean(ds.P.values[late])
    n0, n1 = int(ds.n_bond[0]), int(ds.n_bond[-1])
    return {"N": int(ds.N), "M": int(ds.n_particles), "rate_log10": float(ds.attrs["rate_log10"]),
            "gamma_dot": float(ds.gamma_dot), "sample": int(ds.attrs["sample"]),
            "L": float(ds.L), "phi_M": float(ds.phi_M), "P_settled": float(ds.P_settled),
            "bonds_initial": int(ds.bonds_initial), "n_bond_start": n0, "n_bond_end": n1,
            "broken_fraction": (n0 - n1) / n0, "k_mean_start": float(ds.k_mean[0]),
            "k_mean_end": float(ds.k_mean[-1]), "k_mass_start": float(ds.k_mass[0]),
            "k_mass_end": float(ds.k_mass[-1]), "strain_end": float(ds.strain[-1]),
            "shear_stress": tau, "shear_stress_err": tau_err, "P": p, "P_err": p_err,
            "pieces_strain": float(ds.snapshot_strain[-1]),
            "whole_particles": int(np.count_nonzero(largest >= WHOLE_FRACTION)),
            "largest_piece_min": float(largest.min()),
            "largest_piece_median": float(np.median(largest)),
            "largest_piece_max": float(largest.max())}


def shear_table(paths):
    """One row per shear run, sorted by N, rate (fastest first), sample."""
    rows = []
    for path in paths:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            rows.append(shear_row(ds))
    table = pd.DataFrame(rows)
    return table.sort_values(["N", "rate_log10", "sample"],
                             ascending=[True, False, True]).reset_index(drop=True)


def running_mean(x, width):
    """Centred running mean over ``width`` samples (odd; shrinking at the ends)."""
    x = np.asarray(x, dtype=np.float64)
    half = max(0, int(width) // 2)
    c = np.concatenate([[0.0], np.cumsum(x)])
    lo = np.maximum(np.arange(x.size) - half, 0)
    hi = np.minimum(np.arange(x.size) + half + 1, x.size)
    return (c[hi] - c[lo]) / (hi - lo)


def shear_means(runs, smooth_strain=0.0):
    """Mean over the samples of one rate: a DataFrame of strain, shear stress -P_xy
    (running mean over ``smooth_strain`` of strain, after the sample mean), <k> and
    mass-weighted <k>, with ``n_samples``. The runs share their sampling grid; a longer
    run is cut to the shortest."""
    n = min(ds.sizes["t"] for ds in runs)
    strain = runs[0].strain.values[:n]
    for ds in runs[1:]:
        if not np.allclose(ds.strain.values[:n], strain, rtol=1e-12, atol=1e-15):
            raise ValueError("shear_means: runs sampled at different strains")

    def mean(name, sign=1.0):
        return sign * np.mean([ds[name].values[:n] for ds in runs], axis=0)

    step = float(strain[1] - strain[0]) if n > 1 else 1.0
    tau = mean("P_xy", -1.0)
    return pd.DataFrame({"strain": strain,
                         "shear_stress": running_mean(tau, round(smooth_strain / step) | 1),
                         "shear_stress_raw": tau, "k_mean": mean("k_mean"),
                         "k_mass": mean("k_mass"), "n_samples": len(runs)})

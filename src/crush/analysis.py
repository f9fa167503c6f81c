"""Tables and derived numbers of the collision and shear studies (tidy pandas tables).

* ``collision_table``: one row per collision run, from the runs' NetCDF files;
* ``seed_means``: mean and standard error over samples per (N, b, V);
* ``threshold``: the breakage threshold V_c per (N, b) with its error, a test of whether
  the broken fraction bends at all, the steepness of its rise, the energy estimate
  ``V_c ~ u sqrt(4 N_bond/N)`` and the paper's values, and the fragmentation speed V_f,
  where the second moment M2 of the fragment masses (largest left out) peaks
  (``fragment_peak``), or the bound the grid puts on it;
* ``mass_distribution``, ``fit_mass_exponent``, ``mass_exponents``: the fragment-mass
  distribution above V_f and the exponent tau of ``n(m) ~ m^-tau``;
* ``threshold_n``: V_c and V_f against N;
* ``energy_estimate``: the paper's bond energy ``U_bonds = k_n u^2 d^2 N_bond``;
* ``shear_table``: one row per shear run; ``shear_means``: time series averaged over
  samples per rate (Fig. 6).

Threshold method: below the threshold the broken fraction grows like the kinetic energy,
f ~ V^2 (each broken bond costs about the same energy), above it much more slowly as the
particles run out of bonds to break. For each (N, b) we fit a broken power law to every run
with f > 0, continuous at V_c: ``ln f = c + a (ln V - ln V_c)`` below V_c and
``c + a' (ln V - ln V_c)`` above (least squares; V_c on a grid, c, a, a' solved exactly for
each), each branch holding at least three speeds, so V_c is the crossover speed where the
growth of f slows down. A logistic fit in ln V (the first method tried) puts V_c at the
midpoint of a plateau that a N = 500 particle does not reach within V <= 0.08, so its V_c
followed the top of the V grid; the crossover does not. A crossover is reported only where
the break is real: the broken law must beat both a single power law and a smooth
curvature (a quadratic in ln V, one parameter fewer than the broken law), F-statistic
against each one's residual-bootstrap null (``break_test``, p < 0.05 for both): a bend
that a smooth curve describes as well is not a threshold. A crossover on the edge of its
search range (the third speed from either end) is a bound, not a value, and has no
symmetric error (``V_c_text``: ``<= 0.008``). Its error adds in quadrature (in ln V)
the jackknife over speeds (how much V_c hangs on the grid) and the bootstrap over samples.
The steepness of the rise is the largest local slope ``d ln f / d ln V`` between
neighbouring speeds of the sample means (``max_local_slope``; over the speeds that every
sample has run, so that no slope compares one pair's mean with another's), which a step
raises on any grid, and the ratio
of the two branches' slopes, each with its error.
"""

import numpy as np
import pandas as pd
import xarray as xr

from .io import read_dataset, require_finite
from .observables import T_MAX, block_mean, break_modes, largest_piece_by_body
from .params import D_SMALL, SIZE_RATIO, disc_mass
from .stats import CONFIDENCE, edge_bound, t_interval, t_quantile

#: the mean constituent mass of the factory's particles [m]: half small discs (mass m),
#: half large (1.4^2 m)
MEAN_DISC_MASS = float(np.mean(disc_mass(np.array([D_SMALL, SIZE_RATIO * D_SMALL]))))

PAPER_VC_SEEN = 1.0e-2  #: threshold seen in the paper's Fig. 3 [d sqrt(k_n/m)]
PAPER_VC_ESTIMATE = 1.3e-2  #: the paper's energy estimate [d sqrt(k_n/m)]
#: speeds on each branch of the broken power law: two points fix any line, so a branch
#: of two says nothing about the bend; three at least test it
BRANCH_SPEEDS = 3
#: speeds with broken bonds that the threshold fit needs (the crossover may sit on one)
MIN_SPEEDS = 2 * BRANCH_SPEEDS - 1
#: a break is detected when a single power law is rejected at this p-value
BREAK_P = 0.05
#: draws of the single power law for the break test's p-value
BREAK_NULL_DRAWS = 400

#: the channels of a collision's energy budget, as shares of the initial energy at the end
SHARES = ["share_kinetic_com", "share_kinetic_internal", "share_elastic",
          "share_dissipated_normal", "share_dissipated_tangential",
          "share_dissipated_sliding", "share_released_by_breaks"]
FRAGMENTS = ["n_fragments", "largest_fraction", "second_fraction", "M2", "shattering"]
SCALARS = ["N", "V", "b", "dt", "n_bond_initial", "n_bond_final", "broken_fraction",
           "bonds_per_disc_initial", "V_n", "e", "e_tilde", "t_contact_start",
           "t_contact_end", "end_reason", "end_window", "energy_initial", "energy_final",
           "reached_t_max", "touched", "in_contact_at_end", *FRAGMENTS, *SHARES,
           "energy_closing_error"]

#: units of the table columns (also written next to the CSV by the workflow)
UNITS = {"N": "1", "V": "d sqrt(k_n/m)", "b": "D", "dt": "sqrt(m/k_n)", "sample": "1",
         "seed_a": "1", "seed_b": "1", "n_bond_initial": "1", "n_bond_final": "1",
         "broken_fraction": "1",
         "bonds_per_disc_initial": "1", "V_n": "d sqrt(k_n/m)", "e": "1", "e_tilde": "1",
         "t_contact_start": "sqrt(m/k_n)", "t_contact_end": "sqrt(m/k_n)",
         "end_reason": "-", "end_window": "sqrt(m/k_n)",
         "energy_initial": "k_n d^2", "energy_final": "k_n d^2", "reached_t_max": "1",
         "touched": "1", "in_contact_at_end": "1",
         **{k: "1" for k in FRAGMENTS + SHARES}, "energy_closing_error": "1",
         "tension_share": "1"}


def tension_share(ds: xr.Dataset):
    """The share of a run's broken bonds that broke mainly in tension
    (``observables.break_modes``; NaN without a break log or without breaks)."""
    if "break_normal" not in ds:
        return float("nan")
    return break_modes(ds.break_normal.values, ds.break_tangential.values)[1]


def collision_row(ds: xr.Dataset):
    """The scalars of one collision run as a dict (one table row), with the share of its
    breaks that were mainly tensile (``tension_share``)."""
    require_finite(ds, SCALARS)
    row = {k: ds[k].item() for k in SCALARS}
    row["tension_share"] = tension_share(ds)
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
        rows.append(collision_row(read_dataset(path)))
    table = pd.DataFrame(rows)
    first = [c for c in ("N", "b", "V", "sample", "seed_a", "seed_b") if c in table]
    table = table[first + [c for c in table.columns if c not in first]]
    return table.sort_values(first[:4]).reset_index(drop=True)


def energy_estimate(n_bond, u, k_n=1.0):
    """The paper's estimate of the energy the bonds of one particle hold, ``U_bonds = k_n
    u^2 d^2 N_bond`` [k_n d^2] (d = 1; ``n_bond`` the particle's bonds): a bond breaks at a
    stretch of about u d."""
    return k_n * u * u * np.asarray(n_bond, dtype=np.float64)


def threshold_estimate(bonds_per_disc, u, disc_mass_m=1.0):
    """The speed [d sqrt(k_n/m)] at which the initial kinetic energy of two equal particles,
    ``M V^2 / 4`` (reduced mass M/2), equals one particle's bond energy ``k_n u^2 N_bond``
    (``energy_estimate``): ``V_c = u sqrt(4 (N_bond/N) / m_disc)`` with ``M = N m_disc``.
    The paper takes ``m_disc = m`` (M ~ N m); the factory's discs weigh
    ``MEAN_DISC_MASS`` = 1.48 m on average, which lowers it by a factor 1.22."""
    return u * np.sqrt(4.0 * np.asarray(bonds_per_disc, float) / disc_mass_m)


#: the two readings of eq. 1 by ``ContactLaw.spring_only``
READINGS = {False: "total forces", True: "spring forces"}


def reading_name(spring_only):
    """Name of the reading of eq. 1 (``READINGS``): on the total forces (the paper's) or on
    the spring forces alone."""
    return READINGS[bool(spring_only)]


def seed_means(table, columns=("broken_fraction", "e", "e_tilde", "V_n")):
    """Mean, standard error (``<col>_se``; NaN for one sample), the half width of its
    ``crush.stats.CONFIDENCE`` t interval for the number of values (``<col>_ci``; NaN for
    one) and that number (``<col>_count``) of each column per (N, b, V), over the runs
    where it is defined (NaN values, e.g. e of a run still in contact at its end, are left
    out), and the number of runs ``n_samples``."""
    g = table.groupby(["N", "b", "V"])
    cols = list(columns)
    out = g[cols].mean().join(g[cols].sem().add_suffix("_se"))
    out = out.join(g[cols].count().add_suffix("_count")).join(g.size().rename("n_samples"))
    for c in cols:
        t = out[f"{c}_count"].map(lambda n: t_quantile(n - 1) if n > 1 else np.nan)
        out[f"{c}_ci"] = t * out[f"{c}_se"]
    return out.reset_index()


#: how a collision ended, as Fig. 4 and the restitution table class its runs: the bodies
#: flew apart (separated), came to rest on each other (settled: stuck, e is the closing
#: speed the settling rule leaves, not a rebound), or neither by t_max (no e)
END_CLASSES = ("separated", "settled", "t_max")

#: units of the restitution table's columns
RESTITUTION_UNITS = {"N": "1", "b": "D", "V": "d sqrt(k_n/m)", "end_class": "-",
                     "n_runs": "1", "V_n": "d sqrt(k_n/m)", "e": "1", "e_ci": "1",
                     "e_min": "1", "e_max": "1", "e_tilde": "1", "e_tilde_ci": "1",
                     "e_tilde_min": "1", "e_tilde_max": "1", "confidence": "1"}


def restitution_table(table):
    """Fig. 4's numbers, one row per (N, b, V) and end class (``END_CLASSES``): the runs
    of that class, their mean V_n, e and e~ with the half widths of their t intervals
    (NaN for one run) and their least and largest values; a class is never averaged with
    another, and runs that reached t_max have no e."""
    rows = []
    for (n, b, v, end), g in table.groupby(["N", "b", "V", "end_reason"]):
        if end not in END_CLASSES:
            raise ValueError(f"restitution_table: end reason {end!r} is not one of "
                             f"{END_CLASSES}")
        row = {"N": int(n), "b": float(b), "V": float(v), "end_class": end,
               "n_runs": len(g), "V_n": float(g["V_n"].mean()), "confidence": CONFIDENCE}
        for c in ("e", "e_tilde"):
            x = g[c].dropna().values
            mean, half, _ = t_interval(x) if x.size else (np.nan, np.nan, 0)
            row.update({c: mean, f"{c}_ci": half,
                        f"{c}_min": float(x.min()) if x.size else np.nan,
                        f"{c}_max": float(x.max()) if x.size else np.nan})
        rows.append(row)
    out = pd.DataFrame(rows, columns=list(RESTITUTION_UNITS))
    order = {c: k for k, c in enumerate(END_CLASSES)}
    return out.sort_values(["N", "b", "V", "end_class"],
                           key=lambda c: c.map(order) if c.name == "end_class" else c
                           ).reset_index(drop=True)


#: units of the paired comparison of impact parameters (``b_pairs``)
B_PAIRS_UNITS = {"N": "1", "b": "D", "b_ref": "D", "V": "d sqrt(k_n/m)",
                 "compare": "-", "n_pairs": "1", "ratio": "1", "ratio_low": "1",
                 "ratio_high": "1", "ln_ratio": "1", "ln_ratio_ci": "1",
                 "ratio_min": "1", "ratio_max": "1", "confidence": "1"}


def _ln_f_at(v, f, at):
    """ln f of one sample's curve (speeds ``v``, broken fractions ``f``, all > 0)
    interpolated linearly in (ln V, ln f) at the speeds ``at``; NaN outside its speeds."""
    order = np.argsort(v)
    lnv, lnf = np.log(np.asarray(v, float)[order]), np.log(np.asarray(f, float)[order])
    x = np.log(np.asarray(at, float))
    return np.where((x >= lnv[0]) & (x <= lnv[-1]), np.interp(x, lnv, lnf), np.nan)


def b_pairs(table, b_ref=0.0):
    """The broken fraction at each impact parameter b against ``b_ref``, paired by sample
    (the same two particles collide at every b and V, so the particles' own strength
    cancels in each pair's ratio): per (N, b, V) and ``compare`` ``V`` (both at the same
    speed V) or ``V_n`` (the b run's normal speed V_n against the b_ref curve of the same
    sample interpolated there in (ln V, ln f); pairs outside that curve's speeds left
    out), the mean of the pairs' ln(f_b / f_ref) with the half width of its t interval,
    the ratio exp(mean) with its interval, and the least and largest pair ratio; and per
    (N, b, compare) over every speed (V NaN): each pair's mean ln ratio over the speeds,
    then its t interval over the pairs. Runs with f = 0 have no ratio and are left out
    (``n_pairs`` counts the rest)."""
    rows = []
    for n, grid in table.groupby("N"):
        ref = grid[np.isclose(grid["b"], b_ref) & (grid["broken_fraction"] > 0)]
        curves = {s: g for s, g in ref.groupby("sample")}
        pairs = []
        for (b, v), g in grid[~np.isclose(grid["b"], b_ref)].groupby(["b", "V"]):
            g = g[(g["broken_fraction"] > 0) & g["sample"].isin(list(curves))]
            for compare in ("V", "V_n"):
                for _, run in g.iterrows():
                    c = curves[run["sample"]]
                    at = run["V"] if compare == "V" else run["V_n"]
                    ln_ref = float(_ln_f_at(c["V"].values, c["broken_fraction"].values,
                                            [at])[0])
                    if np.isfinite(ln_ref):
                        pairs.append((b, compare, v, run["sample"],
                                      np.log(run["broken_fraction"]) - ln_ref))
        pairs = pd.DataFrame(pairs, columns=["b", "compare", "V", "sample", "ln_r"])
        # per (b, compare, V), and over every speed: each pair's mean over the speeds,
        # then over the pairs (V NaN)
        per_v = [(b, c, v, g["ln_r"].values)
                 for (b, c, v), g in pairs.groupby(["b", "compare", "V"])]
        per_all = [(b, c, np.nan, g.groupby("sample")["ln_r"].mean().values)
                   for (b, c), g in pairs.groupby(["b", "compare"])]
        for b, compare, v, ln_r in per_v + per_all:
            mean, half, k = t_interval(ln_r)
            rows.append({"N": int(n), "b": float(b), "b_ref": float(b_ref), "V": float(v),
                         "compare": compare, "n_pairs": k, "ratio": float(np.exp(mean)),
                         "ratio_low": float(np.exp(mean - half)),
                         "ratio_high": float(np.exp(mean + half)),
                         "ln_ratio": mean, "ln_ratio_ci": half,
                         "ratio_min": float(np.exp(min(ln_r))),
                         "ratio_max": float(np.exp(max(ln_r))), "confidence": CONFIDENCE})
    return pd.DataFrame(rows, columns=list(B_PAIRS_UNITS))


def broken_power_law(lnv, ln_vc, c, a_low, a_high):
    """``ln f`` of the broken power law (see module docstring) at ``lnv = ln V``."""
    x = lnv - ln_vc
    return c + np.where(x < 0, a_low * x, a_high * x)


def _break_grid(speeds, n_grid):
    """Crossovers ln V_c searched by the fit: from the third-lowest to the third-highest
    speed, so that each branch holds at least ``BRANCH_SPEEDS`` speeds."""
    return np.linspace(speeds[BRANCH_SPEEDS - 1], speeds[-BRANCH_SPEEDS], n_grid)


def _offsets(sample, n):
    """One column per sample (1 on its runs): each pair of particles its own intercept;
    a single column of ones without samples."""
    if sample is None:
        return np.ones((n, 1))
    _, index = np.unique(np.asarray(sample), return_inverse=True)
    return np.eye(index.max() + 1)[index]


def _fit_batch(lnv, lnf, grid, offsets):
    """Least squares of the broken power law for every crossover of ``grid`` and every
    row of ``lnf`` (shape (B, n)), with the intercept columns ``offsets`` (n, S): ``(cost,
    coef)`` of the best crossover per row, ``cost`` (B,) the residual sum of squares,
    ``coef`` (B, 3 + S) = ln V_c, a_low, a_high, the S intercepts."""
    x = lnv[None, :] - grid[:, None]  # (G, n)
    design = np.concatenate([np.minimum(x, 0.0)[..., None], np.maximum(x, 0.0)[..., None],
                             np.broadcast_to(offsets, x.shape + offsets.shape[1:])], axis=2)
    gram = np.einsum("gni,gnj->gij", design, design)  # (G, 2 + S, 2 + S)
    rhs = np.einsum("gni,bn->bgi", design, lnf)  # (B, G, 2 + S)
    coef = np.linalg.solve(gram[None], rhs[..., None])[..., 0]
    cost = np.sum(lnf**2, axis=1)[:, None] - np.sum(coef * rhs, axis=2)  # (B, G)
    best = np.argmin(cost, axis=1)
    rows = np.arange(lnf.shape[0])
    return cost[rows, best], np.column_stack([grid[best], coef[rows, best]])


def _positive(v, f, sample=None):
    v, f = np.asarray(v, float), np.asarray(f, float)
    keep = f > 0
    speeds = np.unique(v[keep])
    if speeds.size < MIN_SPEEDS:
        raise ValueError(f"the threshold fit needs runs at {MIN_SPEEDS} or more speeds "
                         f"with f > 0 ({BRANCH_SPEEDS} on each branch), got {speeds.size}")
    offsets = _offsets(None if sample is None else np.asarray(sample)[keep], keep.sum())
    return np.log(v[keep]), np.log(f[keep]), np.log(speeds), offsets


def fit_threshold(v, f, sample=None, n_grid=400):
    """Least-squares broken power law in (ln V, ln f) over the runs with f > 0; returns
    ``(V_c, a_low, a_high, c)``, ``c`` the mean over samples of ``ln f(V_c)``. With
    ``sample`` (the sample of each run) each sample has its own intercept: a pair of
    particles that breaks more at every speed shifts its curve, not the shape the fit
    reads. The crossover is searched so that each branch holds at least
    ``BRANCH_SPEEDS`` speeds (``MIN_SPEEDS`` speeds with f > 0 in all)."""
    lnv, lnf, speeds, offsets = _positive(v, f, sample)
    _, coef = _fit_batch(lnv, lnf[None], _break_grid(speeds, n_grid), offsets)
    ln_vc, a_low, a_high = coef[0, :3]
    return float(np.exp(ln_vc)), float(a_low), float(a_high), float(np.mean(coef[0, 3:]))


#: the smooth laws a break must beat (``break_test``): a single power law, and a smooth
#: curvature, a quadratic in ln V (one parameter fewer than the broken law, so that what
#: passes is a bend sharper than any smooth one, not curvature alone)
NULL_LAWS = ("power", "quadratic")


def _null_design(lnv, offsets, law):
    """The smooth law's design matrix: each sample's intercept and ``ln V`` (``power``),
    and ``(ln V)^2`` (``quadratic``)."""
    if law not in NULL_LAWS:
        raise ValueError(f"break_test: null law {law!r} is not one of {NULL_LAWS}")
    columns = [lnv] + ([lnv**2] if law == "quadratic" else [])
    return np.column_stack(columns + [offsets])


def break_test(v, f, sample=None, n_null=BREAK_NULL_DRAWS, n_grid=200, seed=0,
               null="power"):
    """Is there a break? The broken power law (``fit_threshold``: S intercepts for S
    samples, two slopes and V_c, S + 3 parameters) against a smooth law over the runs
    with f > 0: ``null`` ``power``, a single power law ``ln f = c_s + a ln V`` (S + 1
    parameters), or ``quadratic``, ``ln f = c_s + a ln V + q (ln V)^2`` (S + 2). The
    statistic ``F = ((RSS_0 - RSS_2) / k) / (RSS_2 / (n - S - 3))``, k the broken law's
    extra parameters, and its p-value under the smooth law, from ``n_null``
    residual-bootstrap draws of that law each refitted with the same crossover search
    (the tabulated F distribution does not apply: the crossover is searched, which
    inflates F). Returns ``(F, p, a_single)``, ``a_single`` the single power law's
    exponent."""
    lnv, lnf, speeds, offsets = _positive(v, f, sample)
    n, dof = lnv.size, max(lnv.size - offsets.shape[1] - 3, 1)
    design = _null_design(lnv, offsets, null)
    extra = offsets.shape[1] + 3 - design.shape[1]
    proj = design @ np.linalg.pinv(design)
    fit0 = proj @ lnf
    resid = lnf - fit0
    grid = _break_grid(speeds, n_grid)

    def stat(y):
        rss0 = np.sum((y - y @ proj.T) ** 2, axis=1)
        rss2 = np.maximum(_fit_batch(lnv, y, grid, offsets)[0], 1e-300)
        return ((rss0 - rss2) / extra) / (rss2 / dof)

    f_obs = float(stat(lnf[None])[0])
    rng = np.random.default_rng(seed)
    draws = fit0[None, :] + rng.choice(resid, size=(n_null, n), replace=True)
    p = (1 + np.count_nonzero(stat(draws) >= f_obs)) / (n_null + 1)
    line = _null_design(lnv, offsets, "power")
    slope = np.linalg.lstsq(line, lnf, rcond=None)[0][0]
    return f_obs, float(p), float(slope)


def jackknife_speeds(v, f, sample, estimate):
    """The jackknife over speeds of ``estimate(v, f, sample)`` (a number, e.g. ln V_c, or
    an array of numbers, each taken on its own): the standard error
    ``sqrt((k-1)/k sum (theta_(i) - mean)^2)`` over the fits with speed i left out (all
    its runs), over the k speeds whose omission leaves a valid fit (no ValueError, no NaN).
    NaN if fewer than two such fits. This is how much the number hangs on the grid."""
    v, f, sample = np.asarray(v, float), np.asarray(f, float), np.asarray(sample)
    thetas = []
    for speed in np.unique(v):
        keep = v != speed
        try:
            thetas.append(estimate(v[keep], f[keep], sample[keep]))
        except ValueError:
            continue
    thetas = np.array([x for x in thetas if np.all(np.isfinite(x))], float)
    k = len(thetas)
    if k < 2:
        return np.full(thetas.shape[1:], np.nan) if thetas.ndim > 1 else float("nan")
    se = np.sqrt((k - 1) / k * np.sum((thetas - thetas.mean(axis=0)) ** 2, axis=0))
    return se if se.ndim else float(se)


def max_local_slope(v, f, f_se):
    """The steepest rise of the broken fraction on the grid: the largest slope
    ``d ln f / d ln V`` between neighbouring speeds of the sample means ``f`` (> 0) with
    standard errors ``f_se``, its error (propagated, ``se(ln f) = se / f``) and the
    geometric middle of its interval. A pure power law V^a gives a on every interval; a
    step gives a much larger slope on the interval that holds it, whatever the grid.
    Returns ``(slope, slope_err, V_mid)``; NaN with fewer than two speeds."""
    v, f, f_se = (np.asarray(x, float) for x in (v, f, f_se))
    keep = f > 0
    v, f, f_se = v[keep], f[keep], np.nan_to_num(f_se[keep])
    if v.size < 2:
        return float("nan"), float("nan"), float("nan")
    order = np.argsort(v)
    lnv, lnf, se = np.log(v[order]), np.log(f[order]), f_se[order] / f[order]
    slopes = np.diff(lnf) / np.diff(lnv)
    errs = np.hypot(se[1:], se[:-1]) / np.diff(lnv)
    k = int(np.argmax(slopes))
    return float(slopes[k]), float(errs[k]), float(np.exp(0.5 * (lnv[k] + lnv[k + 1])))


#: standard errors of its mean that the mean of M2 at a speed must exceed for the samples
#: to agree on it (``fragment_peak``): the mean of a spike in one sample (a value there,
#: nothing in the others) is exactly its own standard error, whatever the number of
#: samples, so one sample's crack never passes, while with two samples a value that both
#: show passes when the smaller is at least a third of the larger
PEAK_STANDARD_ERRORS = 2.0


def fragment_peak(v, m2):
    """The fragmentation speed V_f: where the sample mean of ``M2`` (the second moment of
    the fragment masses without the largest) peaks against ``v``; refined by the parabola
    in ln V through the peak's mean and its two neighbours. Speeds where the samples do
    not agree on M2 (its mean at most ``PEAK_STANDARD_ERRORS`` standard errors, as for one
    sample's crack) are left out, as candidates and as neighbours. Returns ``(V_f,
    kind)``: kind ``"value"`` for a peak inside the grid that stands above both
    neighbours by more than the standard error of its mean; ``"above"`` (V_f > the grid's
    top speed, returned) where the mean is highest at the top speed left (no speed above
    it shows the fall); ``"below"`` (V_f < the lowest speed) likewise at the bottom;
    ``"unresolved"`` (NaN) for an interior maximum within its error, no speed left, or
    M2 zero everywhere."""
    grp = pd.Series(np.asarray(m2, float)).groupby(np.asarray(v, float))
    means, se = grp.mean(), grp.sem().fillna(np.inf)
    if not (means > 0).any():
        return float("nan"), "unresolved"
    agreed = (means > PEAK_STANDARD_ERRORS * se).values
    top, bottom = means.index.values[-1], means.index.values[0]
    means, se = means[agreed], se[agreed]
    if means.empty:
        return float("nan"), "unresolved"
    lnv, y = np.log(means.index.values), means.values
    k = int(np.argmax(y))
    if k == y.size - 1:  # nothing the samples agree on above it: still growing
        return float(top), "above"
    if k == 0:
        return float(bottom), "below"
    if y[k] - max(y[k - 1], y[k + 1]) <= se.values[k]:
        return float("nan"), "unresolved"
    a, b, _ = np.polyfit(lnv[k - 1:k + 2], y[k - 1:k + 2], 2)
    return float(np.exp(np.clip(-b / (2 * a), lnv[k - 1], lnv[k + 1]))), "value"


def fragment_peak_text(v_f, kind, err=float("nan")):
    """How the table and the figures state V_f: ``0.0123 ± 0.001``, ``> 0.032``,
    ``< 0.004`` or ``not resolved``."""
    if kind == "value":
        return f"{v_f:.3g} ± {err:.2g}" if np.isfinite(err) else f"{v_f:.3g}"
    return {"above": f"> {v_f:.3g}", "below": f"< {v_f:.3g}"}.get(kind, "not resolved")


def threshold(table, u, n_boot=200, seed=0):
    """V_c per (N, b) (rows) with its error, whether there is a break at all, V_f, the
    steepness of the rise, the energy estimate from the measured N_bond/N, and the
    paper's values (see the module docstring). Each (N, b) draws its resamples from its
    own generator seeded with ``seed``, so that its errors depend on its runs alone."""
    rows = []
    for (n, b), grp in table.groupby(["N", "b"]):
        rng = np.random.default_rng(seed)
        samples = grp["sample"].unique() if "sample" in grp else np.arange(len(grp))
        nb = float(grp["bonds_per_disc_initial"].mean())
        v, f = grp["V"].values, grp["broken_fraction"].values
        smp = grp["sample"].values if "sample" in grp else np.zeros(len(grp), int)
        n_speeds = np.unique(v[f > 0]).size
        boots = [pd.concat([grp[grp["sample"] == s]
                            for s in rng.choice(samples, size=len(samples), replace=True)])
                 for _ in range(n_boot if len(samples) > 1 else 0)]
        row = {"N": int(n), "b": float(b), "n_samples": len(samples), "n_speeds": n_speeds}
        nan = float("nan")
        row.update(V_c=nan, V_c_err=nan, V_c_err_grid=nan, V_c_err_samples=nan,
                   slope_below=nan, slope_above=nan, slope_ratio=nan, slope_ratio_err=nan,
                   broken_fraction_at_V_c=nan, break_F=nan, break_p=nan, break_F_smooth=nan,
                   break_p_smooth=nan, break_detected=0, slope_single=nan, V_c_at_edge=0,
                   V_c_search_low=nan, V_c_search_high=nan, V_c_text="")
        if n_speeds >= MIN_SPEEDS:
            f_stat, p, a_single = break_test(v, f, smp, seed=seed)
            f_smooth, p_smooth, _ = break_test(v, f, smp, seed=seed, null="quadratic")
            low, high = np.exp(_break_grid(np.log(np.unique(v[f > 0])), 2))
            row.update(break_F=f_stat, break_p=p, break_F_smooth=f_smooth,
                       break_p_smooth=p_smooth,
                       break_detected=int(p < BREAK_P and p_smooth < BREAK_P),
                       slope_single=a_single, V_c_search_low=low, V_c_search_high=high)
        if row["break_detected"]:
            v_c, a_low, a_high, c = fit_threshold(v, f, smp)

            # NaN (no valid fit left out) stands for both numbers
            err_grid, r_grid = np.broadcast_to(jackknife_speeds(v, f, smp, _ln_vc_and_ratio), 2)
            err_samples, r_samples = _spread([
                _ln_vc_and_ratio(x["V"].values, x["broken_fraction"].values,
                                 x["sample"].values) for x in boots], width=2)
            row.update(V_c=v_c, V_c_err_grid=v_c * err_grid, V_c_err_samples=v_c * err_samples,
                       V_c_err=v_c * float(np.hypot(np.nan_to_num(err_grid),
                                                    np.nan_to_num(err_samples))),
                       slope_below=a_low, slope_above=a_high, slope_ratio=a_low / a_high,
                       slope_ratio_err=float(np.hypot(np.nan_to_num(r_grid),
                                                      np.nan_to_num(r_samples))),
                       broken_fraction_at_V_c=float(np.exp(c)),
                       V_c_at_edge=int(bool(edge_bound(v_c, [low, high]))))
            if row["V_c_at_edge"]:  # a bound of the grid's making: no symmetric error
                row.update(V_c_err=nan, V_c_err_grid=nan, V_c_err_samples=nan)
        row["V_c_text"] = vc_bound_text(row)
        # the steepest rise between sample means over the same pairs of particles: speeds
        # that not every sample has run yet would mix a weaker pair's mean with both's
        means = seed_means(grp, ("broken_fraction",))
        means = means[means["n_samples"] == len(samples)]
        slope, slope_err, slope_v = max_local_slope(means["V"], means["broken_fraction"],
                                                    means["broken_fraction_se"])
        row.update(max_local_slope=slope, max_local_slope_err=slope_err,
                   max_local_slope_V=slope_v)
        v_f, kind, v_f_err = nan, "unresolved", nan
        if "M2" in grp:
            v_f, kind = fragment_peak(v, grp["M2"].values)
            if kind == "value":
                vals = [fragment_peak(x["V"].values, x["M2"].values) for x in boots]
                v_f_err = _spread([x for x, k in vals if k == "value"])
        row.update(V_f=v_f if kind == "value" else nan, V_f_err=v_f_err,
                   V_f_bound=v_f if kind in ("above", "below") else nan, V_f_kind=kind,
                   V_f_text=fragment_peak_text(v_f, kind, v_f_err),
                   bonds_per_disc=nb, V_c_energy_estimate=float(threshold_estimate(nb, u)),
                   V_c_energy_estimate_real_mass=float(threshold_estimate(nb, u,
                                                                          MEAN_DISC_MASS)),
                   V_c_paper_seen=PAPER_VC_SEEN, V_c_paper_estimate=PAPER_VC_ESTIMATE)
        tests = (f"p = {row['break_p']:.3g} against a single power law, "
                 f"{row['break_p_smooth']:.3g} against a quadratic in ln V")
        if row["break_detected"]:
            row["method"] = (f"break detected ({tests}, both < {BREAK_P}); V_c crossover of "
                             "the broken power law, searched over "
                             f"[{row['V_c_search_low']:.3g}, {row['V_c_search_high']:.3g}]; "
                             + ("on the search range's edge, so a bound" if row["V_c_at_edge"]
                                else "err: jackknife over speeds and bootstrap over samples "
                                "in quadrature"))
        elif n_speeds >= MIN_SPEEDS:
            row["method"] = (f"no break: a smooth law is not rejected ({tests}; a break "
                             f"needs both < {BREAK_P}), so no V_c")
        else:
            row["method"] = (f"V_c not fitted: {n_speeds} speeds with f > 0, the broken "
                             f"power law needs {MIN_SPEEDS} ({BRANCH_SPEEDS} per branch)")
        rows.append(row)
    return pd.DataFrame(rows)


def vc_bound_text(row):
    """V_c of a threshold row as a table states it: ``0.0122 ± 0.0016``, a bound ``<=
    0.008`` (``>= ...``) where the crossover sits on the lower (upper) edge of its search
    range, or why there is none."""
    v_c = row["V_c"]
    if np.isfinite(v_c):
        if row["V_c_at_edge"]:
            return f"{edge_bound(v_c, [row['V_c_search_low'], row['V_c_search_high']])} " \
                   f"{v_c:.3g}"
        return f"{v_c:.3g} ± {row['V_c_err']:.2g}" if np.isfinite(row["V_c_err"]) \
            else f"{v_c:.3g}"
    if np.isfinite(row["break_p"]):
        return "no break"
    return "not fitted"


def _spread(values, width=None):
    """Standard deviation of the finite resampled values (numbers, or rows of ``width``
    numbers, each column on its own; rows with a NaN left out); NaN for none."""
    values = np.asarray(values, float).reshape(-1, width or 1)
    values = values[np.all(np.isfinite(values), axis=1)]
    out = np.std(values, axis=0) if len(values) else np.full(values.shape[1], np.nan)
    return out if width else float(out[0])


def _ln_vc_and_ratio(v, f, sample):
    """``[ln V_c, a_low / a_high]`` of ``fit_threshold``, NaN where a resample leaves too
    few speeds for the fit."""
    try:
        v_c, a_low, a_high, _ = fit_threshold(v, f, sample)
    except ValueError:
        return np.array([np.nan, np.nan])
    return np.array([np.log(v_c), a_low / a_high])


def convergence(table, u, columns=("broken_fraction", "e", "e_tilde")):
    """The time-step convergence of collision results (``table``: runs of one (N, b) at
    several ``dt``, the same samples at each). Returns ``(by_speed, thresholds)``:

    * ``by_speed``, one row per (dt, V): each column's mean and standard error over the
      samples (``<col>``, ``<col>_se``; e and e~ over the runs that ended), and its
      difference from the smallest dt paired by sample, ``<col>_diff`` with the standard
      error of the mean difference ``<col>_diff_se`` (a bias shows as a difference
      larger than its error; chaos as a spread of the differences with a mean near 0);
    * ``thresholds``: ``threshold`` per dt, with a column ``dt``."""
    if table["dt"].nunique() < 2:
        raise ValueError("convergence: the runs have a single time step")
    dt_ref = float(table["dt"].min())
    cols = list(columns)
    data = table.copy()
    data.loc[data["end_reason"] == T_MAX, ["e", "e_tilde"]] = np.nan
    ref = data[data["dt"] == dt_ref].set_index(["V", "sample"])[cols]
    rows = []
    for (dt, v), grp in data.groupby(["dt", "V"]):
        row = {"dt": float(dt), "V": float(v), "n_samples": len(grp)}
        paired = grp.set_index(["V", "sample"])[cols] - ref.reindex(
            grp.set_index(["V", "sample"]).index)
        for c in cols:
            row[c], row[f"{c}_se"] = float(grp[c].mean()), float(grp[c].sem())
            row[f"{c}_diff"] = float(paired[c].mean())
            row[f"{c}_diff_se"] = float(paired[c].sem())
        rows.append(row)
    thresholds = []
    for dt, grp in data.groupby("dt"):
        thr = threshold(grp, u)
        thr.insert(0, "dt", float(dt))
        thresholds.append(thr)
    return pd.DataFrame(rows), pd.concat(thresholds, ignore_index=True)


def convergence_units(by_speed):
    """Units of ``convergence``'s per-speed table columns."""
    return {c: ("sqrt(m/k_n)" if c == "dt" else "d sqrt(k_n/m)" if c == "V" else "1")
            for c in by_speed.columns}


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


def threshold_n(table, u, b=0.0):
    """The threshold against N at impact parameter ``b``: ``threshold`` per N."""
    return threshold(table[np.isclose(table["b"], b)], u)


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


THRESHOLD_UNITS = {"N": "1", "b": "D", "n_samples": "1", "n_speeds": "1",
                   "V_c": "d sqrt(k_n/m)", "V_c_err": "d sqrt(k_n/m)",
                   "V_c_err_grid": "d sqrt(k_n/m)", "V_c_err_samples": "d sqrt(k_n/m)",
                   "slope_below": "1", "slope_above": "1", "slope_ratio": "1",
                   "slope_ratio_err": "1", "broken_fraction_at_V_c": "1", "break_F": "1",
                   "break_p": "1", "break_detected": "1", "slope_single": "1",
                   "V_c_at_edge": "1", "break_F_smooth": "1", "break_p_smooth": "1",
                   "V_c_search_low": "d sqrt(k_n/m)", "V_c_search_high": "d sqrt(k_n/m)",
                   "V_c_text": "d sqrt(k_n/m)",
                   "max_local_slope": "1", "max_local_slope_err": "1",
                   "max_local_slope_V": "d sqrt(k_n/m)", "V_f": "d sqrt(k_n/m)",
                   "V_f_err": "d sqrt(k_n/m)", "V_f_bound": "d sqrt(k_n/m)", "V_f_kind": "-",
                   "V_f_text": "d sqrt(k_n/m)", "bonds_per_disc": "1",
                   "V_c_energy_estimate": "d sqrt(k_n/m)",
                   "V_c_energy_estimate_real_mass": "d sqrt(k_n/m)",
                   "V_c_paper_seen": "d sqrt(k_n/m)",
                   "V_c_paper_estimate": "d sqrt(k_n/m)", "method": "-", "tau": "1",
                   "tau_err": "1", "tau_runs": "1"}


#: units of the shear table's columns
SHEAR_UNITS = {"N": "1", "M": "1", "control": "1", "rate_log10": "1",
               "gamma_dot": "sqrt(k_n/m)", "sample": "1", "L": "d", "phi_M": "1",
               "P_setup": "k_n", "P_settled": "k_n", "kinetic_settled": "k_n d^2",
               "settle_time": "sqrt(m/k_n)", "P_target": "k_n", "P_target_err": "k_n",
               "n_unbonded": "1",
               "k_bonded_start": "1", "k_bonded_end": "1", "L_y_end": "d", "phi_M_end": "1",
               "mu": "1", "mu_err": "1", "inertial": "1",
               "bonds_initial": "1", "n_bond_start": "1", "n_bond_end": "1",
               "broken_fraction": "1", "k_mean_start": "1", "k_mean_end": "1",
               "k_mass_start": "1", "k_mass_end": "1", "strain_end": "1",
               "shear_stress": "k_n", "shear_stress_err": "k_n", "P": "k_n",
               "P_err": "k_n", "pieces_strain": "1", "whole_particles": "1",
               "largest_piece_min": "1", "largest_piece_median": "1",
               "largest_piece_max": "1", "tension_share": "1"}

#: a sheared particle counts as whole while its largest piece keeps this share of its mass
WHOLE_FRACTION = 0.9


#: the variables of a shear run that its table row and Fig. 6 read, every sample finite
SHEAR_SERIES = ("strain", "shear_stress", "P", "P_yy", "L_y", "n_bond", "k_mean", "k_mass",
                "k_bonded")
SHEAR_READ = (*SHEAR_SERIES, "gamma_dot", "L", "phi_M", "P_setup", "P_settled",
              "kinetic_settled", "settle_time", "P_target", "D_particle", "rho_particle",
              "diameter")


def shear_row(ds: xr.Dataset):
    """The scalars of one shear run (``crush.shear.run_shear``) as a dict. Stress means
    are over the second half of the run in strain; shear stress = -(P_xy + P_yx)/2, the
    symmetric part (P compression positive); mu is the ratio of those means of the shear
    stress and P, and the inertial number I that of the mean P. How each particle broke
    is read from the last snapshot (at strain
    ``pieces_strain``): the mass fraction of its largest piece (``largest_piece_*``: the
    least, the median and the most over the particles) and the number of particles whose
    largest piece keeps at least ``WHOLE_FRACTION`` of their mass (``whole_particles``).
    ``P_target_err`` is the error of a target matched to volume-controlled runs
    (``crush.shear.matched_pressure``), NaN for a set target or volume control."""
    require_finite(ds, SHEAR_READ)
    late = ds.strain.values >= 0.5 * float(ds.strain[-1])
    largest = largest_piece_by_body(ds.fragment.values[-1].astype(np.int64),
                                    disc_mass(ds.diameter.values), ds.body.values)
    tau, tau_err = block_mean(ds.shear_stress.values[late])
    p, p_err = block_mean(ds.P.values[late])
    mu = tau / p  # of the means: a sample's P can be ~0 or negative (bonds in tension)
    mu_err = abs(mu) * float(np.hypot(tau_err / tau, p_err / p))
    n0, n1 = int(ds.n_bond[0]), int(ds.n_bond[-1])
    L_y = float(ds.L_y[-1])
    return {"N": int(ds.N), "M": int(ds.n_particles), "control": str(ds.control.values),
            "rate_log10": float(ds.attrs["rate_log10"]),
            "gamma_dot": float(ds.gamma_dot), "sample": int(ds.attrs["sample"]),
            "L": float(ds.L), "phi_M": float(ds.phi_M), "P_setup": float(ds.P_setup),
            "P_settled": float(ds.P_settled), "kinetic_settled": float(ds.kinetic_settled),
            "settle_time": float(ds.settle_time), "P_target": float(ds.P_target),
            "P_target_err": float(ds.P_target_err) if "P_target_err" in ds else np.nan,
            "n_unbonded": int(ds.n_unbonded), "k_bonded_start": float(ds.k_bonded[0]),
            "k_bonded_end": float(ds.k_bonded[-1]), "L_y_end": L_y,
            "phi_M_end": float(ds.phi_M) * float(ds.L) / L_y,
            "mu": mu, "mu_err": mu_err,
            "inertial": float(ds.gamma_dot * ds.D_particle * np.sqrt(ds.rho_particle / p))
            if p > 0 else np.nan,
            "bonds_initial": int(ds.bonds_initial), "n_bond_start": n0, "n_bond_end": n1,
            "broken_fraction": (n0 - n1) / n0, "k_mean_start": float(ds.k_mean[0]),
            "k_mean_end": float(ds.k_mean[-1]), "k_mass_start": float(ds.k_mass[0]),
            "k_mass_end": float(ds.k_mass[-1]), "strain_end": float(ds.strain[-1]),
            "shear_stress": tau, "shear_stress_err": tau_err, "P": p, "P_err": p_err,
            "pieces_strain": float(ds.snapshot_strain[-1]),
            "whole_particles": int(np.count_nonzero(largest >= WHOLE_FRACTION)),
            "largest_piece_min": float(largest.min()),
            "largest_piece_median": float(np.median(largest)),
            "largest_piece_max": float(largest.max()), "tension_share": tension_share(ds)}


def shear_table(paths):
    """One row per shear run, sorted by N, rate (fastest first), sample."""
    rows = []
    for path in paths:
        rows.append(shear_row(read_dataset(path)))
    table = pd.DataFrame(rows)
    return table.sort_values(["N", "control", "rate_log10", "sample"],
                             ascending=[True, False, False, True]).reset_index(drop=True)


def runs_by_rate(datasets):
    """Shear runs grouped by rate: ``{log10 rate: [datasets]}`` in the order given."""
    out = {}
    for ds in datasets:
        out.setdefault(float(ds.attrs["rate_log10"]), []).append(ds)
    return out


def runs_by_size(datasets):
    """Shear runs grouped by N, then by rate: ``{N: {log10 rate: [datasets]}}``."""
    sizes = {}
    for ds in datasets:
        sizes.setdefault(int(ds.N), []).append(ds)
    return {n: runs_by_rate(runs) for n, runs in sorted(sizes.items())}


def running_mean(x, width):
    """Centred running mean over ``width`` samples (odd; shrinking at the ends) of the
    finite samples in each window (NaN where a window holds none): a sample without a
    value, such as mu where P <= 0, drops out of its windows instead of blanking them."""
    x = np.asarray(x, dtype=np.float64)
    ok = np.isfinite(x)
    half = max(0, int(width) // 2)
    c = np.concatenate([[0.0], np.cumsum(np.where(ok, x, 0.0))])
    n = np.concatenate([[0], np.cumsum(ok)])
    lo = np.maximum(np.arange(x.size) - half, 0)
    hi = np.minimum(np.arange(x.size) + half + 1, x.size)
    count = n[hi] - n[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, (c[hi] - c[lo]) / count, np.nan)


def shear_means(runs, smooth_strain=0.0):
    """Mean over the samples of one rate: a DataFrame of strain, shear stress -(P_xy +
    P_yx)/2 (running mean over ``smooth_strain`` of strain, after the sample mean), the
    friction ratio mu and the inertial number I (both smoothed alike), the number mean
    fragment size over all fragments and over those of bonded discs, and the mass-weighted
    one, with ``n_samples``; ``shear_stress_err`` and ``mu_err``, the standard errors of
    the smoothed means over the samples (their scatter at each strain; NaN for one
    sample). The runs share their sampling grid; a longer run is cut to the shortest."""
    for ds in runs:  # mu and I are NaN where P <= 0, by definition
        require_finite(ds, ("strain", "shear_stress", "k_mean", "k_mass", "k_bonded"))
    n = min(ds.sizes["t"] for ds in runs)
    strain = runs[0].strain.values[:n]
    for ds in runs[1:]:
        if not np.allclose(ds.strain.values[:n], strain, rtol=1e-12, atol=1e-15):
            raise ValueError("shear_means: runs sampled at different strains")

    def mean(name, sign=1.0):
        """Sample mean; mu and I (NaN where a sample's P <= 0) over the samples with one."""
        values = np.array([ds[name].values[:n] for ds in runs])
        ok = np.isfinite(values)
        with np.errstate(invalid="ignore"):
            return sign * np.where(ok.any(axis=0),
                                   np.where(ok, values, 0.0).sum(axis=0) / ok.sum(axis=0),
                                   np.nan)

    step = float(strain[1] - strain[0]) if n > 1 else 1.0
    width = round(smooth_strain / step) | 1

    def error(name):
        """Standard error over the samples of the smoothed series (NaN below two)."""
        values = np.array([running_mean(ds[name].values[:n], width) for ds in runs])
        ok = np.isfinite(values)
        count = ok.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            m = np.where(ok, values, 0.0).sum(axis=0) / count
            var = np.where(ok, (values - m) ** 2, 0.0).sum(axis=0) / (count - 1)
            return np.where(count >= 2, np.sqrt(var / count), np.nan)

    tau = mean("shear_stress")
    return pd.DataFrame({"strain": strain, "shear_stress": running_mean(tau, width),
                         "shear_stress_err": error("shear_stress"),
                         "mu_err": error("mu"),
                         "shear_stress_raw": tau, "mu": running_mean(mean("mu"), width),
                         "inertial": running_mean(mean("inertial"), width),
                         "k_mean": mean("k_mean"), "k_bonded": mean("k_bonded"),
                         "k_mass": mean("k_mass"), "n_samples": len(runs)})

"""The plan of a study: what runs a configuration asks for and what their files are called,
computed without the engine (this module imports neither Numba nor a compiled kernel, so the
workflow builds its job graph and validates a configuration in well under a second).

Run-grid labels (``label``, ``rate_label``), sample counts per shear cell, the regime
study's runs, the heads of volume-controlled runs, the sensitivity variants' reach, the
particle diameter the factory makes, and the job and memory estimates of
``crush.config``'s size check. ``workflow/rules/common.smk`` and ``crush.config`` read the
run grid from here only.
"""

import numpy as np

from .params import D_SMALL, SIZE_RATIO

# --- file-name labels --------------------------------------------------------------

def label(x):
    """The file-name label of a speed or impact parameter: 0.032 -> '0.032', 0.0 -> '0'."""
    return f"{x:g}"


def rate_label(lg):
    """The file-name label of a shear rate given as log10(gamma_dot*): -2.5 -> '1e-2.5'."""
    return f"1e{lg:g}"


# --- the run grid ------------------------------------------------------------------

def shear_samples(shear, N, control):
    """Samples per rate of the shear runs of ``N`` discs per particle under ``control``:
    the shear.samples_by entry of that pair, else shear.samples."""
    for entry in shear["samples_by"]:
        if entry["N"] == int(N) and entry["control"] == control:
            return entry["samples"]
    return shear["samples"]


def shear_setup_samples(shear, N):
    """Setups of ``N`` discs per particle the shear runs use: the most samples of any
    control at that N."""
    return max(shear_samples(shear, N, c) for c in shear["controls"])


def as_list(value):
    """A key that takes one value or a list of them (fig2.b, fig6.N), as a list."""
    return list(value) if isinstance(value, list) else [value]


def regime_runs(regime):
    """Every run of the regime study as ``(N, P, rate_log10, sample, strain_end)``, grid by
    grid (config section ``regime``)."""
    return [(g["N"], p, lg, s, g["strain_end"]) for g in regime["grids"] for p in g["P"]
            for lg in g["rates_log10"] for s in range(g["samples"])]


#: the fewest discs a particle of the factory has: below about 100 the rim of a particle
#: at phi = 0.80 cannot be relaxed (the run fails after a minute of FIRE; N = 16 to 64 take
#: minutes or more, N = 2 does not converge), so a smaller N is refused before any work, by
#: the factory, the command line and the bench; the tests and the default configurations
#: start at 100
PACK_MIN_N = 100


def particle_diameter(n, phi):
    """Diameter D [d] of the circle that N bidisperse discs fill at area fraction phi."""
    return D_SMALL * np.sqrt((1.0 + SIZE_RATIO**2) * n / (2.0 * phi))


#: the shear section's keys a setup takes (config section shear, ``x-used-by`` shear_setup,
#: but M: the setup takes as many particles as it is given)
SETUP_KEYS = ("pressure", "phi_start", "barostat_time", "barostat_modulus", "settle_window",
              "settle_tolerance", "rest_kinetic", "settle_max_time", "dt", "compress_speed")


# --- shear heads -------------------------------------------------------------------

def strain_window(window, who):
    """The strain window ``(lo, hi)`` [1] as floats, ValueError naming ``who`` unless
    0 <= lo < hi: the one check of the window over which pressure-controlled runs hold
    their partners' P_yy, for the target (``matched_pressure``) and for the heads
    (``head_strain``) alike."""
    lo, hi = (float(x) for x in window)
    if not 0.0 <= lo < hi:
        raise ValueError(f"{who}: window {window} is not 0 <= lo < hi")
    return lo, hi


def head_strain(window, sample_strain, strain_end):
    """The strain [1] to which a volume-controlled run is first made as its own job (its
    head) when pressure-controlled runs hold its P_yy over the strain ``window`` (lo, hi)
    (``matched_pressure``), or None where the head would not be shorter than the run
    (``strain_end``). One sampling interval ``sample_strain`` past ``hi``: the head then
    holds every sample of the run up to ``hi`` (the same steps, so the same bits), and its
    last sample, off the sampling grid, lies past the window. The run extends the head's
    end state to ``strain_end`` (``run_shear``'s ``restart``: the bits of one run made at
    once), so the pressure-controlled runs need the heads only and run beside the rest of
    their partners."""
    lo, hi = strain_window(window, "head_strain")
    if not sample_strain > 0:
        raise ValueError(f"head_strain: sample_strain must be > 0, got {sample_strain}")
    strain = hi + float(sample_strain)
    return strain if strain < strain_end else None


def head_snapshots(snapshot_strains, strain):
    """The snapshot strains [1] a head made to ``strain`` takes: those it reaches. The
    extended run takes the rest (``run_shear`` skips the snapshots its restart state has
    taken)."""
    return [g for g in snapshot_strains if g <= strain]


# --- sensitivity variants ----------------------------------------------------------

#: the sections a variant may change (and its shear control), and the experiments each
#: change reaches
SECTIONS = {"physics": ("collision", "shear"), "packing": ("collision", "shear"),
            "collision": ("collision",), "shear": ("shear",), "control": ("shear",)}

#: the strain window of the early stress [1] (after the start's transient)
EARLY_STRAIN = (0.2, 1.0)


#: shortest strain of runs with a flatness: their last third lies past the early window
MIN_FLATNESS_STRAIN = 1.5 * EARLY_STRAIN[1]


def experiments(overrides):
    """The experiments (``collision``, ``shear``) a variant's ``overrides`` reach; the
    default (no override) reaches both."""
    bad = set(overrides) - set(SECTIONS)
    if bad:
        raise ValueError(f"a sensitivity variant may change only {sorted(SECTIONS)}, "
                         f"not {sorted(bad)}")
    if not overrides:
        return ("collision", "shear")
    return tuple(e for e in ("collision", "shear")
                 if any(e in SECTIONS[k] for k in overrides))


# --- size of the study -------------------------------------------------------------

def job_estimate(config):
    """About how many engine jobs the configuration's targets ask for, every target
    together: three per packing (place, relax, bond), one per collision, grain, shear
    setup and run, the tables and figures not counted. It counts each study's packings and
    setups as its own where the workflow shares those of equal files, so it is within a
    factor 1.5 of a dry run's count on the shipped configurations
    (tests/test_workflow.py): enough for ``crush.config``'s size check, which guards
    against a job graph a hundred times too large."""
    samples, tn, conv, sens, sh = (config["samples"], config["threshold_n"],
                                   config["convergence"], config["sensitivity"],
                                   config["shear"])
    coll = config["collision"]
    n_variants = len(sens["variants"])
    n_collision_variants = sum("collision" in experiments(v)
                               for v in sens["variants"].values())
    packings = (2 * samples + len(tn["N"]) * 2 * tn["samples"] + 2 * conv["samples"]
                + 2 * sens["samples"] * n_variants)
    setups = sum(shear_setup_samples(sh, n) for n in sh["N"])
    runs = sum(shear_samples(sh, n, c) for n in sh["N"] for c in sh["controls"])
    grains = sh["M"] * setups + sh["M"] * sens["shear_samples"] * n_variants
    collisions = (len(coll["V"]) * len(coll["b"]) * samples
                  * (2 if config["criterion_ablation"] else 1)
                  + len(tn["N"]) * len(coll["V"]) * tn["samples"]
                  + len(conv["dt"]) * len(conv["V"]) * conv["samples"]
                  + n_collision_variants * len(sens["V"]) * sens["samples"])
    shear = (setups + runs * len(sh["rates_log10"])
             + n_variants * sens["shear_samples"] * (1 + len(sens["rates_log10"])))
    regime = len(regime_runs(config["regime"]))
    return 3 * packings + grains + collisions + shear + regime


def largest_job_discs(config):
    """Discs in the largest engine job of the configuration: a collision of two particles
    or a shear box of M particles."""
    tn, conv, sens, sh = (config["threshold_n"], config["convergence"],
                          config["sensitivity"], config["shear"])
    regime = [g["N"] for g in config["regime"]["grids"]]
    return max(2 * config["packing"]["N"], 2 * max(tn["N"], default=0), 2 * conv["N"],
               2 * sens["N"], sh["M"] * max(sh["N"] + regime), sh["M"] * sens["shear_N"])

# Helpers of the workflow: config validation (crush.config, before any job runs), the run
# grid and its file-name labels (crush.plan: neither imports the engine, so the job graph
# is built without Numba), wildcard constraints and the collisions' input functions.
# Included first by the Snakefile, then studies.smk (the other studies' input functions),
# variants.smk (the sensitivity study's) and resources.smk (what a job asks for); the
# rule files hold rules only.

import math
import re
from types import SimpleNamespace

from snakemake.exceptions import WorkflowError

from crush.config import ConfigError, check, keys_used_by, variant_config
from crush.plan import (
    MIN_FLATNESS_STRAIN,
    as_list,
    experiments,
    head_snapshots,
    head_strain,
    label,
    particle_diameter,
    rate_label,
    regime_runs,
    shear_samples,
)

try:
    check(config)
except ConfigError as err:
    raise WorkflowError(str(err)) from None


# ---------------------------------------------------------------------------------------
# The run grid. Speeds and impact parameters appear in file names by their label; the
# rules look the number up from the label (never parse it back).

PACKING = config["packing"]
PHYSICS = config["physics"]
COLLISION = config["collision"]
FIG1 = config["fig1"]
FIG2 = config["fig2"]
SHEAR = config["shear"]
FIG5 = config["fig5"]
FIG6 = config["fig6"]
GRAINS = config["grains"]
MOVIES = config["movies"]
THRESHOLD_N = config["threshold_n"]
CONVERGENCE = config["convergence"]
SENSITIVITY = config["sensitivity"]
REGIME = config["regime"]
try:  # each variant's whole configuration, validated, and its shear control
    _VARIANTS = {
        name: variant_config(config, name, changes)
        for name, changes in SENSITIVITY["variants"].items()
    }
except (ConfigError, ValueError) as err:
    raise WorkflowError(str(err)) from None
VARIANT = {name: cfg for name, (cfg, _) in _VARIANTS.items()}
VARIANT_CONTROL = {name: control for name, (_, control) in _VARIANTS.items()}

# the grid's speeds and impact parameters, Fig. 1's (its run may lie off the grid) and the
# time-step study's
V_OF = {
    label(v): v
    for v in COLLISION["V"] + [FIG1["V"]] + CONVERGENCE["V"] + SENSITIVITY["V"]
}
B_OF = {
    label(b): b
    for b in COLLISION["b"] + [FIG1["b"]] + [CONVERGENCE["b"], SENSITIVITY["b"]]
}
DT_OF = {label(x): x for x in CONVERGENCE["dt"]}
SAMPLES = list(range(config["samples"]))
SEEDS = list(range(2 * config["samples"]))  # sample s: seeds 2s (body A), 2s + 1 (B)
RATE_OF = {
    rate_label(x): x
    for x in SHEAR["rates_log10"]
    + [FIG5["rate_log10"]]
    + SENSITIVITY["rates_log10"]
    + [lg for g in REGIME["grids"] for lg in g["rates_log10"]]
}
# the regime study's runs: (N, P label, rate label, sample) -> strain_end, and its
# normal stresses by label
REGIME_RUNS = {
    (n, label(p), rate_label(lg), s): end for n, p, lg, s, end in regime_runs(REGIME)
}
P_OF = {label(p): p for g in REGIME["grids"] for p in g["P"]}
SHEAR_RUN_KEYS = keys_used_by(config, "shear", "shear_run")
PRESSURE_RUN_KEYS = keys_used_by(config, "shear", "pressure_run")
# the strain of the volume-controlled runs' heads (rule shear_head), where pressure-
# controlled runs hold their P_yy over shear.pressure_window and it ends before
# shear.strain_end; None: no heads, the pressure-controlled runs read the whole runs
HEAD_STRAIN = (
    head_strain(SHEAR["pressure_window"], SHEAR["sample_strain"], SHEAR["strain_end"])
    if SHEAR["pressure_target"] == "volume_runs"
    and {"volume", "pressure"} <= set(SHEAR["controls"])
    else None
)
# the flatness table needs runs whose last third lies past strain 1
FLATNESS_IN_ALL = SHEAR["strain_end"] >= MIN_FLATNESS_STRAIN
# the collision section as the runs' params: not the grid, not the checkpoint interval
COLLISION_RUN_KEYS = {
    k: v for k, v in COLLISION.items() if k not in ("V", "b", "checkpoint_minutes")
}
# the other reading of eq. 1 for the criterion ablation (rules/ablation.smk)
OTHER_READING = {**PHYSICS, "spring_only": not PHYSICS["spring_only"]}


wildcard_constraints:
    seed=r"\d+",
    sample=r"\d+",
    V="|".join(re.escape(x) for x in V_OF),
    b="|".join(re.escape(x) for x in B_OF),
    N=r"\d+",
    rate="|".join(re.escape(x) for x in RATE_OF),
    control="volume|pressure",
    variant="|".join(re.escape(x) for x in SENSITIVITY["variants"]),
    rest="created|contact",
    dt="|".join(re.escape(x) for x in DT_OF),
    P="|".join(re.escape(x) for x in P_OF) or "none",


def grain_packing(wildcards):
    """The factory's keys for a particle of N = wildcards.N discs (the packing section's
    phi, u and rest length)."""
    return {
        "N": int(wildcards.N),
        **{k: PACKING[k] for k in ("phi", "u", "rest_length")},
    }


def packing_params(*keys):
    """The packing section restricted to ``keys``: what a stage depends on (its params, so
    that a change reruns exactly the stages it affects) and records (provenance)."""
    return {"packing": {k: PACKING[k] for k in keys}}


def collide_inputs(wildcards):
    """The bonded particles of a sample: seed 2s is body A, seed 2s + 1 is body B."""
    s = int(wildcards.sample)
    return {
        "a": expand(rules.bond.output.particle, seed=2 * s)[0],
        "b": expand(rules.bond.output.particle, seed=2 * s + 1)[0],
    }


def is_fig1_run(wildcards):
    return (
        wildcards.V == label(FIG1["V"])
        and wildcards.b == label(FIG1["b"])
        and int(wildcards.sample) == FIG1["sample"]
    )


def run_params(wildcards):
    """What identifies one collision run: V [d sqrt(k_n/m)], b [D], the sample, its seeds,
    and the snapshot times [d/V] (t = 0 and Fig. 1's time, for the Fig. 1 run only)."""
    s = int(wildcards.sample)
    return {
        "V": V_OF[wildcards.V],
        "b": B_OF[wildcards.b],
        "sample": s,
        "seed_a": 2 * s,
        "seed_b": 2 * s + 1,
        "snapshots_d_over_V": (
            [0.0, FIG1["t_snapshot_d_over_V"]] if is_fig1_run(wildcards) else []
        ),
    }


def collision_runs(speeds, impacts, pattern=None):
    """Collision files for every (V, b, sample) with V in ``speeds``, b in ``impacts``
    (of rule collide, or of the output ``pattern``)."""
    return expand(
        pattern or rules.collide.output.run,
        V=[label(v) for v in speeds],
        b=[label(b) for b in impacts],
        sample=SAMPLES,
    )


def fig1_run(pattern=None):
    """The Fig. 1 run's file (of rule collide, or of the output ``pattern``)."""
    return expand(
        pattern or rules.collide.output.run,
        V=label(FIG1["V"]),
        b=label(FIG1["b"]),
        sample=FIG1["sample"],
    )[0]


def all_targets(wildcards):
    """The default target's inputs (the target all): the paper's figures and tables, and the
    optional studies the configuration puts in it (movies, ablation, threshold against N,
    regime, the flatness table of runs long enough for it)."""
    optional = [
        (rules.fig6.output, "volume" in SHEAR["controls"]),
        (rules.fig6_pressure.output, "pressure" in SHEAR["controls"]),
        (rules.shear_flatness.output, FLATNESS_IN_ALL),
        (rules.movie_collision.output, MOVIES["in_all"]),
        (rules.movie_shear.output, MOVIES["in_all"]),
        (rules.ablation.input, config["criterion_ablation"]),
        (rules.fig_vc_n.output, bool(THRESHOLD_N["N"])),
        (rules.regime.input, REGIME["in_all"] and bool(REGIME["grids"])),
    ]
    always = [
        rules.fig1.output,
        rules.fig2.output,
        rules.fig3.output,
        rules.fig4.output,
        rules.threshold.output,
        rules.collision_table.output,
        rules.threshold_table.output,
        rules.fig5.output,
        rules.shear_table.output,
        rules.fig_fragments.output,
        rules.fig_energy.output,
        rules.break_table.output,
        rules.precursor_table.output,
        rules.fig_breaks.output,
        rules.fig_precursors.output,
        rules.fig_grain_stress.output,
    ]
    return [
        f for files in always + [o for o, wanted in optional if wanted] for f in files
    ]

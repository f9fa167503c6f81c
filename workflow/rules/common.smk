# Helpers of the workflow: config validation (crush.config, before any job runs), the run
# grid and its file-name labels, wildcard constraints, input functions and resource
# estimates. Included first by the Snakefile; the rule files hold rules only.

import math
import re

from snakemake.exceptions import WorkflowError

from crush.config import (
    ConfigError,
    as_list,
    check,
    keys_used_by,
    label,
    rate_label,
    shear_samples,
)
from crush.packing import particle_diameter
from crush.sensitivity import MIN_FLATNESS_STRAIN, experiments, variant_config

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
MOVIES = config["movies"]
THRESHOLD_N = config["threshold_n"]
CONVERGENCE = config["convergence"]
SENSITIVITY = config["sensitivity"]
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
    for x in SHEAR["rates_log10"] + [FIG5["rate_log10"]] + SENSITIVITY["rates_log10"]
}
SHEAR_RUN_KEYS = keys_used_by(config, "shear", "shear_run")
PRESSURE_RUN_KEYS = keys_used_by(config, "shear", "pressure_run")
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


def evenly_spaced(end, n):
    """``n`` values from 0 to ``end``, the last exactly ``end``."""
    return [end * k / (n - 1) for k in range(n - 1)] + [end]


def movie_collision_params(wildcards):
    """``run_params`` with movies.frames snapshots from t = 0 to the Fig. 1 time."""
    times = evenly_spaced(FIG1["t_snapshot_d_over_V"], MOVIES["frames"])
    return {**run_params(wildcards), "snapshots_d_over_V": times}


def collide_n_inputs(wildcards):
    """The particles of a threshold_n sample: seeds 2s (A) and 2s + 1 (B) of size N."""
    s = int(wildcards.sample)
    return {
        k: expand(rules.grain_n.output.particle, N=wildcards.N, seed=2 * s + i)[0]
        for i, k in enumerate("ab")
    }


def run_params_no_snapshots(wildcards):
    """``run_params`` without snapshots (the threshold_n and ablation runs)."""
    return {**run_params(wildcards), "snapshots_d_over_V": []}


def collide_n_runtime(wildcards, threads, attempt):
    """Wall-time request of a threshold_n collision [minutes]."""
    return collide_runtime(wildcards, threads, attempt, int(wildcards.N))


def threshold_n_runs():
    """The threshold_n collision files: every N of threshold_n.N, speed, sample."""
    return expand(
        rules.collide_n.output.run,
        N=THRESHOLD_N["N"],
        V=[label(v) for v in COLLISION["V"]],
        b=label(THRESHOLD_N["b"]),
        sample=range(THRESHOLD_N["samples"]),
    )


def convergence_runs():
    """The time-step study's collision files: every dt, speed and sample."""
    return expand(
        rules.collide_dt.output.run,
        N=CONVERGENCE["N"],
        dt=list(DT_OF),
        V=[label(v) for v in CONVERGENCE["V"]],
        b=label(CONVERGENCE["b"]),
        sample=range(CONVERGENCE["samples"]),
    )


def convergence_collision(wildcards):
    """The collision section with the run's own time step and the study's longest run."""
    return {
        **COLLISION_RUN_KEYS,
        "dt": DT_OF[wildcards.dt],
        "t_max_D_over_V": CONVERGENCE["t_max_D_over_V"],
    }


def convergence_runtime(wildcards, threads, attempt):
    """Wall-time request of a time-step study's collision [minutes]: a grid run's, scaled
    by its smaller time step and its longer t_max."""
    scale = (COLLISION["dt"] / DT_OF[wildcards.dt]) * (
        CONVERGENCE["t_max_D_over_V"] / COLLISION["t_max_D_over_V"]
    )
    return collide_runtime(wildcards, threads, attempt, int(wildcards.N)) * math.ceil(
        scale
    )


def grain_seeds(sample):
    """Particle seeds of shear sample s: seed_base + s M ... seed_base + s M + M - 1."""
    first = SHEAR["seed_base"] + int(sample) * SHEAR["M"]
    return list(range(first, first + SHEAR["M"]))


def shear_setup_inputs(wildcards):
    return expand(
        rules.grain.output.particle, N=wildcards.N, seed=grain_seeds(wildcards.sample)
    )


def shear_run_params(wildcards):
    """What identifies one shear run: gamma_dot* [sqrt(k_n/m)] and its log10, the sample,
    what the box holds (volume or pressure) and the run keys of the shear section (with
    those of the pressure control for a pressure-controlled run)."""
    lg = RATE_OF[wildcards.rate]
    pressure = PRESSURE_RUN_KEYS if wildcards.control == "pressure" else {}
    return {
        "gamma_dot": 10.0**lg,
        "rate_log10": lg,
        "sample": int(wildcards.sample),
        "N": int(wildcards.N),
        "control": wildcards.control,
        **SHEAR_RUN_KEYS,
        **pressure,
    }


def matched_volume_runs(wildcards):
    """The volume-controlled runs whose P_yy a pressure-controlled run holds
    (shear.pressure_target volume_runs): every sample at the same N and rate; none for a
    volume-controlled run or a target of shear.pressure."""
    if wildcards.control != "pressure" or SHEAR["pressure_target"] != "volume_runs":
        return []
    return shear_runs([wildcards.N], [RATE_OF[wildcards.rate]], ["volume"])


def movie_shear_params(wildcards):
    """``shear_run_params`` with movies.frames snapshots from strain 0 to the end."""
    frames = evenly_spaced(SHEAR["strain_end"], MOVIES["frames"])
    return {**shear_run_params(wildcards), "snapshot_strains": frames}


def shear_runs(sizes, rates, controls=None):
    """Shear run files for every (N, control, rate, sample) with N in ``sizes``, rates as
    log10, controls those of the shear section unless given, the samples of each N and
    control (``crush.config.shear_samples``)."""
    return [
        path
        for n in sizes
        for control in (SHEAR["controls"] if controls is None else controls)
        for path in expand(
            rules.shear_run.output.run,
            N=n,
            control=control,
            rate=[rate_label(x) for x in rates],
            sample=range(shear_samples(SHEAR, n, control)),
        )
    ]


def fig5_run(pattern=None):
    """The Fig. 5 run's file (of rule shear_run, or of the output ``pattern``)."""
    return expand(
        pattern or rules.shear_run.output.run,
        N=FIG5["N"],
        control=FIG5["control"],
        rate=rate_label(FIG5["rate_log10"]),
        sample=FIG5["sample"],
    )[0]


# ---------------------------------------------------------------------------------------
# The sensitivity study (rules/sensitivity.smk): one configuration per variant.


def sens_grain(variant, n, seed):
    """A sensitivity particle file: N discs, seed, the variant's rest length."""
    rest = VARIANT[variant]["packing"]["rest_length"]
    return expand(rules.sens_grain.output.particle, rest=rest, N=n, seed=seed)[0]


def sens_collide_inputs(wildcards):
    """The particles of a sensitivity collision: seeds 2s (A) and 2s + 1 (B)."""
    s = int(wildcards.sample)
    return {
        k: sens_grain(wildcards.variant, SENSITIVITY["N"], 2 * s + i)
        for i, k in enumerate("ab")
    }


def sens_shear_setup_inputs(wildcards):
    return [
        sens_grain(wildcards.variant, wildcards.N, seed)
        for seed in grain_seeds(wildcards.sample)
    ]


def sens_shear_params(wildcards):
    """``shear_run_params`` of a sensitivity run: the variant's shear keys and control,
    to sensitivity.strain_end; under pressure control at the variant's shear.pressure
    (the study's runs have no volume-controlled partners to match)."""
    lg = RATE_OF[wildcards.rate]
    end = SENSITIVITY["strain_end"]
    cfg, control = VARIANT[wildcards.variant], VARIANT_CONTROL[wildcards.variant]
    pressure = {}
    if control == "pressure":
        pressure = {
            **keys_used_by(cfg, "shear", "pressure_run"),
            "pressure_target": "setup",
        }
    return {
        "gamma_dot": 10.0**lg,
        "rate_log10": lg,
        "sample": int(wildcards.sample),
        "N": int(wildcards.N),
        "control": control,
        **keys_used_by(cfg, "shear", "shear_run"),
        **pressure,
        "strain_end": end,
        "snapshot_strains": [0.0, end],
    }


def sensitivity_inputs(wildcards):
    """Every variant's runs, by the variant's place in sensitivity.variants:
    ``collision_<k>`` and ``shear_<k>`` for the experiments it reaches."""
    out = {}
    for k, (name, changes) in enumerate(SENSITIVITY["variants"].items()):
        reach = experiments(changes)
        if "collision" in reach:
            out[f"collision_{k}"] = expand(
                rules.sens_collide.output.run,
                variant=name,
                V=[label(v) for v in SENSITIVITY["V"]],
                b=label(SENSITIVITY["b"]),
                sample=range(SENSITIVITY["samples"]),
            )
        if "shear" in reach:
            out[f"shear_{k}"] = expand(
                rules.sens_shear_run.output.run,
                variant=name,
                N=SENSITIVITY["shear_N"],
                rate=[rate_label(x) for x in SENSITIVITY["rates_log10"]],
                sample=range(SENSITIVITY["shear_samples"]),
            )
    return out


# ---------------------------------------------------------------------------------------
# Resource estimates (what a cluster job asks for; a profile may override them). Wall
# time from the engine's speed on one thread (README, "Speed": ~1.5e7 particle-steps/s),
# at most 2x from more threads, with a safety factor; it doubles on each retry.

ENGINE_RATE = 1.5e7  # particle-steps per second, one thread
RUNTIME_SAFETY = 3.0
STARTUP_MIN = 10  # imports, Numba compilation or cache load, I/O


def collide_runtime(wildcards, threads, attempt, n=None):
    """Wall-time request of a collision run of two particles of ``n`` discs (default
    packing.N) [minutes]."""
    n = PACKING["N"] if n is None else n
    V = V_OF[wildcards.V]
    D = particle_diameter(n, PACKING["phi"])
    t_max = COLLISION["t_max_D_over_V"] * D / V
    if is_fig1_run(wildcards) and n == PACKING["N"]:
        t_max = max(t_max, FIG1["t_snapshot_d_over_V"] / V)
    particle_steps = 2 * n * t_max / COLLISION["dt"]
    seconds = particle_steps / (ENGINE_RATE * min(max(threads, 1), 2))
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def relax_runtime(wildcards, attempt):
    """Wall-time request of a packing relaxation [minutes]."""
    return attempt * (STARTUP_MIN + math.ceil(PACKING["N"] / 100))


def engine_mem_mb(factor=1):
    """Memory request of an engine job [MB]: interpreter and Numba, plus the discs."""
    return 1000 + math.ceil(factor * PACKING["N"] / 10)


SHEAR_ENGINE_RATE = (
    1.0e7  # particle-steps per second, one thread, bonded shear (README)
)


def shear_run_runtime(wildcards, threads, attempt):
    """Wall-time request of a shear run [minutes] (a run that hits it resumes from its
    checkpoint on the retry)."""
    steps = SHEAR["strain_end"] / (10.0 ** RATE_OF[wildcards.rate] * SHEAR["dt"])
    seconds = (
        SHEAR["M"]
        * int(wildcards.N)
        * steps
        / (SHEAR_ENGINE_RATE * min(max(threads, 1), 2))
    )
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def sens_collide_runtime(wildcards, threads, attempt):
    """Wall-time request of a sensitivity collision [minutes] (its variant's time step)."""
    dt = VARIANT[wildcards.variant]["collision"]["dt"]
    return collide_runtime(wildcards, threads, attempt, SENSITIVITY["N"]) * math.ceil(
        COLLISION["dt"] / dt
    )


def sens_shear_runtime(wildcards, threads, attempt):
    """Wall-time request of a sensitivity shear run [minutes]."""
    cfg = VARIANT[wildcards.variant]["shear"]
    steps = SENSITIVITY["strain_end"] / (10.0 ** RATE_OF[wildcards.rate] * cfg["dt"])
    seconds = (
        cfg["M"]
        * int(wildcards.N)
        * steps
        / (SHEAR_ENGINE_RATE * min(max(threads, 1), 2))
    )
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def shear_mem_mb(wildcards):
    """Memory request of a shear setup or run [MB]."""
    return 1000 + math.ceil(SHEAR["M"] * int(wildcards.N) / 5)

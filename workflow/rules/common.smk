# Helpers of the workflow: config validation (before any job runs), the run grid and its
# file-name labels, wildcard constraints, input functions and resource estimates.
# Included first by the Snakefile; the rule files hold rules only.

import math
import re
from pathlib import Path

import jsonschema
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from crush.packing import particle_diameter
from crush.params import ContactLaw, stable_dt_limit

SCHEMA = Path(workflow.basedir, "workflow", "schemas", "config.schema.yaml")


# ---------------------------------------------------------------------------------------
# Validation: the schema first (types, ranges, unknown keys), then the checks a schema
# cannot express. Every message names the offending key.


def config_key(path):
    """Dotted name of a config entry from its path: ('collision', 'V', 2) -> collision.V[2]."""
    name = ""
    for part in path:
        if isinstance(part, int):
            name += f"[{part}]"
        else:
            name += f".{part}" if name else str(part)
    return name or "(top level)"


def coerce_numbers(node, schema):
    """Strings where the schema asks for a number, integer or boolean, converted.

    YAML 1.1 reads ``5e-3`` (no dot) as a string, and ``--config key='{a: 1.0}'`` hands
    nested values over as strings; both are meant as numbers.
    """
    kind = schema.get("type")
    if kind == "object" and isinstance(node, dict):
        props = schema.get("properties", {})
        for key, value in node.items():
            if key in props:
                node[key] = coerce_numbers(value, props[key])
        return node
    if kind == "array" and isinstance(node, list):
        return [coerce_numbers(item, schema.get("items", {})) for item in node]
    if isinstance(node, str):
        text = node.strip()
        try:
            if kind == "integer":
                return int(text)
            if kind == "number":
                return float(text)
        except ValueError:
            return node
        if kind == "boolean" and text.lower() in ("true", "false"):
            return text.lower() == "true"
    return node


def schema_errors(config, schema):
    """One line per schema violation, naming the key."""
    lines = []
    validator = jsonschema.Draft202012Validator(schema)
    for err in sorted(validator.iter_errors(config), key=lambda e: list(map(str, e.path))):
        path = list(err.absolute_path)
        if err.validator == "additionalProperties":
            known = sorted(err.schema.get("properties", {}))
            for extra in sorted(set(err.instance) - set(known)):
                lines.append(
                    f"unknown config key {config_key(path + [extra])!r} "
                    f"(known keys{' of ' + config_key(path) if path else ''}: "
                    f"{', '.join(known)})"
                )
            continue
        desc = err.schema.get("description")
        lines.append(
            f"config key {config_key(path)!r}: {err.message}"
            + (f" ({' '.join(str(desc).split())})" if desc else "")
        )
    return lines


def label(x):
    """The file-name label of a speed or impact parameter: 0.032 -> '0.032', 0.0 -> '0'."""
    return f"{x:g}"


def check_config(config):
    """Validate ``config`` in place (schema defaults filled in); raise WorkflowError."""
    with open(SCHEMA) as fh:
        schema = yaml.safe_load(fh)
    coerce_numbers(config, schema)
    errors = schema_errors(config, schema)
    if errors:
        raise WorkflowError(
            "invalid configuration (workflow/schemas/config.schema.yaml):\n  "
            + "\n  ".join(errors)
        )
    validate(config, str(SCHEMA))  # fills in the schema's defaults

    errors = []
    coll = config["collision"]
    limit = stable_dt_limit(ContactLaw(**config["physics"]))
    if coll["dt"] >= limit:
        errors.append(
            f"config key 'collision.dt' = {coll['dt']:g}: at or beyond the engine's stable "
            f"limit {limit:.4g} sqrt(m/k_n) for this physics (crush.params.stable_dt_limit)"
        )
    for key in ("V", "b"):
        labels = [label(x) for x in coll[key]]
        if len(set(labels)) != len(labels):
            errors.append(
                f"config key 'collision.{key}' = {coll[key]}: values must differ in their "
                f"first 6 significant digits (file names use {labels})"
            )
    grid_v = {label(v) for v in coll["V"]}
    grid_b = {label(b) for b in coll["b"]}
    fig1, fig2 = config["fig1"], config["fig2"]
    if label(fig1["V"]) not in grid_v:
        errors.append(
            f"config key 'fig1.V' = {fig1['V']:g} is not one of collision.V = {coll['V']}: "
            "the Fig. 1 run is a run of the collision grid (add the speed to collision.V)"
        )
    if label(fig1["b"]) not in grid_b:
        errors.append(
            f"config key 'fig1.b' = {fig1['b']:g} is not one of collision.b = {coll['b']}"
        )
    if fig1["sample"] >= config["samples"]:
        errors.append(
            f"config key 'fig1.sample' = {fig1['sample']}: samples run from 0 to "
            f"samples - 1 = {config['samples'] - 1}"
        )
    missing = [v for v in fig2["V"] if label(v) not in grid_v]
    if missing:
        errors.append(
            f"config key 'fig2.V': {missing} not in collision.V = {coll['V']} "
            "(Fig. 2 plots runs of the collision grid)"
        )
    if label(fig2["b"]) not in grid_b:
        errors.append(
            f"config key 'fig2.b' = {fig2['b']:g} is not one of collision.b = {coll['b']}"
        )
    errors += shear_config_errors(config, limit)
    if errors:
        raise WorkflowError("invalid configuration:\n  " + "\n  ".join(errors))


def rate_label(lg):
    """The file-name label of a shear rate given as log10(gamma_dot*): -2.5 -> '1e-2.5'."""
    return f"1e{lg:g}"


def shear_config_errors(config, dt_limit):
    """The checks of the shear, fig5 and fig6 sections that the schema cannot express."""
    errors = []
    sh, fig5, fig6 = config["shear"], config["fig5"], config["fig6"]
    if sh["dt"] >= dt_limit:
        errors.append(
            f"config key 'shear.dt' = {sh['dt']:g}: at or beyond the engine's stable "
            f"limit {dt_limit:.4g} sqrt(m/k_n) for this physics"
        )
    rates = sh["rates_log10"] + [fig5["rate_log10"]]
    if len({rate_label(x) for x in rates}) != len(set(rates)):
        errors.append(
            f"config key 'shear.rates_log10' = {sh['rates_log10']}: values must differ in "
            "their first 6 significant digits (file names use them)"
        )
    late = [g for g in sh["snapshot_strains"] if g > sh["strain_end"]]
    if late:
        errors.append(
            f"config key 'shear.snapshot_strains': {late} beyond shear.strain_end = "
            f"{sh['strain_end']:g}"
        )
    if sh["sample_strain"] > sh["strain_end"]:
        errors.append(
            f"config key 'shear.sample_strain' = {sh['sample_strain']:g} exceeds "
            f"shear.strain_end = {sh['strain_end']:g}"
        )
    for name, fig in (("fig5", fig5), ("fig6", fig6)):
        if fig["N"] not in sh["N"]:
            errors.append(f"config key '{name}.N' = {fig['N']} is not one of shear.N = {sh['N']}")
    if fig5["sample"] >= sh["samples"]:
        errors.append(
            f"config key 'fig5.sample' = {fig5['sample']}: shear samples run from 0 to "
            f"shear.samples - 1 = {sh['samples'] - 1}"
        )
    missing = [g for g in fig5["strains"] if g not in sh["snapshot_strains"]]
    if missing:
        errors.append(
            f"config key 'fig5.strains': {missing} not in shear.snapshot_strains = "
            f"{sh['snapshot_strains']} (the runs record snapshots only there)"
        )
    missing = [x for x in fig6["rates_log10"] if x not in sh["rates_log10"]]
    if missing:
        errors.append(
            f"config key 'fig6.rates_log10': {missing} not in shear.rates_log10 = "
            f"{sh['rates_log10']}"
        )
    return errors


check_config(config)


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

V_OF = {label(v): v for v in COLLISION["V"]}
B_OF = {label(b): b for b in COLLISION["b"]}
SAMPLES = list(range(config["samples"]))
SEEDS = list(range(2 * config["samples"]))  # sample s: seeds 2s (body A), 2s + 1 (B)
RATE_OF = {rate_label(x): x for x in SHEAR["rates_log10"] + [FIG5["rate_log10"]]}
SHEAR_SAMPLES = list(range(SHEAR["samples"]))


wildcard_constraints:
    seed=r"\d+",
    sample=r"\d+",
    V="|".join(re.escape(x) for x in V_OF),
    b="|".join(re.escape(x) for x in B_OF),
    N=r"\d+",
    rate="|".join(re.escape(x) for x in RATE_OF),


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


def collision_runs(speeds, impacts):
    """Collision files for every (V, b, sample) with V in ``speeds``, b in ``impacts``."""
    return expand(
        rules.collide.output.run,
        V=[label(v) for v in speeds],
        b=[label(b) for b in impacts],
        sample=SAMPLES,
    )


def fig1_run():
    return expand(
        rules.collide.output.run,
        V=label(FIG1["V"]),
        b=label(FIG1["b"]),
        sample=FIG1["sample"],
    )[0]


def grain_seeds(sample):
    """Particle seeds of shear sample s: seed_base + s M ... seed_base + s M + M - 1."""
    first = SHEAR["seed_base"] + int(sample) * SHEAR["M"]
    return list(range(first, first + SHEAR["M"]))


def shear_setup_inputs(wildcards):
    return expand(rules.grain.output.particle, N=wildcards.N, seed=grain_seeds(wildcards.sample))


def shear_run_params(wildcards):
    """What identifies one shear run: gamma_dot* [sqrt(k_n/m)] and its log10, the sample,
    and the run control of the shear section."""
    keys = ("dt", "strain_end", "sample_strain", "snapshot_strains")
    lg = RATE_OF[wildcards.rate]
    return {"gamma_dot": 10.0**lg, "rate_log10": lg, "sample": int(wildcards.sample),
            "N": int(wildcards.N), **{k: SHEAR[k] for k in keys}}


def shear_runs(sizes, rates):
    """Shear run files for every (N, rate, sample) with N in ``sizes``, rates as log10."""
    return expand(
        rules.shear_run.output.run,
        N=sizes,
        rate=[rate_label(x) for x in rates],
        sample=SHEAR_SAMPLES,
    )


def fig5_run():
    return expand(
        rules.shear_run.output.run,
        N=FIG5["N"],
        rate=rate_label(FIG5["rate_log10"]),
        sample=FIG5["sample"],
    )[0]


# ---------------------------------------------------------------------------------------
# Resource estimates (what a cluster job asks for; a profile may override them). Wall
# time from the engine's speed on one thread (README, "Speed": ~1.5e7 particle-steps/s),
# at most 2x from more threads, with a safety factor; it doubles on each retry.

ENGINE_RATE = 1.5e7  # particle-steps per second, one thread
RUNTIME_SAFETY = 3.0
STARTUP_MIN = 10  # imports, Numba compilation or cache load, I/O


def collide_runtime(wildcards, threads, attempt):
    """Wall-time request of a collision run [minutes]."""
    V = V_OF[wildcards.V]
    D = particle_diameter(PACKING["N"], PACKING["phi"])
    t_max = COLLISION["t_max_D_over_V"] * D / V
    if is_fig1_run(wildcards):
        t_max = max(t_max, FIG1["t_snapshot_d_over_V"] / V)
    particle_steps = 2 * PACKING["N"] * t_max / COLLISION["dt"]
    seconds = particle_steps / (ENGINE_RATE * min(max(threads, 1), 2))
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def relax_runtime(wildcards, attempt):
    """Wall-time request of a packing relaxation [minutes]."""
    return attempt * (STARTUP_MIN + math.ceil(PACKING["N"] / 100))


def engine_mem_mb(factor=1):
    """Memory request of an engine job [MB]: interpreter and Numba, plus the discs."""
    return 1000 + math.ceil(factor * PACKING["N"] / 10)


SHEAR_ENGINE_RATE = 1.0e7  # particle-steps per second, one thread, bonded shear (README)


def shear_run_runtime(wildcards, threads, attempt):
    """Wall-time request of a shear run [minutes] (a run that hits it resumes from its
    checkpoint on the retry)."""
    steps = SHEAR["strain_end"] / (10.0 ** RATE_OF[wildcards.rate] * SHEAR["dt"])
    seconds = SHEAR["M"] * int(wildcards.N) * steps / (SHEAR_ENGINE_RATE * min(max(threads, 1), 2))
    return attempt * (STARTUP_MIN + math.ceil(RUNTIME_SAFETY * seconds / 60))


def shear_mem_mb(wildcards):
    """Memory request of a shear setup or run [MB]."""
    return 1000 + math.ceil(SHEAR["M"] * int(wildcards.N) / 5)

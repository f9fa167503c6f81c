"""The workflow's configuration: validation against the schema and the checks a schema
cannot express (every message names the offending key), and the file-name labels of the
run grid. ``workflow/rules/common.smk`` calls ``check`` before any job starts; the tests
call it directly.
"""

import copy
import math
import os

import jsonschema

from .params import ContactLaw, check_time_step, particle_max_speed
from .plan import (
    as_list,
    experiments,
    job_estimate,
    label,
    largest_job_discs,
    rate_label,
    shear_samples,
)
from .schema import SCHEMA, load_schema
from .stats import BLOCKS

#: the most jobs a configuration may ask for. Snakemake builds the whole job graph, and
#: checks every output, before the first job starts, in a time that grows faster than the
#: number of jobs: a dry run of the default grid took 8 s for about 1 100 jobs and 190 s
#: (0.5 GB) for about 11 000 on a 2-core machine; the paper-scale campaign has under 2 000.
MAX_JOBS = 20_000
#: memory of one engine job: the interpreter with NumPy, xarray and Numba's compiled
#: kernels [bytes] ...
JOB_BASE_BYTES = 300e6
#: ... plus this much per disc it simulates [bytes]: measured 2.0 kB per disc (peak
#: resident memory of a collision of two 20 000-disc particles with three snapshots, less
#: the interpreter's), doubled for longer series and more snapshots
BYTES_PER_DISC = 4096
#: environment variable that sets the memory one job may use [GB] where the jobs run on
#: other machines (a cluster's nodes) than the one that checks the configuration; by
#: default the physical memory of this machine
MEMORY_ENV = "CRUSH_JOB_MEMORY_GB"


class ConfigError(ValueError):
    """The configuration is invalid; the message lists every problem, by key."""


def fill_defaults(node, schema):
    """Fill in the schema's defaults where ``node`` has no value, depth first (an absent
    section gets its default, then the defaults of its own keys)."""
    if schema.get("type") != "object" or not isinstance(node, dict):
        return node
    for key, sub in schema.get("properties", {}).items():
        if key not in node and "default" in sub:
            node[key] = copy.deepcopy(sub["default"])
        if key in node:
            fill_defaults(node[key], sub)
    return node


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

    YAML 1.1 reads ``5e-3`` and ``1e6`` (no dot) as strings, and ``--config key='{a:
    1.0}'`` hands nested values over as strings; both are meant as numbers. A whole number
    where the schema asks for an integer (``samples: 2.0``, ``'1e6'``) becomes that
    integer; any other value there stays, for the schema to refuse.
    """
    for alternative in schema.get("anyOf", ()):  # one N or a list of them
        if (alternative.get("type") == "array") == isinstance(node, list):
            return coerce_numbers(node, alternative)
    kind = schema.get("type")
    if kind == "object" and isinstance(node, dict):
        props = schema.get("properties", {})
        for key, value in node.items():
            if key in props:
                node[key] = coerce_numbers(value, props[key])
        return node
    if kind == "array" and isinstance(node, list):
        return [coerce_numbers(item, schema.get("items", {})) for item in node]
    if kind == "integer" and isinstance(node, float) and node.is_integer():
        return int(node)  # 2.0 for an integer key is 2 (range(), file names)
    if isinstance(node, str):
        text = node.strip()
        try:
            if kind == "integer":
                try:
                    return int(text)
                except ValueError:  # 1e6, as YAML 1.1 hands it over: a whole number
                    number = float(text)
                    return int(number) if number.is_integer() else node
            if kind == "number":
                return float(text)
        except (ValueError, OverflowError):
            return node
        if kind == "boolean" and text.lower() in ("true", "false"):
            return text.lower() == "true"
    return node


def nonfinite_errors(node, path=()):
    """One line for every number of the configuration that is NaN or infinite: no key of
    the model takes one (a NaN passes every range check of the schema, and an infinite
    bond factor bonds every pair)."""
    if isinstance(node, dict):
        return [e for k, v in node.items() for e in nonfinite_errors(v, (*path, k))]
    if isinstance(node, list):
        return [e for k, v in enumerate(node) for e in nonfinite_errors(v, (*path, k))]
    if isinstance(node, float) and not math.isfinite(node):
        return [f"config key {config_key(path)!r} = {node}: must be a finite number"]
    return []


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


def keys_used_by(config, section, rule, schema=None):
    """The entries of ``config[section]`` that ``rule`` receives as params (so that
    changing one reruns the rule): the keys whose schema entry lists the rule under
    ``x-used-by``. The schema tags every key of such a section with the rules that read
    it, ``grid`` (the run grid: wildcards) or ``control`` (run control that does not change
    results), so a new key cannot miss its rule unnoticed (tests/test_config.py)."""
    props = (schema or load_schema())["properties"][section]["properties"]
    return {k: config[section][k] for k, sub in props.items()
            if rule in sub.get("x-used-by", ())}


def speed_errors(key, speeds, law, dts):
    """One line for each collision speed of ``speeds`` (config ``key``) beyond what the
    contact law resolves at the time steps ``dts`` (``crush.params.particle_max_speed``)."""
    errors = []
    for dt in as_list(dts):
        if not (isinstance(dt, (int, float)) and dt > 0):
            continue  # the time step's own check names it
        limit = particle_max_speed(law, dt)
        fast = [v for v in as_list(speeds) if v > limit]
        if fast:
            errors.append(f"config key '{key}': {fast} beyond {limit:.4g} d sqrt(k_n/m), "
                          f"the fastest collision the contact law resolves at dt = {dt:g} "
                          "(crush.params.particle_max_speed, docs/model.md section 6)")
    return errors


def check(config, schema_path=SCHEMA):
    """Validate ``config`` in place (numbers given as strings converted, the schema's
    defaults filled in); raise ``ConfigError`` naming every bad key."""
    schema = load_schema(schema_path)
    fill_defaults(config, schema)  # before the checks: a default is checked like a value
    coerce_numbers(config, schema)
    errors = nonfinite_errors(config) + schema_errors(config, schema)
    if errors:
        raise ConfigError(
            "invalid configuration (workflow/schemas/config.schema.yaml):\n  "
            + "\n  ".join(errors)
        )

    coll = config["collision"]
    law = ContactLaw(**config["physics"])
    errors = time_step_errors("collision.dt", coll["dt"], law)
    for key, speeds, dts in (("collision.V", coll["V"], [coll["dt"]]),
                             ("convergence.V", config["convergence"]["V"],
                              config["convergence"]["dt"]),
                             ("sensitivity.V", config["sensitivity"]["V"], [coll["dt"]])):
        errors += speed_errors(key, speeds, law, dts)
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
    off = [b for b in as_list(fig2["b"]) if label(b) not in grid_b]
    if off:
        errors.append(
            f"config key 'fig2.b' = {fig2['b']}: {off} not in collision.b = {coll['b']}"
        )
    tn = config["threshold_n"]
    if tn["N"] and label(tn["b"]) not in grid_b:
        errors.append(
            f"config key 'threshold_n.b' = {tn['b']:g} is not one of collision.b = "
            f"{coll['b']} (the runs at packing.N come from the grid)"
        )
    if config["packing"]["N"] in tn["N"]:
        errors.append(
            f"config key 'threshold_n.N' = {tn['N']}: packing.N = {config['packing']['N']} "
            "comes from the collision grid; list only the other sizes"
        )
    errors += shear_config_errors(config, law)
    errors += regime_errors(config)
    errors += size_errors(config)
    if errors:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(errors))
    return config


def time_step_errors(key, dt, law):
    """``[message]`` naming the config ``key`` if ``dt`` is not a stable time step for
    ``law`` (``params.check_time_step``), else ``[]``."""
    try:
        check_time_step(dt, law)
    except ValueError as err:
        return [f"config key {key!r} = {dt:g}: {err}"]
    return []


def samples_by_errors(sh):
    """The checks of shear.samples_by and shear.pressure_target."""
    errors, seen = [], set()
    for entry in sh["samples_by"]:
        pair = (entry["N"], entry["control"])
        if entry["N"] not in sh["N"]:
            errors.append(f"config key 'shear.samples_by': N = {entry['N']} is not one of "
                          f"shear.N = {sh['N']}")
        if entry["control"] not in sh["controls"]:
            errors.append(f"config key 'shear.samples_by': control {entry['control']!r} is "
                          f"not one of shear.controls = {sh['controls']}")
        if pair in seen:
            errors.append(f"config key 'shear.samples_by': N = {entry['N']}, control "
                          f"{entry['control']!r} given twice")
        seen.add(pair)
    lo, hi = sh["pressure_window"]
    if not lo < hi:
        errors.append(f"config key 'shear.pressure_window' = {sh['pressure_window']}: the "
                      "window must run from a smaller to a larger strain")
    if sh["pressure_target"] == "volume_runs" and "pressure" in sh["controls"]:
        if hi - lo < BLOCKS * sh["sample_strain"]:
            errors.append(f"config key 'shear.pressure_window' = {sh['pressure_window']}: "
                          f"shorter than {BLOCKS} samples of the time series (shear."
                          f"sample_strain = {sh['sample_strain']:g}), too few for the "
                          "block mean's error")
        if "volume" not in sh["controls"]:
            errors.append("config key 'shear.pressure_target' = 'volume_runs' needs volume "
                          f"in shear.controls = {sh['controls']}")
        if hi > sh["strain_end"]:
            errors.append(f"config key 'shear.pressure_window' = {sh['pressure_window']}: "
                          f"ends past shear.strain_end = {sh['strain_end']:g} (the volume-"
                          "controlled runs must cover it)")
        for n in sh["N"]:
            if (shear_samples(sh, n, "pressure") > 0 and "volume" in sh["controls"]
                    and shear_samples(sh, n, "volume") == 0):
                errors.append(f"config key 'shear.pressure_target' = 'volume_runs': N = {n} "
                              "has pressure-controlled runs but no volume-controlled ones")
    return errors


def shear_config_errors(config, law):
    """The checks of the shear, fig5 and fig6 sections that the schema cannot express."""
    sh, fig5, fig6 = config["shear"], config["fig5"], config["fig6"]
    errors = time_step_errors("shear.dt", sh["dt"], law)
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
    errors += samples_by_errors(sh)
    for name, fig in (("fig5", fig5), ("fig6", fig6)):
        off = [n for n in as_list(fig["N"]) if n not in sh["N"]]
        if off:
            errors.append(f"config key '{name}.N' = {fig['N']}: {off} not in shear.N = "
                          f"{sh['N']}")
    n5 = shear_samples(sh, fig5["N"], fig5["control"])
    if fig5["sample"] >= n5:
        errors.append(
            f"config key 'fig5.sample' = {fig5['sample']}: the shear runs of N = {fig5['N']} "
            f"under {fig5['control']} control have samples 0 to {n5 - 1}"
        )
    for n in as_list(fig6["N"]):
        if "volume" in sh["controls"] and shear_samples(sh, n, "volume") == 0:
            errors.append(f"config key 'fig6.N': N = {n} has no volume-controlled shear runs "
                          "(shear.samples_by)")
    missing = [g for g in fig5["strains"] if g not in sh["snapshot_strains"]]
    if missing:
        errors.append(
            f"config key 'fig5.strains': {missing} not in shear.snapshot_strains = "
            f"{sh['snapshot_strains']} (the runs record snapshots only there)"
        )
    if fig5["control"] not in sh["controls"]:
        errors.append(
            f"config key 'fig5.control' = {fig5['control']!r} is not one of shear.controls = "
            f"{sh['controls']}"
        )
    missing = [x for x in fig6["rates_log10"] if x not in sh["rates_log10"]]
    if missing:
        errors.append(
            f"config key 'fig6.rates_log10': {missing} not in shear.rates_log10 = "
            f"{sh['rates_log10']}"
        )
    return errors


def regime_errors(config):
    """The checks of the regime section that the schema cannot express: a (N, P, rate) in
    one grid only, labels that tell pressures and rates apart, snapshot and flatness
    windows that a run reaches."""
    errors, seen, reg = [], {}, config["regime"]
    for k, g in enumerate(reg["grids"]):
        key = f"regime.grids[{k}]"
        for name, values, lab in (("P", g["P"], label), ("rates_log10", g["rates_log10"],
                                                         rate_label)):
            if len({lab(x) for x in values}) != len(values):
                errors.append(f"config key '{key}.{name}' = {values}: values must differ "
                              "in their first 6 significant digits (file names use them)")
        if g["strain_end"] < config["shear"]["sample_strain"] * 2 * BLOCKS:
            errors.append(f"config key '{key}.strain_end' = {g['strain_end']:g}: shorter "
                          f"than {2 * BLOCKS} samples of shear.sample_strain = "
                          f"{config['shear']['sample_strain']:g} (the early window's block "
                          "errors need them)")
        for p in g["P"]:
            for lg in g["rates_log10"]:
                cell = (g["N"], label(p), rate_label(lg))
                if cell in seen:
                    errors.append(f"config key '{key}': N = {g['N']}, P = {p:g}, rate "
                                  f"10^{lg:g} is also in regime.grids[{seen[cell]}]")
                seen.setdefault(cell, k)
    for k, (early, late) in enumerate(reg["flatness_windows"]):
        if not (early[0] < early[1] <= late[0] < late[1]):
            errors.append(f"config key 'regime.flatness_windows[{k}]' = {[early, late]}: "
                          "the early window must run from a smaller to a larger strain and "
                          "end where the late one starts or before")
    return errors


def job_memory_limit():
    """Memory one job may use [bytes]: ``$CRUSH_JOB_MEMORY_GB`` if set, else this machine's
    physical memory."""
    text = os.environ.get(MEMORY_ENV)
    if text is not None:
        try:
            gb = float(text)
        except ValueError:
            gb = math.nan
        if not (math.isfinite(gb) and gb > 0):
            raise ConfigError(f"environment variable {MEMORY_ENV} = {text!r}: must be a "
                              "positive number of gigabytes")
        return gb * 1e9
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def memory_error(discs, what):
    """The reason a job simulating ``discs`` discs cannot run here (``JOB_BASE_BYTES +
    BYTES_PER_DISC`` per disc against ``job_memory_limit``), or None: the workflow's check,
    for the command line and the Python API too. ``what`` names the input that sets the
    size (a config key, a flag)."""
    need, limit = JOB_BASE_BYTES + BYTES_PER_DISC * discs, job_memory_limit()
    if need <= limit:
        return None
    return (f"{what}: {discs} discs need about {need / 1e9:.3g} GB, more than the "
            f"{limit / 1e9:.3g} GB a job may use (this machine's memory, or ${MEMORY_ENV})")


def size_errors(config):
    """The configuration's size against what the workflow and the machine can hold: the
    number of jobs (``MAX_JOBS``) and the memory of the largest engine job
    (``JOB_BASE_BYTES + BYTES_PER_DISC`` per disc) against ``job_memory_limit``."""
    errors = []
    jobs = job_estimate(config)
    if jobs > MAX_JOBS:
        errors.append(
            f"the configuration asks for about {jobs} jobs, more than {MAX_JOBS} (Snakemake "
            "builds the whole job graph before the first job, in a time that grows faster "
            "than the number of jobs): fewer samples (samples, threshold_n.samples, "
            "convergence.samples, sensitivity.samples, shear.samples) or a smaller grid")
    discs = largest_job_discs(config)
    error = memory_error(discs, "the largest job")
    if error:
        errors.append(f"{error}: smaller packing.N, threshold_n.N, shear.M or shear.N")
    return errors


def variant_config(config, name, overrides):
    """The configuration of variant ``name``: a copy of ``config`` with the keys of
    ``overrides`` changed, validated by the schema, and the variant's shear control (the
    override's, else the first of shear.controls). Returns ``(config, control)``."""
    experiments(overrides)
    cfg = copy.deepcopy(config)
    for section, keys in overrides.items():
        if section != "control":
            cfg[section].update(copy.deepcopy(keys))
    try:
        check(cfg)
    except ConfigError as err:
        raise ConfigError(f"sensitivity variant {name!r}: {err}") from None
    return cfg, overrides.get("control", cfg["shear"]["controls"][0])

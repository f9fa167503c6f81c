"""crush.config: the workflow's configuration checks, called directly (the Snakemake-level
tests in test_workflow.py check that a bad config stops the workflow before any job)."""

import copy
from pathlib import Path

import pytest
import yaml

from crush import config as C
from crush import plan

ROOT = Path(__file__).resolve().parents[1]


def default():
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


@pytest.mark.parametrize("name", ["config.yaml", "test.yaml", "paper.yaml"])
def test_shipped_configs_pass(name):
    cfg = yaml.safe_load((ROOT / "config" / name).read_text())
    assert C.check(cfg) is cfg


def test_defaults_filled_in_depth():
    """An absent section takes its default, then the defaults of its own keys."""
    cfg = default()
    del cfg["physics"]
    del cfg["shear"]["settle_window"]
    C.check(cfg)
    assert cfg["physics"]["F0_t"] == 5.0e-3 and cfg["physics"]["spring_only"] is False
    assert cfg["shear"]["settle_window"] == 100.0


def test_numbers_given_as_strings_are_numbers():
    cfg = default()
    cfg["physics"]["F0_n"] = "4e-3"  # YAML 1.1 reads this as a string
    cfg["samples"] = "2"
    C.check(cfg)
    assert cfg["physics"]["F0_n"] == 4e-3 and cfg["samples"] == 2


@pytest.mark.parametrize("edit, key", [
    (lambda c: c["physics"].update(k_tt=1.0), "physics.k_tt"),
    (lambda c: c["packing"].update(phi=0.95), "packing.phi"),
    (lambda c: c["collision"].update(dt=0.09), "collision.dt"),
    (lambda c: c["shear"].update(dt=0.5), "shear.dt"),
    (lambda c: c["fig5"].update(strains=[0.7]), "fig5.strains"),
    (lambda c: c["collision"].update(V=[0.01, 0.0100000001]), "collision.V"),
])
def test_bad_values_name_their_key(edit, key):
    cfg = default()
    edit(cfg)
    with pytest.raises(C.ConfigError, match="invalid configuration") as err:
        C.check(copy.deepcopy(cfg))
    assert key in str(err.value)


def test_file_name_labels():
    assert plan.label(0.032) == "0.032" and plan.label(0.0) == "0"
    assert plan.rate_label(-2.5) == "1e-2.5"


def test_every_shear_key_says_who_uses_it():
    """Each key of the shear section names the rules it is a param of, or ``grid`` /
    ``control``; the setup and the run get exactly their keys (a key the schema tags for
    a rule reaches that rule's params, and its change reruns it)."""
    props = C.load_schema()["properties"]["shear"]["properties"]
    allowed = {"shear_setup", "shear_run", "pressure_run", "grid", "control"}
    for key, sub in props.items():
        assert sub.get("x-used-by") and set(sub["x-used-by"]) <= allowed, key
    cfg = C.check(default())
    assert set(C.keys_used_by(cfg, "shear", "shear_setup")) == {
        "M", "pressure", "phi_start", "barostat_time", "barostat_modulus", "settle_window",
        "settle_tolerance", "rest_kinetic", "settle_max_time", "dt", "compress_speed"}
    assert set(C.keys_used_by(cfg, "shear", "shear_run")) == {
        "pressure", "barostat_time", "barostat_modulus", "dt", "strain_end", "sample_strain",
        "snapshot_strains", "ramp_strain"}
    assert C.keys_used_by(cfg, "shear", "shear_run")["dt"] == cfg["shear"]["dt"]
    assert set(C.keys_used_by(cfg, "shear", "pressure_run")) == {
        "pressure_target", "pressure_window"}


def test_samples_per_size_and_control():
    """shear.samples_by changes the samples of one (N, control) only; the setups of an N
    serve its largest control; fig6.N is one N or a list (strings converted)."""
    cfg = C.check(merged(default(), {
        "shear": {"N": [200, 400], "samples": 1,
                  "samples_by": [{"N": 200, "control": "volume", "samples": 3},
                                 {"N": 400, "control": "pressure", "samples": 0}]},
        "fig6": {"N": ["200", "400"]}}))
    sh = cfg["shear"]
    assert [plan.shear_samples(sh, n, c) for n in (200, 400) for c in ("volume", "pressure")] \
        == [3, 1, 1, 0]
    assert [plan.shear_setup_samples(sh, n) for n in (200, 400)] == [3, 1]
    assert plan.as_list(cfg["fig6"]["N"]) == [200, 400] and plan.as_list(cfg["fig5"]["N"]) == [200]


#: (override merged into config/config.yaml, the key the error must name)
BAD_CONFIGS = [
    ({"movies": {"frames": 1}}, "movies.frames"),
    ({"criterion_ablation": "yes"}, "criterion_ablation"),
    ({"bogus": 1}, "'bogus'"),
    ({"packing": {"bogus": 1}}, "packing.bogus"),
    ({"collision": {"V_max": 1.0}}, "collision.V_max"),
    ({"packing": {"N": 0}}, "packing.N"),
    ({"packing": {"N": 98}}, "packing.N"),
    ({"packing": {"N": 501}}, "packing.N"),
    ({"packing": {"N": "many"}}, "packing.N"),
    ({"packing": {"phi": 0.0}}, "packing.phi"),
    ({"packing": {"phi": 0.9}}, "packing.phi"),
    ({"packing": {"u": -1.0e-3}}, "packing.u"),
    ({"packing": {"u": 0.0}}, "packing.u"),
    ({"collision": {"V": [0.01, -0.02]}}, "collision.V[1]"),
    ({"collision": {"V": [0.0, 0.032]}}, "collision.V[0]"),
    ({"collision": {"b": [0.0, 1.0]}}, "collision.b[1]"),
    ({"collision": {"b": [-0.1, 0.6]}}, "collision.b[0]"),
    ({"collision": {"dt": 0.09}}, "collision.dt"),
    ({"physics": {"eta_t": 3.0}}, "collision.dt"),  # the limit falls to 1/36
    ({"physics": {"mu": "high"}}, "physics.mu"),
    ({"samples": 0}, "samples"),
    ({"fig1": {"sample": 3}}, "fig1.sample"),
    ({"fig2": {"V": [0.004, 0.07]}}, "fig2.V"),
    ({"fig2": {"b": 0.5}}, "fig2.b"),
    ({"fig2": {"b": [0.0, 0.5]}}, "fig2.b"),
    ({"fig2": {"b": [0.0, 1.2]}}, "fig2.b"),
    ({"shear": {"N": [99]}}, "shear.N[0]"),
    ({"shear": {"M": 1}}, "shear.M"),
    ({"shear": {"pressure": 0.0}}, "shear.pressure"),
    ({"shear": {"ramp_strain": -0.1}}, "shear.ramp_strain"),
    ({"shear": {"controls": ["volume", "stress"]}}, "shear.controls[1]"),
    ({"fig5": {"control": "stress"}}, "fig5.control"),
    ({"shear": {"rates_log10": [-2.5, 0.0]}}, "shear.rates_log10[1]"),
    ({"shear": {"dt": 0.1}}, "shear.dt"),
    ({"shear": {"snapshot_strains": [0.0, 1.5]}}, "shear.snapshot_strains"),
    ({"shear": {"bogus": 1}}, "shear.bogus"),
    ({"fig5": {"N": 500}}, "fig5.N"),
    ({"fig5": {"sample": 2}}, "fig5.sample"),
    ({"fig5": {"strains": [0.0, 0.3]}}, "fig5.strains"),
    ({"fig6": {"rates_log10": [-2.5, -4.0]}}, "fig6.rates_log10"),
    ({"fig6": {"N": [200, 500]}}, "fig6.N"),
    ({"fig6": {"N": [200, 200]}}, "fig6.N"),
    ({"shear": {"samples_by": [{"N": 500, "control": "volume", "samples": 3}]}},
     "shear.samples_by"),
    ({"shear": {"samples_by": [{"N": 200, "control": "stress", "samples": 3}]}},
     "shear.samples_by[0].control"),
    ({"shear": {"samples_by": [{"N": 200, "control": "volume", "samples": -1}]}},
     "shear.samples_by[0].samples"),
    ({"shear": {"samples_by": [{"N": 200, "control": "volume"}]}}, "shear.samples_by[0]"),
    ({"shear": {"samples_by": [{"N": 200, "control": "volume", "samples": 3},
                               {"N": 200, "control": "volume", "samples": 1}]}},
     "shear.samples_by"),
    ({"shear": {"controls": ["volume"],
                "samples_by": [{"N": 200, "control": "pressure", "samples": 1}]}},
     "shear.samples_by"),
    ({"shear": {"samples_by": [{"N": 200, "control": "volume", "samples": 0}]}},
     "fig6.N"),  # Fig. 6 has no runs left at its N
    ({"fig5": {"sample": 1}, "shear": {"samples_by": [{"N": 200, "control": "volume",
                                                       "samples": 1}]}}, "fig5.sample"),
    ({"shear": {"pressure_target": "runs"}}, "shear.pressure_target"),
    ({"shear": {"pressure_window": [1.0, 0.2]}}, "shear.pressure_window"),
    ({"shear": {"pressure_window": [0.2]}}, "shear.pressure_window"),
    ({"shear": {"pressure_target": "volume_runs", "pressure_window": [0.2, 1.5]}},
     "shear.pressure_window"),  # past strain_end
    ({"shear": {"pressure_target": "volume_runs", "pressure_window": [0.2, 0.21]}},
     "shear.pressure_window"),  # too few samples for a block mean
    ({"shear": {"pressure_target": "volume_runs", "controls": ["pressure"]},
      "fig5": {"control": "pressure"}}, "shear.pressure_target"),
    ({"shear": {"pressure_target": "volume_runs",
                "samples_by": [{"N": 200, "control": "volume", "samples": 0}]},
      "fig6": {"N": 200}}, "shear.pressure_target"),
    # NaN and infinity pass every range of the schema; no key takes one
    ({"packing": {"u": float("inf")}}, "packing.u"),
    ({"packing": {"phi": float("nan")}}, "packing.phi"),
    ({"collision": {"gap": float("inf")}}, "collision.gap"),
    ({"collision": {"sample_dt": float("nan")}}, "collision.sample_dt"),
    ({"collision": {"V": [0.01, float("nan")]}}, "collision.V[1]"),
    ({"shear": {"phi_start": float("nan")}}, "shear.phi_start"),
    ({"shear": {"strain_end": "inf"}}, "shear.strain_end"),  # a string, converted first
    ({"physics": {"F0_t": float("-inf")}}, "physics.F0_t"),
    ({"samples": 2.5}, "samples"),  # not a whole number
    ({"threshold_n": {"N": [200.5]}}, "threshold_n.N[0]"),
]


def merged(base, override):
    """``base`` with ``override`` merged in, section by section."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merged(out[key], value)
        else:
            out[key] = value
    return out


@pytest.mark.parametrize("override, key", BAD_CONFIGS, ids=[key for _, key in BAD_CONFIGS])
def test_bad_config_names_its_key(override, key):
    with pytest.raises(C.ConfigError, match="invalid configuration") as err:
        C.check(merged(default(), override))
    assert key in str(err.value)


#: a value of each JSON-schema type
TYPE_CHECKS = {"number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
               "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
               "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
               "array": lambda v: isinstance(v, list), "object": lambda v: isinstance(v, dict),
               "null": lambda v: v is None}


def schema_defaults(node, path=()):
    """Every (key, default, declared type) of the schema."""
    if isinstance(node, dict):
        if "default" in node and "type" in node:
            yield C.config_key(path), node["default"], node["type"]
        for key, sub in node.get("properties", {}).items():
            yield from schema_defaults(sub, (*path, key))


def test_every_default_has_its_declared_type():
    """Every default of the schema, read as YAML reads it (``2.0e4`` without a dot would be
    a string), is of the type its key declares, and a configuration of defaults only
    passes the checks: a default is never the value that fails."""
    defaults = list(schema_defaults(C.load_schema()))
    assert len(defaults) > 100
    wrong = [(key, value, kind) for key, value, kind in defaults
             if not any(TYPE_CHECKS[k](value) for k in (kind if isinstance(kind, list)
                                                         else [kind]))]
    assert wrong == []


def test_a_default_is_checked_like_a_value(tmp_path):
    """The defaults are filled before the checks, so a bad default is refused by name
    (here a schema whose default for shear.settle_max_time is the string YAML makes of
    2.0e4), not passed on to a job that fails on it."""
    schema = yaml.safe_load(C.SCHEMA.read_text())
    schema["properties"]["shear"]["properties"]["settle_max_time"]["default"] = "2.0e-4x"
    path = tmp_path / "schema.yaml"
    path.write_text(yaml.safe_dump(schema))
    cfg = default()
    cfg["shear"].pop("settle_max_time", None)
    with pytest.raises(C.ConfigError, match="shear.settle_max_time"):
        C.check(cfg, schema_path=path)


@pytest.mark.parametrize("key", ["collision", "convergence", "sensitivity"])
def test_a_collision_faster_than_the_law_resolves_is_refused(key):
    """A collision speed beyond crush.params.particle_max_speed at its time step (0.186 at
    dt = 0.04, where discs would pass through each other) is refused by key."""
    cfg = default()
    C.check(cfg)  # the defaults filled: each key's own grid, plus one speed too fast
    cfg[key]["V"] = [*cfg[key]["V"], 50.0]
    with pytest.raises(C.ConfigError, match=rf"{key}.V.*\[50.0\] beyond 0.1858"):
        C.check(cfg)


def test_integers_written_with_an_exponent_are_integers():
    """``samples: 1e1`` (YAML 1.1 reads it as the string '1e1') is 10, as ``5e-3`` is a
    number; ``1.5e0`` for an integer key stays for the schema to refuse."""
    cfg = merged(default(), {"samples": "1e1"})
    C.check(cfg)
    assert cfg["samples"] == 10 and type(cfg["samples"]) is int
    with pytest.raises(C.ConfigError, match="samples"):
        C.check(merged(default(), {"samples": "1.5e0"}))


def test_whole_number_floats_are_integers():
    """``samples: 2.0`` is 2 (a range and file names need an int; N200.0 would be a
    file name of its own)."""
    cfg = merged(default(), {"samples": 2.0, "threshold_n": {"N": [200.0]},
                             "shear": {"M": 20.0}})
    C.check(cfg)
    assert cfg["samples"] == 2 and type(cfg["samples"]) is int
    assert cfg["threshold_n"]["N"] == [200] and type(cfg["threshold_n"]["N"][0]) is int
    assert type(cfg["shear"]["M"]) is int


def test_size_beyond_the_job_graph_is_refused():
    """A million samples is refused at once, by the job count, not after hours of
    building a job graph."""
    cfg = merged(default(), {"samples": 1_000_000})
    with pytest.raises(C.ConfigError, match=r"about \d+ jobs, more than 20000"):
        C.check(cfg)
    assert plan.job_estimate(C.check(default())) < C.MAX_JOBS


@pytest.mark.parametrize("override", [{"packing": {"N": 10**9}},
                                      {"shear": {"N": [10**8], "M": 20}},
                                      {"threshold_n": {"N": [10**9]}}])
def test_size_beyond_the_memory_is_refused(override, monkeypatch):
    monkeypatch.delenv(C.MEMORY_ENV, raising=False)
    cfg = merged(default(), override)
    with pytest.raises(C.ConfigError, match="the largest job: .* discs need about"):
        C.check(cfg)


def test_job_memory_from_the_environment(monkeypatch):
    """Where jobs run on bigger nodes than the machine that checks: the limit is set."""
    n = 10**6  # 2 x 10^6 discs: about 8 GB
    monkeypatch.setenv(C.MEMORY_ENV, "4")
    with pytest.raises(C.ConfigError, match="more than the 4 GB"):
        C.check(merged(default(), {"packing": {"N": n}}))
    monkeypatch.setenv(C.MEMORY_ENV, "64")
    C.check(merged(default(), {"packing": {"N": n}}))
    monkeypatch.setenv(C.MEMORY_ENV, "lots")
    with pytest.raises(C.ConfigError, match=C.MEMORY_ENV):
        C.check(default())

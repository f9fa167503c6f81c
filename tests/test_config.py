"""crush.config: the workflow's configuration checks, called directly (the Snakemake-level
tests in test_workflow.py check that a bad config stops the workflow before any job)."""

import copy
from pathlib import Path

import pytest
import yaml

from crush import config as C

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
    del cfg["shear"]["settle_time"]
    C.check(cfg)
    assert cfg["physics"]["F0_t"] == 5.0e-3 and cfg["physics"]["spring_only"] is False
    assert cfg["shear"]["settle_time"] == 200.0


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
    (lambda c: c["fig1"].update(V=0.011), "fig1.V"),
    (lambda c: c["fig5"].update(strains=[0.5]), "fig5.strains"),
    (lambda c: c["collision"].update(V=[0.01, 0.0100000001]), "collision.V"),
])
def test_bad_values_name_their_key(edit, key):
    cfg = default()
    edit(cfg)
    with pytest.raises(C.ConfigError, match="invalid configuration") as err:
        C.check(copy.deepcopy(cfg))
    assert key in str(err.value)


def test_file_name_labels():
    assert C.label(0.032) == "0.032" and C.label(0.0) == "0"
    assert C.rate_label(-2.5) == "1e-2.5"


def test_every_shear_key_says_who_uses_it():
    """Each key of the shear section names the rules it is a param of, or ``grid`` /
    ``control``; the setup and the run get exactly their keys (a key the schema tags for
    a rule reaches that rule's params, and its change reruns it)."""
    props = C.load_schema()["properties"]["shear"]["properties"]
    allowed = {"shear_setup", "shear_run", "grid", "control"}
    for key, sub in props.items():
        assert sub.get("x-used-by") and set(sub["x-used-by"]) <= allowed, key
    cfg = C.check(default())
    assert set(C.keys_used_by(cfg, "shear", "shear_setup")) == {
        "M", "phi_M", "dt", "compress_speed", "settle_time"}
    assert set(C.keys_used_by(cfg, "shear", "shear_run")) == {
        "dt", "strain_end", "sample_strain", "snapshot_strains"}
    assert C.keys_used_by(cfg, "shear", "shear_run")["dt"] == cfg["shear"]["dt"]

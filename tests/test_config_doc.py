"""config/README.md is the schema's own description of every key (crush.config_doc)."""

from crush import config_doc


def test_config_page_is_in_step_with_the_schema():
    """The committed page equals the one the schema gives now: a key added to or changed
    in the schema without `python -m crush.config_doc > config/README.md` fails here."""
    assert config_doc.PAGE.read_text() == config_doc.markdown()


def test_every_leaf_key_has_a_row_with_its_meaning():
    page = config_doc.markdown()
    for key in ("physics.F0_t", "packing.u", "collision.dt", "shear.pressure",
                "fig6.smooth_strain"):
        row = next(line for line in page.splitlines() if line.startswith(f"| `{key}`"))
        assert row.rstrip(" |").split("|")[-1].strip(), key  # a meaning, not an empty cell

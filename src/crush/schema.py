"""The configuration's schema (``config.schema.yaml``): every key's type, range, default and
meaning, and the lookups that make it the one place of each default and range: the
contact law (``crush.params.ContactLaw``), the library's functions, the command line and
the configuration checks (``crush.config``) read their defaults and ranges from here.
This module imports only PyYAML.
"""

import copy
import functools
from pathlib import Path

import yaml

#: the schema: every key's type, range, default and meaning
SCHEMA = Path(__file__).with_name("config.schema.yaml")


def load_schema(path=SCHEMA):
    with open(path) as fh:
        return yaml.safe_load(fh)


@functools.cache
def _package_schema():
    """The package's schema, read once (for lookups that do not change it)."""
    return load_schema()


def schema_default(section, key):
    """The schema's default of ``section.key`` (a copy): the workflow's and the command
    line's defaults are one."""
    return copy.deepcopy(_package_schema()["properties"][section]["properties"][key]["default"])


def schema_keys(section):
    """The schema's entries of ``section``: ``{key: its schema node}`` (a copy)."""
    return copy.deepcopy(_package_schema()["properties"][section]["properties"])


def schema_range(section, key):
    """``(lo, hi, lo_open, hi_open)`` of the schema's ``section.key`` (of its items, for a
    list; None for a side without a bound; open for an exclusive bound): the one set of
    ranges the configuration and the command line check against."""
    node = _package_schema()["properties"][section]["properties"][key]
    node = node.get("items", node) if node.get("type") == "array" else node
    return (node.get("exclusiveMinimum", node.get("minimum")),
            node.get("exclusiveMaximum", node.get("maximum")),
            "exclusiveMinimum" in node, "exclusiveMaximum" in node)


def schema_bounds(section, key):
    """``(lo, hi)`` of ``schema_range``."""
    return schema_range(section, key)[:2]

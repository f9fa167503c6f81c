"""``python -m crush.config_doc``: the configuration keys as a Markdown page, written from
the workflow's schema (``workflow/schemas/config.schema.yaml``), the one place where each
key's type, default, range and meaning are stated. ``config/README.md`` is this page; a
test keeps the two in step.
"""

import json
import sys
from pathlib import Path

from .schema import SCHEMA, load_schema

PAGE = Path(__file__).resolve().parents[2] / "config" / "README.md"

_BOUNDS = (("minimum", ">= {}"), ("exclusiveMinimum", "> {}"), ("maximum", "<= {}"),
           ("exclusiveMaximum", "< {}"), ("minItems", "at least {} items"))


def _kind(node):
    """Type of a schema node in words, with its item type for arrays."""
    if "anyOf" in node:
        return " or ".join(_kind(alternative) for alternative in node["anyOf"])
    if "enum" in node and "type" not in node:
        return "string"
    kind = node.get("type", "")
    if kind == "array" and "items" in node:
        return f"list of {_kind(node['items'])}"
    return kind


def _limits(node):
    """The node's bounds in words (its own and its items', or its alternatives')."""
    if "anyOf" in node:
        return " or ".join(f"({text})" if text else "any"
                           for text in map(_limits, node["anyOf"]))
    parts = [fmt.format(node[key]) for key, fmt in _BOUNDS if key in node]
    items = node.get("items", {})
    parts += [fmt.format(items[key]) for key, fmt in _BOUNDS if key in items]
    if "enum" in node:
        parts.append("one of " + ", ".join(map(str, node["enum"])))
    return "; ".join(parts)


def _text(value):
    return " ".join(str(value).split()).replace("|", "\\|")


def _rows(node, prefix=""):
    """One table row per leaf key, depth first, in the schema's order."""
    for name, child in node.get("properties", {}).items():
        key = f"{prefix}{name}"
        if child.get("type") == "object" and "properties" in child:
            yield from _rows(child, key + ".")
        else:
            default = json.dumps(child["default"]) if "default" in child else ""
            yield (f"| `{key}` | {_kind(child)} | `{_text(default)}` | {_limits(child)} | "
                   f"{_text(child.get('description', ''))} |")


def markdown(schema_path=SCHEMA):
    """The page for the schema at ``schema_path``."""
    schema = load_schema(schema_path)
    lines = ["# Configuration keys", "",
             "Written by `python -m crush.config_doc > config/README.md` from "
             "`workflow/schemas/config.schema.yaml`; edit the schema, not this page.", "",
             _text(schema.get("description", "")), ""]
    for name, section in schema.get("properties", {}).items():
        lines += [f"## `{name}`", "", _text(section.get("description", "")), "",
                  "| key | type | default | range | meaning |",
                  "| --- | --- | --- | --- | --- |"]
        lines += list(_rows(section, name + ".")) or [
            f"| `{name}` | {_kind(section)} | `{json.dumps(section.get('default', ''))}` | "
            f"{_limits(section)} | |"]
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def main(argv=None, prog="python -m crush.config_doc"):
    import argparse

    argparse.ArgumentParser(prog=prog, description="Print the configuration keys' page "
                            "(config/README.md) from the schema.").parse_args(argv)
    sys.stdout.write(markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())

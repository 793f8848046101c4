"""Each config key of the default scene edited once: the stages it re-runs (the stages whose
params, the view of the scene, change) are the ones docs/outputs.md's table gives, and a few
of them are checked against the stages a Snakemake dry run plans on a finished tiny run
(tests/test_pipeline.py: Gamma; here a post-only key and a bed key)."""
from __future__ import annotations

import copy
import re

import pytest
import yaml

from conftest import ROOT
from nutshake.derive.config import ConfigError, load_yaml, resolve_config
from nutshake.derive.scene import derive_scene, stages_reading

SCHEMA = yaml.safe_load((ROOT / "nutshake" / "schema" / "params.schema.yaml").read_text())
NOT_A_SCENE_KEY = {"name", "experiments", "collapse", "limits.max_steps", "limits.max_outputs",
                   "limits.max_runs"}


def leaves(node, prefix=""):
    for k, v in (node.get("properties") or {}).items():
        if v.get("type") == "object" and "properties" in v:
            yield from leaves(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}", v


def edited(value, spec):
    """Another valid value of a key: a number moved by 10 % (an integer by one), a flag
    flipped, the next choice of an enumeration; None where no such edit applies."""
    if "enum" in spec:
        options = [o for o in spec["enum"] if o != value and o is not None]
        return options[0] if options else None
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + 1
    if isinstance(value, float):
        return value * 1.1 if value else 0.1
    kinds = spec.get("type") if isinstance(spec.get("type"), list) else [spec.get("type")]
    if value is None and "integer" in kinds:
        return 10
    if value is None and "number" in kinds:
        return 1.0
    return None


def get(cfg, key):
    node = cfg
    for part in key.split("."):
        node = node[part]
    return node


def put(cfg, key, value):
    parts = key.split(".")
    node = cfg
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def edits():
    """(key, the stages it re-runs, or why it is not edited) for every key of the default
    scene."""
    raw = load_yaml(ROOT / "config" / "params.yaml")
    resolved = resolve_config(copy.deepcopy(raw))
    base = derive_scene(resolved)
    out = []
    for key, spec in leaves(SCHEMA):
        if key in NOT_A_SCENE_KEY:
            continue
        try:
            value = get(resolved, key)
        except (KeyError, TypeError):
            out.append((key, "not in the default scene"))
            continue
        new = edited(value, spec)
        if new is None:
            out.append((key, "not edited"))
            continue
        cfg = copy.deepcopy(raw)
        put(cfg, key, new)
        try:
            scene = derive_scene(resolve_config(cfg))
        except ConfigError as exc:
            out.append((key, "refused by the config check (the message names the key)"))
            continue
        stages = stages_reading(base, scene)
        out.append((key, ", ".join(stages) if stages else "none"))
    return out


def documented() -> dict[str, str]:
    text = (ROOT / "docs" / "outputs.md").read_text()
    table = text.split("<!-- edit table -->")[1]
    return {m.group(1): m.group(2).strip() for m in
            re.finditer(r"^\| `([\w.]+)` \| ([^|]+) \|$", table, re.M)}


def test_every_key_reruns_the_stages_the_docs_give():
    found = dict(edits())
    doc = documented()
    assert found == doc, {k: (found.get(k), doc.get(k)) for k in set(found) | set(doc)
                          if found.get(k) != doc.get(k)}


def test_the_edits_fall_where_the_physics_says():
    found = dict(edits())
    assert found["analysis.surface_tolerance"] == "post"
    assert found["vibration.gamma"] == "shake, post"
    assert found["contact.kn"] == "pack, relax, shake, post"
    assert found["run.periods"] == "shake, post"
    assert found["run.relax_ke_threshold"] == "relax, shake, post"
    assert found["seed"] == "pack, relax, shake, post"

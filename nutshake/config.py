"""Loading and validating a nutshake scene configuration.

The schema (``nutshake/schema/params.schema.yaml``, JSON Schema draft 2020-12) gives every key
a description, a unit and a default. :func:`resolve_config` validates a raw config against it,
resolves the groups of alternative keys (``grain_count`` or ``fill_height``; two of ``gamma``,
``amplitude``, ``frequency``; ``timestep`` or ``timestep_fraction``), fills the defaults and
returns a new dict. Every problem is reported as a :class:`ConfigError` that names the key, the
value and the reason, before anything is simulated.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import yaml

SCHEMA_PATH = Path(__file__).parent / "schema" / "params.schema.yaml"

# Groups of keys of which the user gives `count` and leaves the others null. When the user names
# any key of a group, the group's defaults no longer apply to the keys the user left out.
ALTERNATIVES = (
    ("bed", ("grain_count", "fill_height"), 1),
    ("vibration", ("gamma", "amplitude", "frequency"), 2),
    ("numerics", ("timestep", "timestep_fraction"), 1),
)


class ConfigError(ValueError):
    """A config value that nutshake refuses: names the key, the value and the reason."""

    def __init__(self, key: str, value: Any, reason: str):
        self.key, self.value, self.reason = key, value, reason
        super().__init__(f"config key '{key}' = {value!r}: {reason}")


# YAML 1.1 (PyYAML, and so Snakemake's config loader) reads 1.0e5 as a string: it wants 1.0e+5.
# Numbers written either way are accepted where the schema expects a number.
_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _Loader(yaml.SafeLoader):
    pass


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\d+\.\d*|\.\d+|\d+)[eE][-+]?\d+$"), list("-+0123456789."))


def _coerce_numbers(value: Any, schema: Mapping) -> Any:
    """Numbers that YAML 1.1 left as strings ("1.0e5") become floats where a number is due."""
    types = schema.get("type")
    types = [types] if isinstance(types, str) else (types or [])
    if isinstance(value, dict) and "properties" in schema:
        return {k: _coerce_numbers(v, schema["properties"].get(k, {})) for k, v in value.items()}
    if isinstance(value, str) and "number" in types and _FLOAT.match(value.strip()):
        return float(value)
    return value


def load_schema() -> dict:
    with open(SCHEMA_PATH) as fh:
        return yaml.load(fh, Loader=_Loader)


def load_yaml(path: str | Path) -> dict:
    with open(path) as fh:
        data = yaml.load(fh, Loader=_Loader)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError("<root>", type(data).__name__, f"{path} must hold a mapping of keys")
    return data


def _key_path(error: jsonschema.ValidationError) -> str:
    parts = [str(p) for p in error.absolute_path]
    return ".".join(parts) if parts else "<root>"


def _schema_error(error: jsonschema.ValidationError) -> ConfigError:
    key = _key_path(error)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = sorted(set(error.instance) - set(allowed))
        name = f"{key}.{extra[0]}" if key != "<root>" else extra[0]
        return ConfigError(name, error.instance[extra[0]],
                           f"unknown key; allowed here: {', '.join(allowed)}")
    if error.validator == "required":
        return ConfigError(key, None, error.message)
    return ConfigError(key, error.instance, error.message)


def _defaults(schema: Mapping) -> Any:
    """The default instance of a schema node: objects are built from their properties."""
    if schema.get("type") == "object" and "properties" in schema:
        return {k: _defaults(v) for k, v in schema["properties"].items()}
    return copy.deepcopy(schema.get("default"))


def _merge(defaults: Any, given: Any) -> Any:
    if isinstance(defaults, dict) and isinstance(given, dict):
        out = {k: _merge(v, given[k]) if k in given else v for k, v in defaults.items()}
        return out
    return copy.deepcopy(given)


def resolve_config(raw: Mapping | None) -> dict:
    """Validate ``raw`` and return the full config with defaults filled (``raw`` is not changed)."""
    schema = load_schema()
    raw = {} if raw is None else _coerce_numbers(copy.deepcopy(dict(raw)), schema)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(raw), key=lambda e: (len(e.absolute_path), e.path))
    if errors:
        raise _schema_error(errors[0])

    config = _merge(_defaults(schema), raw)
    for section, keys, count in ALTERNATIVES:
        given = raw.get(section, {}) or {}
        named = [k for k in keys if k in given]
        if named:
            for k in keys:
                if k not in given:
                    config[section][k] = None
        present = [k for k in keys if config[section][k] is not None]
        if len(present) != count:
            what = "one" if count == 1 else str(count)
            shown = {k: config[section][k] for k in keys}
            raise ConfigError(f"{section}.{present[-1] if len(present) > count else keys[0]}",
                              shown, f"give exactly {what} of {', '.join(keys)} "
                              f"(the others null); got {len(present)}")
    # The defaults filled in must themselves satisfy the schema.
    errors = sorted(validator.iter_errors(config), key=lambda e: (len(e.absolute_path), e.path))
    if errors:
        raise _schema_error(errors[0])
    return config


def load_config(path: str | Path) -> dict:
    """Read a YAML config file and resolve it (see :func:`resolve_config`)."""
    return resolve_config(load_yaml(path))


def iter_leaves(schema: Mapping, prefix: str = ""):
    """Yield (dotted key, schema node) for every leaf key of the schema."""
    for name, node in schema.get("properties", {}).items():
        key = f"{prefix}{name}"
        if node.get("type") == "object" and "properties" in node:
            yield from iter_leaves(node, key + ".")
        else:
            yield key, node

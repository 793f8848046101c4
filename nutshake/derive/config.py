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
import functools
import json
import logging
import math
import re
from pathlib import Path
from typing import Any, Mapping

import jsonschema
import yaml

log = logging.getLogger("nutshake.derive.config")

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "schema" / "params.schema.yaml"

# Groups of keys of which the user gives `count` and leaves the others null. When the user names
# any key of a group, the group's defaults no longer apply to the keys the user left out.
ALTERNATIVES = (
    ("bed", ("grain_count", "fill_height"), 1),
    ("vibration", ("gamma", "amplitude", "frequency"), 2),
    ("numerics", ("timestep", "timestep_fraction"), 1),
)


MESSAGE_VALUE_CHARS = 120     # a value is shown in a message up to this many characters


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= MESSAGE_VALUE_CHARS else (
        text[:MESSAGE_VALUE_CHARS] + f"... ({len(text)} characters)")


class ConfigError(ValueError):
    """A config value that nutshake refuses: names the key, the value and the reason (the value
    and the reason are cut to a readable length)."""

    def __init__(self, key: str, value: Any, reason: str):
        self.key, self.value, self.reason = str(key)[:200], value, str(reason)[:1000]
        super().__init__(f"config key '{self.key}' = {_shown(value)}: {self.reason}")


# YAML 1.1 (PyYAML, and so Snakemake's config loader) reads 1.0e5 as a string: it wants 1.0e+5.
# Numbers written either way are accepted where the schema expects a number.
_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, with 1e5-style floats, and refusing a key given twice in one
    mapping (PyYAML keeps the last one silently: a second `vibration:` section would replace
    the first, a repeated experiment name drop a whole experiment)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            seen = {}
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:       # an unhashable key: PyYAML's own error follows
                    break
                if first is not None:
                    raise ConfigError(str(key), "(given twice)",
                                      f"the key is given twice in one section, at line "
                                      f"{first + 1} and at line {key_node.start_mark.line + 1} "
                                      f"of {key_node.start_mark.name}; keep one")
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(\d+\.\d*|\.\d+|\d+)[eE][-+]?\d+$"), list("-+0123456789."))


def _coerce_numbers(value: Any, schema: Mapping, key: str = "") -> Any:
    """Numbers that YAML 1.1 left as strings ("1.0e5") become floats where a number is due;
    a whole float (80.0) becomes an int where a count is due (said in the log)."""
    types = schema.get("type")
    types = [types] if isinstance(types, str) else (types or [])
    if isinstance(value, dict) and "properties" in schema:
        return {k: _coerce_numbers(v, schema["properties"].get(k, {}),
                                   f"{key}.{k}" if key else str(k)) for k, v in value.items()}
    if isinstance(value, str) and "number" in types and _FLOAT.match(value.strip()):
        return float(value)
    if (isinstance(value, float) and "integer" in types and "number" not in types
            and math.isfinite(value) and value.is_integer()):
        log.info("config key '%s' = %r: a count, read as the integer %d", key, value,
                 int(value))
        return int(value)
    return value


def check_finite(value: Any, key: str = "") -> None:
    """Refuse NaN and infinities anywhere in a config (they pass every JSON-schema bound, or
    every bound that has no maximum, and reach the decks as 'nan')."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(key or "<root>", value, "not a finite number")
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{key}.{k}" if key else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_finite(v, f"{key}[{i}]")


@functools.lru_cache(maxsize=1)
def _schema_cached() -> dict:
    with open(SCHEMA_PATH) as fh:
        return yaml.load(fh, Loader=_Loader)


def load_schema() -> dict:
    """The schema (read once; each call gets its own copy)."""
    return copy.deepcopy(_schema_cached())


@functools.lru_cache(maxsize=1)
def _validator() -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(_schema_cached())


@functools.lru_cache(maxsize=None)
def _section_validator(key: str) -> jsonschema.Draft202012Validator:
    return jsonschema.Draft202012Validator(_schema_cached()["properties"][key])


@functools.lru_cache(maxsize=16384)
def _section_valid(key: str, blob: str) -> bool:
    return _section_validator(key).is_valid(json.loads(blob))


def _sections_valid(raw: Mapping, schema: Mapping) -> bool:
    """Whether every top-level section of ``raw`` is valid, each judged once per distinct value
    (a sweep's runs repeat most sections): the schema has no rule across sections and no
    reference between them, so the sections' validity is the config's. False sends the config
    to the whole schema's validation, which names the first error."""
    known = schema["properties"]
    for key, value in raw.items():
        if key not in known:
            return False
        try:
            blob = json.dumps(value, sort_keys=True, allow_nan=False)
        except (TypeError, ValueError):
            return False
        if not _section_valid(key, blob):
            return False
    return True


def load_yaml(path: str | Path) -> dict:
    """A YAML config file as a mapping; every way a file can be unreadable is a ConfigError
    naming the file (missing, a folder, not UTF-8, not YAML, a key given twice, a tag that
    asks for a Python object)."""
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            data = yaml.load(fh, Loader=_Loader)
    except FileNotFoundError:
        raise ConfigError("<file>", str(path), "no such config file") from None
    except IsADirectoryError:
        raise ConfigError("<file>", str(path), "a folder, not a config file") from None
    except UnicodeDecodeError as exc:
        raise ConfigError("<file>", str(path), f"not UTF-8 text (byte {exc.start}); save the "
                          f"file as UTF-8") from None
    except ConfigError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError("<file>", str(path), f"not a valid YAML config{where}: "
                          f"{problem}") from None
    except OSError as exc:
        raise ConfigError("<file>", str(path), f"cannot be read ({exc.strerror})") from None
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


@functools.lru_cache(maxsize=1)
def _defaults_frozen() -> str:
    return json.dumps(_defaults(_schema_cached()))


def _defaults_cached() -> dict:
    """The schema's default config (built once; each call gets its own copy)."""
    return json.loads(_defaults_frozen())


def deep_merge(base: Mapping, over: Mapping) -> dict:
    """``base`` with ``over`` laid on it, mapping by mapping (neither is changed): an
    experiment's ``set`` and ``variants`` on the base config, a second config on a first."""
    out = copy.deepcopy(dict(base))
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _merge(defaults: Any, given: Any) -> Any:
    if isinstance(defaults, dict) and isinstance(given, dict):
        out = {k: _merge(v, given[k]) if k in given else v for k, v in defaults.items()}
        return out
    return copy.deepcopy(given)


def resolve_config(raw: Mapping | None) -> dict:
    """Validate ``raw`` and return the full config with defaults filled (``raw`` is not changed)."""
    schema = _schema_cached()
    if raw is not None and not isinstance(raw, Mapping):
        raise ConfigError("<root>", type(raw).__name__, "a config is a mapping of keys")
    raw = {} if raw is None else _coerce_numbers(copy.deepcopy(dict(raw)), schema)
    check_finite(raw)
    for k in raw:
        if not isinstance(k, str):
            raise ConfigError(str(k), raw[k], "a config key must be a name, not a "
                              f"{type(k).__name__}")
    if not _sections_valid(raw, schema):
        validator = _validator()
        errors = sorted(validator.iter_errors(raw),
                        key=lambda e: (len(e.absolute_path), e.path))
        if errors:
            raise _schema_error(errors[0])

    config = _merge(_defaults_cached(), raw)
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
    for key, value, refused, why in INAPPLICABLE:
        section, name = key.split(".")
        if config[section][name] != value:
            continue
        for other in refused:
            s, n = other.split(".")
            if (raw.get(s) or {}).get(n) is not None:
                raise ConfigError(other, raw[s][n], f"does not apply with {key} = {value}: {why}")
            config[s][n] = None      # not part of this scene (its default does not apply)
    for key, value, needed in REQUIRED:
        section, name = key.split(".")
        if config[section][name] == value:
            for other in needed:
                s, n = other.split(".")
                if config[s][n] is None:
                    raise ConfigError(other, None, f"required with {key} = {value}")
    # The defaults filled in satisfy the schema by themselves (tests/test_config.py), and the
    # schema has no other rule across keys: the merged config needs no second validation.
    return config


# Keys a scene needs, which may be null in others: (the key that decides, its value, the keys).
REQUIRED = [
    ("container.shape", "cylinder", ["container.diameter", "container.mesh_segments"]),
    ("container.shape", "periodic_box", ["container.width"]),
    ("tracer.start", "floor", ["tracer.start_height"]),
]

# Keys that do not apply to some scenes, refused when given (and null in the resolved config):
# (the key that decides, its value, the keys refused, why).
INAPPLICABLE = [
    ("container.shape", "periodic_box",
     ["container.diameter", "container.mesh_segments", "run.mesh_dump_interval"],
     "a periodic box has no cylinder wall and no mesh; its size is container.width"),
    ("container.shape", "cylinder", ["container.width"],
     "container.width is the side of a periodic box; a cylinder's size is container.diameter"),
    ("tracer.start", "top", ["tracer.start_height", "run.early_stop_periods",
                             "run.stall_stop_periods"],
     "a tracer dropped onto the bed starts at its surface: it has arrived at once, so there is "
     "no start height and no early stop or stall test (the run shakes all its periods)"),
]


def validate_resolved(config: Mapping) -> None:
    """Check a resolved config against the schema once more (what the workflow does before it
    expands the experiments); the first error, as the other schema errors read."""
    errors = sorted(_validator().iter_errors(dict(config)),
                    key=lambda e: (len(e.absolute_path), e.path))
    if errors:
        raise _schema_error(errors[0])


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


def _flat(node: Any, prefix: str = "") -> dict:
    if not isinstance(node, Mapping):
        return {prefix[:-1]: node}
    out = {}
    for k, v in node.items():
        if k == "experiments":
            continue
        out.update(_flat(v, f"{prefix}{k}."))
    return out


def defaults_unlike(raw: Mapping, reference: Mapping) -> list[str]:
    """The keys a config leaves to the schema's defaults where a reference config (the
    default scene, config/params.yaml) sets another value: what a user who copied only some
    sections of the reference would not expect. One line each, "key: default (reference
    value in the reference)"."""
    given = _flat(raw)
    defaults = _flat(_defaults_cached())
    lines = []
    for key, value in _flat(reference).items():
        if key in given or key == "name" or any(g.startswith(key + ".") for g in given):
            continue
        if key in defaults and defaults[key] != value:
            lines.append(f"{key}: {_shown(defaults[key])} (the schema's default; "
                         f"{_shown(value)} in the default scene)")
    return lines

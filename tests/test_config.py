"""Schema and validation: every key documented, bad configs refused with the key named."""
from pathlib import Path

import pytest
import yaml

from nutshake.derive.config import ConfigError, iter_leaves, load_config, load_schema, resolve_config
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent


def test_every_leaf_key_has_description_unit_and_default():
    leaves = list(iter_leaves(load_schema()))
    assert len(leaves) > 40
    for key, node in leaves:
        assert node.get("description", "").strip(), f"{key} has no description"
        assert "unit" in node and str(node["unit"]).strip(), f"{key} has no unit"
        assert "default" in node, f"{key} has no default"


def test_the_default_config_satisfies_the_schema():
    """resolve_config validates what the user gave; the defaults it fills in must be valid on
    their own (so that the merged config needs no second validation)."""
    import jsonschema
    errors = list(jsonschema.Draft202012Validator(load_schema()).iter_errors(resolve_config({})))
    assert not errors, errors[0].message


def test_defaults_alone_make_a_valid_scene():
    cfg = resolve_config({})
    assert cfg["bed"]["grain_count"] == 1200 and cfg["bed"]["fill_height"] is None
    scene = derive_scene(cfg, resolved=True)
    assert scene["bed"]["grain_count"] == 1200


def test_shipped_configs_validate():
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    for name in ("params.yaml", "thesis.yaml", "thesis-fast.yaml", "thesis-mini.yaml",
                 "tradeoff.yaml"):
        derive_scene(load_config(ROOT / "config" / name), resolved=True)
        assert expand(load_yaml(ROOT / "config" / name))     # every run of every experiment


def test_naming_one_alternative_clears_the_others():
    cfg = resolve_config({"bed": {"fill_height": 12.0}})
    assert cfg["bed"]["grain_count"] is None
    cfg = resolve_config({"vibration": {"gamma": 2.0, "frequency": 0.3}})
    assert cfg["vibration"]["amplitude"] is None
    cfg = resolve_config({"numerics": {"timestep": 1e-4}})
    assert cfg["numerics"]["timestep_fraction"] is None


def test_yaml_1_1_exponents_are_numbers(tmp_path):
    # PyYAML (YAML 1.1) reads 1.0e5 as a string; nutshake accepts it where a number is due.
    path = tmp_path / "c.yaml"
    path.write_text("contact: {kn: 2.0e5, kt: 1e5}\nnumerics: {timestep: 1e-4}\n")
    cfg = load_config(path)
    assert cfg["contact"]["kn"] == 2.0e5 and cfg["contact"]["kt"] == 1.0e5
    assert cfg["numerics"]["timestep"] == 1e-4
    assert resolve_config({"contact": {"kn": "3.0e5"}})["contact"]["kn"] == 3.0e5


# (config, key the message must name, words the reason must contain)
INVALID = [
    ({"container": {"diameter": -1}}, "container.diameter", "minimum"),
    ({"container": {"diameter": "wide"}}, "container.diameter", "not of type"),
    ({"container": {"mesh_segments": 4}}, "container.mesh_segments", "minimum"),
    ({"container": {"radius": 5}}, "container.radius", "unknown key"),
    ({"colour": "red"}, "colour", "unknown key"),
    ({"bed": {"size_spread": 1.0}}, "bed.size_spread", "maximum"),
    ({"bed": {"grain_count": 0}}, "bed.grain_count", "minimum"),
    ({"bed": {"grain_count": 100, "fill_height": 10.0}}, "bed.fill_height", "exactly one"),
    ({"bed": {"grain_count": None}}, "bed.grain_count", "exactly one"),
    ({"bed": {"packing_fraction": 0.9}}, "bed.packing_fraction", "maximum"),
    ({"tracer": {"diameter": 0}}, "tracer.diameter", "minimum"),
    ({"tracer": {"diameter": 9.5}}, "tracer.diameter", "does not fit"),
    ({"contact": {"damping": "viscous"}}, "contact.damping", "is not one of"),
    ({"contact": {"friction_grain_wall": -0.1}}, "contact.friction_grain_wall", "minimum"),
    ({"contact": {"gamma_n": 1.0e4}}, "contact.gamma_n", "not underdamped"),
    ({"contact": {"specify": "restitution", "restitution": 1.5}}, "contact.restitution",
     "maximum"),
    ({"vibration": {"gamma": 0}}, "vibration.gamma", "minimum"),
    ({"vibration": {"gamma": 3.0, "amplitude": 2.0, "frequency": 0.2}}, "vibration.frequency",
     "exactly 2"),
    ({"vibration": {"amplitude": 2.0}}, "vibration.gamma", "exactly 2"),
    ({"vibration": {"law": "sine", "phase": 0.5}}, "vibration.phase", "no phase"),
    ({"numerics": {"timestep": 1e-3}}, "numerics.timestep", "smallest collision time"),
    ({"numerics": {"timestep_fraction": 0.3}}, "numerics.timestep_fraction", "limit"),
    ({"numerics": {"mpi_ranks": 0}}, "numerics.mpi_ranks", "minimum"),
    ({"run": {"output_interval": 0.3}}, "run.output_interval", "whole number"),
    ({"run": {"periods": 2.5}}, "run.periods", "not of type"),
    ({"bed": {"grain_count": 20000}}, "bed.grain_count", "container height"),
    ({"seed": -3}, "seed", "minimum"),
    ({"seed": 10 ** 6}, "seed", "maximum"),
    ({"engine": "lammps", "container": {"lid": True}}, "container.lid",
     "do not support a moving lid"),
    ({"vibration": {"frame": "comoving"}, "run": {"mesh_dump_interval": 1.0}},
     "run.mesh_dump_interval", "no mesh to dump"),
    ({"vibration": {"frame": "moving"}}, "vibration.frame", "is not one of"),
    ({"engine": "lammps", "vibration": {"law": "sine"}}, "vibration.law", "cosine law only"),
    ({"engine": "gromacs"}, "engine", "is not one of"),
    ({"container": {"height": 0}}, "container.height", "minimum"),
    ({"container": {"lid": True, "height": 20.0}}, "bed.grain_count", "the lid"),
    ({"bed": {"size_classes": 0}}, "bed.size_classes", "minimum"),
    ({"bed": {"grain_diameter": 6.0}}, "bed.grain_diameter", "do not fit"),
    ({"run": {"output_interval": 0}}, "run.output_interval", "minimum"),
    ({"run": {"relax_ke_threshold": 0}}, "run.relax_ke_threshold", "minimum"),
    ({"run": {"checkpoint_interval": 0}}, "run.checkpoint_interval", "minimum"),
    ({"run": {"output_interval": 1.0 / 16384}}, "run.output_interval", "cannot resolve"),
    ({"analysis": {"stay_fraction": 1.5}}, "analysis.stay_fraction", "maximum"),
    ({"checks": {"max_overlap": 0}}, "checks.max_overlap", "minimum"),
    ({"contact": {"specify": "restitution", "restitution": 0.01}}, "contact.restitution",
     "underdamped"),
    ({"name": "my run"}, "name", "does not match"),
]


@pytest.mark.parametrize("raw,key,reason", INVALID, ids=[k for _, k, _ in INVALID])
def test_invalid_config_is_refused_naming_the_key(raw, key, reason):
    with pytest.raises(ConfigError) as info:
        derive_scene(raw)
    err = info.value
    assert err.key == key, str(err)
    assert f"'{key}'" in str(err)
    assert reason in str(err), str(err)


def test_distinct_messages():
    messages = set()
    for raw, _, _ in INVALID:
        with pytest.raises(ConfigError) as info:
            derive_scene(raw)
        messages.add(str(info.value))
    assert len(messages) == len(INVALID)


def test_non_mapping_file_is_refused(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("- a\n- b\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_config(path)


def test_schema_file_is_draft_2020_12():
    schema = yaml.safe_load((ROOT / "nutshake" / "schema" / "params.schema.yaml").read_text())
    assert schema["$schema"].endswith("2020-12/schema")


def comment_blocks(text: str) -> list[tuple[int, int]]:
    """(first line, length) of each run of comment lines."""
    out, start, run = [], 0, 0
    for i, line in enumerate(text.splitlines() + [""], 1):
        if line.strip().startswith("#"):
            start, run = (i, 1) if run == 0 else (start, run + 1)
        else:
            if run:
                out.append((start, run))
            run = 0
    return out


def test_config_comments_say_what_a_key_is_in_under_five_lines():
    """A config says what each key is and points to the docs for the evidence: no comment over
    four lines (docs/config.md, "The study configs", holds what the settings rest on)."""
    root = Path(__file__).resolve().parent.parent / "config"
    long = [f"{p.name}:{line} ({n} lines)" for p in sorted(root.glob("*.yaml"))
            for line, n in comment_blocks(p.read_text()) if n > 4]
    assert not long, long
    assert comment_blocks("a: 1\n# one\n# two\nb: 2\n#\n") == [(2, 2), (5, 1)]

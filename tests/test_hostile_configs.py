"""Hostile configs, as a new user writes them: every one is refused before anything runs, with a
short message that names the key, the value and the reason, and no traceback; none loses a run
silently (colliding run names, keys given twice)."""
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from nutshake.derive.config import ConfigError, load_yaml
from nutshake.derive.experiments import expand
from nutshake.run.render import render_deck
from nutshake.derive.scene import derive_scene, stage_view

ROOT = Path(__file__).resolve().parent.parent
NAN, INF = float("nan"), float("inf")
V = {"vibration": {"gamma": 3.0, "amplitude": 2.0}}


def sweep(**values):
    return {**V, "analysis": {"rise_height": 15.0}, "experiments": {"e": {"sweep": values}}}


# (raw config, the key the message must name, words the reason must contain)
CASES = [
    # 1. Non-finite numbers, wherever they are.
    ({"bed": {"density": NAN}}, "bed.density", "not a finite number"),
    ({"tracer": {"density": INF}}, "tracer.density", "not a finite number"),
    ({"vibration": {"gamma": NAN, "amplitude": 2.0}}, "vibration.gamma", "not a finite"),
    ({"vibration": {"phase": NAN}}, "vibration.phase", "not a finite number"),
    ({"contact": {"friction_grain_wall": NAN}}, "contact.friction_grain_wall", "not a finite"),
    ({"contact": {"kn": INF}}, "contact.kn", "not a finite number"),
    ({"checks": {"max_overlap": NAN}}, "checks.max_overlap", "not a finite number"),
    ({"container": {"diameter": -INF}}, "container.diameter", "not a finite number"),
    ({"container": {"height": NAN}}, "container.height", "not a finite number"),
    ({"numerics": {"timestep_fraction": NAN}}, "numerics.timestep_fraction", "not a finite"),
    ({"run": {"relax_max_time": INF}}, "run.relax_max_time", "not a finite number"),
    ({"analysis": {"surface_tolerance": NAN}}, "analysis.surface_tolerance", "not a finite"),
    ({"bed": {"grain_count": None, "fill_height": INF}}, "bed.fill_height", "not a finite"),
    (sweep(**{"vibration.gamma": [3.0, NAN]}), "experiments.e.sweep.vibration.gamma[1]",
     "not a finite number"),
    ({**V, "experiments": {"e": {"set": {"bed": {"density": INF}}, "sweep": {}}}},
     "experiments.e.set.bed.density", "not a finite number"),
    # 2. Colliding run names.
    (sweep(**{"vibration.gamma": [3, 3.0]}), "experiments.e.sweep.vibration.gamma",
     "the same run name 'gamma3'"),
    (sweep(**{"vibration.gamma": [0.1, 0.10000001]}), "experiments.e.sweep.vibration.gamma",
     "the same run name 'gamma0.1'"),
    (sweep(seed=[1, 1.0]), "experiments.e.sweep.seed", "the same run name 'seed1'"),
    (sweep(**{"vibration.gamma": [2.0, 2.0]}), "experiments.e.sweep.vibration.gamma",
     "the same run name"),
    # 4. Counts: a non-whole float is refused (a whole one is read as an integer, below).
    ({"run": {"periods": 80.5}}, "run.periods", "not of type"),
    ({"container": {"mesh_segments": 8.5}}, "container.mesh_segments", "not of type"),
    ({"run": {"periods": True}}, "run.periods", "not of type"),
    # 5. Sanity bounds.
    ({"vibration": {"phase": 1e300}}, "vibration.phase", "maximum"),
    ({"vibration": {"phase": -20.0}}, "vibration.phase", "minimum"),
    ({"contact": {"kn": 1e300}}, "contact.kn", "limits.max_steps"),
    ({"numerics": {"timestep": 1e-12}}, "numerics.timestep", "limits.max_steps"),
    ({"run": {"periods": 1e12}}, "run.periods", "limits.max_steps"),
    ({"run": {"relax_max_time": 1e12}}, "run.relax_max_time", "limits.max_steps"),
    ({"run": {"snapshot_interval": 1e-5}}, "run.snapshot_interval", "limits.max_outputs"),
    ({"vibration": {"frame": "lab"}, "run": {"mesh_dump_interval": 1e-5}},
     "run.mesh_dump_interval", "limits.max_outputs"),
    ({"run": {"output_interval": 5e-324}}, "run.output_interval", "minimum"),
    ({"run": {"periods": 10000, "output_interval": 0.01}}, "run.output_interval",
     "limits.max_outputs"),
    ({"run": {"relax_ke_threshold": 1e6}}, "run.relax_ke_threshold", "not at rest"),
    ({"analysis": {"surface_tolerance": 1000}}, "analysis.surface_tolerance",
     "has not arrived"),
    ({"bed": {"grain_count": 1}}, "bed.grain_count", "shallower than the 3 d tracer"),
    ({"container": {"diameter": 10.0}, "tracer": {"diameter": 8.79}}, "tracer.diameter",
     "less than the smallest grain"),
    ({"limits": {"max_steps": 0}}, "limits.max_steps", "minimum"),
    ({"analysis": {"rest_dilation": 5.0}}, "analysis.rest_dilation", "maximum"),
    # 6.-8. Names and the number of runs.
    ({**V, "experiments": {"../../x": {"sweep": {}}}}, "experiments.../../x", "folder"),
    ({**V, "experiments": {"/etc": {"sweep": {}}}}, "experiments./etc", "folder"),
    ({**V, "experiments": {"": {"sweep": {}}}}, "experiments.", "folder"),
    ({**V, "experiments": {"x/y": {"sweep": {}}}}, "experiments.x/y", "folder"),
    ({**V, "experiments": {"a\nb": {"sweep": {}}}}, "experiments.a\nb", "folder"),
    ({**V, "experiments": {"x" * 300: {"sweep": {}}}}, "experiments." + "x" * 300, "folder"),
    ({"name": "n" * 300}, "name", "is too long"),
    (sweep(**{"bed.size_spread": [0.1 + 1e-9 * i for i in range(2)]}),
     "experiments.e.sweep.bed.size_spread", "the same run name"),
    ({**V, "experiments": {"e": {"variants": {"a/b": {}}, "sweep": {}}}},
     "experiments.e.sweep", "not a usable folder name"),
    ({**V, "experiments": {"e": {"sweep": {}, "sweeps": {}}}}, "experiments.e.sweeps",
     "unknown key"),
    ({**V, "experiments": {"e": {"sweep": {"seed": []}}}}, "experiments.e.sweep.seed",
     "non-empty list"),
    (sweep(seed=list(range(1, 1002))), "experiments.e.sweep", "limits.max_runs"),
    ({**V, "limits": {"max_runs": 3}, "experiments": {"e": {"sweep": {"seed": [1, 2, 3, 4]}}}},
     "experiments.e.sweep", "limits.max_runs"),
]


@pytest.mark.parametrize("raw,key,reason", CASES, ids=[repr(k)[:60] for _, k, _ in CASES])
def test_hostile_config_is_refused_naming_the_key(raw, key, reason):
    with pytest.raises(ConfigError) as info:
        expand(raw)
    err = info.value
    assert err.key == key[:200], str(err)
    assert reason in str(err), str(err)
    assert len(str(err)) < 1500


def test_a_whole_float_count_is_read_as_an_integer():
    scene = derive_scene({"run": {"periods": 80.0, "checkpoint_interval": 10.0},
                          "container": {"mesh_segments": 8.0}})
    assert scene["shake"]["periods"] == 80 and isinstance(scene["shake"]["periods"], int)
    deck = render_deck("liggghts", "shake", stage_view(scene, "shake"),
                       mesh_file="c.stl", restart_in="i", series_out="s", final_dump="f",
                       restart_out="o", checkpoint="c.*", resume_step=None, snapshots="x",
                       es=None, sr={"record": "surface.dump", "window_offset": 1.0})
    assert f"run             {scene['shake']['steps']} upto" in deck
    assert ".0 upto" not in deck and "restart         473760 " in deck


def test_a_long_checkpoint_interval_runs_with_a_warning(caplog):
    import logging
    with caplog.at_level(logging.WARNING, logger="nutshake.derive.scene"):
        derive_scene({"run": {"periods": 5, "checkpoint_interval": 50}})
    assert "writes no checkpoint" in caplog.text


# --- files ---------------------------------------------------------------------------------

FILES = [
    ("missing", None, "no such config file"),
    ("folder", None, "a folder"),
    ("latin1", b"name: caf\xe9\n", "not UTF-8"),
    ("complex", b"seed: !!python/complex 1+2j\n", "could not determine a constructor"),
    ("syntax", b"vibration: {gamma: 3\n", "not a valid YAML config at line"),
    ("duplicate", b"name: a\nvibration: {gamma: 3.0, amplitude: 2.0}\n"
                  b"vibration: {gamma: 5.0, amplitude: 2.0}\n", "given twice"),
    ("duplicate experiment", b"vibration: {gamma: 3.0, amplitude: 2.0}\nexperiments:\n"
                             b"  e: {sweep: {seed: [1, 2]}}\n  e: {sweep: {seed: [3]}}\n",
     "at line 3 and at line 4"),
    ("list", b"- a\n- b\n", "mapping"),
]


def _file(tmp_path, name, content):
    path = tmp_path / f"{name.replace(' ', '_')}.yaml"
    if name == "folder":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    return path


@pytest.mark.parametrize("name,content,reason", FILES, ids=[f[0] for f in FILES])
def test_unreadable_files_are_refused(tmp_path, name, content, reason):
    path = _file(tmp_path, name, content)
    with pytest.raises(ConfigError, match=reason):
        load_yaml(path)
    # The command line says it in one line, without a traceback.
    proc = subprocess.run([sys.executable, "-m", "nutshake", "scene", str(path)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and reason.split()[0] in proc.stderr
    # One line, in the user's words: what is wrong with the file, and its path; a file that
    # cannot be read at all is not called a config key.
    assert proc.stderr.startswith("nutshake: ") and proc.stderr.count("\n") == 1
    assert str(path) in proc.stderr
    assert ("config key" in proc.stderr) == (name in ("duplicate", "duplicate experiment", "list"))


def test_an_alias_bomb_gives_a_short_message(tmp_path):
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 6):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    lines.append("colour: *a5")
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as info:
        expand(load_yaml(path))
    assert len(str(info.value)) < 1500


def test_cli_scene_and_render_refuse_what_the_pipeline_refuses(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(sweep(**{"vibration.gamma": [3, 3.0]})))
    for cmd in (["scene", str(path)], ["render", "shake", str(path)]):
        proc = subprocess.run([sys.executable, "-m", "nutshake", *cmd], capture_output=True,
                              text=True)
        assert proc.returncode == 2 and "the same run name 'gamma3'" in proc.stderr, proc.stderr
        assert "Traceback" not in proc.stderr
    ok = subprocess.run([sys.executable, "-m", "nutshake", "render", "shake",
                         str(ROOT / "config" / "thesis-mini.yaml"), "--run",
                         "tracer_gamma/tracer4_gamma5"], capture_output=True, text=True)
    assert ok.returncode == 0 and "dump            surface bed custom" in ok.stdout


def test_snakemake_refuses_a_key_given_twice_before_writing_anything(tmp_path):
    path = _file(tmp_path, "duplicate", FILES[5][1])
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                           "-d", str(tmp_path / "work"), "-n", "all", "--configfile",
                           str(path)], capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "given twice" in proc.stdout + proc.stderr
    assert not (tmp_path / "work" / "results").exists()


def test_a_thousand_run_sweep_expands():
    """Expansion reads the schema once (see bench/run.py for its time)."""
    raw = sweep(**{"vibration.gamma": [2.0 + 0.01 * i for i in range(100)],
                   "seed": list(range(1, 11))})
    runs = expand(raw)["e"].runs
    assert len(runs) == 1000 and len({r.name for r in runs}) == 1000


def test_lammps_refuses_a_tangential_dashpot_without_a_normal_one():
    """LAMMPS writes gamma_t as a ratio to gamma_n: with gamma_n = 0 it would silently vanish."""
    from nutshake.derive.config import ConfigError
    from nutshake.derive.scene import derive_scene
    cfg = {"engine": "lammps", "contact": {"specify": "stiffness", "kn": 1.0e5, "kt": 5.0e4,
                                           "gamma_n": 0.0, "gamma_t": 8.0}}
    with pytest.raises(ConfigError) as err:
        derive_scene(cfg)
    assert "contact.gamma_t" in str(err.value) and "ratio" in str(err.value)
    cfg["engine"] = "liggghts"       # LIGGGHTS takes both dashpots as they are
    assert derive_scene(cfg)["contact"]["gamma_t_over_gamma_n"] == 0.0

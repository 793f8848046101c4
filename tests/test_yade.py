"""YADE from the same config (engine: yade, the reference study's engine): what it refuses, a
real run of the tiny scene through the same stages and checks, and its two-body collisions."""
from __future__ import annotations

import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.config import ConfigError
from nutshake.io.readers import DumpReader, read_series
from nutshake.derive.scene import derive_scene
from nutshake.run import stages
from nutshake.derive.scene import stage_view
from nutshake.studies.twobody import measure
from nutshake.derive.vibration import wall_height


@pytest.mark.parametrize("over,key", [
    ({"vibration": {"frame": "comoving"}}, "vibration.frame"),
    ({"contact": {"damping": "mass_scaled", "gamma_n": 60.0, "gamma_t": 30.0}},
     "contact.damping"),
    ({"contact": {"limit_force": False}}, "contact.limit_force"),
    ({"checks": {"escapes": "remove"}}, "checks.escapes"),
])
def test_what_the_yade_scripts_do_not_do_is_refused(tiny_config, over, key):
    with pytest.raises(ConfigError) as err:
        derive_scene(tiny_config(engine="yade", **over))
    assert err.value.key == key


def test_yade_refuses_the_periodic_box(tiny_config):
    cfg = tiny_config(engine="yade")
    cfg["container"] = {"shape": "periodic_box", "width": 6.0, "height": 20.0}
    with pytest.raises(ConfigError) as err:
        derive_scene(cfg)
    assert err.value.key == "container.shape"


def test_yade_materials_are_twice_the_contact(tiny_scene):
    c = tiny_scene(engine="yade")["contact"]
    assert c["yade"]["material_kn"] == 2 * c["kn"] and c["yade"]["material_cs"] == 2 * c["gamma_t"]




def _need_yade():
    if shutil.which("yade") is None:
        pytest.fail("YADE is not installed: run `bash scripts/setup.sh`")


def _shake_until_killed(args, kwargs, workdir, checkpoints=2):
    """Run the shake stage in a child process and kill it once its monitor has recorded
    ``checkpoints`` checkpoints (the engine went past them: the files are whole), as a
    cluster's time limit would."""
    import multiprocessing
    import os
    import signal
    import time
    proc = multiprocessing.get_context("fork").Process(target=stages.shake, args=args,
                                                       kwargs=kwargs)
    proc.start()
    deadline = time.time() + 300
    import json

    def recorded():
        try:
            return len(json.loads((workdir / "checkpoint.json").read_text())
                       .get("checkpoints", {}))
        except (OSError, ValueError):
            return 0
    while recorded() < checkpoints:
        assert proc.is_alive() and time.time() < deadline, "the shake ended before its checkpoints"
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGTERM)
    proc.join()


@pytest.mark.engine
def test_yade_tiny_scene_runs_clean_and_resumes(tmp_path, tiny_scene):
    """The tiny scene through pack, relax and a shake killed after two periods and resumed from
    its checkpoint: the same stages and checks as the other engines, no row lost or doubled."""
    _need_yade()
    s = tiny_scene(engine="yade", run={"periods": 4, "early_stop_periods": 5,
                                       "checkpoint_interval": 1})
    root = tmp_path
    for sub in ("pack", "relax", "shake", "post"):
        (root / sub).mkdir()
    stages.pack(stage_view(s, "pack"), None, root / "pack" / "pack.restart")
    bed = stages.relax(stage_view(s, "relax"), None, root / "pack" / "pack.restart",
                       root / "relax" / "relax.restart", root / "relax" / "bed.dump",
                       root / "relax" / "bed.json")
    assert bed["n_bed"] == 250 and bed["n_large"] == 1
    assert 0.45 < bed["packing_fraction"] < 0.64
    args = (stage_view(s, "shake"), None, root / "relax" / "relax.restart",
            root / "shake" / "series.dat", root / "shake" / "final.dump",
            root / "shake" / "shake.restart")
    kwargs = {"bed_file": root / "relax" / "bed.json"}
    _shake_until_killed(args, kwargs, root / "shake")
    shaken = stages.shake(*args, **kwargs)
    assert shaken["resumed_from"] == 2 * s["shake"]["steps_per_period"]
    frame = DumpReader(root / "shake" / "final.dump")[-1]
    assert frame.n_atoms == 251
    R = s["container"]["radius"]
    assert np.all(np.hypot(frame["x"], frame["y"]) + frame["radius"] <= R + 0.02)
    series = read_series(root / "shake" / "series.dat")
    assert len(series) == s["shake"]["periods"] * s["shake"]["outputs_per_period"]
    assert_allclose(np.diff(series["time"]), series["time"].iloc[0], atol=1e-7)
    # The facets follow the floor law, across the resume too; the HarmonicMotionEngine sets
    # their velocity from the time at the start of the step, so they lag it by at most a step.
    v = s["vibration"]
    lag = v["amplitude"] * v["omega"] * s["shake"]["timestep"]
    assert_allclose(series["wall_z"], wall_height(v, series["time"].to_numpy()), atol=1.5 * lag)
    assert np.ptp(series["wall_z"]) == pytest.approx(2 * v["amplitude"], rel=1e-3)
    assert np.ptp(series["z"]) > 1.5 * v["amplitude"]       # the tracer rides the floor
    log = (root / "shake" / "yade.log").read_text()
    assert "NUTSHAKE early_stop period 3" in log and "NUTSHAKE settle final" in log
    rise = stages.post(stage_view(s, "post"), root / "shake" / "series.dat",
                       root / "relax" / "bed.json", root / "post" / "trajectory.csv",
                       root / "post" / "segregation.csv", root / "shake" / "final.dump",
                       root / "shake" / "surface.dump.gz")
    assert rise["periods_run"] == s["shake"]["periods"]


@pytest.mark.engine
@pytest.mark.parametrize("pair", ["grain-grain", "grain-wall"])
def test_yade_two_body_collision_matches_the_closed_form(tmp_path, pair):
    """e and t_c of YADE's ViscElMat contact with the study's materials, against nutshake's
    closed form of the clamped Hooke law (YADE never pulls the bodies together)."""
    _need_yade()
    s = derive_scene({"engine": "yade", "contact": {"damping": "absolute", "kn": 1.0e5,
                                                    "kt": 5.0e4, "gamma_n": 16.75,
                                                    "gamma_t": 8.375, "limit_force": True},
                      "run": {"periods": 2, "checkpoint_interval": 1}})
    m = measure(s, pair, tmp_path)
    assert abs(m["restitution_error"]) < 0.01, m
    assert abs(m["collision_time_error"]) < 0.01, m

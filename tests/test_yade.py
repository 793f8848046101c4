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
from nutshake.measure.post import post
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


def test_yade_materials_are_the_seeds_own(tiny_scene):
    """The study's scripts give every body ViscElMat kn 2e5, ks 1e5, cn 33.5, cs 16.75
    (docs/physics.md); YADE puts two such materials in series, k1 k2 / (k1 + k2), which is
    the configured contact (kn 1e5, kt 5e4, gamma_n 16.75, gamma_t 8.375)."""
    c = tiny_scene(engine="yade", contact={"specify": "stiffness", "kn": 1e5, "kt": 5e4,
                                           "gamma_n": 16.75, "gamma_t": 8.375})["contact"]
    materials = [c["yade"][k] for k in ("material_kn", "material_ks", "material_cn",
                                        "material_cs")]
    assert materials == [2e5, 1e5, 33.5, 16.75]
    for k in materials:
        assert k * k / (k + k) in (1e5, 5e4, 16.75, 8.375)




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
    # The settling after the shake reports its progress, a line a check, its step going on
    # from the shake's last (the hang watchdog sees it move; the rule's log shows it).
    settling = log[log.index("NUTSHAKE shake done"):log.index("NUTSHAKE settle final")]
    steps = [int(line.split()[0]) for line in settling.splitlines()
             if len(line.split()) == 3 and line.split()[0].isdigit()]
    assert steps and steps[0] == s["shake"]["steps"] + s["relax"]["check_steps"]
    assert np.all(np.diff(steps) == s["relax"]["check_steps"])
    rise = post(stage_view(s, "post"), root / "shake" / "series.dat",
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


def _settled_liggghts_bed(root, tiny_scene):
    """The tiny scene packed and settled by LIGGGHTS: its bed dump and summary."""
    s = tiny_scene()
    for sub in ("pack", "relax"):
        (root / sub).mkdir(parents=True)
    mesh = None
    if stages.needs_mesh(s):
        mesh = root / "container.stl"
        stages.write_mesh(s, mesh)
    stages.pack(stage_view(s, "pack"), mesh, root / "pack" / "pack.restart")
    bed = stages.relax(stage_view(s, "relax"), mesh, root / "pack" / "pack.restart",
                       root / "relax" / "relax.restart", root / "relax" / "bed.dump",
                       root / "relax" / "bed.json")
    return root / "relax" / "bed.dump", bed


@pytest.mark.engine
def test_yade_settles_the_bed_liggghts_settled(tmp_path, tiny_scene):
    """One settled bed for two engines (the full-size YADE cross-check): LIGGGHTS's settled
    tiny bed placed in YADE as it lay settles there without moving: the same grains, the
    tracer within a tenth of a grain of where it was, the bed's height within 2 %."""
    _need_yade()
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    dump, bed = _settled_liggghts_bed(tmp_path / "liggghts", tiny_scene)
    s = tiny_scene(engine="yade")
    root = tmp_path / "yade"
    for sub in ("pack", "relax"):
        (root / sub).mkdir(parents=True)
    stages.transfer_bed(stage_view(s, "pack"), None, dump, root / "pack" / "pack.restart")
    deck = "".join(p.read_text() for p in (root / "pack").glob("*.py"))
    assert "a bed settled by another engine (bed.dump)" in deck
    moved = stages.relax(stage_view(s, "relax"), None, root / "pack" / "pack.restart",
                         root / "relax" / "relax.restart", root / "relax" / "bed.dump",
                         root / "relax" / "bed.json")
    assert (moved["n_bed"], moved["n_large"]) == (bed["n_bed"], bed["n_large"]) == (250, 1)
    assert moved["bed_height"] == pytest.approx(bed["bed_height"], rel=0.02)
    before, after = DumpReader(dump)[-1], DumpReader(root / "relax" / "bed.dump")[-1]
    big = s["types"]["large"]
    t0 = before.positions()[before["type"] == big][0]
    t1 = after.positions()[after["type"] == big][0]
    assert np.linalg.norm(t1 - t0) < 0.1, (t0, t1)
    assert_allclose(np.sort(after["radius"]), np.sort(before["radius"]), atol=1e-6)


def test_a_bed_of_another_scene_is_refused_before_the_engine_starts(tmp_path, tiny_scene):
    """transfer_bed checks the bed against the scene first: its families' counts, the
    container, the engine."""
    from nutshake.io.readers import Frame
    rng = np.random.default_rng(1)
    n = 251
    r = np.full(n, 0.5)
    r[0] = 1.0
    cols = {"id": np.arange(1, n + 1), "type": np.r_[2, np.ones(n - 1)],
            "x": rng.uniform(-1.5, 1.5, n), "y": rng.uniform(-1.5, 1.5, n),
            "z": rng.uniform(1.0, 9.0, n), "radius": r}
    path = tmp_path / "bed.dump"

    def write(c):
        lines = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(c["id"])),
                 "ITEM: BOX BOUNDS ff ff ff", "-5 5", "-5 5", "0 30",
                 "ITEM: ATOMS id type x y z radius"]
        lines += [" ".join(f"{c[k][i]:.6g}" for k in ("id", "type", "x", "y", "z", "radius"))
                  for i in range(len(c["id"]))]
        path.write_text("\n".join(lines) + "\n")
    s = tiny_scene(engine="yade")
    assert s["types"]["large"] == 2 and s["types"]["bed"] == 1
    out = tmp_path / "pack" / "pack.restart"
    write({k: v[:-10] for k, v in cols.items()})
    with pytest.raises(ValueError, match="240 bed and 1 large grains; the scene has 250 and 1"):
        stages.transfer_bed(stage_view(s, "pack"), None, path, out)
    far = dict(cols, x=cols["x"] + np.r_[np.zeros(n - 1), 5.0])
    write(far)
    with pytest.raises(ValueError, match="1 grains of the settled bed lie outside"):
        stages.transfer_bed(stage_view(s, "pack"), None, path, out)
    write(cols)
    with pytest.raises(ValueError, match="transferred to LAMMPS or YADE"):
        stages.transfer_bed(stage_view(tiny_scene(), "pack"), None, path, out)
    assert not out.exists() and not (tmp_path / "pack" / "yade.log").exists()
    assert isinstance(DumpReader(path)[-1], Frame)

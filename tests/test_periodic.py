"""The periodic box (container.shape: periodic_box) and the tracer dropped onto the bed
(tracer.start: top): what the config refuses, what the decks hold, and real tiny runs in both
engines where grains cross the periodic sides and none is lost."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from nutshake.derive.config import ConfigError, resolve_config
from nutshake.io.readers import DumpReader, read_series
from nutshake.run.render import render_deck
from nutshake.derive.scene import derive_scene, stage_view
from nutshake.run.local import run_scene

BOX = {"shape": "periodic_box", "width": 6.0, "height": 20.0, "headroom": 10.0}


@pytest.mark.parametrize("container,extra,key", [
    ({**BOX, "diameter": 6.0}, {}, "container.diameter"),
    ({**BOX, "mesh_segments": 24}, {}, "container.mesh_segments"),
    ({"diameter": 6.0, "width": 6.0}, {}, "container.width"),
    ({"shape": "periodic_box", "height": 20.0}, {}, "container.width"),
    (BOX, {"tracer": {"start": "top", "start_height": 1.0}}, "tracer.start_height"),
    (BOX, {"tracer": {"start": "top"}, "run": {"early_stop_periods": 5}},
     "run.early_stop_periods"),
    (BOX, {"tracer": {"start": "top"}, "run": {"stall_stop_periods": 8}},
     "run.stall_stop_periods"),
])
def test_keys_that_do_not_apply_are_refused(tiny_config, container, extra, key):
    cfg = tiny_config(vibration={"frame": "comoving"}, **extra)
    cfg["container"] = container
    with pytest.raises(ConfigError) as err:
        derive_scene(cfg)
    assert err.value.key == key
    assert "apply" in str(err.value) or "required" in str(err.value)


def test_liggghts_lab_frame_and_big_tracers_are_refused(tiny_config):
    cfg = tiny_config()
    cfg["container"] = BOX
    with pytest.raises(ConfigError, match="comoving") as err:
        derive_scene(cfg)
    assert err.value.key == "vibration.frame"
    cfg = tiny_config(vibration={"frame": "comoving"}, tracer={"diameter": 3.5})
    cfg["container"] = BOX
    with pytest.raises(ConfigError, match="periodic image") as err:
        derive_scene(cfg)
    assert err.value.key == "tracer.diameter"


def test_resolved_periodic_config_resolves_again(tiny_config):
    cfg = tiny_config(vibration={"frame": "comoving"}, tracer={"start": "top"})
    cfg["container"] = BOX
    once = resolve_config(cfg)
    assert once["container"]["diameter"] is None and once["tracer"]["start_height"] is None
    assert resolve_config(once) == once


def _box_scene(tiny_config, engine, frame, **over):
    cfg = tiny_config(engine=engine, vibration={"frame": frame},
                      run={"periods": 3, "snapshot_interval": 0.125}, **over)
    cfg["container"] = BOX
    cfg["bed"] = {"grain_count": 200, "size_spread": 0.2, "size_classes": 5}
    return derive_scene(cfg)


@pytest.mark.parametrize("engine,frame", [("liggghts", "comoving"), ("lammps", "lab"),
                                          ("lammps", "comoving")])
def test_decks_render_only_what_the_box_needs(tiny_config, engine, frame):
    s = _box_scene(tiny_config, engine, frame)
    files = dict(mesh_file=None, restart_in="in", restart_out="o", bed_dump="b",
                 series_out="s", final_dump="f", checkpoint="c.*", resume_step=None,
                 snapshots="snap", es=None, sr=None, data_file="d")
    for stage in ("pack", "relax", "shake"):
        deck = render_deck(engine, stage, stage_view(s, stage), **files)
        assert "boundary        p p f" in deck
        for absent in ("zcylinder", "wall_side", "mesh/surface", "beyond_wall", "n_outside",
                       "side_overlap"):
            assert absent not in deck, (stage, absent)
        assert "wall_floor" in deck
    assert s["box"]["xlo"] == -3.0 and s["box"]["xhi"] == 3.0
    assert s["checks"]["escape_radius"] is None and s["container"]["area"] == 36.0


@pytest.mark.engine
@pytest.mark.parametrize("engine,frame", [("liggghts", "comoving"), ("lammps", "lab")])
def test_grains_cross_the_periodic_sides_and_none_is_lost(tmp_path, tiny_config, engine, frame):
    binary = {"liggghts": "liggghts", "lammps": "lmp"}[engine]
    if shutil.which(binary) is None:
        pytest.fail(f"{engine} is not installed: run `bash scripts/setup.sh`")
    s = _box_scene(tiny_config, engine, frame)
    out = run_scene(s, tmp_path)
    n = s["checks"]["atoms"]
    assert out["bed"]["n_bed"] == 200 and out["bed"]["n_large"] == 1
    half = s["container"]["half_width"]
    frames = list(DumpReader(tmp_path / "shake" / "snapshots.dump.gz"))
    assert len(frames) >= 20
    crossings = 0
    previous = None
    for f in frames:
        assert f.n_atoms == n                                  # conserved, frame by frame
        # Inside the box (atoms are wrapped back at each neighbour build: up to a skin out).
        reach = half + s["numerics"]["skin"]
        assert np.all(np.abs(f["x"]) <= reach) and np.all(np.abs(f["y"]) <= reach)
        order = np.argsort(f["id"])
        xy = np.stack([f["x"][order], f["y"][order]], axis=1)
        if previous is not None:
            # A grain that crosses a side comes back on the other: a jump of about the width.
            crossings += int((np.abs(xy - previous) > half).sum())
        previous = xy
    assert crossings > 0
    final = DumpReader(tmp_path / "shake" / "final.dump")[-1]
    assert final.n_atoms == n and np.all(final["z"] - final["radius"] >= -0.02)
    series = read_series(tmp_path / "shake" / "series.dat")
    assert "n_outside" not in series
    assert len(series) == s["shake"]["periods"] * s["shake"]["outputs_per_period"]
    # The settled bed fills the box's whole cross-section: its packing is a bed's.
    assert 0.5 < out["bed"]["packing_fraction"] < 0.66


@pytest.mark.engine
def test_a_tracer_dropped_on_top_lands_on_the_bed(tmp_path, tiny_config):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    s = _box_scene(tiny_config, "liggghts", "comoving", tracer={"start": "top"})
    s["shake"]["snapshot_every"] = None
    out = run_scene(s, tmp_path)
    bed = out["bed"]
    # On the surface: its bottom near the bed's top, far above the floor.
    z_t = bed["tracer_z"] if "tracer_z" in bed else None
    frame = DumpReader(tmp_path / "relax" / "bed.dump")[-1]
    tracer = frame["type"] == 2
    z = float(frame["z"][tracer][0])
    assert z - s["tracer"]["radius"] > 0.6 * bed["bed_height"], (z, bed["bed_height"], z_t)
    assert out["result"]["periods_run"] == s["shake"]["periods"]

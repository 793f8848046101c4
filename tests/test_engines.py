"""LAMMPS from the same config: a tiny real scene runs clean through the same stages, checks and
analysis as LIGGGHTS, and settles to the same bed."""
import json
import math
import shutil

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from nutshake.derive.config import resolve_config
from nutshake.io.readers import DumpReader, read_series
from nutshake.derive.scene import derive_scene
from nutshake.derive.vibration import wall_height
from nutshake.run.local import run_scene

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


def test_lammps_tiny_scene_runs_clean(tmp_path, tiny_scene):
    if shutil.which("lmp") is None:
        pytest.fail("LAMMPS is not installed: run `bash scripts/setup.sh`")
    scene = tiny_scene(engine="lammps")
    out = run_scene(scene, tmp_path)
    bed = out["bed"]
    assert bed["n_bed"] == 250 and bed["n_large"] == 1
    assert 0.45 < bed["packing_fraction"] < 0.64
    frame = DumpReader(tmp_path / "shake" / "final.dump")[-1]
    assert frame.n_atoms == 251
    R = scene["container"]["radius"]
    assert np.all(np.hypot(frame["x"], frame["y"]) + frame["radius"] <= R + 0.02)
    assert np.all(frame["z"] - frame["radius"] >= -0.02)
    series = read_series(tmp_path / "shake" / "series.dat")
    assert len(series) == scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    # The series' wall_z is the floor law the deck prints (its own variable) ...
    assert_allclose(series["wall_z"], wall_height(scene["vibration"], series["time"].to_numpy()),
                    atol=1e-6)
    # ... and the engine's wall is there: no grain below it, and the lowest grain on it at a
    # quarter of the outputs or more (a wall moved otherwise would fail one or the other).
    r_min = 0.5 * scene["bed"]["min_diameter"]
    bottom = series["z_lowest"].to_numpy() - r_min       # the lowest centre, less a radius
    wall = series["wall_z"].to_numpy()
    assert (bottom >= wall - 0.5 * (scene["bed"]["max_diameter"] - scene["bed"]["min_diameter"])
            - 0.02).all()
    assert np.mean(np.abs(bottom - wall) < 0.12) >= 0.25
    # The floor really moves: the tracer, resting on it, goes down with it by 2 A.
    rel = series["z"].to_numpy()
    assert np.ptp(rel) > 1.5 * scene["vibration"]["amplitude"]
    assert out["result"]["periods_run"] == scene["shake"]["periods"]
    assert (tmp_path / "post" / "segregation.csv").exists()


def settle(engine, root):
    from nutshake.run import stages
    from nutshake.derive.scene import stage_view
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    cfg["engine"] = engine
    scene = derive_scene(resolve_config(cfg), resolved=True)
    mesh = root / "container.stl" if stages.needs_mesh(scene) else None   # LAMMPS: no mesh
    if mesh:
        stages.write_mesh(scene, mesh)
    stages.pack(stage_view(scene, "pack"), mesh, root / "pack" / "pack.restart")
    return stages.relax(stage_view(scene, "relax"), mesh,
                        root / "pack" / "pack.restart", root / "relax" / "relax.restart",
                        root / "relax" / "bed.dump", root / "relax" / "bed.json")


def test_both_engines_settle_the_default_bed_alike(tmp_path):
    """The default scene (1000 grains in a 10 d cylinder, a 3 d tracer) settled by LIGGGHTS and
    by LAMMPS: bed height and packing fraction within 2 % (each engine places its own random
    cloud, so the grains differ; the statistics must not)."""
    for exe in ("liggghts", "lmp"):
        if shutil.which(exe) is None:
            pytest.fail(f"{exe} is not installed: run `bash scripts/setup.sh`")
    beds = {e: settle(e, tmp_path / e) for e in ("liggghts", "lammps")}
    a, b = beds["liggghts"], beds["lammps"]
    assert abs(a["bed_height"] / b["bed_height"] - 1) < 0.02, (a["bed_height"], b["bed_height"])
    assert abs(a["packing_fraction"] / b["packing_fraction"] - 1) < 0.02
    assert abs(a["packing_fraction_bulk"] / b["packing_fraction_bulk"] - 1) < 0.02
    assert a["n_bed"] == b["n_bed"] == 1000

"""The co-moving frame: the container at rest as analytic walls, gravity modulated by the
container's acceleration. The same physics as the moving walls, cheaper per step.

LAMMPS has the same analytic walls in both frames, so there the two frames are compared step
for step on one settled bed: the heights from the floor agree to round-off-driven divergence
(measured: 9e-5 d for the bed's centre of mass, 3e-2 d for the tracer after 1/8 period) while
a wrong sign or size of g_eff would part them by about A. In LIGGGHTS the frames also differ in
geometry (a faceted mesh against the exact cylinder); there the co-moving run is checked on its
own: clean, the lab-frame series consistent with the law, the same settled bed statistics.
"""
import shutil

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.io.readers import read_series
from nutshake.derive.scene import stage_view
from nutshake.derive.vibration import wall_height
from nutshake.run.local import run_scene
from nutshake.run.stages import needs_mesh, shake

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


@pytest.fixture
def tiny(tiny_scene):
    return lambda engine, frame, **run: tiny_scene(engine=engine, run=run,
                                                   vibration={"frame": frame})


def test_lammps_frames_agree_step_for_step(tmp_path, tiny):
    if shutil.which("lmp") is None:
        pytest.fail("LAMMPS is not installed: run `bash scripts/setup.sh`")
    lab = tiny("lammps", "lab", periods=1, output_interval=1 / 64, snapshot_interval=None,
               checkpoint_interval=1)
    out = run_scene(lab, tmp_path / "lab")
    comoving = tiny("lammps", "comoving", periods=1, output_interval=1 / 64,
                    snapshot_interval=None, checkpoint_interval=1)
    assert not needs_mesh(comoving)
    d = tmp_path / "comoving"
    shake(stage_view(comoving, "shake"), None, tmp_path / "lab" / "relax" / "relax.restart",
          d / "series.dat", d / "final.dump", d / "shake.restart",
          bed_file=tmp_path / "lab" / "relax" / "bed.json")
    a = read_series(tmp_path / "lab" / "shake" / "series.dat")
    b = read_series(d / "series.dat")
    assert_allclose(a["time"], b["time"])
    assert_allclose(b["wall_z"], a["wall_z"], atol=1e-9)      # the lab-frame floor, both
    first = slice(0, 8)                                       # the first 1/8 period
    assert_allclose((b["bed_zcm"] - b["wall_z"])[first], (a["bed_zcm"] - a["wall_z"])[first],
                    atol=1e-3)
    assert_allclose((b["z"] - b["wall_z"])[first], (a["z"] - a["wall_z"])[first], atol=0.1)
    # Velocities are written in the lab frame too (the floor's velocity added back).
    assert_allclose(b["vz"][first], a["vz"][first], atol=0.1)
    # After a whole period the bed is still the same bed (chaos parts single grains, not it).
    assert abs(b["bed_zcm"].iloc[-1] - a["bed_zcm"].iloc[-1]) < 0.2
    assert out["result"]["periods_run"] == 1


def test_liggghts_comoving_scene_runs_clean(tmp_path, tiny):
    scene = tiny("liggghts", "comoving")
    assert scene["container"]["walls"] == "analytic" and scene["box"]["zlo"] == -1.0
    out = run_scene(scene, tmp_path)
    assert not (tmp_path / "container.stl").exists()           # no mesh is written or read
    assert "mesh/surface" not in (tmp_path / "shake" / "in.shake").read_text()
    bed = out["bed"]
    assert bed["n_bed"] == 250 and bed["n_large"] == 1
    assert 0.55 < bed["packing_fraction_bulk"] < 0.63
    series = read_series(tmp_path / "shake" / "series.dat")
    assert len(series) == scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    assert_allclose(series["wall_z"], wall_height(scene["vibration"], series["time"].to_numpy()),
                    atol=1e-6)
    # Lab-frame positions: the tracer resting on the floor goes down with it by about 2 A,
    # and it never is below the floor; wall overlaps come from the analytic walls.
    assert np.ptp(series["z"]) > 1.5 * scene["vibration"]["amplitude"]
    assert (series["z"] - series["wall_z"] > 0.5).all()
    assert (series["wall_overlap"] < 0.05).all() and (series["wall_overlap"] > 0).any()
    assert (series["z_lowest"] >= series["wall_z"] - 1e-9).all()
    assert out["result"]["periods_run"] == scene["shake"]["periods"]

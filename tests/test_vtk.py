"""The ParaView time series, on a tiny dump: the container's floor follows the floor law at
each frame's time (lab frame), a co-moving run's grains are moved back into the lab frame, and
every file reads back with meshio."""
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.figures import vtk
from nutshake.derive.vibration import derive_vibration, wall_height

HEADER = """ITEM: TIMESTEP
{step}
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff ff
-6.0 6.0
-6.0 6.0
-5.0 60.0
ITEM: ATOMS id type x y z vx vy vz radius
1 2 0.0 0.0 {z1} 0.0 0.0 0.1 1.5
2 1 1.0 0.5 {z2} 0.0 0.0 0.0 0.5
"""


def scene(frame: str) -> dict:
    omega = 2 * math.pi / 4.0
    return {"scene": "tracer",
            "container": {"diameter": 8.0, "radius": 4.0, "height": 20.0, "mesh_segments": 16,
                          "lid": False, "walls": "mesh" if frame == "lab" else "analytic"},
            "vibration": derive_vibration({"frame": frame, "law": "cosine", "amplitude": 1.0,
                                           "frequency": omega / (2 * math.pi), "gamma": None,
                                           "phase": 0.0}),
            "shake": {"timestep": 0.01}}


@pytest.fixture
def dump(tmp_path):
    # Frames at a quarter, a half, three quarters and one period (T = 4, dt = 0.01).
    text = "".join(HEADER.format(step=s, z1=1.5 + 0.001 * s, z2=0.5) for s in (100, 200, 300, 400))
    path = tmp_path / "snapshots.dump"
    path.write_text(text)
    return path


@pytest.mark.parametrize("frame", ["lab", "comoving"])
def test_series_follows_the_floor(dump, tmp_path, frame):
    s = scene(frame)
    out = tmp_path / "snapshots.pvd"
    times = vtk.dump_to_pvd(dump, s, out)
    # In periods (the period is 4 time units): ParaView's time readout counts periods.
    assert_allclose(times, [0.25, 0.5, 0.75, 1.0])
    assert_allclose([float(d.get("timestep")) for d in ET.parse(out).getroot().findall(
        "./Collection/DataSet")][::2], times)
    sets = ET.parse(out).getroot().findall("./Collection/DataSet")
    assert [d.get("name") for d in sets] == ["grains", "container"] * 4
    floors = []
    for i, t in enumerate(times):
        grains = meshio.read(tmp_path / sets[2 * i].get("file"))
        wall = meshio.read(tmp_path / sets[2 * i + 1].get("file"))
        floor = float(wall_height(s["vibration"], t * s["vibration"]["period"]))
        floors.append(floor)
        assert wall.points[:, 2].min() == pytest.approx(floor, abs=1e-12)
        assert wall.points[:, 2].max() == pytest.approx(floor + 20.0, abs=1e-12)
        assert len(wall.cells_dict["triangle"]) == 3 * (16 if frame == "lab" else 64)  # wall, floor
        # Lab frame: the dump's heights as they are; co-moving: moved up by the floor's height.
        z_dump = np.array([1.5 + 0.001 * 100 * (i + 1), 0.5])
        shift = 0.0 if frame == "lab" else floor
        assert_allclose(grains.points[:, 2], z_dump + shift, atol=1e-12)
        assert_allclose(grains.point_data["radius"], [1.5, 0.5])
        assert list(grains.point_data["type"]) == [2, 1]
        assert grains.point_data["velocity"].shape == (2, 3)
    # The floor moves: -1, -2, -1, 0 at a quarter, a half, three quarters and one period.
    assert_allclose(floors, [-1.0, -2.0, -1.0, 0.0], atol=1e-12)


def test_single_frame_vtk_reads_back(dump, tmp_path):
    out = tmp_path / "bed.vtk"
    vtk.dump_to_vtk(dump, out)
    mesh = meshio.read(out)
    assert_allclose(mesh.points[:, 2], [1.9, 0.5])
    assert_allclose(mesh.point_data["radius"], [1.5, 0.5])

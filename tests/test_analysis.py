"""Crossing-time analysis of a golden bidisperse run, the tables, and the mesh writer (the rise
time and its rest samples: tests/test_sampling.py)."""
import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.measure.analysis import rise_time
from nutshake.derive.mesh import cylinder_facets, read_stl, write_stl
from nutshake.derive.scene import derive_scene

def test_cylinder_mesh(tmp_path):
    tris = cylinder_facets(10.0, 30.0, 16)
    assert tris.shape == (48, 3, 3)
    path = tmp_path / "c.stl"
    write_stl(path, tris)
    back = read_stl(path)
    assert_allclose(back, tris, atol=1e-8)
    # Normals point into the container: up for the floor, to the axis for the wall.
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    centroid = tris.mean(axis=1)
    floor = np.ptp(tris[:, :, 2], axis=1) == 0
    assert np.all(n[floor][:, 2] > 0)
    radial = np.einsum("ij,ij->i", n[~floor][:, :2], centroid[~floor][:, :2])
    assert np.all(radial < 0)
    r = np.hypot(tris[..., 0], tris[..., 1])
    assert_allclose(r[~floor], 5.0)


# Golden tests on committed trajectories of real runs (LIGGGHTS 3.8): the default scene (a 3 d
# tracer, 1000 grains, Gamma 3, A 2, 80 periods) and a bidisperse bed (600 small grains and 3 d
# large ones, Gamma 3, A 1, 30 periods).
from pathlib import Path

from nutshake.measure.analysis import crossing, family_table
from nutshake.derive.config import load_config
from nutshake.io.readers import read_series

TRAJ = Path(__file__).resolve().parent / "data" / "trajectories"
ROOT = Path(__file__).resolve().parent.parent


def test_golden_crossing_time_of_a_bidisperse_run():
    import json
    s = derive_scene(load_config(TRAJ / "bidisperse_bi.yaml"))
    series = read_series(TRAJ / "bidisperse_bi.dat")
    bed = json.loads((TRAJ / "bidisperse_bi.bed.json").read_text())
    table = family_table(series, s, bed)
    row = crossing(table, s, bed)
    assert row["crossed"] and row["inverted"]
    assert_allclose(row["crossing_time_periods"], 25.875)
    assert_allclose(row["initial_separation"], -3.370, atol=1e-3)
    assert_allclose(row["final_separation"], 0.513, atol=1e-3)
    assert row["result"] == "crossed in 26 periods"


def test_solid_fraction_of_known_shapes():
    from nutshake.measure.analysis import solid_fraction
    centre = np.array([[0.0, 0.0, 2.0]])
    # One sphere of radius 1 inside a cylinder of radius 2 from z = 0 to 4.
    got = solid_fraction(centre, np.array([1.0]), 2.0, 0.0, 4.0, spacing=0.05)
    assert_allclose(got, (4 / 3 * math.pi) / (math.pi * 4 * 4), rtol=0.02)
    # Excluding that same sphere leaves an empty core.
    assert solid_fraction(centre, np.array([1.0]), 2.0, 0.0, 4.0, spacing=0.05,
                          exclude=((0.0, 0.0, 2.0), 1.0)) == 0.0
    assert math.isnan(solid_fraction(centre, np.array([1.0]), 0.0, 0.0, 4.0))


def test_markdown_table_of_golden_runs():
    """The rows of golden runs (arrived and stays; censored; crossed) as the tables `nutshake
    tables` prints: a row per tracer size, a column per Gamma, one table per definition."""
    import json

    import pandas as pd

    from nutshake.measure.tables import markdown_table
    from test_sampling import golden
    s5, _, t5, r5 = golden("mini_g5_liggghts")
    cut = t5[t5["time_periods"] <= 20.0 + 1e-6]
    s20 = dict(s5, shake=dict(s5["shake"], periods=20))
    r20 = rise_time(cut, s20)
    rows = [dict(r5, **{"tracer.diameter": 4.0, "vibration.gamma": 5.0}),
            dict(r20, **{"tracer.diameter": 4.0, "vibration.gamma": 2.0})]
    lines = markdown_table(pd.DataFrame(rows), "vibration.gamma", "tracer.diameter").splitlines()
    assert lines[0] == "| diameter | gamma 2 | gamma 5 |"
    # The rise, read off the golden trajectory by hand: the tracer's centre at its last rest
    # sample within 20 T less at its first (the row's own start and final heights not used).
    rest = cut[cut["rest_sample"].astype(bool)]
    gain = float(rest["z"].iloc[-1] - rest["z"].iloc[0])
    assert lines[2] == f"| 4 d | not within 20 T (rose {gain:.2f} d) | 26.8 T |"
    lines = markdown_table(pd.DataFrame(rows), "vibration.gamma", "tracer.diameter",
                           "fixed_height").splitlines()
    # The tracer's centre never rests at 8 d (its top rests at the 8 d surface), ...
    rest5 = t5[t5["rest_sample"].astype(bool)]
    assert lines[2] == (f"| 4 d | not within 20 T (centre at {rest['z'].iloc[-1]:.2f} d) | "
                        f"not within 31 T (centre at {rest5['z'].iloc[-1]:.2f} d) |")
    # ... while the study's rule (lab frame, any phase) is met once it is near the surface.
    lines = markdown_table(pd.DataFrame(rows), "vibration.gamma", "tracer.diameter",
                           "study_rule").splitlines()
    assert lines[2] == "| 4 d | not within 20 T | 27.5 T |"
    s = derive_scene(load_config(TRAJ / "bidisperse_bi.yaml"))
    bed = json.loads((TRAJ / "bidisperse_bi.bed.json").read_text())
    row = crossing(family_table(read_series(TRAJ / "bidisperse_bi.dat"), s, bed), s, bed)
    text = markdown_table(pd.DataFrame([row]), None, None)
    assert text.splitlines()[2] == (f"|  | {row['crossing_time_periods']:.1f} T "
                                    f"({row['final_separation_rel']:+.2f} h) |")


def test_bed_summary_of_a_hand_built_packing():
    """A simple-cubic packing of unit spheres (centres on the integer lattice + 0.5, inside a
    cylinder of radius 6, 10 layers) has known answers: its height is 10 (every column's top),
    its centre of mass 5, its bulk solid fraction pi/6, its whole-bed fraction N (pi/6) / (pi R^2
    10), every radius 0.5."""
    from nutshake.io.readers import Frame
    from nutshake.measure.analysis import bed_summary
    radius, layers = 6.0, 10
    s = derive_scene({"container": {"diameter": 2 * radius, "height": 40.0},
                      "bed": {"grain_count": 1000, "size_spread": 0.0, "size_classes": 1},
                      "tracer": {"diameter": 2.0}})
    # The lattice is shifted off the estimator's grid of test points (0.1 d, at multiples of
    # 0.1 from the core's edge): aligned with it, the grid aliases with the lattice and reads
    # the bulk fraction 5.7 % low (0.494); shifted, it reads it within 1 %.
    axis = np.arange(-radius + 0.5, radius, 1.0)
    gx, gy = np.meshgrid(axis + 0.1234, axis + 0.3771)
    inside = np.hypot(gx, gy) <= radius - 0.5
    x, y = gx[inside], gy[inside]
    per_layer = len(x)
    xs = np.tile(x, layers)
    ys = np.tile(y, layers)
    zs = np.repeat(np.arange(layers) + 0.5, per_layer)
    n = len(zs)
    frame = Frame(step=0, box=np.array([[-7.0, 7.0], [-7.0, 7.0], [0.0, 40.0]]), columns={
        "id": np.arange(1, n + 1, dtype=float), "type": np.full(n, float(s["types"]["bed"])),
        "x": xs, "y": ys, "z": zs, "vx": np.zeros(n), "vy": np.zeros(n), "vz": np.zeros(n),
        "radius": np.full(n, 0.5)})
    out = bed_summary(frame, s)
    assert out["n_bed"] == n and out["n_large"] == 0
    assert_allclose(out["bed_height"], layers, atol=1e-12)
    assert_allclose(out["bed_zcm"], layers / 2, atol=1e-12)
    assert_allclose(out["packing_fraction_bulk"], math.pi / 6, rtol=0.02)
    assert_allclose(out["packing_fraction"], n * math.pi / 6 / (math.pi * radius ** 2 * layers),
                    rtol=1e-9)
    assert out["radius_min"] == out["radius_max"] == 0.5 and out["radius_std"] == 0.0
    # The free surface: the top layer's profile falls to half the bulk one between its equator
    # (9.5) and its top (10).
    assert 9.5 < out["surface_height"] < 10.0

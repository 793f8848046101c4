"""Rise-time analysis on short synthetic series with known answers, and the mesh writer."""
import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.analysis import rise_time, tracer_table
from nutshake.mesh import cylinder_facets, read_stl, write_stl
from nutshake.scene import derive_scene

BED = {"bed_height": 12.0, "bed_zcm": 6.0}


def scene(periods=10):
    return derive_scene({"run": {"periods": periods, "output_interval": 0.25},
                         "tracer": {"diameter": 2.0}})


def series(s, z_of_period, flight=3.0):
    """A shaken-bed series: 4 outputs a period; the bed and tracer are in flight at phases 0, 1
    and 2 and rest on the floor at phase 3 (the compact phase, 0.75 T). In flight the tracer is
    lifted by ``flight`` and the bed's centre of mass by a quarter of it (the bed dilates)."""
    T = s["vibration"]["period"]
    n = s["shake"]["periods"] * 4
    t = T * np.arange(1, n + 1) / 4
    slot = np.arange(1, n + 1) % 4
    lift = flight * np.select([slot == 0, slot == 1, slot == 2], [0.3, 1.0, 0.6], 0.0)
    wall = s["vibration"]["amplitude"] * (np.cos(s["vibration"]["omega"] * t) - 1)
    z = np.array([z_of_period(x) for x in t / T]) + lift + wall
    zcm = BED["bed_zcm"] + lift / 4 + wall
    return pd.DataFrame({"time": t, "x": 0.0, "y": 0.0, "z": z, "vx": 0.0, "vy": 0.0,
                         "vz": 0.0, "bed_zcm": zcm, "wall_z": wall})


def test_rising_tracer_arrives_at_the_first_compact_sample():
    s = scene()
    # Centre at 1 + 1.2 per period; its top (r = 1) reaches 12 - 0.5 when the centre is 10.5.
    table = tracer_table(series(s, lambda p: 1.0 + 1.2 * p), s, BED)
    assert_allclose(table["sample_phase"].iloc[0], 0.75)
    assert table["phase_sample"].sum() == 10
    assert_allclose(table["surface_height"][table["phase_sample"]], 12.0)
    row = rise_time(table, s)
    # First compact sample with 1 + 1.2 p + 1 >= 11.5: p >= 7.92 -> the sample at p = 7.75 is
    # not yet, the one at 8.75 is.
    assert row["arrived"] and row["stays"]
    assert_allclose(row["rise_time_periods"], 8.75)
    assert_allclose(row["rise_time"], 8.75 * s["vibration"]["period"])
    assert row["result"] == "rose in 9 periods"


def test_flight_phase_does_not_fake_an_arrival():
    s = scene()
    # The tracer sits at 8 d; it is thrown 5 d up in flight (above the surface then) but never
    # reaches the surface at the compact phase.
    table = tracer_table(series(s, lambda p: 8.0, flight=5.0), s, BED)
    assert table["at_surface"].any()
    row = rise_time(table, s)
    assert not row["arrived"]
    assert math.isnan(row["rise_time_periods"])
    assert row["result"] == "not within 10 periods"


def test_tracer_that_sinks_back_does_not_stay():
    s = scene()
    table = tracer_table(series(s, lambda p: 10.8 if 3 < p < 5 else 4.0), s, BED)
    row = rise_time(table, s)
    assert row["arrived"] and not row["stays"]
    assert_allclose(row["rise_time_periods"], 3.75)
    assert row["fraction_at_surface_after"] < 0.5
    assert row["result"].endswith("(does not stay)")


def test_heights_are_from_the_floor():
    s = scene(2)
    table = tracer_table(series(s, lambda p: 2.0, flight=0.0), s, BED)
    assert_allclose(table["z"], 2.0)
    assert_allclose(table["bed_zcm"], 6.0)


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

from nutshake.analysis import crossing, family_table
from nutshake.config import load_config
from nutshake.readers import read_series

TRAJ = Path(__file__).resolve().parent / "data" / "trajectories"
ROOT = Path(__file__).resolve().parent.parent


def golden_tracer(periods):
    import json
    cfg = load_config(ROOT / "config" / "params.yaml")
    cfg["run"]["periods"] = periods
    s = derive_scene(cfg, resolved=True)
    series = read_series(TRAJ / "tracer_default.dat")
    series = series[series["time"] <= periods * s["vibration"]["period"] * (1 + 1e-9)]
    bed = json.loads((TRAJ / "tracer_default.bed.json").read_text())
    return s, tracer_table(series, s, bed)


def test_golden_rise_time_of_the_default_run():
    s, table = golden_tracer(80)
    assert_allclose(table["sample_phase"].iloc[0], 0.875)
    row = rise_time(table, s)
    assert row["arrived"] and row["stays"]
    assert_allclose(row["rise_time_periods"], 47.875)
    assert_allclose(row["fraction_at_surface_after"], 1.0)
    assert_allclose(row["start_height"], 1.529, atol=1e-3)
    assert row["result"] == "rose in 48 periods"


def test_golden_censored_when_cut_before_the_arrival():
    s, table = golden_tracer(40)
    row = rise_time(table, s)
    assert not row["arrived"] and math.isnan(row["rise_time"])
    assert row["result"] == "not within 40 periods"
    assert 8.0 < row["final_height"] < 10.0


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
    from nutshake.analysis import solid_fraction
    centre = np.array([[0.0, 0.0, 2.0]])
    # One sphere of radius 1 inside a cylinder of radius 2 from z = 0 to 4.
    got = solid_fraction(centre, np.array([1.0]), 2.0, 0.0, 4.0, spacing=0.05)
    assert_allclose(got, (4 / 3 * math.pi) / (math.pi * 4 * 4), rtol=0.02)
    # Excluding that same sphere leaves an empty core.
    assert solid_fraction(centre, np.array([1.0]), 2.0, 0.0, 4.0, spacing=0.05,
                          exclude=((0.0, 0.0, 2.0), 1.0)) == 0.0
    assert math.isnan(solid_fraction(centre, np.array([1.0]), 0.0, 0.0, 4.0))


def test_markdown_table_of_golden_runs():
    """The rows of the golden runs (arrived and stays; censored; crossed) as the table
    `nutshake tables` prints: a row per tracer size, a column per Gamma."""
    import json

    import pandas as pd

    from nutshake.tables import markdown_table
    s80, t80 = golden_tracer(80)
    s40, t40 = golden_tracer(40)
    rows = [dict(rise_time(t80, s80), **{"tracer.diameter": 3.0, "vibration.gamma": 3.0}),
            dict(rise_time(t40, s40), **{"tracer.diameter": 3.0, "vibration.gamma": 2.0})]
    text = markdown_table(pd.DataFrame(rows), "vibration.gamma", "tracer.diameter")
    lines = text.splitlines()
    assert lines[0] == "| diameter | gamma 2 | gamma 3 |"
    gain = rows[1]["final_height"] - rows[1]["start_height"]
    assert lines[2] == f"| 3 d | not within 40 T (rose {gain:.2f} d) | 47.9 T |"
    s = derive_scene(load_config(TRAJ / "bidisperse_bi.yaml"))
    bed = json.loads((TRAJ / "bidisperse_bi.bed.json").read_text())
    row = crossing(family_table(read_series(TRAJ / "bidisperse_bi.dat"), s, bed), s, bed)
    text = markdown_table(pd.DataFrame([row]), None, None)
    assert text.splitlines()[2] == f"|  | 25.9 T ({row['final_separation_rel']:+.2f} h) |"

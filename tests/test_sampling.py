"""Rest samples and the free surface (nutshake.measure.sampling): known shapes, synthetic series with
period-1, period-2 and chaotic bed motion, golden real runs at Gamma 5 and 9, and real engine
runs at Gamma 3, 5, 9 in which the surface from the upper-layer record is checked against the
surface of the full-bed dumps at the same instants."""
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from nutshake.measure import analysis
from nutshake.measure import early_stop
from nutshake.io import readers
from nutshake.measure import sampling
from nutshake.derive.config import load_config, resolve_config
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent
TRAJ = Path(__file__).resolve().parent / "data" / "trajectories"


# --- the free surface on known shapes --------------------------------------------------------

def layered_bed(layers, radius=0.5, spacing=1.0, half_width=5):
    """Simple-cubic layers of spheres, centres at 0.5, 1.5, ... in a square of side 2 half_width."""
    xs = np.arange(-half_width + 0.5, half_width, spacing)
    gx, gy = np.meshgrid(xs, xs)
    z = np.concatenate([np.full(gx.size, 0.5 + k) for k in range(layers)])
    return z, np.full(z.size, radius), (2 * half_width) ** 2


def test_half_fraction_surface_of_a_layered_bed():
    z, r, area = layered_bed(6)
    phi = sampling.solid_fraction_profile(z, r, area, np.array([3.5, 4.0]))
    # At a layer's equator each unit cell holds a disc of radius 0.5; between layers, nothing.
    assert_allclose(phi, [math.pi / 4, 0.0], atol=1e-12)
    ref = sampling.settled_reference(z, r, area, cell_height=6.0)
    # The profile of a layer is pi (0.25 - u^2) at a distance u from its equator, u uniform in
    # [0, 0.5]: its median is at u = 0.25, pi (0.25 - 1/16) = 3 pi / 16.
    assert_allclose(ref["solid_fraction_reference"], 3 * math.pi / 16, atol=0.003)
    expected = 5.5 + math.sqrt(0.25 - ref["solid_fraction_reference"] / (2 * math.pi))
    # The crossing is interpolated between the grid's points (0.02 d apart): far closer than
    # a grid step to the closed form.
    off_grid = abs(expected - 6.0) % sampling.PROFILE_STEP
    assert min(off_grid, sampling.PROFILE_STEP - off_grid) > 0.004     # not on a grid point
    assert_allclose(ref["surface_height"], expected, atol=0.002)


def test_grains_in_flight_do_not_move_the_surface():
    z, r, area = layered_bed(6)
    ref = sampling.settled_reference(z, r, area, cell_height=6.0)
    rng = np.random.default_rng(1)
    # 30 grains (a third of a layer) scattered 2-15 d above the bed.
    fz = rng.uniform(8.0, 21.0, 30)
    got = sampling.surface_height(np.concatenate([z, fz]), np.full(len(z) + 30, 0.5), area,
                                  ref["solid_fraction_reference"])
    assert_allclose(got, ref["surface_height"], atol=sampling.PROFILE_STEP)
    # ... while the highest top moves 15 d.
    assert (fz + 0.5).max() - 6.0 > 13.0


def test_the_tracer_is_left_out_of_the_area():
    """A 5 d tracer in the loose top of a 6 x 6 d bed (simple-cubic layers, the top three 75,
    50 and 25 % full), in the place of the grains it displaced: left out of the area, the
    surface is within 0.3 d of the bed's own; counted as open area, the layers around it look
    emptier and the surface sinks by more than a layer."""
    z, r, area = layered_bed(6, half_width=3)
    phi_ref = sampling.settled_reference(z, r, area, cell_height=6.0)["solid_fraction_reference"]
    gx, gy = (a.ravel() for a in np.meshgrid(np.arange(-2.5, 3.0), np.arange(-2.5, 3.0)))
    rng = np.random.default_rng(0)
    x, y, h = [], [], []
    for k, filled in enumerate([1, 1, 1, 1, 1, 1, 0.75, 0.5, 0.25]):
        sel = rng.random(len(gx)) < filled
        x += list(gx[sel])
        y += list(gy[sel])
        h += [0.5 + k] * int(sel.sum())
    x, y, h = map(np.array, (x, y, h))
    radii = np.full(len(h), 0.5)
    bed = sampling.surface_height(h, radii, area, phi_ref)
    tz, tr = 7.5, 2.5
    keep = np.hypot(np.hypot(x, y), h - tz) > tr        # the grains outside the tracer
    assert (~keep).sum() >= 20
    with_tracer = sampling.surface_height(h[keep], radii[keep], area, phi_ref,
                                          exclude=(tz, tr))
    without = sampling.surface_height(h[keep], radii[keep], area, phi_ref)
    assert abs(with_tracer - bed) < 0.3
    assert bed - without > 1.0


def test_a_crossing_below_the_record_is_not_a_surface():
    """The record is complete only above valid_from: a crossing found below it is no surface
    (NaN); one found above it stands. The surface of this bed is at 5.91 d."""
    z, r, area = layered_bed(6)
    ref = sampling.settled_reference(z, r, area, cell_height=6.0)
    phi = ref["solid_fraction_reference"]
    assert math.isnan(sampling.surface_height(z, r, area, phi, valid_from=5.95))
    assert_allclose(sampling.surface_height(z, r, area, phi, valid_from=5.5),
                    ref["surface_height"], atol=1e-9)


# --- rest samples on synthetic motion --------------------------------------------------------

BED = {"bed_height": 12.5, "bed_zcm": 6.0, "surface_height": 12.0,
       "solid_fraction_reference": 0.6}


def scene(periods=10, outputs=4, **analysis_keys):
    return derive_scene({"run": {"periods": periods, "output_interval": 1.0 / outputs},
                         "tracer": {"diameter": 2.0},
                         "analysis": {"rise_height": 11.0, **analysis_keys}})


def series(s, z_of_period, lands, outputs=4, rest_output=3, edit=None):
    """``outputs`` a period. In a period in which the bed lands (``lands(k)``), it rests at
    output ``rest_output`` of the period (centre of mass at its settled height, a grain on the
    floor, bed and tracer moving with the floor) and flies at the others; in a period in which
    it does not land, it flies at every output. In flight the bed is lifted by 3 d, dilated
    (its centre of mass 3.6 d up), moving at 1.5 relative to the floor, and the tracer with
    it. ``edit(columns, resting)`` may change the columns (heights from the floor, velocities
    relative to the floor) before the floor is added."""
    v = s["vibration"]
    n = s["shake"]["periods"] * outputs
    t = v["period"] * np.arange(1, n + 1) / outputs
    k = np.ceil(t / v["period"] - 1e-9).astype(int)
    resting = np.array([lands(kk) for kk in k]) & (np.arange(1, n + 1) % outputs == rest_output)
    lift = np.where(resting, 0.0, 3.0)
    c = {"z": np.array([z_of_period(x) for x in t / v["period"]]) + lift,
         "vz": np.where(resting, 0.0, 1.5), "bed_zcm": BED["bed_zcm"] + 1.2 * lift,
         "bed_vz": np.where(resting, 0.0, 1.5), "z_lowest": 0.45 + lift}
    if edit is not None:
        edit(c, resting)
    wall = v["amplitude"] * (np.cos(v["omega"] * t) - 1)
    wall_v = -v["amplitude"] * v["omega"] * np.sin(v["omega"] * t)
    return {"time": t, "x": np.zeros(n), "y": np.zeros(n), "z": c["z"] + wall,
            "vx": np.zeros(n), "vy": np.zeros(n), "vz": c["vz"] + wall_v,
            "bed_zcm": c["bed_zcm"] + wall, "bed_vz": c["bed_vz"] + wall_v, "wall_z": wall,
            "z_lowest": c["z_lowest"] + wall}


def surfaces_for(s, ser, value=12.0):
    steps = np.rint(ser["time"] / s["shake"]["timestep"]).astype(int)
    return {int(st): value for st in steps}


def rise(s, ser):
    import pandas as pd
    df = pd.DataFrame(ser)
    table = analysis.tracer_table(df, s, BED, surfaces_for(s, ser))
    return table, analysis.rise_time(table, s)


def test_a_bed_that_lands_every_period_gives_a_sample_every_period():
    s = scene()
    ser = series(s, lambda p: 1.0 + 1.2 * p, lands=lambda k: True)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert_allclose(samples["time_periods"], np.arange(10) + 0.75)
    assert samples["known"].all() and samples["bed_vz_measured"]
    # Top = centre + 1 within 0.5 of 12: centre >= 10.5, i.e. 1 + 1.2 p >= 10.5, p >= 7.92.
    table, row = rise(s, ser)
    assert row["arrived_surface"] and row["stays"]
    assert_allclose(row["rise_time_surface_periods"], 8.75)
    assert row["result_surface"] == "at the surface at 8.8 periods"
    assert row["rest_samples"] == 10 and row["rest_fraction"] == 1.0
    assert row["rest_samples_in_flight"] == 0


def test_period_doubling_samples_only_the_landing_periods():
    s = scene(12)
    ser = series(s, lambda p: 10.8, lands=lambda k: k % 2 == 1)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert list(samples["period"]) == [1, 3, 5, 7, 9, 11]
    assert list(samples["rests"]) == [True, False] * 6
    # The periods without a landing fail at their lowest output on the bed's velocity.
    assert set(samples["rest_reason"][1::2]) == {"moving relative to the floor"}
    # The tracer sits 0.2 d under the surface; in flight (3 d higher) it would look arrived
    # at the other outputs too, but only rest samples count.
    table, row = rise(s, ser)
    assert_allclose(row["rise_time_surface_periods"], 0.75)
    assert row["rest_fraction"] == 0.5


def test_a_tracer_thrown_up_in_flight_has_not_arrived():
    s = scene(12)
    ser = series(s, lambda p: 8.0, lands=lambda k: k % 3 == 0)
    table, row = rise(s, ser)
    assert (table["tracer_top"] > 11.5).any()      # in flight it is above the surface
    assert not row["arrived_surface"]
    assert math.isnan(row["rise_time_surface_periods"])
    assert row["result_surface"] == "not within 12 periods"


# Each condition of the rest test decides alone: the candidate (the lowest centre of mass of
# the period, at output 3 of 4) is made to fail one condition, everything else at rest.

def _one_condition(s, **change):
    def edit(c, resting):
        at = np.flatnonzero(resting)
        for name, value in change.items():
            c[name][at] = c[name][at] + value
    return series(s, lambda p: 4.0, lands=lambda k: True, edit=edit)


@pytest.mark.parametrize("change, reason", [
    ({}, "rest"),
    ({"bed_vz": 0.3}, "moving relative to the floor"),     # 0.12 A omega, bound 0.1
    ({"bed_vz": -0.2}, "rest"),                              # 0.08 A omega
    ({"z_lowest": 0.2}, "no grain on the floor"),            # 0.65 > r_max + 0.05 = 0.6
    ({"z_lowest": 0.1}, "rest"),                             # 0.55
    ({"bed_zcm": 0.3}, "dilated"),                           # 0.3 d above, bound 0.25 d
    ({"bed_zcm": 0.2}, "rest"),                              # 0.2 d
])
def test_each_rest_condition_decides_alone(change, reason):
    s = scene(6)
    a_omega = s["vibration"]["amplitude"] * s["vibration"]["omega"]
    assert_allclose(a_omega, 2.449, atol=1e-3)      # Gamma 3 at A = 2
    ser = _one_condition(s, **change)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert set(samples["rest_reason"]) == {reason}
    assert len(samples["index"]) == (6 if reason == "rest" else 0)


def test_a_bed_compacting_at_its_lowest_rests_later_in_the_period():
    """At the impact the bed's centre of mass is lowest (compacted 2 %) while it still moves
    down against the floor (0.2 A omega); one output later it rests: the rest sample is that
    later output, the lowest at rest, not the period's lowest."""
    s = scene(6)

    def edit(c, resting):
        impact = np.flatnonzero(np.roll(resting, -1))        # the output before the rest
        c["bed_zcm"][impact] = BED["bed_zcm"] * 0.98
        c["bed_vz"][impact] = -0.5
        c["z_lowest"][impact] = 0.45
    ser = series(s, lambda p: 4.0, lands=lambda k: True, edit=edit)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert_allclose(samples["time_periods"], np.arange(6) + 0.75)
    assert set(samples["rest_reason"]) == {"rest"}


def test_a_series_without_the_bed_velocity_skips_that_condition_only():
    s = scene(6)
    ser = _one_condition(s, bed_vz=1.0)
    ser.pop("bed_vz")
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert not samples["bed_vz_measured"] and len(samples["index"]) == 6
    ser = _one_condition(s, bed_zcm=0.4)
    ser.pop("bed_vz")
    assert set(sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)["rest_reason"]) \
        == {"dilated"}


@pytest.mark.parametrize("lift, vz, known, at_surface", [
    (0.0, 0.0, True, False),     # centre 4, top 5: under the surface 12, moving with the bed
    (7.5, -1.0, True, True),     # bottom 10.5 <= 12 + 0.5: in the surface layer, falling or not
    (10.0, -1.0, False, False),  # bottom 13 > 12.5 and falling at 0.41 A omega: in flight
    (10.0, 0.2, True, True),     # bottom 13 but moving with the bed (0.08 A omega): on top
])
def test_a_tracer_in_flight_above_a_resting_bed_is_unknown(lift, vz, known, at_surface):
    s = scene(6)
    ser = _one_condition(s, z=lift, vz=vz)       # tracer centre 4 + lift at the rest output
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert len(samples["index"]) == 6
    assert samples["known"].all() == known and samples["at_surface"].all() == at_surface
    # The fixed height (11 d) counts the tracer's centre only when its place is known.
    assert samples["above_rise_height"].all() == (known and 4.0 + lift >= 11.0)
    table, row = rise(s, ser)
    assert row["rest_samples"] == 6
    assert row["rest_samples_in_flight"] == (0 if known else 6)
    assert row["arrived_surface"] == at_surface


def test_unknown_samples_neither_break_nor_extend_the_streak():
    """Hand-counted: 10 periods, tracer below (B), at the surface (S) or in flight (F) at the
    rest samples: B S F S S B S F F S. Counting the known samples only, the streaks of S are
    S | S S | S S: the third S in a row never comes; with a streak of 2 the early stop fires
    at the 5th sample (period 5); the stay fraction from the first arrival (period 2) on is
    5 known S of 6 known samples."""
    pattern = "BSFSSBSFFS"
    s = scene(10)

    def edit(c, resting):
        at = np.flatnonzero(resting)
        for i, p in zip(at, pattern):
            c["z"][i] = {"B": 6.0, "S": 11.0, "F": 14.0}[p]
            c["vz"][i] = -1.0 if p == "F" else 0.0
    ser = series(s, lambda p: 4.0, lands=lambda k: True, edit=edit)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert "".join("F" if not k else ("S" if a else "B")
                   for k, a in zip(samples["known"], samples["at_surface"])) == pattern
    known = sampling.known_samples(samples)
    flags = sampling.answer_flags(known, s)
    assert list(flags) == [False, True, True, True, False, True, True]
    assert sampling.first_streak(flags, 3) == 3          # S S S over the skipped F
    assert sampling.first_streak(flags, 4) is None
    table, row = rise(s, ser)
    assert_allclose(row["rise_time_surface_periods"], 1.75)
    assert_allclose(row["fraction_at_surface_after"], 5 / 6)
    assert row["rest_samples_in_flight"] == 3


def test_the_three_rules_on_a_hand_counted_series():
    """16 outputs a period; the bed rests at output 12 (phase 0.75). The tracer's centre from
    the floor: 8 + 0.5 p at rest, 3 d higher in flight. The floor is at A (cos wt - 1), so at
    the outputs where it is down the lab-frame centre is lower by up to 2A = 4 d.

    * surface rule: top (centre + 1) >= 11.5 at rest: 9 + 0.5 p >= 11.5, p >= 5: the rest
      sample of period 6, at 5.75 T;
    * rest-sample fixed height 11: 8 + 0.5 p >= 11, p >= 6: 6.75 T;
    * the study's rule: centre in the lab frame >= 11 at a multiple of T/8: in flight the
      centre is 11 + 0.5 p from the floor, and the floor at phase j/8 is at 2 (cos(2 pi j/8) -
      1): 0, -0.586, -2, -3.41, -4, ...; the first read at which 11 + 0.5 p + floor >= 11 is
      p = 1 (the floor back at 0), while the output at p = 15/16, an odd sixteenth the study
      did not read, would have counted (11.47 - 0.152 >= 11)."""
    s = scene(10, outputs=16)
    ser = series(s, lambda p: 8.0 + 0.5 * p, lands=lambda k: True, outputs=16, rest_output=12)
    table, row = rise(s, ser)
    assert_allclose(row["rise_time_surface_periods"], 5.75)
    assert_allclose(row["rise_time_fixed_height_periods"], 6.75)
    z_lab = 11.0 + 0.5 * 0.9375 + 2.0 * (math.cos(2 * math.pi * 0.9375) - 1)
    assert z_lab >= 11.0                                    # the output the study did not read
    assert table["z_lab"].iloc[14] >= 11.0 and abs(table["time_periods"].iloc[14] - 0.9375) < 1e-9
    assert_allclose(row["rise_time_study_rule_periods"], 1.0)
    assert row["result_study_rule"] == ("centre at 11 d in the lab frame, any phase "
                                        "(the study's rule) at 1.00 periods")
    assert row["result_fixed_height"] == "centre at 11 d at rest at 6.8 periods"


def test_chaotic_landings_and_the_early_stop_streak():
    s = scene(40)
    rng = np.random.default_rng(7)
    landing = set(np.flatnonzero(rng.random(41) < 0.4))
    ser = series(s, lambda p: 4.0 + 0.25 * p, lands=lambda k: k in landing)
    samples = sampling.tracer_samples(ser, surfaces_for(s, ser), s, BED)
    assert set(samples["period"]) == {k for k in landing if 1 <= k <= 40}
    table, row = rise(s, ser)
    # Top within 0.5 of 12: 5 + 0.25 p >= 11.5, p >= 26: the first landing period from 27 on.
    first = min(k for k in landing if k >= 27)
    assert_allclose(row["rise_time_surface_periods"], first - 0.25)
    # Fixed height 11 (centre), read at the rest samples: 4 + 0.25 p >= 11: p >= 28.
    assert_allclose(row["rise_time_fixed_height_periods"],
                    min(k for k in landing if k - 0.25 >= 28) - 0.25)
    # The early stop fires at the sample that completes 3 arrivals in a row: every rest sample
    # from the first arrival on is at the surface, so it is the third landing period from 27.
    flags = sampling.answer_flags(sampling.known_samples(samples), s)
    third = sorted(k for k in landing if k >= 27)[2]
    assert sampling.first_streak(flags, 3) == list(samples["period"]).index(third)


# --- golden real runs (LIGGGHTS Gamma 5 and LAMMPS Gamma 9) -----------------------------------

def golden(name):
    import pandas as pd
    cfg = load_config(TRAJ / f"{name}.yaml")
    s = derive_scene(cfg, resolved=True)
    series = readers.read_series(TRAJ / f"{name}.dat")
    bed = json.loads((TRAJ / f"{name}.bed.json").read_text())
    surfaces = analysis.rest_surfaces(TRAJ / f"{name}.surface.dump.gz", series, s, bed)
    table = analysis.tracer_table(series, s, bed, surfaces)
    return s, bed, table, analysis.rise_time(table, s)


def test_golden_gamma5_lands_every_other_period():
    s, bed, table, row = golden("mini_g5_liggghts")
    assert row["periods_run"] == 31           # stopped early: 3 rest samples at the surface
    samples = table[table["rest_sample"]]
    # Period doubling: the bed rests in the odd periods only.
    assert set(np.ceil(samples["time_periods"] - 1e-6).astype(int) % 2) == {1}
    assert row["rest_samples"] == 16
    assert_allclose(row["rise_time_surface_periods"], 26.75)
    assert row["stays"]
    # The free surface at rest stays within 0.5 d of the settled one (8.04 d) throughout.
    assert_allclose(samples["surface_height"], bed["surface_height"], atol=0.5)
    # Heights from the floor, the tracer's centre is at 8 d at 1.4 T, thrown up with the bed
    # (the rule as read before: every output, heights from the floor). The study's rule as
    # the study ran it reads the lab frame, in which the floor is up to 2A = 4 d lower: it is
    # met only at 27.5 T, near the rise at rest (26.75 T).
    z_floor = table["z"].to_numpy()
    assert_allclose(table["time_periods"].to_numpy()[np.argmax(z_floor >= 8.0)], 1.375)
    assert_allclose(row["rise_time_study_rule_periods"], 27.5)


def test_golden_gamma9_chaotic_flights():
    s, bed, table, row = golden("mini_g9_lammps")
    assert row["periods_run"] == 21
    # The bed lands in 5 of 21 periods by the rest test (its centre of mass at most 0.25 d
    # above the settled one); in 12 of the others it is dilated more at every output, in 4 off
    # the floor (this series has no bed_vz, so the velocity condition is not tested).
    series = readers.read_series_arrays(TRAJ / "mini_g9_lammps.dat")
    rest = sampling._rest(series, s, "bed_zcm", bed["bed_zcm"], s["bed"]["max_diameter"] / 2)
    reasons = list(rest["reason"])
    assert (reasons.count("rest"), reasons.count("dilated"),
            reasons.count("no grain on the floor")) == (5, 12, 4)
    assert row["rest_fraction"] == 5 / 21
    assert_allclose(row["rise_time_surface_periods"], 16.875)
    samples = table[table["rest_sample"]]
    assert np.isfinite(samples["surface_height"]).all()
    assert (np.abs(samples["surface_height"] - bed["surface_height"]) < 1.0).all()


def test_the_early_stop_check_agrees_with_the_analysis(tmp_path):
    """The check the deck runs, on the golden run's files: it stops exactly where the analysis
    finds the third rest sample in a row at the surface."""
    import shutil
    s, bed, table, row = golden("mini_g5_liggghts")
    shutil.copy(TRAJ / "mini_g5_liggghts.dat", tmp_path / "series.dat.part")
    import gzip
    (tmp_path / "surface.dump.part").write_bytes(
        gzip.decompress((TRAJ / "mini_g5_liggghts.surface.dump.gz").read_bytes()))
    plan = {"scene": s, "bed": bed,
            "files": {"series": "series.dat.part", "record": "surface.dump.part",
                      "state": "state.json", "verdict": "early_stop.in", "log": "check.log"}}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    assert early_stop.main([str(tmp_path / "plan.json")]) == 0
    text = (tmp_path / "early_stop.in").read_text()
    assert not (tmp_path / "check.log").exists(), (tmp_path / "check.log").read_text()
    assert text.startswith("variable stop equal 1\n")
    assert "period 31 rest_samples 16 streak 3" in text
    # A second check reads only new frames (the state holds the surfaces) and says the same.
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["offset"] > 0 and len(state["surfaces"]) > 200
    assert early_stop.main([str(tmp_path / "plan.json")]) == 0
    assert (tmp_path / "early_stop.in").read_text() == text


# --- real runs: the record against full-bed dumps at Gamma 3, 5 and 9 ------------------------

@pytest.mark.engine
@pytest.mark.parametrize("gamma", [3.0, 5.0, 9.0])
def test_record_surface_matches_full_dumps(tmp_path, gamma):
    from nutshake.run.local import run_scene
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments")
    cfg.update(name=f"g{gamma:g}", seed=2)      # the thesis-mini bed: 600 grains, 8 d deep
    cfg["tracer"]["diameter"] = 3.0
    cfg["vibration"]["gamma"] = gamma
    cfg["run"].update(periods=6, early_stop_periods=None, checkpoint_interval=6,
                      snapshot_interval=0.125)
    s = derive_scene(resolve_config(cfg), resolved=True)
    out = run_scene(s, tmp_path)
    table = __import__("pandas").read_csv(tmp_path / "post" / "trajectory.csv")
    rest = table[table["rest_sample"]]
    if gamma == 3.0:
        assert len(rest) >= 5          # lands (nearly) every period
    else:
        assert 1 <= len(rest) <= 4     # misses periods: doubling, chaos
    snaps = readers.DumpReader(tmp_path / "shake" / "snapshots.dump.gz")
    by_step = {f.step: f for f in snaps}
    dt = s["shake"]["timestep"]
    area = math.pi * s["container"]["radius"] ** 2
    bed = out["bed"]
    for _, r in rest.iterrows():
        f = by_step[int(round(r["time"] / dt))]
        grains = f["type"] == s["types"]["bed"]
        tracer = f["type"] == s["types"]["large"]
        floor = 0.0     # co-moving frame: the floor is at z = 0 in the run's frame
        full = sampling.surface_height(f["z"][grains] - floor, f["radius"][grains], area,
                                       bed["solid_fraction_reference"],
                                       exclude=(float(f["z"][tracer][0]) - floor,
                                                s["tracer"]["radius"]))
        assert abs(r["surface_height"] - full) < 0.5, (r["time_periods"], r["surface_height"],
                                                      full)
        # ... and both are near the settled surface (the bed at rest, not in flight).
        assert abs(full - bed["surface_height"]) < 1.5


# --- the stall test of the early stop -------------------------------------------------------

def _stall_scene(window=16, margin=4.0, periods=100):
    return {"shake": {"periods": periods,
                      "early_stop": {"stay_periods": 5, "stall_periods": window,
                                     "stall_margin": margin}}}


def test_stall_flat_progress_is_stalled():
    t = np.arange(1, 33, dtype=float)
    v = sampling.stall(t, 3.0 + 0.001 * np.sin(t), 15.0, False, 32, _stall_scene())
    assert v["stalled"] and abs(v["rate"]) < 0.01 and v["left"] == pytest.approx(12.0, abs=0.01)


def test_stall_steady_climb_that_can_arrive_is_kept():
    # 0.05 d a period, 10 d to go, 68 periods left: 4 x 0.05 x 68 = 13.6 d > 10 d.
    t = np.arange(1, 33, dtype=float)
    v = sampling.stall(t, 3.0 + 0.05 * t, 14.6, False, 32, _stall_scene())
    assert v["rate"] == pytest.approx(0.05) and not v["stalled"]
    # The same climb with 20 d to go is stalled.
    assert sampling.stall(t, 3.0 + 0.05 * t, 24.6, False, 32, _stall_scene())["stalled"]


def test_stall_does_not_apply_early_after_arrival_or_unconfigured():
    t = np.arange(1, 33, dtype=float)
    flat = np.full_like(t, 3.0)
    assert sampling.stall(t, flat, 15.0, False, 10, _stall_scene()) is None     # before the window
    assert sampling.stall(t, flat, 15.0, True, 32, _stall_scene()) is None      # it arrived once
    assert sampling.stall(t[:3], flat[:3], 15.0, False, 32, _stall_scene()) is None  # 3 samples
    scene = _stall_scene()
    scene["shake"]["early_stop"]["stall_periods"] = None
    assert sampling.stall(t, flat, 15.0, False, 32, scene) is None


def test_stall_reads_only_the_window():
    # A fast early climb, then flat for the last 16 periods: stalled on the window's rate.
    t = np.arange(1, 49, dtype=float)
    z = np.where(t <= 32, 0.3 * t, 9.6)
    v = sampling.stall(t, z, 15.0, False, 48, _stall_scene())
    assert v["stalled"] and v["rate"] == pytest.approx(0.0, abs=1e-9)


def test_a_compacting_bidisperse_bed_is_stalled_a_segregating_one_is_not():
    """The stall test of a bidisperse bed reads the large family's own rise: a loose bed that
    compacts (the small family's centre falls 0.01 d a period, the large one's rises 0.001),
    480 periods left, is stalled (4 x 0.001 x 480 = 1.9 d < 6.1 d to go) though the families'
    separation closes fast enough to keep it (4 x 0.011 x 480 = 21 d); large grains rising
    0.05 d a period are kept."""
    t = np.arange(1, 33, dtype=float)
    scene = {**_stall_scene(periods=512), "scene": "bidisperse"}
    compacting = {"time_periods": t, "large_zcm": 6.0 + 0.001 * t, "small_zcm": 12.4 - 0.01 * t,
                  "crossed": np.zeros(32, bool)}
    v = sampling.stall_of_samples(compacting, scene, {}, 32)
    assert v["stalled"] and v["rate"] == pytest.approx(0.001)
    assert v["left"] == pytest.approx(12.4 - 0.01 * 28.5 - 6.0 - 0.001 * 30.5, abs=0.02)
    # The separation alone (the test before) would have kept it: 0.011 d a period closing.
    assert not sampling.stall(t, compacting["large_zcm"] - compacting["small_zcm"], 0.0,
                              False, 32, scene)["stalled"]
    rising = {"time_periods": t, "large_zcm": 6.0 + 0.05 * t, "small_zcm": np.full(32, 13.6),
              "crossed": np.zeros(32, bool)}
    assert not sampling.stall_of_samples(rising, scene, {}, 32)["stalled"]


def test_lost_grains_are_sorted_by_the_way_they_left():
    # Output by output: two grains pass over the rim (outside 0 -> 1 -> 2), one of them is lost
    # at the box's floor (outside 2 -> 1, atoms 100 -> 99); one grain leaves through the top
    # (atoms 99 -> 98, outside unchanged); the second outside grain is lost (1 -> 0, 98 -> 97).
    series = {"n_atoms": np.array([100, 100, 100, 99, 98, 97]),
              "n_outside": np.array([0, 1, 2, 1, 1, 0])}
    assert sampling.escape_routes(series) == {"lost": 3, "over_rim": 2, "through_top": 1}
    # A rimless container: nothing is ever outside, every loss is through the top.
    rimless = {"n_atoms": np.array([10, 9, 9, 7]), "n_outside": np.zeros(4)}
    assert sampling.escape_routes(rimless) == {"lost": 3, "over_rim": 0, "through_top": 3}
    # Nothing removed (no atom count): nothing to sort.
    assert sampling.escape_routes({"n_outside": np.array([0, 3])})["lost"] == 0

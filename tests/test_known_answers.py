"""Known answers, derived by hand or in closed form here, for the rules that decide a number of a
result row and that the rise-time tests do not pin: the early stop's streak, the stall test,
the stay fraction at its boundary, the rise-time units, the floor-touch radius of the rest
test, the contact coefficients (reduced masses, mass-scaled damping, restitution), the friction
rules, the time-step bound and the plan's trends. Offline: no engine. Each fails on a one-line
change of the code it guards (tests/mutation/run.py makes those changes)."""
from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.config import load_yaml, resolve_config
from nutshake.derive.scene import derive_scene
from nutshake.measure import analysis, sampling
from nutshake.studies import plan

from conftest import ROOT


def scene_of(**changes) -> dict:
    cfg = load_yaml(ROOT / "config" / "params.yaml")
    cfg.pop("experiments", None)
    for dotted, value in changes.items():
        node = cfg
        *path, last = dotted.split(".")
        for key in path:
            node = node.setdefault(key, {})
        node[last] = value
    return derive_scene(resolve_config(cfg), resolved=True)


# --- the early stop's streak --------------------------------------------------------------------

@pytest.mark.parametrize("flags, length, expected", [
    ([1, 1, 0, 1, 1, 1], 3, 5),      # the streak completes at the sixth sample
    ([1, 1, 1], 3, 2),               # exactly as long as asked
    ([1, 1, 1], 4, None),            # one short
    ([0, 0, 0], 1, None), ([0, 1], 1, 1)])
def test_the_streak_completes_where_counted_by_hand(flags, length, expected):
    assert sampling.first_streak(np.array(flags, bool), length) == expected


# --- the stall test -------------------------------------------------------------------------

def stall_scene(window=8, margin=4.0, periods=100) -> dict:
    return {"shake": {"periods": periods, "early_stop": {"stall_periods": window,
                                                        "stall_margin": margin}}}


def climb(rate, start=0.0, periods=40):
    t = np.arange(1, periods + 1, dtype=float)
    return t, start + rate * t


def test_a_steady_climb_is_stalled_exactly_where_its_reach_falls_short():
    # Seen 40 of 100 periods at 0.01 d a period: margin 4 x 0.01 x 60 periods = 2.4 d reach.
    t, top = climb(0.01)
    # The window holds the last 8 samples; the distance left is from the mean of its last
    # eighth (one sample here).
    left_at = top[-1]
    below = sampling.stall(t, top, left_at + 2.39, False, 40, stall_scene())
    above = sampling.stall(t, top, left_at + 2.41, False, 40, stall_scene())
    assert_allclose(below["rate"], 0.01) and assert_allclose(below["reach"], 2.4)
    assert not below["stalled"] and above["stalled"]


def test_a_sinking_tracer_is_no_progress():
    t, top = climb(-0.01)
    verdict = sampling.stall(t, top, top[-5:].mean() + 0.05, False, 40, stall_scene())
    assert verdict["reach"] == 0.0 and verdict["stalled"]


def test_a_run_that_arrived_once_is_never_stalled():
    t, top = climb(0.0)
    assert sampling.stall(t, top, 10.0, True, 40, stall_scene()) is None


@pytest.mark.parametrize("seen, decided", [(7, False), (8, True)])
def test_the_stall_test_waits_for_its_window(seen, decided):
    t, top = climb(0.0, periods=seen)
    verdict = sampling.stall(t, top, 10.0, False, seen, stall_scene(window=8))
    assert (verdict is not None) == decided


# --- the stay fraction and the rise-time units ------------------------------------------------

def tracer_table(at_surface, period_of_first=10) -> pd.DataFrame:
    """Rest samples one a period, the tracer at the surface at the flagged ones."""
    n = len(at_surface)
    t = np.arange(period_of_first, period_of_first + n, dtype=float)
    return pd.DataFrame({"time_periods": t, "rest_sample": True, "tracer_in_flight": False,
                         "z": 5.0, "wall_z": 0.0, "surface_height": 20.0,
                         "at_surface": np.array(at_surface, bool),
                         "above_rise_height": False, "tracer_top": 6.0})


@pytest.mark.parametrize("after, stays", [
    ([1, 1, 1, 1, 0], True),     # 4 of 5: exactly the 0.8 of the default stay fraction
    ([1, 1, 1, 0, 0], False),    # 3 of 5
    ([1, 0, 1, 1, 1, 1, 1, 1, 1, 0], True), ([1, 0, 1, 1, 1, 1, 1, 0, 1, 0], False)])
def test_the_stay_fraction_counts_the_arrival_and_its_boundary(after, stays):
    scene = scene_of(**{"analysis.stay_fraction": 0.8, "run.periods": 200})
    row = analysis.rise_time(tracer_table([0, 0] + after), scene)
    assert row["arrived_surface"] and row["stays"] == stays
    assert_allclose(row["fraction_at_surface_after"], sum(after) / len(after))


def test_the_rise_times_are_in_periods_and_in_time_units():
    scene = scene_of(**{"run.periods": 200, "analysis.rise_height": 4.0})
    table = tracer_table([0, 0, 0, 1, 1])
    table.loc[4:, "above_rise_height"] = True          # the centre at 4 d at rest from 14 T
    row = analysis.rise_time(table, scene)
    period = 2 * math.pi * math.sqrt(scene["vibration"]["amplitude"]
                                     / scene["vibration"]["gamma"])     # g = 1
    assert row["rise_time_surface_periods"] == 13.0
    assert_allclose(row["rise_time_surface"], 13.0 * period)
    assert row["rise_time_fixed_height_periods"] == 14.0
    assert_allclose(row["rise_time_fixed_height"], 14.0 * period)
    # The study's rule: the centre (5 d, floor at 0) above 4 d at the first read, 10 T.
    assert row["rise_time_study_rule_periods"] == 10.0
    assert_allclose(row["rise_time_study_rule"], 10.0 * period)


# --- the floor-touch radius of the rest test ---------------------------------------------------

@pytest.mark.parametrize("lift, rests", [(-1e-9, True), (1e-9, False)])
def test_a_grain_touches_the_floor_within_its_radius_and_the_slack(lift, rests):
    r_max = 0.58        # the largest bed grain's radius; a touch within 0.05 d of it
    out = sampling.rest_samples(np.array([0.5]), np.array([10.0]),
                                np.array([r_max + 0.05 + lift]),
                                cm_rest=10.0, r_max=r_max, dilation=0.25)
    assert bool(out["rests"][0]) == rests


# --- the contact: reduced masses, damping, restitution ---------------------------------------

def sphere(d, rho=1.91):
    return math.pi / 6.0 * rho * d ** 3


def hooke(kn, c, m):
    """Closed form of a linear spring-dashpot collision: (collision time, restitution)."""
    w0 = math.sqrt(kn / m)
    zeta = c / (2 * math.sqrt(kn * m))
    w = w0 * math.sqrt(1 - zeta ** 2)
    return math.pi / w, math.exp(-zeta * w0 * math.pi / w)


def pairs_of(scene):
    return {p["name"]: p for p in scene["contact"]["pairs"]}


@pytest.mark.parametrize("damping", ["absolute", "mass_scaled"])
def test_each_pair_has_its_reduced_mass_and_its_closed_form_collision(damping):
    scene = scene_of(**{"contact.limit_force": False, "contact.damping": damping,
                        "contact.specify": "stiffness", "contact.kn": 1e5, "contact.kt": 5e4,
                        "contact.gamma_n": 16.75 if damping == "absolute" else 20.0,
                        "contact.gamma_t": 8.0})
    grain = sphere(1.0)
    tracer = sphere(scene["tracer"]["diameter"])
    smallest = sphere(scene["bed"]["min_diameter"])
    expected_mass = {"grain-grain": grain / 2, "grain-wall": grain,
                     "tracer-grain": tracer * grain / (tracer + grain), "tracer-wall": tracer,
                     "smallest grain-grain": smallest / 2}
    for name, m in expected_mass.items():
        pair = pairs_of(scene)[name]
        assert_allclose(pair["m_eff"], m, rtol=1e-3)
        c = 16.75 if damping == "absolute" else 20.0 * pair["m_eff"]
        assert_allclose(pair["damping_abs"], c, rtol=1e-12)
        tc, e = hooke(1e5, c, pair["m_eff"])
        assert_allclose((pair["collision_time"], pair["restitution"]), (tc, e), rtol=1e-9)


def test_the_time_step_is_bounded_by_the_smallest_grains():
    scene = scene_of(**{"contact.limit_force": False})
    smallest = pairs_of(scene)["smallest grain-grain"]
    assert scene["contact"]["min_collision_time"] == smallest["collision_time"]
    assert all(p["collision_time"] >= smallest["collision_time"]
               for p in scene["contact"]["pairs"])
    fraction = load_yaml(ROOT / "config" / "params.yaml")["numerics"]["timestep_fraction"]
    assert_allclose(scene["numerics"]["timestep"], fraction * smallest["collision_time"],
                    rtol=1e-12)


def test_restitution_and_collision_time_give_the_two_mean_grains_them_back():
    scene = scene_of(**{"contact.specify": "restitution", "contact.restitution": 0.8,
                        "contact.collision_time": 0.01, "contact.limit_force": False,
                        "contact.damping": "mass_scaled"})
    pair = pairs_of(scene)["grain-grain"]
    assert_allclose((pair["collision_time"], pair["restitution"]), (0.01, 0.8), rtol=1e-6)
    # Mass-scaled: the deck's gamman is the dashpot over the pair's reduced mass.
    assert_allclose(scene["contact"]["gamma_n"], pair["damping_abs"] / pair["m_eff"],
                    rtol=1e-9)


@pytest.mark.parametrize("rule, wall, grains, expected_wall", [
    ("pair", 0.3, 0.5, 0.3), ("pair", 0.9, 0.5, 0.9),
    ("materials_min", 0.3, 0.5, 0.3), ("materials_min", 0.9, 0.5, 0.5)])
def test_the_tracer_wall_contact_takes_the_friction_rule(rule, wall, grains, expected_wall):
    scene = scene_of(**{"contact.friction_rule": rule, "contact.friction_grain_wall": wall,
                        "contact.friction_grain_grain": grains})
    friction = np.array(scene["contact"]["matrix"]["friction"]).reshape(3, 3)
    assert friction[1, 2] == expected_wall          # tracer (type 2) - wall (type 3)
    assert friction[0, 2] == expected_wall          # grain - wall
    assert friction[0, 1] == grains and friction[1, 1] == grains


# --- the plan's trends ---------------------------------------------------------------------

def full_scene(**changes):
    cfg = load_yaml(ROOT / "config" / "thesis-fast.yaml")
    cfg.pop("experiments", None)
    cfg.pop("collapse", None)
    cfg = copy.deepcopy(cfg)
    for dotted, value in changes.items():
        section, key = dotted.split(".")
        cfg[section][key] = value
    return derive_scene(resolve_config(cfg), resolved=True)


def test_a_larger_amplitude_or_gamma_never_costs_more_periods():
    periods = [plan.planned_periods(full_scene(**{"vibration.gamma": 3.0,
                                                  "vibration.amplitude": a}))[0]
               for a in (0.7, 1.2, 2.0, 2.7, 6.0)]
    assert all(b <= a for a, b in zip(periods, periods[1:])), periods
    by_gamma = [plan.planned_periods(full_scene(**{"vibration.gamma": g}))[0]
                for g in (2.0, 3.0, 5.0)]
    assert all(b <= a for a, b in zip(by_gamma, by_gamma[1:])), by_gamma


def test_a_larger_tracer_never_costs_more_periods():
    periods = [plan.planned_periods(full_scene(**{"tracer.diameter": d}))[0]
               for d in (2.0, 3.0, 4.0)]
    assert periods[0] >= periods[1] >= periods[2], periods


# --- config validation at its bounds ---------------------------------------------------------

@pytest.mark.parametrize("tolerance, accepted", [(2.0, True), (2.01, False)])
def test_the_surface_tolerance_is_at_most_two_grain_diameters(tolerance, accepted):
    from nutshake.derive.config import ConfigError
    if accepted:
        scene_of(**{"analysis.surface_tolerance": tolerance})
    else:
        with pytest.raises(ConfigError, match="analysis.surface_tolerance"):
            scene_of(**{"analysis.surface_tolerance": tolerance})


def test_a_value_that_is_not_finite_is_refused_by_its_key():
    from nutshake.derive.config import ConfigError
    with pytest.raises(ConfigError, match="vibration.gamma"):
        scene_of(**{"vibration.gamma": float("nan")})


# --- the flight report, the escapes, the bidisperse crossing ---------------------------------

def test_the_inelastic_flight_bound_is_the_ball_s_largest_gap():
    """The largest height above the floor of a perfectly inelastic bed (the bound of the
    flight report) against the inelastic ball's own flight, sampled finely here."""
    from nutshake.derive.vibration import inelastic_ball, inelastic_flight
    scene = scene_of(**{"vibration.gamma": 3.0})
    v = scene["vibration"]
    ball = inelastic_ball(v, 6)
    t = np.linspace(ball["takeoff"][2], ball["landing"][2], 20001)
    assert_allclose(inelastic_flight(v), ball["height"](t).max(), rtol=1e-4)


@pytest.mark.parametrize("flight, high", [(1.99, False), (2.01, True)])
def test_the_bed_flies_high_beyond_twice_the_inelastic_bound(flight, high):
    from nutshake.derive.vibration import inelastic_flight
    from nutshake.measure.health import flight_report
    scene = scene_of(**{"vibration.gamma": 3.0})
    bound = inelastic_flight(scene["vibration"])
    series = {"bed_zcm": np.array([10.0, 10.0 + flight * bound]), "wall_z": np.zeros(2),
              "z_highest": np.array([19.0, 80.0])}
    report = flight_report(series, scene, {"bed_zcm": 10.0})
    assert_allclose(report["flight_max"], flight * bound)
    assert report["flies_high"] is high
    assert report["highest_above_floor"] == 80.0
    assert report["reached_rim"] is (not scene["container"].get("lid")
                                     and 80.0 > scene["container"]["height"])


@pytest.mark.parametrize("lost, stops", [(128, False), (129, True)])
def test_the_escape_stop_fires_beyond_max_escapes(lost, stops):
    from nutshake.measure.health import escape_stop
    scene = scene_of(**{"checks.escapes": "remove", "checks.max_escapes": 128})
    atoms = scene["checks"]["atoms"]
    series = pd.DataFrame({"time": [1.0, 2.0, 3.0], "n_outside": [0, 0, 0],
                           "n_atoms": [atoms, atoms - 10, atoms - lost]})
    verdict = escape_stop(series, scene)
    assert (verdict is not None) == stops
    if stops:
        assert verdict["grains"] == lost
        assert_allclose(verdict["period"], 3.0 / scene["vibration"]["period"])


def test_the_crossing_and_the_final_separation_by_hand():
    scene = scene_of(**{"scene": "bidisperse", "bed.grain_count": 600, "run.periods": 200})
    sep = np.array([-3.0, -2.0, -0.5, 0.2, -0.1, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6])
    n = len(sep)
    table = pd.DataFrame({"time_periods": np.arange(1, n + 1, dtype=float),
                          "rest_sample": True, "separation": sep,
                          "separation_rel": sep / 10.0})
    row = analysis.crossing(table, scene, {"bed_height": 10.0})
    assert row["crossed"] and row["crossing_time_periods"] == 4.0    # the first above 0
    assert_allclose(row["crossing_time"], 4.0 * scene["vibration"]["period"])
    assert_allclose(row["final_separation"], 1.6)                    # the last tenth: 1 sample
    assert row["inverted"]

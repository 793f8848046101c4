"""Known answers for the bed's state (nutshake.measure.state): synthetic flight sequences of a
known cycle, a switch at a known period, noise, and the completely inelastic bouncing ball whose
flight time and bifurcations are computed here in closed form or by bisection, not read from a
run. Offline: no engine."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.vibration import derive_vibration, inelastic_ball, wall_height
from nutshake.measure import state

ANALYSIS = {"state_transient": 8, "state_window": 12, "state_tolerance": 0.3,
            "state_relative_tolerance": 0.1}


def classes_of(heights, airborne=None, **kw):
    h = np.asarray(heights, float)
    air = np.full(len(h), 0.5) if airborne is None else airborne
    opts = dict(window=12, tolerance=0.3, relative=0.1)
    opts.update(kw)
    return list(state.classify(h, air, **opts))


def table_of(heights, airborne=None) -> pd.DataFrame:
    h = np.asarray(heights, float)
    air = np.full(len(h), 0.5) if airborne is None else airborne
    cyc = state.cycles(h, air, window=12, tolerance=0.3, relative=0.1)
    return pd.DataFrame({"period": np.arange(1, len(h) + 1), "airborne_fraction": air,
                         "takeoff_phase": 0.8, "landing_phase": 0.6, "peak_height": h,
                         "splash": 1.0, "cycle": cyc, "state": classes_of(h, airborne)})


def cycle(values, periods, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    h = np.resize(np.asarray(values, float), periods)
    return h + rng.normal(0.0, noise, periods) if noise else h


# --- synthetic sequences of a known cycle ------------------------------------------------------

@pytest.mark.parametrize("values, expected", [
    ([3.8], "period-1"), ([1.3, 6.4], "period-2"), ([1.6, 4.5, 9.0], "period-3"),
    ([1.0, 5.0, 2.0, 8.0], "longer"), ([1.0, 5.0, 2.0, 8.0, 3.0, 6.5], "longer")])
@pytest.mark.parametrize("noise", [0.0, 0.15])
def test_a_known_cycle_is_named(values, expected, noise):
    run = state.run_state(table_of(cycle(values, 48, noise, seed=len(values))), 8)
    assert run["state"] == expected
    assert run["state_cycle"] == len(values)
    assert run["state_switch_count"] == 0
    assert run[f"fraction_{expected.replace('-', '')}"] == 1.0


def test_noise_as_large_as_the_swing_is_irregular():
    h = np.random.default_rng(3).uniform(1.0, 9.0, 60)
    assert state.run_state(table_of(h), 8)["state"] == "irregular"


def test_a_bed_that_never_leaves_the_floor_has_no_flight():
    run = state.run_state(table_of(np.full(30, -0.05), airborne=np.zeros(30)), 8)
    assert run["state"] == "no flight"


def test_a_switch_is_found_at_its_period():
    h = np.concatenate([cycle([3.8], 24, 0.1, 1), cycle([1.3, 6.4], 36, 0.1, 2)])
    run = state.run_state(table_of(h), 8)
    # The first period-2 period (25) is one odd period in a window of period-1 ones, which a
    # window's mean tolerates: the switch is placed within one period of its true place.
    prefix, at = run["state_switches"].split(" at period ")
    assert prefix == "period-1 -> period-2" and int(at) in (25, 26)
    assert run["state"] == "period-2"
    assert_allclose(run["fraction_period1"], (int(at) - 9) / 52)
    assert_allclose(run["fraction_period2"], (61 - int(at)) / 52)


def test_the_transient_is_not_counted():
    h = np.concatenate([np.random.default_rng(5).uniform(1, 9, 10), cycle([1.3, 6.4], 30)])
    assert state.run_state(table_of(h), 10)["state_switch_count"] == 0
    assert state.run_state(table_of(h), 10)["state_periods"] == 30
    assert state.run_state(table_of(h), 0)["state_switch_count"] == 1


# --- thresholds at their boundaries -----------------------------------------------------------

@pytest.mark.parametrize("swing, expected", [(0.29, 1), (0.31, 2)])
def test_the_absolute_tolerance_bounds_period_one(swing, expected):
    h = cycle([1.0, 1.0 + swing], 12)       # mean |h_j - h_(j+1)| = swing, mean h ~ 1
    assert state.cycle_of(h, tolerance=0.3, relative=0.1) == expected


@pytest.mark.parametrize("swing, expected", [(0.95, 1), (1.05, 2)])
def test_the_relative_tolerance_bounds_period_one(swing, expected):
    h = cycle([10.0 - swing / 2, 10.0 + swing / 2], 12)       # bound 0.1 * 10 = 1.0
    assert state.cycle_of(h, tolerance=0.3, relative=0.1) == expected


@pytest.mark.parametrize("wobble, expected", [(1.9, 2), (2.1, -1)])
def test_the_contrast_admits_a_noisy_cycle(wobble, expected):
    # Lag 1 differs by 8 on average; lag 2 by `wobble` (the low and the high peak each
    # alternate by it): a cycle when lag 2 is within a quarter of lag 1 (2.0), though above the
    # 0.3 d / 10 % bound.
    low = np.resize([1.0 - wobble / 2, 1.0 + wobble / 2], 6)
    high = np.resize([9.0 - wobble / 2, 9.0 + wobble / 2], 6)
    h = np.ravel(np.column_stack([low, high]))
    assert_allclose(np.mean(np.abs(h[2:] - h[:-2])), wobble)
    d1 = np.mean(np.abs(np.diff(h)))
    assert d1 == pytest.approx(8 - wobble / 11)        # the bound: 1.957 (w 1.9), 1.952 (2.1)
    assert state.cycle_of(h, tolerance=0.3, relative=0.1, max_cycle=3) == \
        (expected if expected > 0 else -1)


@pytest.mark.parametrize("length, switches", [(2, 0), (3, 2)])
def test_a_blip_shorter_than_the_minimum_segment_is_no_switch(length, switches):
    classes = ["period-1"] * 10 + ["irregular"] * length + ["period-1"] * 10
    segs = state.segments(classes)
    assert len(segs) - 1 == switches
    assert sum(s[2] for s in segs) == len(classes)


def test_flights_interpolate_their_take_off_and_landing():
    t = np.arange(0.0, 10.0, 1.0)
    gap = np.array([0, 0, 0.2, 1.0, 1.0, 0.6, 0.0, 0, 0, 0.4])
    trips = state.flights(t, gap, 0.1)
    assert_allclose(trips[0], (1.5, 5.0 + 0.5 / 0.6))
    assert trips[1][0] == pytest.approx(8.25) and math.isnan(trips[1][1])


# --- the completely inelastic bouncing ball ---------------------------------------------------

def vibration(gamma, amplitude=2.0):
    return derive_vibration({"gamma": gamma, "amplitude": amplitude, "frequency": None,
                             "phase": 0.0, "law": "cosine", "frame": "comoving"})


def ball_series(v, periods, outputs=64):
    """The ball as a bed: its height above the floor is the bed's lift and its flight."""
    ball = inelastic_ball(v, periods)
    t = np.arange(1, periods * outputs + 1) * v["period"] / outputs
    h = ball["height"](t)
    floor = wall_height(v, t)
    return {"time": t, "wall_z": floor, "bed_zcm": floor + 10.0 + h,
            "z_lowest": floor + 0.5 + h, "z_highest": floor + 19.0 + h}


def ball_state(gamma, periods=60, transient=20):
    v = vibration(gamma)
    scene = {"scene": "tracer", "vibration": v,
             "analysis": {**ANALYSIS, "state_transient": transient}}
    table, run = state.of_run(ball_series(v, periods), scene,
                              {"bed_zcm": 10.0, "surface_height": 19.0})
    return table, run


def first_root(gap, start: float, step: float = 1e-3) -> float:
    """The first s > start where gap(s) falls through 0: march by ``step``, then bisect."""
    s = start
    while gap(s) > 0:
        s += step
    lo, hi = s - step, s
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) > 0 else (lo, mid)
    return 0.5 * (lo + hi)


def flight_time_closed_form(gamma):
    """The period-1 flight of the inelastic ball from its take-off phase, cos(phi0) = 1/Gamma
    (the floor decelerating at g), in periods: the first root of ball height = floor height
    (phases in radians, units where A = 1 and omega = 1)."""
    phi0 = 2 * math.pi - math.acos(1 / gamma)
    v0 = -math.sin(phi0)                 # floor velocity at take-off / (A omega)

    def gap(s):                          # ball - floor, over A, after phase s of flight
        return math.cos(phi0) + v0 * s - s * s / (2 * gamma) - math.cos(phi0 + s)
    return first_root(gap, 1e-3) / (2 * math.pi)


@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.0])
def test_the_ball_flies_the_closed_form_time(gamma):
    v = vibration(gamma)
    ball = inelastic_ball(v, 10)
    # The first flight leaves from rest at t = 0 (the floor at its top already decelerates
    # faster than g); every later one from the floor's take-off phase.
    flights = (ball["landing"] - ball["takeoff"])[1:] / v["period"]
    assert_allclose(flights, flight_time_closed_form(gamma), rtol=1e-7)
    take = (v["omega"] * ball["takeoff"][1:] / (2 * math.pi)) % 1.0
    assert_allclose(take, 1 - math.acos(1 / gamma) / (2 * math.pi), atol=1e-9)


@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_flight_spans_n_periods_at_the_closed_form_gamma(n):
    # Taking off with the floor's speed A omega sqrt(1 - 1/Gamma^2), the ball lands back on
    # the same phase n periods later where Gamma^2 = 1 + (n pi)^2.
    v = vibration(math.sqrt(1 + (n * math.pi) ** 2))
    ball = inelastic_ball(v, 4 * n)
    assert_allclose((ball["landing"][1] - ball["takeoff"][1]) / v["period"], n, rtol=1e-6)


def time_above(gamma, level):
    """In periods, how long the period-1 ball stays more than ``level`` (in A) above the
    floor, and the floor's phase (fraction of a period) where it rises through it, on a grid
    of 20001 phases over the flight."""
    phi0 = 2 * math.pi - math.acos(1 / gamma)

    def gap(s):
        return (math.cos(phi0) - math.sin(phi0) * s - s * s / (2 * gamma)
                - math.cos(phi0 + s) - level)

    s = np.linspace(1e-6, 2 * math.pi * flight_time_closed_form(gamma), 20001)
    above = np.flatnonzero(np.array([gap(x) for x in s]) > 0)
    up, down = s[above[0]], s[above[-1]]
    return (down - up) / (2 * math.pi), ((phi0 + up) / (2 * math.pi)) % 1.0


def test_the_period_table_reads_the_ball_flight_and_phase():
    table, run = ball_state(2.0, periods=20, transient=4)
    # Airborne: the lowest grain (the ball) more than TOUCH_SLACK above the floor (A = 2 d).
    duration, rise = time_above(2.0, state.TOUCH_SLACK / 2.0)
    assert_allclose(table["airborne_fraction"].iloc[2:], duration, atol=1 / 64)
    assert_allclose(table["takeoff_phase"].iloc[2:], rise, atol=1 / 128)
    assert run["state"] == "period-1"
    assert_allclose(run["splash_max"], 0.0, atol=1e-9)


# The period doubling of the ball's period-1 orbit (a flight of exactly T, leaving again as it
# lands): the landing map's slope at that orbit is 1 - sqrt(Gamma^2 - pi^2) (its take-off
# phase has sin(phi) = -pi/Gamma), -1 at Gamma = sqrt(pi^2 + 4).
GAMMA_DOUBLING = math.sqrt(math.pi ** 2 + 4)


def test_the_doubling_gamma_is_where_the_map_slope_is_minus_one():
    def slope(gamma, eps=1e-6):
        def landing(phi):                  # phase of the next landing after a take-off at phi
            return phi + first_root(lambda s: (math.cos(phi) - math.sin(phi) * s
                                               - s * s / (2 * gamma) - math.cos(phi + s)), 1.0)
        star = 2 * math.pi - math.asin(math.pi / gamma)
        return (landing(star + eps) - landing(star - eps)) / (2 * eps)
    assert_allclose(slope(GAMMA_DOUBLING), -1.0, atol=1e-4)
    assert_allclose(slope(3.5), 1 - math.sqrt(3.5 ** 2 - math.pi ** 2), atol=1e-4)


@pytest.mark.parametrize("gamma, expected", [
    (GAMMA_DOUBLING - 0.1, "period-1"), (GAMMA_DOUBLING + 0.1, "period-2"),
    (5.0, "period-2"), (8.5, "period-3")])
def test_the_classifier_names_the_ball_state(gamma, expected):
    assert ball_state(gamma)[1]["state"] == expected

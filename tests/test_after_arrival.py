"""Known answers after the arrival: synthetic rest-sample series with a verdict set by
construction (stays, sinks and rises again, leaves), a period-2 hop at the surface that is not
an excursion, the window cutting a verdict, and the separation's plateau rule on an exponential
approach whose plateau time is solved in closed form."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.measure import after_arrival as aa

TOL = 0.5          # analysis.surface_tolerance, d
SINK = 2.0         # analysis.sink_depth, d


def series(depths, start=50.0):
    t = start + np.arange(len(depths), dtype=float)
    d = np.asarray(depths, float)
    return t, d, d <= TOL


def judge(depths, window=None, arrival=50.0):
    t, d, at = series(depths)
    return aa.tracer_after(t, d, at, arrival=arrival, window=window, sink_depth=SINK,
                           last_period=float(t[-1]))


def test_stays_at_the_surface():
    v = judge([0.0, 0.2, -0.1, 0.3, 0.0] * 8)
    assert v["after_verdict"] == "stays"
    assert v["after_excursions"] == 0
    assert v["after_fraction_at_surface"] == 1.0
    assert v["after_periods_below"] == 0.0


def test_a_period2_hop_shallower_than_the_sink_depth_is_not_an_excursion():
    # The 2 d tracer on a period-2 bed: its top 1.5 d below, then 0.2 d above the surface.
    v = judge([0.0] + [1.5, -0.2] * 20)
    assert v["after_verdict"] == "stays"
    assert_allclose(v["after_fraction_at_surface"], 21 / 41)
    assert_allclose(v["after_max_depth"], 1.5)


def test_sinks_and_rises_again_with_depth_count_and_time_below():
    depths = [0.0] * 5 + [1.0, 3.0, 5.5, 4.0, 1.0, 0.2] + [0.0] * 10 + [2.5, 2.6, 0.0] + [0.1] * 5
    v = judge(depths)
    assert v["after_verdict"] == "sinks and rises again"
    assert v["after_excursions"] == 2
    assert_allclose(v["after_max_depth"], 5.5)
    # First: below from sample 6 (3.0) to the first sample back at the surface (10: 0.2),
    # 4 periods; second: 21 to 23, 2 periods.
    assert_allclose(v["after_periods_below"], 4.0 + 2.0)


def test_between_the_sink_depth_and_the_surface_an_excursion_is_not_yet_closed():
    # 3.0 (below), 1.0 (neither below nor at the surface), then back at 0.0: one excursion,
    # closed at the 0.0 sample.
    trips = aa.excursions([0, 1, 2, 3], [3.0, 1.0, 1.0, 0.0], [False, False, False, True],
                          sink_depth=SINK)
    assert trips == [{"start": 0.0, "depth": 3.0, "end": 3.0, "closed": True}]


def test_leaves_when_the_last_excursion_is_open_at_the_window_end():
    v = judge([0.0] * 10 + [1.0, 2.5, 4.0, 6.0, 8.0, 9.0, 9.5])
    assert v["after_verdict"] == "leaves"
    assert v["after_excursions"] == 1
    assert_allclose(v["after_periods_below"], 16.0 - 11.0)


def test_the_window_decides_what_is_seen():
    depths = [0.0] * 10 + [3.0] * 20 + [0.0] * 30
    assert judge(depths, window=5)["after_verdict"] == "stays"
    assert judge(depths, window=20)["after_verdict"] == "leaves"
    assert judge(depths, window=40)["after_verdict"] == "sinks and rises again"
    # The window counts from the arrival, which need not be the first sample.
    late = judge(depths, window=5, arrival=75.0)
    assert late["after_verdict"] == "sinks and rises again"
    v = judge(depths, window=100)
    assert v["after_window_covered"] is False
    assert_allclose(v["after_periods_followed"], 59.0)
    assert judge(depths, window=59)["after_window_covered"] is True


def test_the_arrivals_own_sample_is_counted():
    # Arrival, then 4 samples of which 3 at the surface: 4 of 5 with the arrival's own.
    v = judge([0.0, 1.0, 0.0, 0.0, 0.0])
    assert_allclose(v["after_fraction_at_surface"], 0.8)


def test_not_arrived():
    t, d, at = series([5.0] * 10)
    v = aa.tracer_after(t, d, at, arrival=float("nan"), window=20, sink_depth=SINK,
                        last_period=59.0)
    assert v["after_verdict"] == "not arrived"


@pytest.mark.parametrize("tau,W,tol", [(8.0, 10, 0.5), (15.0, 10, 0.3), (5.0, 6, 0.2)])
def test_plateau_of_an_exponential_approach_in_closed_form(tau, W, tol):
    # s(t) = S (1 - exp(-(t - t0)/tau)) sampled once a period: the running mean rises, so its
    # spread over starts t..t+W is the mean over [t+W, t+2W) less the mean over [t, t+W),
    # computed here exactly on the samples; the rule picks the first t where it is <= tol.
    S, t0 = 6.0, 12.0
    t = np.arange(0.0, 200.0)
    s = np.where(t >= t0, S * (1 - np.exp(-(t - t0) / tau)), -2.0 + t / t0 * 2.0)
    crossing = t0 + 1
    expected = None
    for i in np.flatnonzero(t >= crossing):
        m1 = s[(t >= t[i]) & (t < t[i] + W)].mean()
        m2 = s[(t >= t[i] + W) & (t < t[i] + 2 * W)].mean()
        if abs(m2 - m1) <= tol:
            expected = t[i]
            break
    # The same from the formula: the difference is S e^{-(t-t0)/tau} (1 - e^{-W/tau})^2 /
    # (W (1 - e^{-1/tau})) for samples a period apart.
    c = S * (1 - math.exp(-W / tau)) ** 2 / (W * (1 - math.exp(-1 / tau)))
    closed = t0 + math.ceil(tau * math.log(c / tol) - 1e-9)
    assert expected == max(closed, crossing)
    p = aa.plateau(t, s, crossing=crossing, plateau_periods=W, tolerance=tol)
    assert p["plateau_reached"]
    assert_allclose(p["plateau_time_periods"], expected)
    i = int(expected)
    assert_allclose(p["plateau_separation"], s[i:i + 2 * W].mean())
    assert p["plateau_separation"] > S * (1 - 2 * tol / S) - tol


def test_no_plateau_on_a_steady_climb_or_before_the_crossing():
    t = np.arange(0.0, 100.0)
    climb = 0.2 * t                      # 2 d between the windows at W = 10: never flat
    assert not aa.plateau(t, climb, crossing=5.0, plateau_periods=10, tolerance=0.5)[
        "plateau_reached"]
    flat = np.full(100, 3.0)
    assert not aa.plateau(t, flat, crossing=float("nan"), plateau_periods=10,
                          tolerance=0.5)["plateau_reached"]
    # A flat series needs both windows in the samples: 19 samples are not enough at W = 10.
    assert not aa.plateau(t[:19], flat[:19], crossing=0.0, plateau_periods=10,
                          tolerance=0.5)["plateau_reached"]
    assert aa.plateau(t[:20], flat[:20], crossing=0.0, plateau_periods=10,
                      tolerance=0.5)["plateau_time_periods"] == 0.0


def test_noise_within_the_tolerance_gives_a_plateau_and_beyond_it_none():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 120.0)
    level = np.where(t < 30, t / 5, 6.0)
    quiet = level + rng.normal(0, 0.3, len(t))
    p = aa.plateau(t, quiet, crossing=1.0, plateau_periods=10, tolerance=0.5)
    assert p["plateau_reached"] and 20 <= p["plateau_time_periods"] <= 40
    assert_allclose(p["plateau_separation"], 6.0, atol=0.3)
    swing = level + 3.0 * np.sign(np.sin(2 * np.pi * (t + 0.5) / 20))   # +-3 d, 2 windows a cycle
    assert not aa.plateau(t, swing, crossing=1.0, plateau_periods=10,
                          tolerance=0.5)["plateau_reached"]


def test_the_stop_period_counts_whole_periods_from_the_arrival():
    assert aa.arrival_stop_period(52.875, 30) == 83
    assert aa.arrival_stop_period(53.0, 30) == 83
    assert aa.arrival_stop_period(53.0625, 1) == 55

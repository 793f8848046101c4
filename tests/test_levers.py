"""bench/levers.py's paired statistics on hand-made seeds: the paired difference, its standard
deviation, the Student 95 % interval and the verdict against the seed spread, computed here by
hand (no engine)."""
from __future__ import annotations


import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import levers  # noqa: E402

STUDY = [5.0, 6.0, 4.0, 5.5, 4.5]          # seed sd 0.7906 (by hand: sqrt(2.5 / 4))
FAST = [4.0, 5.0, 3.0, 4.5, 3.5]


def table(settings: dict[str, list[float]], cpu: dict[str, float]) -> pd.DataFrame:
    return pd.DataFrame([{"setting": st, "seed": seed, "rise": v, "cpu_s": cpu[st],
                          "source": "this run"}
                         for st, values in settings.items()
                         for seed, v in enumerate(values, start=1)])


def pair(rows, a, b):
    (hit,) = [p for p in rows if p["setting"] == a and p["against"] == b]
    return hit


def test_a_paired_lever_by_hand():
    d = np.array([0.5, -0.5, 1.0, 0.0, 0.5])
    df = table({"study": STUDY, "fast": FAST, "comoving": list(np.array(FAST) + d)},
               {"study": 1000.0, "fast": 250.0, "comoving": 200.0})
    p = pair(levers.paired(df, "tracer4"), "comoving", "fast")
    assert p["n"] == 5 and p["seeds"] == [1, 2, 3, 4, 5]
    assert_allclose(p["differences"], d, atol=1e-12)
    assert_allclose([p["mean"], p["sd"]], [0.3, 0.5700877], rtol=1e-6)
    # t(0.975, 4) = 2.776: half-width 2.776 x 0.5701 / sqrt(5) = 0.7077
    assert_allclose([p["ci_low"], p["ci_high"]], [0.3 - 0.7077439, 0.3 + 0.7077439], rtol=1e-6)
    assert_allclose(p["study_sd"], 0.7905694, rtol=1e-6)
    assert p["spread_of"] == "study"
    assert_allclose(p["speedup"], 1.25)
    assert p["verdict"] == "inside the spread"
    # thesis-fast against the study: 1 d on every seed, larger than the study's sd
    q = pair(levers.paired(df, "tracer4"), "fast", "study")
    assert_allclose([q["mean"], q["sd"]], [-1.0, 0.0], atol=1e-12)
    assert q["verdict"] == "outside the spread"


def test_a_small_steady_bias_is_named():
    d = np.array([0.5, 0.6, 0.4, 0.5, 0.55])   # mean 0.51 < 0.79, interval well above 0
    df = table({"study": STUDY, "fast": FAST, "comoving": list(np.array(FAST) + d)},
               {"study": 1000.0, "fast": 250.0, "comoving": 200.0})
    p = pair(levers.paired(df, "tracer4"), "comoving", "fast")
    assert p["ci_low"] > 0
    assert p["verdict"] == "inside the spread, biased"


@pytest.mark.parametrize("with_fast_spread", [True, False])
def test_without_the_study_the_spread_is_thesis_fasts_and_says_so(with_fast_spread):
    fast = FAST if with_fast_spread else FAST[:1]
    d = np.array([0.5, -0.5, 1.0, 0.0, 0.5])[:len(fast)]
    df = table({"fast": fast, "comoving": list(np.array(fast) + d)},
               {"fast": 250.0, "comoving": 200.0})
    rows = levers.paired(df, "tracer4")
    if not with_fast_spread:          # one seed: no pair, and no spread to hold a lever to
        assert rows == []
        return
    p = pair(rows, "comoving", "fast")
    assert p["spread_of"] == "fast"
    assert_allclose(p["study_sd"], np.std(FAST, ddof=1))
    assert p["verdict"] == "inside the spread"
    assert "(fast)" in levers.markdown(df, rows, "tracer4", 24, 9.0)


def test_a_bidisperse_lever_compares_crossing_times():
    df = table({"study": STUDY, "fast": FAST, "comoving": FAST},
               {"study": 600.0, "fast": 150.0, "comoving": 120.0})
    df["rise_time_surface_periods"] = df["rise"] * 3        # crossing times (T)
    p = pair(levers.paired(df, "bidisperse4"), "fast", "study")
    assert_allclose(p["mean"], -3.0)
    assert_allclose(p["study_sd"], 3 * 0.7905694, rtol=1e-6)


def test_a_run_that_did_not_arrive_leaves_its_seed_out_and_is_counted():
    fast = [30.0, 28.0, np.nan, 31.0, 29.0]
    comoving = [31.0, 27.0, 33.0, 30.0, 30.0]
    df = table({"fast": fast, "comoving": comoving}, {"fast": 400.0, "comoving": 300.0})
    df["rise_time_surface_periods"] = df["rise"]
    assert levers.answer_column(df, "tracer4", gamma=9.0) == "rise_time_study_rule_periods"
    assert levers.answer_column(df, "tracer4", gamma=3.0) == "rise"
    rows = levers.paired(df, "tracer4", "rise_time_surface_periods")
    p = pair(rows, "comoving", "fast")
    assert p["seeds"] == [1, 2, 4, 5] and p["censored"] == 1
    assert_allclose(p["differences"], [1.0, -1.0, -1.0, 1.0])
    assert_allclose(p["study_sd"], np.std([30.0, 28.0, 31.0, 29.0], ddof=1))
    text = levers.markdown(df, rows, "tracer4", 48, 9.0, "rise_time_surface_periods")
    assert "not arrived" in text and "rise time, surface rule (T)" in text


def test_two_seeds_are_too_few_for_a_verdict():
    df = table({"fast": [12.0, 19.0], "comoving": [18.0, 17.0]},
               {"fast": 400.0, "comoving": 350.0})
    df["rise_time_study_rule_periods"] = df["rise"]
    rows = levers.paired(df, "tracer4", "rise_time_study_rule_periods")
    p = pair(rows, "comoving", "fast")
    assert p["verdict"] == "too few seeds to tell (2)"
    text = levers.markdown(df, rows, "tracer4", 48, 9.0, "rise_time_study_rule_periods")
    assert "+2.00 ± 5.66 T | [" in text    # differences +6, -2: sd sqrt(32); a time, in T


def test_the_grains_lost_are_shown_by_route_where_any_were_lost():
    df = table({"fast": [12.0, 19.0, 15.0], "comoving": [18.0, 17.0, 16.0]},
               {"fast": 400.0, "comoving": 350.0})
    df["lost_over_rim"] = [57, 41, 30, 0, 0, 0]
    df["lost_through_top"] = [8, 12, 5, 4, 4, 3]
    rows = levers.paired(df, "tracer4")
    text = levers.markdown(df, rows, "tracer4", 48, 9.0)
    assert "grains lost over the rim / through the top" in text
    assert "| 57/8, 41/12, 30/5 |" in text and "| 0/4, 0/4, 0/3 |" in text
    # None lost anywhere: no column.
    df[["lost_over_rim", "lost_through_top"]] = 0
    assert "over the rim" not in levers.markdown(df, rows, "tracer4", 48, 9.0)


def test_a_cpu_ratio_of_shakes_run_at_other_times_is_flagged_not_a_speed_up():
    df = table({"study": STUDY, "fast": FAST}, {"study": 1000.0, "fast": 250.0})
    df.loc[df["setting"] == "study", "source"] = "committed"
    p = pair(levers.paired(df, "tracer4"), "fast", "study")
    assert_allclose(p["speedup"], 4.0)
    assert p["speedup_side_by_side"] is False
    assert "not a measured speed-up" in levers.markdown(df, [p], "tracer4", 24, 3.0)
    same = pair(levers.paired(table({"study": STUDY, "fast": FAST},
                                    {"study": 1000.0, "fast": 250.0}), "tracer4"), "fast", "study")
    assert same["speedup_side_by_side"] is True
    assert "not a measured" not in levers.markdown(df, [same], "tracer4", 24, 3.0)

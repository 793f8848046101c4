"""Censored answers (runs that ended without arriving) by Kaplan-Meier: known answers on small
hand-worked samples, the Greenwood variance against the binomial one without censoring, and a
synthetic answer generator (exponential answer times, a fixed run length) whose median and
interval coverage are known."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.measure.survival import kaplan_meier, median_answer


def test_without_censoring_the_median_is_the_samples():
    m = median_answer([4.0, 1.0, 3.0, 2.0], [True] * 4)
    assert m["median"] == 2.0 and m["censored"] == 0 and m["median_reached"]
    km = kaplan_meier([1.0, 2.0, 3.0, 4.0], [True] * 4)
    assert_allclose(km["survival"], [0.75, 0.5, 0.25, 0.0])


def test_a_censored_run_leaves_the_count_without_being_an_arrival():
    # 2.0 censored: at 3 two runs are at risk, S = 3/4 * 1/2.
    km = kaplan_meier([1.0, 2.0, 3.0, 4.0], [True, False, True, True])
    assert_allclose(km["time"], [1.0, 3.0, 4.0])
    assert_allclose(km["survival"], [0.75, 0.375, 0.0])
    assert list(km["at_risk"]) == [4, 2, 1]
    m = median_answer([1.0, 2.0, 3.0, 4.0], [True, False, True, True])
    assert m["median"] == 3.0 and m["answered"] == 3 and m["censored"] == 1
    # Left out, the censored run would give the median 3 too; counted as an arrival at 2, 2.
    assert median_answer([1.0, 2.0, 3.0, 4.0], [True] * 4)["median"] == 2.0


def test_half_or_more_censored_gives_not_before():
    m = median_answer([10.0, 512.0, 512.0], [True, False, False])
    assert not m["median_reached"] and math.isnan(m["median"])
    assert m["not_before"] == 512.0


def test_greenwood_matches_the_binomial_variance_without_censoring():
    rng = np.random.default_rng(1)
    t = rng.exponential(10.0, 200)
    km = kaplan_meier(t, np.ones(200, bool))
    s = km["survival"][:-1]
    assert_allclose(s ** 2 * km["greenwood"][:-1], s * (1 - s) / 200, rtol=1e-9)


def test_the_synthetic_answers_median_and_interval_coverage():
    """Answer times exponential with mean 50 T, runs 60 T long (censored beyond): the median is
    50 ln 2 = 34.7 T; over 400 samples of 20 runs the 95 % interval holds it 91-99 % of the
    time, and a large sample finds it within 3 %."""
    rng = np.random.default_rng(7)
    truth = 50.0 * math.log(2.0)
    big = rng.exponential(50.0, 20000)
    m = median_answer(np.minimum(big, 60.0), big <= 60.0)
    assert m["median"] == pytest.approx(truth, rel=0.03)
    hits = 0
    for _ in range(400):
        x = rng.exponential(50.0, 20)
        m = median_answer(np.minimum(x, 60.0), x <= 60.0)
        hits += bool(m["median_low"] <= truth <= m["median_high"])
    assert 0.91 <= hits / 400 <= 0.995, hits / 400


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="same, non-zero length"):
        median_answer([1.0, 2.0], [True])
    with pytest.raises(ValueError, match="needs a time"):
        median_answer([1.0, float("nan")], [True, False])

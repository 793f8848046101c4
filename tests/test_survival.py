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


def test_logrank_known_answers():
    from nutshake.measure.survival import logrank
    # Every A answers before any B: A sooner, small p on 6 against 6.
    r = logrank([10, 11, 12, 13, 14, 15], [True] * 6, [30, 31, 32, 33, 34, 35], [True] * 6)
    assert r["sooner"] == "a" and r["p"] < 0.001
    # The same samples: no difference.
    same = logrank([10, 20, 30], [True] * 3, [10, 20, 30], [True] * 3)
    assert same["chi2"] == pytest.approx(0.0) and same["p"] == pytest.approx(1.0)
    # B never answers within its runs (censored at 100): A sooner, though B has no time.
    cens = logrank([40, 50, 60, 70], [True] * 4, [100, 100, 100, 100], [False] * 4)
    assert cens["sooner"] == "a" and cens["p"] < 0.01


def test_logrank_p_is_uniform_under_the_null_and_powerful_against_a_shift():
    """Synthetic answers with a known difference: under no difference p < 0.05 about 5 % of the
    time; with B twice as slow (exponential means 40 and 80 T, runs of 120 T) the test finds
    it about a quarter of the time on 10 seeds each and most of the time on 30 (what seeds buy:
    docs/findings.md's "inconclusive" rows)."""
    from nutshake.measure.survival import logrank
    rng = np.random.default_rng(11)
    cap = 120.0

    def rejects(n, slow):
        a, b = rng.exponential(40, n), rng.exponential(slow, n)
        return logrank(np.minimum(a, cap), a <= cap, np.minimum(b, cap), b <= cap)["p"] < 0.05
    null = sum(rejects(10, 40) for _ in range(400)) / 400
    ten = sum(rejects(10, 80) for _ in range(400)) / 400
    thirty = sum(rejects(30, 80) for _ in range(200)) / 200
    assert 0.02 <= null <= 0.09, null
    assert 0.15 <= ten <= 0.45, ten
    assert thirty >= 0.55, thirty


def test_the_permutation_test_counts_the_splits_as_far_apart():
    """Three against three: 20 splits; fully apart, the observed one is the only one as far
    (p = 1/20); interleaved, half of them or so; the sign matters (one-sided)."""
    from nutshake.measure.survival import permutation_p
    apart = permutation_p([6.4, 5.6, 5.9], [3.6, 3.7, 3.8])
    assert apart["splits"] == 20 and apart["p"] == pytest.approx(1 / 20)
    assert apart["difference"] == pytest.approx(5.9667 - 3.7, abs=1e-3)
    assert permutation_p([3.6, 3.7, 3.8], [6.4, 5.6, 5.9])["p"] == pytest.approx(1.0)
    mixed = permutation_p([1.0, 4.0, 5.0], [2.0, 3.0, 6.0])
    assert 0.3 < mixed["p"] < 0.8
    # Two against one by hand: splits {a0,a1} vs rest; observed (3+2)/2 - 1 = 1.5 is the largest.
    assert permutation_p([3.0, 2.0], [1.0])["p"] == pytest.approx(1 / 3)
    with pytest.raises(ValueError):
        permutation_p([], [1.0])

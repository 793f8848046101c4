"""The comparisons behind docs/findings.md's verdicts (nutshake.measure.comparisons): the tests
against known values and their error rates measured on synthetic seeds, and the findings'
verdict words and claims as bench/verdicts.py derives them from the committed runs."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import verdicts
from nutshake.measure import comparisons as cmp

ROOT = Path(__file__).resolve().parent.parent


def test_student_p_matches_known_values():
    # Two-sided p of Student's t (tables; df 1 is the Cauchy: p = 1 - 2 atan(t) / pi).
    assert_allclose(cmp.student_p(1.0, 1), 0.5, rtol=1e-12)
    assert_allclose(cmp.student_p(3.0, 1), 1 - 2 * math.atan(3.0) / math.pi, rtol=1e-12)
    assert_allclose(cmp.student_p(2.776445105, 4), 0.05, rtol=1e-7)
    assert_allclose(cmp.student_p(12.70620474, 1), 0.05, rtol=1e-7)
    assert_allclose(cmp.student_p(1.959963985, 1e7), 0.05, rtol=1e-5)
    assert cmp.student_p(0.0, 3) == pytest.approx(1.0)


def test_welch_and_paired_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(7)
    for _ in range(50):
        a, b = rng.normal(10, 2, rng.integers(2, 8)), rng.normal(11, 4, rng.integers(2, 8))
        assert_allclose(cmp.welch(a, b)["p"], stats.ttest_ind(a, b, equal_var=False).pvalue,
                        rtol=1e-9)
        n = min(len(a), len(b))
        assert_allclose(cmp.paired(a[:n], b[:n])["p"], stats.ttest_rel(a[:n], b[:n]).pvalue,
                        rtol=1e-9)


def test_compare_chooses_its_test_and_the_verdict_its_word():
    done = [True] * 3
    fast, slow = [50.0, 52.0, 51.0], [70.0, 73.0, 71.0]
    r = cmp.compare(fast, done, slow, done)
    assert r["test"] == "Welch t" and r["smaller"] == "a" and r["p"] < 0.01
    assert cmp.verdict(r, "a") == "reproduced" and cmp.verdict(r, "b") == "contradicted"
    assert cmp.compare(fast, done, slow, done, is_paired=True)["test"] == "paired t"
    # A seed that did not answer by its run's end: the log-rank test, it counted as a bound.
    r = cmp.compare(fast, done, [70.0, 73.0, 90.0], [True, True, False])
    assert r["test"] == "log-rank" and r["smaller"] == "a"
    # One seed a side: no test.
    r = cmp.compare([50.0], [True], [70.0], [True])
    assert r["test"] == "none" and cmp.verdict(r, "a") == "not tested"
    near = cmp.compare([50.0, 60.0, 55.0], done, [52.0, 61.0, 58.0], done)
    assert cmp.verdict(near, "a") == "inconclusive"
    with pytest.raises(ValueError, match="expected"):
        cmp.verdict(near, "faster")


def test_welch_rejects_equal_settings_at_most_five_percent_of_the_time():
    """The error rate the verdicts carry, measured: two settings of one mean and spread, three
    seeds a side, 4000 draws (Welch's test is conservative so small: about 3.3 %, not 5 %);
    and the rate at which a real 3-sd gap is found."""
    rng = np.random.default_rng(11)
    same = [cmp.welch(rng.normal(60, 5, 3), rng.normal(60, 5, 3))["p"] < 0.05
            for _ in range(4000)]
    assert 0.02 < np.mean(same) <= 0.05, np.mean(same)
    apart = [cmp.welch(rng.normal(45, 5, 3), rng.normal(60, 5, 3))["p"] < 0.05
             for _ in range(2000)]
    assert 0.4 < np.mean(apart) < 0.9, np.mean(apart)


def test_seeds_to_decide_is_where_the_test_would_reject():
    a, b = [94.0, 100.0, 106.0], [104.0, 110.0, 116.0]      # 10 apart, sd 6 each

    def p_at(n):                       # Welch's p at n seeds a side, these means and sds
        t = 10.0 / math.sqrt(2 * 36.0 / n)
        return cmp.student_p(t, 2 * (n - 1))
    assert cmp.welch(a, b)["p"] == pytest.approx(p_at(3)) and p_at(3) > 0.05
    n = cmp.seeds_to_decide(a, b)
    assert n == 5 and p_at(n) < 0.05 <= p_at(n - 1)
    assert cmp.seeds_to_decide([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]) is None
    assert cmp.seeds_to_decide([1.0, 50.0, 100.0], [2.0, 51.0, 101.0]) is None


@pytest.fixture(scope="module")
def derived():
    claims = pd.DataFrame(verdicts.all_claims())
    return claims, verdicts.row_verdicts(claims)


def test_the_findings_verdicts_are_the_tests(derived):
    """docs/findings.md is what bench/verdicts.py makes of the committed runs: each row's word,
    its tally and the claims block; and docs/study/verdicts holds the same table."""
    claims, rows = derived
    findings = ROOT / "docs" / "findings.md"
    assert verdicts.rewrite_findings(findings, claims, rows) == findings.read_text(), \
        "docs/findings.md differs from `python bench/verdicts.py --findings docs/findings.md`"
    committed = pd.read_csv(ROOT / "docs" / "study" / "verdicts" / "rows.csv", dtype=str)
    assert list(committed["verdict"]) == list(rows["verdict"])
    assert set(rows["verdict"]) <= set(cmp.VERDICTS)
    assert list(rows["row"].astype(int)) == list(range(1, 19))


def test_a_one_seed_row_is_never_reproduced(derived):
    claims, rows = derived
    word = dict(zip(rows["row"], rows["verdict"]))
    for row in ("8", "9", "17", "18"):
        assert word[row] in ("inconclusive", "contradicted"), (row, word[row])
    assert word["12"] == "not tested"

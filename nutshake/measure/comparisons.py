"""Two settings compared over their seeds, and the verdict the comparison carries.

Which test:

- a seed of either side censored (did not answer by its run's end: "not before T_end"): the
  log-rank test (:func:`nutshake.measure.survival.logrank`), censored runs as bounds;
- every seed answered, the two sides shaking the same beds seed by seed (``paired``: a Gamma
  or amplitude sweep shakes one settled bed per seed): Student's paired t-test on the
  differences, n - 1 degrees of freedom;
- every seed answered, different beds: Welch's t-test (unequal variances, Welch-Satterthwaite
  degrees of freedom);
- fewer than two seeds a side: no test (a difference of single runs is not a finding).

The verdict on a statement "A before B" (or "A larger than B") at the 5 % level, two-sided:
**reproduced** where the test rejects equality in the statement's direction, **contradicted**
where it rejects it the other way, **inconclusive** where it does not reject (with the seeds a
side at which the observed difference, at the spreads measured, would be decided:
:func:`seeds_to_decide`), **not tested** where there is no test.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from nutshake.measure.survival import logrank

ALPHA = 0.05
VERDICTS = ("reproduced", "contradicted", "inconclusive", "not tested")


def _betacf(a: float, b: float, x: float) -> float:
    """The continued fraction of the incomplete beta function (modified Lentz)."""
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                   -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + aa / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-14:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """The regularized incomplete beta function I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
                     + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def student_p(t: float, df: float) -> float:
    """The two-sided p-value of Student's t at ``df`` degrees of freedom (df > 0)."""
    if not math.isfinite(t):
        return 0.0
    return _betainc(df / 2.0, 0.5, df / (df + t * t))


def welch(a: Sequence[float], b: Sequence[float]) -> dict:
    """Welch's t-test of mean(a) against mean(b): the difference, t, the degrees of freedom and
    the two-sided p. Each side needs two values or more."""
    x, y = np.asarray(a, float), np.asarray(b, float)
    if len(x) < 2 or len(y) < 2:
        raise ValueError("Welch's test: at least two values a side")
    va, vb = x.var(ddof=1) / len(x), y.var(ddof=1) / len(y)
    diff = float(x.mean() - y.mean())
    if va + vb == 0.0:
        return {"difference": diff, "t": math.copysign(math.inf, diff) if diff else 0.0,
                "df": float(len(x) + len(y) - 2), "p": 0.0 if diff else 1.0}
    t = diff / math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va ** 2 / (len(x) - 1) + vb ** 2 / (len(y) - 1))
    return {"difference": diff, "t": t, "df": df, "p": student_p(t, df)}


def paired(a: Sequence[float], b: Sequence[float]) -> dict:
    """Student's paired t-test of a - b (the same beds, seed by seed)."""
    x, y = np.asarray(a, float), np.asarray(b, float)
    if len(x) != len(y) or len(x) < 2:
        raise ValueError("paired test: the same number of values a side, at least two")
    d = x - y
    diff, sd = float(d.mean()), float(d.std(ddof=1))
    df = len(d) - 1.0
    if sd == 0.0:
        return {"difference": diff, "t": math.copysign(math.inf, diff) if diff else 0.0,
                "df": df, "p": 0.0 if diff else 1.0}
    t = diff / (sd / math.sqrt(len(d)))
    return {"difference": diff, "t": t, "df": df, "p": student_p(t, df)}


def compare(a_values: Sequence[float], a_done: Sequence[bool], b_values: Sequence[float],
            b_done: Sequence[bool], is_paired: bool = False) -> dict:
    """The test of module docstring on two settings' seeds: its name, p, the difference of
    means (a - b; nan under log-rank) and which side is smaller ("a", "b" or "neither").
    ``*_values``: the answers, or the run's end where not done."""
    ta, tb = np.asarray(a_values, float), np.asarray(b_values, float)
    da, db = np.asarray(a_done, bool), np.asarray(b_done, bool)
    out = {"n_a": len(ta), "n_b": len(tb), "done_a": int(da.sum()), "done_b": int(db.sum())}
    if len(ta) < 2 or len(tb) < 2:
        return {**out, "test": "none", "p": math.nan, "difference": math.nan,
                "smaller": "neither"}
    if not (da.all() and db.all()):
        r = logrank(ta, da, tb, db)
        return {**out, "test": "log-rank", "p": r["p"], "difference": math.nan,
                "smaller": r["sooner"]}
    same = is_paired and len(ta) == len(tb)
    r = paired(ta, tb) if same else welch(ta, tb)
    smaller = "a" if r["difference"] < 0 else "b" if r["difference"] > 0 else "neither"
    return {**out, "test": "paired t" if same else "Welch t", "p": r["p"],
            "difference": r["difference"], "smaller": smaller}


def verdict(result: dict, expected: str, alpha: float = ALPHA) -> str:
    """The verdict word on the statement that side ``expected`` ("a" or "b") is the smaller."""
    if expected not in ("a", "b"):
        raise ValueError(f"expected: 'a' or 'b', not {expected!r}")
    if result["test"] == "none" or not math.isfinite(result["p"]):
        return "not tested"
    if result["p"] >= alpha or result["smaller"] == "neither":
        return "inconclusive"
    return "reproduced" if result["smaller"] == expected else "contradicted"


def seeds_to_decide(a: Sequence[float], b: Sequence[float], n_max: int = 10,
                    alpha: float = ALPHA) -> int | None:
    """The fewest seeds a side (more than now, at most ``n_max``) at which Welch's test, at the
    means and spreads measured, would reject equality; None if not within ``n_max`` (or
    there is no difference). Where a side has one seed its spread is the other's."""
    x, y = np.asarray(a, float), np.asarray(b, float)
    diff = abs(float(x.mean() - y.mean()))
    if diff == 0.0 or not (len(x) and len(y)):
        return None
    sx = float(x.std(ddof=1)) if len(x) > 1 else math.nan
    sy = float(y.std(ddof=1)) if len(y) > 1 else math.nan
    sx, sy = (sy if math.isnan(sx) else sx), (sx if math.isnan(sy) else sy)
    if math.isnan(sx):
        return None
    for n in range(max(len(x), len(y)) + 1, n_max + 1):
        va, vb = sx * sx / n, sy * sy / n
        if va + vb == 0.0:
            return n
        t = diff / math.sqrt(va + vb)
        df = (va + vb) ** 2 / ((va ** 2 + vb ** 2) / (n - 1))
        if student_p(t, df) < alpha:
            return n
    return None

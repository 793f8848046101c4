"""Answers with runs that did not arrive: censoring counted as "not before the run's end".

A run that ended without its answer (stalled, stopped by hand, ended by lost grains, or at its
last period) tells that the answer, if any, comes after its last period: a right-censored
time, never a missing value and never an arrival. Over the seeds of one setting, the
Kaplan-Meier estimate of the probability of no answer by t,

    S(t) = prod over answer times t_i <= t of (1 - d_i / n_i)

(d_i answers at t_i, n_i runs still without one just before it; a run censored at c leaves the count
after c), gives the median answer time as the first t with S(t) <= 1/2, and its 95 % interval as the
times at which the log(-log) Greenwood band of S crosses 1/2 (Kalbfleisch and Prentice; its upper
end infinite where the band's upper curve stays above 1/2 to the last answer: "not before" the runs'
end). Where half the runs or more are censored before any such t, the median is "not before" the
largest censoring time: reported as NaN with ``median_reached`` False.
"""
from __future__ import annotations

import math
from itertools import combinations
from typing import Sequence

import numpy as np

Z95 = 1.959963984540054


def kaplan_meier(times: Sequence[float], answered: Sequence[bool]) -> dict:
    """The Kaplan-Meier curve: the distinct answer times, S just after each, the runs at risk
    and the Greenwood sum of d / (n (n - d)) up to each."""
    t = np.asarray(times, float)
    a = np.asarray(answered, bool)
    if len(t) != len(a) or not len(t):
        raise ValueError("times and answered: two sequences of the same, non-zero length")
    if not np.all(np.isfinite(t)):
        raise ValueError("every run needs a time: its answer, or its last period if censored")
    out_t, out_s, out_n, out_g = [], [], [], []
    s, g = 1.0, 0.0
    for ti in np.unique(t[a]):
        n = int(np.sum(t >= ti))          # at risk: no answer, not censored, before ti
        d = int(np.sum((t == ti) & a))
        s *= 1.0 - d / n
        g += d / (n * (n - d)) if n > d else math.inf
        out_t.append(float(ti)), out_s.append(s), out_n.append(n), out_g.append(g)
    return {"time": np.array(out_t), "survival": np.array(out_s), "at_risk": np.array(out_n),
            "greenwood": np.array(out_g)}


def _crossing(curve_t, curve_s) -> float:
    below = np.flatnonzero(np.asarray(curve_s) <= 0.5 + 1e-12)
    return float(curve_t[below[0]]) if len(below) else float("nan")


def median_answer(times: Sequence[float], answered: Sequence[bool]) -> dict:
    """The Kaplan-Meier median answer time and its 95 % interval (module docstring), with the
    count of runs that answered and of those censored."""
    km = kaplan_meier(times, answered)
    a = np.asarray(answered, bool)
    median = _crossing(km["time"], km["survival"])
    lo = hi = float("nan")
    if len(km["time"]):
        s = np.clip(km["survival"], 1e-12, 1 - 1e-12)
        with np.errstate(divide="ignore", invalid="ignore"):
            se = np.sqrt(km["greenwood"]) / np.abs(np.log(s))
            loglog = np.log(-np.log(s))
            upper_s = np.exp(-np.exp(loglog - Z95 * se))     # the band's upper curve of S
            lower_s = np.exp(-np.exp(loglog + Z95 * se))
        upper_s = np.where(km["survival"] >= 1 - 1e-12, 1.0, upper_s)
        lower_s = np.where(km["survival"] <= 1e-12, 0.0, lower_s)
        lo = _crossing(km["time"], lower_s)
        hi = _crossing(km["time"], upper_s)
        if not np.isfinite(hi):
            hi = math.inf               # the band's upper end lies beyond the runs' last answer
    return {"median": median, "median_reached": bool(np.isfinite(median)),
            "median_low": lo, "median_high": hi, "answered": int(a.sum()),
            "censored": int((~a).sum()),
            "not_before": float(np.max(np.asarray(times, float)[~a])) if (~a).any()
            else float("nan")}


def logrank(times_a: Sequence[float], answered_a: Sequence[bool], times_b: Sequence[float],
            answered_b: Sequence[bool]) -> dict:
    """Do two settings' answer times differ? The log-rank test over their seeds, censored runs
    counted as "not before their last period": at each answer time the answers of setting A
    against those expected were both equally fast (hypergeometric), summed; chi-square with one
    degree of freedom. Returns the statistic, its two-sided p-value and which setting answered
    sooner than expected ("a", "b" or "neither")."""
    ta, tb = np.asarray(times_a, float), np.asarray(times_b, float)
    aa, ab = np.asarray(answered_a, bool), np.asarray(answered_b, bool)
    if not (len(ta) == len(aa) and len(tb) == len(ab)) or not len(ta) or not len(tb):
        raise ValueError("each setting: its times and answered flags, of the same length")
    t = np.concatenate([ta, tb])
    answered = np.concatenate([aa, ab])
    in_a = np.concatenate([np.ones(len(ta), bool), np.zeros(len(tb), bool)])
    observed = expected = variance = 0.0
    for ti in np.unique(t[answered]):
        at_risk = t >= ti
        n, n_a = int(at_risk.sum()), int((at_risk & in_a).sum())
        d = int(((t == ti) & answered).sum())
        d_a = int(((t == ti) & answered & in_a).sum())
        observed += d_a
        expected += d * n_a / n
        if n > 1:
            variance += d * (n_a / n) * (1 - n_a / n) * (n - d) / (n - 1)
    if variance <= 0:
        return {"chi2": 0.0, "p": 1.0, "sooner": "neither"}
    chi2 = (observed - expected) ** 2 / variance
    p = math.erfc(math.sqrt(chi2 / 2.0))          # chi-square, one degree of freedom
    sooner = "a" if observed > expected else "b" if observed < expected else "neither"
    return {"chi2": float(chi2), "p": float(p), "sooner": sooner}


def permutation_p(a: Sequence[float], b: Sequence[float]) -> dict:
    """Is ``a`` larger than ``b`` (for answers every run gave, such as a plateau's height)? The
    exact one-sided permutation test of the difference of means: the fraction of the ways of
    splitting the pooled values into groups of their sizes whose difference is at least the one
    observed. With three values a side its smallest p is 1/20 = 0.05. Returns the difference,
    p, and the number of splits."""

    x, y = np.asarray(a, float), np.asarray(b, float)
    if not len(x) or not len(y) or not (np.isfinite(x).all() and np.isfinite(y).all()):
        raise ValueError("each side: at least one finite value")
    pooled = np.concatenate([x, y])
    observed = x.mean() - y.mean()
    total = pooled.sum()
    splits = list(combinations(range(len(pooled)), len(x)))
    at_least = 0
    for idx in splits:
        s = pooled[list(idx)].sum()
        diff = s / len(x) - (total - s) / len(y)
        at_least += diff >= observed - 1e-12
    return {"difference": float(observed), "p": at_least / len(splits), "splits": len(splits)}

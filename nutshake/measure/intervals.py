"""An answer over its seeds with its uncertainty: the 95 % interval of a setting's answer time,
censored runs counted (nutshake.measure.survival), and the seeds a target interval needs.

Where every seed of a setting answered, the interval is Student's: mean +- t(0.975, n - 1)
sd / sqrt(n). Where some did not answer by their run's end (censored: "not before T_end"), the
mean is not defined and the interval is the Kaplan-Meier median's 95 % band
(:func:`nutshake.measure.survival.median_answer`), its half-width half the band's width (infinite
where the band is open above: the answer is not decided by these seeds). One seed decides
nothing (an infinite half-width).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from nutshake.measure.survival import Z95, median_answer

# Student's t, two-sided 95 %, for 1-30 degrees of freedom (beyond: the Cornish-Fisher series).
_T975 = (12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
         2.2010, 2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
         2.0796, 2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423)


def t975(df: int) -> float:
    """Student's t quantile at 0.975 for ``df`` degrees of freedom (at least 1)."""
    if df < 1:
        raise ValueError(f"t needs at least one degree of freedom, not {df}")
    if df <= len(_T975):
        return _T975[df - 1]
    z = Z95
    return z + (z ** 3 + z) / (4 * df) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * df ** 2)


def answer_interval(times: Sequence[float], answered: Sequence[bool]) -> dict:
    """A setting's answer over its seeds: n, how many answered, the estimate (the mean where all
    answered, else the Kaplan-Meier median), the 95 % interval and its half-width, and how it
    was made ("t", "kaplan-meier", or "none" for a single seed or no answer)."""
    t = np.asarray(times, float)
    a = np.asarray(answered, bool)
    n = len(t)
    out = {"n": n, "answered": int(a.sum()), "censored": int((~a).sum()),
           "estimate": math.nan, "low": math.nan, "high": math.nan,
           "half_width": math.inf, "method": "none"}
    if n == 0:
        return out
    if a.all():
        mean = float(t.mean())
        out["estimate"] = mean
        if n >= 2:
            half = t975(n - 1) * float(t.std(ddof=1)) / math.sqrt(n)
            out.update(low=mean - half, high=mean + half, half_width=half, method="t")
        return out
    km = median_answer(t, a)
    out.update(estimate=km["median"], low=km["median_low"], high=km["median_high"],
               method="kaplan-meier")
    if np.isfinite(km["median_low"]) and np.isfinite(km["median_high"]):
        out["half_width"] = 0.5 * (km["median_high"] - km["median_low"])
    return out


def target_met(interval: dict, target: float, unit: str = "periods") -> bool:
    """Whether an interval is as narrow as the target: its half-width at most ``target``
    periods, or at most ``target`` times the estimate (``unit`` "relative")."""
    half = interval["half_width"]
    if not np.isfinite(half):
        return False
    if unit == "relative":
        est = interval["estimate"]
        return bool(np.isfinite(est) and est > 0 and half <= target * est)
    return bool(half <= target)


def seeds_needed(sd: float, target_half_width: float, n_now: int, n_max: int) -> int:
    """The fewest seeds (at least ``n_now``, at most ``n_max``) whose t interval, at the spread
    ``sd`` measured, is no wider than ``target_half_width``; ``n_max`` where none is."""
    if not (np.isfinite(sd) and target_half_width > 0):
        return n_max
    for n in range(max(2, n_now), n_max + 1):
        if t975(n - 1) * sd / math.sqrt(n) <= target_half_width:
            return n
    return n_max

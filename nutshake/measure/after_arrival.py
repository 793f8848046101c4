"""What happens after the answer: the tracer's place about the free surface after its arrival,
and the bidisperse bed's separation after the crossing, followed over a window of periods.

The tracer (``tracer_after``), at the rest samples whose answer is known, from the arrival's own
sample (the first at the surface) to ``window`` periods after it:

- its depth: the free surface less the tracer's top, in d (> 0 below the surface);
- an *excursion*: consecutive samples deeper than ``sink_depth``; it closes at the next sample
  at the surface (top within ``analysis.surface_tolerance``), and lasts from its first sample
  below to that sample (or to the window's last sample, if still open);
- the verdict: ``stays`` (no excursion), ``sinks and rises again`` (every excursion closed by
  the window's end), ``leaves`` (the last excursion still open at the window's end).

A hop at the surface shallower than ``sink_depth`` (a period-2 bed lifts a small tracer and
drops it about 1.5 d below the surface every other period) is not an excursion; the fraction of
the window's samples at the surface (the arrival's own sample counted) says how much of it the
tracer spent there.

The bidisperse bed (``plateau``): the separation, the large family's centre of mass less the
small one's (d, at the rest samples), has reached its plateau at the first sample t0 after the
crossing from which its running mean over ``plateau_periods`` stays within
``plateau_tolerance`` (largest less smallest) for every window start from t0 to
t0 + ``plateau_periods`` (each window holding at least half its periods in samples); the
plateau's height is the mean over [t0, t0 + 2 ``plateau_periods``). On a monotone approach
this is the mean over the first window against the next; a swing up over one window and down
over the next never passes, one faster than a window is averaged.
"""
from __future__ import annotations

import math

import numpy as np

VERDICTS = ("stays", "sinks and rises again", "leaves")
"""The verdicts after the arrival, in the order of their definitions above."""


def _window(time_periods, arrival: float, window: float | None):
    t = np.asarray(time_periods, float)
    end = math.inf if window is None else arrival + window
    return (t >= arrival - 1e-9) & (t <= end + 1e-9)


def excursions(time_periods, depth, at_surface, *, sink_depth: float) -> list[dict]:
    """The excursions below ``sink_depth`` of a series of samples (already cut to a window):
    for each its start and end times (periods; the end is the first sample back at the surface,
    or the last sample when it stays open), its greatest depth (d) and whether it closed."""
    t = np.asarray(time_periods, float)
    depth = np.asarray(depth, float)
    at_surface = np.asarray(at_surface, bool)
    found, open_one = [], None
    for i in range(len(t)):
        if depth[i] > sink_depth:
            if open_one is None:
                open_one = {"start": float(t[i]), "depth": float(depth[i])}
            open_one["depth"] = max(open_one["depth"], float(depth[i]))
        elif open_one is not None and at_surface[i]:
            found.append({**open_one, "end": float(t[i]), "closed": True})
            open_one = None
    if open_one is not None:
        found.append({**open_one, "end": float(t[-1]), "closed": False})
    return found


def tracer_after(time_periods, depth, at_surface, *, arrival: float, window: float | None,
                 sink_depth: float, last_period: float) -> dict:
    """The verdict after the arrival (module docstring) over ``window`` periods (None: every
    sample after the arrival), with its figures. ``last_period``: the run's last period, to
    say how much of the window was followed."""
    if not np.isfinite(arrival):
        return {"after_verdict": "not arrived", "after_periods_followed": float("nan"),
                "after_window_covered": False, "after_fraction_at_surface": float("nan"),
                "after_excursions": 0, "after_max_depth": float("nan"),
                "after_periods_below": float("nan")}
    keep = _window(time_periods, arrival, window)
    t = np.asarray(time_periods, float)[keep]
    d = np.asarray(depth, float)[keep]
    a = np.asarray(at_surface, bool)[keep]
    trips = excursions(t, d, a, sink_depth=sink_depth)
    verdict = (VERDICTS[0] if not trips else VERDICTS[2] if not trips[-1]["closed"]
               else VERDICTS[1])
    followed = min(last_period, math.inf if window is None else arrival + window) - arrival
    return {"after_verdict": verdict, "after_periods_followed": float(followed),
            "after_window_covered": bool(window is None or last_period >= arrival + window - 1),
            "after_fraction_at_surface": float(a.mean()) if len(a) else float("nan"),
            "after_excursions": len(trips),
            "after_max_depth": float(np.nanmax(d)) if len(d) else float("nan"),
            "after_periods_below": float(sum(x["end"] - x["start"] for x in trips))}


def plateau(time_periods, separation, *, crossing: float, plateau_periods: float,
            tolerance: float) -> dict:
    """The separation's plateau after the crossing (module docstring): its time (periods) and
    height (d), NaN where none is found in the samples given."""
    t = np.asarray(time_periods, float)
    s = np.asarray(separation, float)
    none = {"plateau_reached": False, "plateau_time_periods": float("nan"),
            "plateau_separation": float("nan")}
    if not np.isfinite(crossing) or not len(t):
        return none
    need = max(1, math.ceil(plateau_periods / 2))

    def running_mean(start: float) -> float | None:
        inside = (t >= start - 1e-9) & (t < start + plateau_periods - 1e-9)
        return float(s[inside].mean()) if inside.sum() >= need else None

    for i in np.flatnonzero(t >= crossing - 1e-9):
        t0 = t[i]
        if t[-1] < t0 + 2 * plateau_periods - 1 - 1e-9:
            break                       # the last window runs past the last sample
        starts = t[(t >= t0 - 1e-9) & (t <= t0 + plateau_periods + 1e-9)]
        means = [m for m in (running_mean(x) for x in starts) if m is not None]
        if len(means) >= 2 and max(means) - min(means) <= tolerance:
            span = (t >= t0 - 1e-9) & (t < t0 + 2 * plateau_periods - 1e-9)
            return {"plateau_reached": True, "plateau_time_periods": float(t0),
                    "plateau_separation": float(s[span].mean())}
    return none


def arrival_stop_period(arrival: float, window: float) -> int:
    """The period at whose end a run followed ``window`` periods after an arrival at
    ``arrival`` (periods) may stop: the early stop's test and the plan's count."""
    return int(math.ceil(arrival - 1e-9) + math.ceil(window - 1e-9))

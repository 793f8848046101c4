"""The bed's state: how it flies, period by period, and which cycle its flights settle into.

A shaken bed behaves much like a completely inelastic ball on the floor: it leaves the floor
when the floor decelerates faster than g, flies and lands. As Gamma rises its flights lengthen
until they no longer repeat every period: they alternate (period-2), repeat every third period
(period-3), or never repeat. Two runs in different states are two dynamics, so every run's
state is measured beside its answer (docs/physics.md, "The bed's state").

Per period k (the outputs with time in ((k-1) T, k T], as the rest samples), from the series:

* ``airborne_fraction``: the time within the period during which no grain touches the floor
  (the lowest grain centre more than ``TOUCH_SLACK`` above its lowest height within
  ``TOUCH_REACH`` periods either side: :func:`lift`), over T. Take-off and landing times are
  interpolated linearly between the two outputs around each crossing of that height;
* ``takeoff_phase``, ``landing_phase``: the floor's phase, as a fraction of a period in the
  floor law's own argument ``(omega t + cos_phase) / 2 pi mod 1`` (0: the floor at its
  highest, for the cosine law of phase 0), of the first take-off in the period and of the
  landing that ends that flight (NaN when no flight starts in the period);
* ``peak_height``: the largest height of the bed's centre of mass above the floor, less its
  settled height (d; a bidisperse bed's: both families', mass-weighted);
* ``splash``: the largest height of the highest grain centre above the free surface carried
  with the bed, ``(z_highest - z_cm) - (surface - z_cm at rest)`` (d): a grain thrown above
  the bed it left.

The class of a period compares the peak heights at lags p = 1 ... ``MAX_CYCLE``: a window of
``analysis.state_window`` periods is *period-p* when the mean of ``|h_j - h_(j+p)|`` over the window
is within ``max(analysis.state_tolerance, analysis.state_relative_tolerance * mean h)`` or within
``CONTRAST`` (1/4) of its smallest value at the shorter lags, and no smaller p is; a period takes
the smallest p of every window that contains it. Classes: ``no flight`` (no output of the window off
the floor), ``period-1`` (it lands every period, each flight alike), ``period-2``, ``period-3``,
``longer`` (p = 4 ... MAX_CYCLE, the run's ``state_cycle``) and ``irregular``.

Per run, after the first ``analysis.state_transient`` periods: the fraction of periods in each
class, the dominant state (the most frequent class), and every switch between classes that hold
``MIN_SEGMENT`` periods or more.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import pandas as pd

from nutshake.measure.sampling import TOUCH_SLACK, period_index

MAX_CYCLE = 6          # the longest cycle named (with the default 12-period window: 2 cycles)
CONTRAST = 0.25        # a lag whose peaks differ 4 times less than at every shorter lag repeats
TOUCH_REACH = 2.0      # periods either side in which the bed's lowest grain is sought on the floor
MIN_SEGMENT = 3        # periods a class must hold for a change to it to count as a switch
CLASSES = ("no flight", "period-1", "period-2", "period-3", "longer", "irregular")
STATE_COLUMNS = ("state", "state_cycle", "state_periods", "state_switches",
                 "state_switch_count",
                 *(f"fraction_{c.replace(' ', '_').replace('-', '')}" for c in CLASSES),
                 "airborne_fraction_mean", "peak_height_mean", "peak_height_max",
                 "splash_mean", "splash_max", "takeoff_phase_mean")
"""The columns :func:`run_state` adds to a run's result row."""


def class_name(cycle: int) -> str:
    """The class of a window repeating every ``cycle`` periods (0: no flight, -1: none)."""
    if cycle == 0:
        return CLASSES[0]
    if cycle < 0:
        return CLASSES[-1]
    return f"period-{cycle}" if cycle <= 3 else CLASSES[4]


def _crossing(t0: float, g0: float, t1: float, g1: float, level: float) -> float:
    """The time between two outputs at which a linearly interpolated gap crosses ``level``."""
    if g1 == g0:
        return t1
    return t0 + (level - g0) * (t1 - t0) / (g1 - g0)


def flights(time: np.ndarray, gap: np.ndarray, level: float) -> list[tuple[float, float]]:
    """The bed's flights: (take-off, landing) times of each stretch of outputs with ``gap``
    (the lowest grain's height less the touch radius) above ``level``. A flight still going at
    the last output lands at NaN; a series that starts in flight starts its first flight at
    the first output."""
    time, gap = np.asarray(time, float), np.asarray(gap, float)
    up = gap > level
    out, start = [], None
    for i in range(len(time)):
        if up[i] and start is None:
            start = time[0] if i == 0 else _crossing(time[i - 1], gap[i - 1], time[i], gap[i],
                                                      level)
        elif not up[i] and start is not None:
            out.append((start, _crossing(time[i - 1], gap[i - 1], time[i], gap[i], level)))
            start = None
    if start is not None:
        out.append((start, math.nan))
    return out


def _phase(t: float, omega: float, cos_phase: float) -> float:
    return float(((omega * t + cos_phase) / (2.0 * math.pi)) % 1.0) if math.isfinite(t) \
        else math.nan


def cycle_of(heights: np.ndarray, *, tolerance: float, relative: float,
             max_cycle: int = MAX_CYCLE) -> int:
    """The smallest p in 1 ... max_cycle at which the window's peak heights repeat, or -1: the
    mean of |h_j - h_(j+p)| within max(tolerance, relative * mean h), or within
    :data:`CONTRAST` times its smallest value at the shorter lags (a cycle whose noise is
    larger than the bound but much smaller than its swing)."""
    h = np.asarray(heights, float)
    bound = max(tolerance, relative * float(np.mean(np.abs(h)))) if len(h) else tolerance
    smallest = math.inf         # the smallest mean difference at the shorter lags
    for p in range(1, max_cycle + 1):
        if len(h) <= p:
            break
        diff = float(np.mean(np.abs(h[p:] - h[:-p])))
        if diff <= bound or (p > 1 and diff <= CONTRAST * smallest):
            return p
        smallest = min(smallest, diff)
    return -1


def classify(heights, airborne, *, window: int, tolerance: float, relative: float,
             max_cycle: int = MAX_CYCLE) -> np.ndarray:
    """The class of each period (:data:`CLASSES`); see :func:`cycles`."""
    return np.array([class_name(int(c)) for c in cycles(
        heights, airborne, window=window, tolerance=tolerance, relative=relative,
        max_cycle=max_cycle)], dtype=object)


def cycles(heights, airborne, *, window: int, tolerance: float, relative: float,
           max_cycle: int = MAX_CYCLE) -> np.ndarray:
    """The cycle of each period (1 ... max_cycle; 0 no flight, -1 none) from its peak heights
    and airborne fractions: the smallest cycle of every window of ``window`` periods that
    contains it (the whole series when it is shorter); no flight where a window has no time
    off the floor."""
    h = np.asarray(heights, float)
    air = np.asarray(airborne, float)
    n = len(h)
    if n == 0:
        return np.array([], dtype=object)
    w = min(window, n)
    best = np.full(n, -1)
    for start in range(0, n - w + 1):
        sl = slice(start, start + w)
        cycle = 0 if not np.any(air[sl] > 0) else cycle_of(
            h[sl], tolerance=tolerance, relative=relative, max_cycle=max_cycle)
        key = max_cycle + 1 if cycle < 0 else cycle
        for j in range(start, start + w):
            old = max_cycle + 1 if best[j] < 0 else best[j]
            if key < old:
                best[j] = cycle
    return best


def lift(time: np.ndarray, lowest: np.ndarray, period: float) -> np.ndarray:
    """How far the bed's lowest grain centre is above the height at which it touches the
    floor: ``lowest`` (its height above the floor at each output) less its smallest value
    within ``TOUCH_REACH`` periods either side. The touching height is a small grain's radius,
    or a large grain's where the large family covers the floor (a bidisperse bed before it
    segregates); the local minimum follows it as the floor's cover changes."""
    time, lowest = np.asarray(time, float), np.asarray(lowest, float)
    if len(time) < 2:
        return np.zeros_like(lowest)
    reach = max(1, int(round(TOUCH_REACH * period / float(np.median(np.diff(time))))))
    ref = pd.Series(lowest).rolling(2 * reach + 1, center=True, min_periods=1).min()
    return lowest - ref.to_numpy()


def bed_centre(series: Mapping, scene: Mapping, bed: Mapping) -> tuple[np.ndarray, float]:
    """The whole bed's centre of mass at each output (the series' frame) and at rest (from the
    floor, bed.json): the bed's in a tracer scene, the mass-weighted mean of the two families'
    in a bidisperse one (the small family's alone sinks as the large one rises)."""
    small = np.asarray(series["bed_zcm"], float)
    if scene["scene"] != "bidisperse":
        return small, float(bed["bed_zcm"])
    def mean_mass(family):
        return sum(c["number_fraction"] * c["mass"] for c in scene[family]["classes"])
    m_small, m_large = bed["n_bed"] * mean_mass("bed"), bed["n_large"] * mean_mass("large")
    w = m_large / (m_small + m_large)
    large = np.asarray(series["large_zcm"], float)
    return (1 - w) * small + w * large, (1 - w) * bed["bed_zcm"] + w * bed["large_zcm"]


def period_table(series: Mapping, scene: Mapping, bed: Mapping) -> pd.DataFrame:
    """The bed's flight, period by period: one row per period (module docstring), with its
    class in ``state``."""
    vib, ana = scene["vibration"], scene["analysis"]
    t = np.asarray(series["time"], float)
    wall = np.asarray(series["wall_z"], float)
    cm, cm_rest = bed_centre(series, scene, bed)
    cm = cm - wall
    period = vib["period"]
    gap = lift(t, np.asarray(series["z_lowest"], float) - wall, period)
    k = period_index(t / period)
    trips = flights(t, gap, TOUCH_SLACK)
    surface_above_cm = bed["surface_height"] - cm_rest
    high = (np.asarray(series["z_highest"], float) - wall - cm - surface_above_cm
            if "z_highest" in series else np.full(len(t), np.nan))
    rows = []
    for p in (range(1, int(k.max()) + 1) if len(k) else []):
        sel = k == p
        if not sel.any():
            continue
        lo, hi = (p - 1) * period, p * period
        end_of_series = t[-1]
        air = 0.0
        first = None
        for take, land in trips:
            land_c = end_of_series if not math.isfinite(land) else land
            air += max(0.0, min(land_c, hi) - max(take, lo))
            if first is None and lo < take <= hi:
                first = (take, land)
        span = min(hi, end_of_series) - lo if p == k.max() else period
        rows.append({
            "period": p,
            "airborne_fraction": air / period if span > 0 else math.nan,
            "takeoff_phase": _phase(first[0], vib["omega"], vib["cos_phase"]) if first
            else math.nan,
            "landing_phase": _phase(first[1], vib["omega"], vib["cos_phase"]) if first
            else math.nan,
            "peak_height": float(cm[sel].max() - cm_rest),
            "splash": float(np.nanmax(high[sel])) if np.isfinite(high[sel]).any()
            else math.nan,
        })
    table = pd.DataFrame(rows, columns=["period", "airborne_fraction", "takeoff_phase",
                                        "landing_phase", "peak_height", "splash"])
    table["cycle"] = cycles(table["peak_height"], table["airborne_fraction"],
                            window=int(ana["state_window"]),
                            tolerance=float(ana["state_tolerance"]),
                            relative=float(ana["state_relative_tolerance"]))
    table["state"] = [class_name(int(c)) for c in table["cycle"]]
    return table


def segments(classes) -> list[tuple[int, str, int]]:
    """Runs of equal classes as (first index, class, length), each run shorter than
    :data:`MIN_SEGMENT` merged into its longer neighbour (the earlier one on a tie) until
    every run holds MIN_SEGMENT periods or there is one run."""
    runs: list[list] = []
    for i, c in enumerate(classes):
        if runs and runs[-1][1] == c:
            runs[-1][2] += 1
        else:
            runs.append([i, c, 1])
    while len(runs) > 1:
        short = [i for i, r in enumerate(runs) if r[2] < MIN_SEGMENT]
        if not short:
            break
        i = min(short, key=lambda j: (runs[j][2], j))
        left = runs[i - 1][2] if i > 0 else -1
        right = runs[i + 1][2] if i + 1 < len(runs) else -1
        into = i - 1 if left >= right else i + 1
        if into < i:
            runs[into][2] += runs[i][2]
        else:
            runs[into] = [runs[i][0], runs[into][1], runs[into][2] + runs[i][2]]
        del runs[i]
        j = 0
        while j + 1 < len(runs):          # neighbours of one class become one run
            if runs[j][1] == runs[j + 1][1]:
                runs[j][2] += runs.pop(j + 1)[2]
            else:
                j += 1
    return [(int(a), str(b), int(c)) for a, b, c in runs]


def _column(name: str) -> str:
    return f"fraction_{name.replace(' ', '_').replace('-', '')}"


def run_state(table: pd.DataFrame, transient: int) -> dict:
    """A run's state from its :func:`period_table`: the columns :data:`STATE_COLUMNS`, over the
    periods after the first ``transient``. ``state_switches`` lists each switch as
    "A -> B at period k"."""
    after = table[table["period"] > transient]
    out: dict = {"state_periods": int(len(after))}
    if after.empty:
        out.update(state="unknown", state_switches="", state_switch_count=0,
                   **{_column(c): math.nan for c in CLASSES},
                   **{c: math.nan for c in STATE_COLUMNS[5 + len(CLASSES):]}, state_cycle=-1)
        return out
    classes = list(after["state"])
    counts = {c: classes.count(c) for c in CLASSES}
    dominant = max(CLASSES, key=lambda c: (counts[c], -CLASSES.index(c)))
    segs = segments(classes)
    periods = list(after["period"])
    switches = [f"{segs[i - 1][1]} -> {segs[i][1]} at period {periods[segs[i][0]]}"
                for i in range(1, len(segs))]
    # The dominant class's cycle length (4-6 for 'longer'): its most frequent period count.
    ofdom = after.loc[after["state"] == dominant, "cycle"] if "cycle" in after else []
    cycle = int(pd.Series(ofdom).mode().iloc[0]) if len(ofdom) else -1
    out.update(state=dominant, state_cycle=cycle, state_switches="; ".join(switches),
               state_switch_count=len(switches),
               **{_column(c): counts[c] / len(classes) for c in CLASSES},
               airborne_fraction_mean=float(after["airborne_fraction"].mean()),
               peak_height_mean=float(after["peak_height"].mean()),
               peak_height_max=float(after["peak_height"].max()),
               splash_mean=float(after["splash"].mean()),
               splash_max=float(after["splash"].max()),
               takeoff_phase_mean=_circular_mean(after["takeoff_phase"]))
    return out


def _circular_mean(phases) -> float:
    """The mean of phases given as fractions of a period (NaN when there is none)."""
    p = np.asarray(phases, float)
    p = p[np.isfinite(p)]
    if not len(p):
        return math.nan
    angle = math.atan2(np.sin(2 * math.pi * p).mean(), np.cos(2 * math.pi * p).mean())
    return float((angle / (2 * math.pi)) % 1.0)


def of_run(series: Mapping, scene: Mapping, bed: Mapping) -> tuple[pd.DataFrame, dict]:
    """The per-period table and the run's state columns of one shaken run."""
    table = period_table(series, scene, bed)
    return table, run_state(table, int(scene["analysis"]["state_transient"]))

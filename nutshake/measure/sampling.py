"""When and against what the rise is measured: rest samples and the bed's free surface.

This module is the one home of the segregation test. The analysis of a finished run
(:mod:`nutshake.measure.analysis`) and the early-stop check that the shake deck runs once a period
(:mod:`nutshake.measure.early_stop`) both call :func:`tracer_samples` / :func:`family_samples`;
there is no second version in the decks. It needs numpy only (it runs inside the engine, once a
period).

Rest samples
    A shaken bed is compared with its settled self only when it rests on the floor. An output
    is at rest when all of these hold, and each period's *rest sample* (the outputs with time
    in ((k-1) T, k T]) is its output at rest at which the bed's centre of mass is lowest above
    the floor:

    * the bed moves with the floor: its centre-of-mass vertical velocity (the series'
      ``bed_vz``) differs from the floor's by at most ``rest_velocity`` times A omega (a series
      written before ``bed_vz`` existed is not tested for it: :func:`bed_relative_vz`);
    * a grain touches the floor (the lowest grain centre within the largest grain radius plus
      ``TOUCH_SLACK`` of it);
    * the centre of mass is at most ``rest_dilation`` (d) above its settled height: a bed
      dilated that much lifts its free surface by about twice as much, the surface tolerance.

    A period in which the bed never rests (period doubling at Gamma ~ 5, chaotic flights at
    Gamma ~ 9) gives no sample, instead of a sample of a bed in flight; :func:`rest_samples`
    says which condition its lowest output failed. (The lowest centre of mass alone is no rest:
    it is reached at the impact, while the bed still compacts, moving down relative to the
    floor at up to 0.5 A omega at Gamma 3; it rests a few outputs later.)

The tracer at a rest sample
    The bed resting does not make the tracer rest: a heavy tracer thrown up from the surface
    flies on while the bed has landed. At a rest sample the tracer is *known* when it moves
    with the bed (its vertical velocity within ``rest_velocity`` A omega of the bed's, or of
    the floor's in a series without ``bed_vz``) or its
    bottom is no higher than the free surface plus ``surface_tolerance``; otherwise it is in
    flight and the sample is *unknown* for it: neither at the surface nor below, and left out
    of the streak of the early stop, the stay fraction and the stall test
    (:func:`known_samples`).

Free surface
    The height at which the horizontally averaged solid fraction of the bed,
    phi(z) = sum_i pi (r_i^2 - (z - z_i)^2)_+ / (area free of the tracer at z), falls to half
    its settled bulk value, scanning down from the top: the highest z with phi(z) >= phi_ref/2.
    Grains in flight above the bed are too sparse to reach half the bulk fraction, so they do
    not move it (the highest grain top, or a percentile of the tops, is moved by them). The
    tracer is left out of the bed and out of the area, so a tracer poking out of the surface
    neither raises nor lowers it. The engine writes the heights and radii of the grains in the
    bed's upper layers at every output (``surface.dump``: grains whose centre lies above the
    bed's centre of mass plus ``surface_window_offset``); the profile is exact above the
    window's bottom plus the largest radius, and a crossing below that is reported as NaN.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from nutshake.derive.grains import cross_section
from nutshake.derive.vibration import floor_velocity as floor_law_velocity

TOUCH_SLACK = 0.05      # d: a grain whose centre is within r_max + this of the floor touches it
PROFILE_STEP = 0.02     # d: grid of the solid-fraction profile


# --- the free surface ------------------------------------------------------------------------

def solid_fraction_profile(heights: np.ndarray, radii: np.ndarray, area: float,
                           zs: np.ndarray, exclude: tuple[float, float] | None = None
                           ) -> np.ndarray:
    """Horizontally averaged solid fraction of the spheres at the heights ``zs``.

    ``area`` is the container's cross-section; ``exclude`` = (height, radius) of a sphere (the
    tracer) whose cut is taken off the area, so that the fraction is that of the bed around it.
    """
    heights = np.asarray(heights, dtype=float)
    radii = np.asarray(radii, dtype=float)
    zs = np.asarray(zs, dtype=float)
    out = np.zeros(zs.shape)
    for start in range(0, len(zs), 256):
        z = zs[start:start + 256, None]
        cut2 = radii[None, :] ** 2 - (z - heights[None, :]) ** 2
        out[start:start + 256] = math.pi * np.where(cut2 > 0.0, cut2, 0.0).sum(axis=1)
    free = np.full(zs.shape, float(area))
    if exclude is not None:
        ez, er = exclude
        cut2 = er ** 2 - (zs - ez) ** 2
        free -= math.pi * np.where(cut2 > 0.0, cut2, 0.0)
    return out / np.maximum(free, 1e-12 * area)


def surface_height(heights: np.ndarray, radii: np.ndarray, area: float, phi_ref: float,
                   exclude: tuple[float, float] | None = None,
                   valid_from: float | None = None) -> float:
    """The free surface: the highest height at which the solid-fraction profile is at least
    half ``phi_ref``, interpolated between grid points. NaN when no layer is that dense, or when
    the crossing lies below ``valid_from`` (where the profile is no longer complete)."""
    heights = np.asarray(heights, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if len(heights) == 0:
        return float("nan")
    top = float((heights + radii).max())
    bottom = float((heights - radii).min()) if valid_from is None else float(valid_from)
    if top <= bottom:
        return float("nan")
    zs = np.arange(top, bottom - PROFILE_STEP, -PROFILE_STEP)
    phi = solid_fraction_profile(heights, radii, area, zs, exclude)
    half = 0.5 * phi_ref
    dense = np.flatnonzero(phi >= half)
    if len(dense) == 0:
        return float("nan")
    j = int(dense[0])          # the first layer from the top that is dense enough
    if j == 0:
        return float(zs[0])
    z_lo, z_hi, p_lo, p_hi = zs[j], zs[j - 1], phi[j], phi[j - 1]
    z = z_lo + (z_hi - z_lo) * (p_lo - half) / (p_lo - p_hi) if p_lo != p_hi else z_lo
    if valid_from is not None and z < valid_from:
        return float("nan")
    return float(z)


def settled_reference(heights: np.ndarray, radii: np.ndarray, area: float, cell_height: float,
                      exclude: tuple[float, float] | None = None) -> dict:
    """The settled bed's bulk solid fraction (median of the profile between one diameter above
    the floor and two below the surface estimate ``cell_height``) and its free surface by the
    same rule as the shaken bed's."""
    lo, hi = 1.0, cell_height - 2.0
    if hi - lo < 1.0:
        lo, hi = 0.25 * cell_height, 0.75 * cell_height
    zs = np.arange(lo, hi, PROFILE_STEP)
    phi_ref = float(np.median(solid_fraction_profile(heights, radii, area, zs, exclude)))
    return {"solid_fraction_reference": phi_ref,
            "surface_height": surface_height(heights, radii, area, phi_ref, exclude)}


def surface_window_offset(bed: Mapping, window: float) -> float:
    """Where the upper-layer record starts, relative to the bed's centre of mass: ``window`` d
    below the settled surface, carried along with the centre of mass."""
    return float(bed["surface_height"] - bed["bed_zcm"] - window)


# --- rest samples ----------------------------------------------------------------------------

def period_index(cycles: np.ndarray) -> np.ndarray:
    """Period k = 1, 2, ... of each output: the outputs with time in ((k-1) T, k T]."""
    return np.ceil(np.asarray(cycles, dtype=float) - 1e-6).astype(int)


REST_REASONS = ("rest", "moving relative to the floor", "no grain on the floor", "dilated")
"""Why a period's candidate output is or is not a rest sample (the first failed condition)."""


def rest_samples(cycles: np.ndarray, cm_height: np.ndarray, lowest_height: np.ndarray, *,
                 cm_rest: float, r_max: float, dilation: float,
                 relative_vz: np.ndarray | None = None,
                 velocity_tolerance: float | None = None) -> dict:
    """Per period, the output at which the bed rests on the floor lowest, or none.

    ``relative_vz`` is the bed's centre-of-mass vertical velocity less the floor's at each
    output and ``velocity_tolerance`` its bound (both in the same units; None: not tested).
    Returns ``index`` (output index of each rest sample), ``period`` (its period), ``periods``
    (every period seen, with ``rests`` telling which gave a sample and ``reason`` why not, one
    of :data:`REST_REASONS`) and ``candidate`` (each period's candidate output)."""
    k = period_index(cycles)
    cm_height = np.asarray(cm_height, dtype=float)
    lowest_height = np.asarray(lowest_height, dtype=float)
    rel = None if relative_vz is None else np.asarray(relative_vz, dtype=float)
    index, period, seen, rests, reason, candidate = [], [], [], [], [], []
    if len(k) == 0:
        return {"index": np.array([], int), "period": np.array([], int),
                "periods": np.array([], int), "rests": np.array([], bool),
                "reason": np.array([], str), "candidate": np.array([], int)}
    moving = (np.zeros(len(k), bool) if rel is None or velocity_tolerance is None
              else ~(np.abs(rel) <= velocity_tolerance))
    off_floor = ~(lowest_height <= r_max + TOUCH_SLACK)
    dilated = ~(cm_height <= cm_rest + dilation)
    at_rest = ~(moving | off_floor | dilated)
    bounds = np.flatnonzero(np.diff(k)) + 1
    for block in np.split(np.arange(len(k)), bounds):
        # The period's output at which the bed rests lowest; if none rests, its lowest output
        # says why (the first condition it fails).
        resting = block[at_rest[block]]
        j = int((resting if len(resting) else block)[np.argmin(
            cm_height[resting if len(resting) else block])])
        why = (REST_REASONS[0] if at_rest[j] else REST_REASONS[1] if moving[j]
               else REST_REASONS[2] if off_floor[j] else REST_REASONS[3])
        ok = why == REST_REASONS[0]
        seen.append(int(k[j]))
        rests.append(ok)
        reason.append(why)
        candidate.append(j)
        if ok:
            index.append(j)
            period.append(int(k[j]))
    return {"index": np.array(index, int), "period": np.array(period, int),
            "periods": np.array(seen, int), "rests": np.array(rests, bool),
            "reason": np.array(reason, str), "candidate": np.array(candidate, int)}


def first_streak(flags: np.ndarray, length: int) -> int | None:
    """Index of the sample that completes the first run of ``length`` true flags, or None."""
    run = 0
    for i, f in enumerate(np.asarray(flags, bool)):
        run = run + 1 if f else 0
        if run >= length:
            return i
    return None


# --- the samples of a run ----------------------------------------------------------------------

def _heights(series: Mapping, name: str) -> np.ndarray:
    return np.asarray(series[name], float) - np.asarray(series["wall_z"], float)


def series_floor_velocity(series: Mapping, scene: Mapping) -> np.ndarray:
    """The floor's vertical velocity at each output (the floor law's derivative)."""
    return floor_law_velocity(scene["vibration"], np.asarray(series["time"], float))


def bed_relative_vz(series: Mapping, scene: Mapping) -> tuple[np.ndarray | None, bool]:
    """The bed's centre-of-mass vertical velocity relative to the floor at each output, from
    the series' ``bed_vz``, and True; (None, False) for a series written before ``bed_vz``
    existed. Such a series is not given an estimate: differences of the centre of mass over
    outputs T/8 apart read 0.1 A omega for a bed at rest at Gamma 3 (the full-size runs of
    docs/study/fullsize-thesis-fast), too coarse to tell rest from landing."""
    if "bed_vz" in series:
        return np.asarray(series["bed_vz"], float) - series_floor_velocity(series, scene), True
    return None, False


def velocity_tolerance(scene: Mapping) -> float:
    """The rest test's velocity bound: ``analysis.rest_velocity`` times A omega."""
    v = scene["vibration"]
    return float(scene["analysis"]["rest_velocity"] * v["amplitude"] * v["omega"])


def _rest(series: Mapping, scene: Mapping, cm_column: str, cm_rest: float,
          r_max: float) -> dict:
    cycles = np.asarray(series["time"], float) / scene["vibration"]["period"]
    rel, _ = bed_relative_vz(series, scene)
    return rest_samples(cycles, _heights(series, cm_column), _heights(series, "z_lowest"),
                        cm_rest=cm_rest, r_max=r_max,
                        dilation=scene["analysis"]["rest_dilation"], relative_vz=rel,
                        velocity_tolerance=velocity_tolerance(scene))


def tracer_known(tracer_vz, bed_vz, tracer_bottom, surface, *, velocity_tol: float,
                 surface_tol: float) -> np.ndarray:
    """At rest samples, whether the tracer's place is known: it moves with the bed (vertical
    velocities within ``velocity_tol``) or its bottom is no higher than the free surface plus
    ``surface_tol``. A tracer that fails both is in flight above a resting bed."""
    moving_with = np.abs(np.asarray(tracer_vz, float) - np.asarray(bed_vz, float)) <= velocity_tol
    surface = np.asarray(surface, float)
    not_above = np.isfinite(surface) & (np.asarray(tracer_bottom, float) <= surface + surface_tol)
    return moving_with | not_above


def tracer_samples(series: Mapping, surfaces: Mapping[int, float], scene: Mapping,
                   bed: Mapping) -> dict:
    """The tracer at the rest samples: time, height of its centre and top, the free surface
    there (``surfaces``: output step -> surface height from the upper-layer record), whether its
    place is known (``known``: not in flight above the resting bed, :func:`tracer_known`),
    whether, known, its top is within ``surface_tolerance`` of the surface (``at_surface``), and
    whether, known, its centre is at or above the fixed ``rise_height`` (the rest-sample
    fixed-height rule)."""
    ana = scene["analysis"]
    r_max = max(scene["bed"]["max_diameter"] / 2.0, 0.0)
    rest = _rest(series, scene, "bed_zcm", bed["bed_zcm"], r_max)
    idx = rest["index"]
    dt = scene["shake"]["timestep"]
    t = np.asarray(series["time"], float)[idx]
    steps = np.rint(t / dt).astype(int)
    z = _heights(series, "z")[idx]
    radius = scene["tracer"]["radius"]
    top = z + radius
    surface = np.array([surfaces.get(int(s), np.nan) for s in steps], float)
    floor_vz = series_floor_velocity(series, scene)
    rel, measured = bed_relative_vz(series, scene)
    bed_vz = (np.asarray(series["bed_vz"], float) if measured else floor_vz)[idx]
    known = tracer_known(np.asarray(series["vz"], float)[idx], bed_vz, z - radius, surface,
                         velocity_tol=velocity_tolerance(scene),
                         surface_tol=ana["surface_tolerance"])
    rise_height = ana.get("rise_height")
    return {"index": idx, "period": rest["period"], "step": steps, "time": t,
            "time_periods": t / scene["vibration"]["period"], "z": z, "tracer_top": top,
            "surface_height": surface, "known": known,
            "at_surface": known & np.isfinite(surface)
            & (top >= surface - ana["surface_tolerance"]),
            "above_rise_height": known & (z >= rise_height) if rise_height is not None
            else np.zeros(len(z), bool),
            "periods_seen": rest["periods"], "rests": rest["rests"],
            "rest_reason": rest["reason"], "bed_vz_measured": measured}


def family_samples(series: Mapping, scene: Mapping, bed: Mapping) -> dict:
    """The two families at the rest samples of a bidisperse bed (rest judged on the small
    family's centre of mass; the lowest grain may be a large one)."""
    r_max = max(scene["bed"]["max_diameter"], max(c["diameter"] for c in
                                                  scene["large"]["classes"])) / 2.0
    rest = _rest(series, scene, "bed_zcm", bed["bed_zcm"], r_max)
    idx = rest["index"]
    t = np.asarray(series["time"], float)[idx]
    small = _heights(series, "bed_zcm")[idx]
    large = _heights(series, "large_zcm")[idx]
    return {"index": idx, "period": rest["period"], "time": t,
            "time_periods": t / scene["vibration"]["period"], "small_zcm": small,
            "large_zcm": large, "crossed": large > small, "known": np.ones(len(idx), bool),
            "periods_seen": rest["periods"], "rests": rest["rests"],
            "rest_reason": rest["reason"],
            "bed_vz_measured": bed_relative_vz(series, scene)[1]}


def known_samples(samples: Mapping) -> dict:
    """The rest samples at which the answer is known (a tracer not in flight; every sample of
    a bidisperse bed): what the streak, the stay fraction and the stall test count. Per-sample
    arrays are filtered; the per-period ones are kept."""
    known = np.asarray(samples.get("known", np.ones(len(samples["time_periods"]), bool)), bool)
    n = len(known)
    out = {}
    for key, value in samples.items():
        if key in ("periods_seen", "rests", "rest_reason") or np.ndim(value) == 0:
            out[key] = value
        else:
            arr = np.asarray(value)
            out[key] = arr[known] if len(arr) == n else arr
    return out


def stall(time_periods, progress, target: float, arrived: bool, periods_seen: float,
          scene: Mapping) -> dict | None:
    """The stall test of the early stop (``run.stall_stop_periods``): has a run that has not
    arrived stopped getting anywhere?

    ``progress`` is what must reach ``target`` at the rest samples (the tracer's top, against the
    free surface less the tolerance; the large family's centre of mass, against the small one's of
    the last samples), at ``time_periods``. Over the last ``stall_periods`` periods its rate is the
    least-squares slope; the run is stalled when, even at ``stall_margin`` times that rate for every
    period left, it would not reach the target. A run that ever arrived (a tracer riding the
    convection rolls back down) is never stalled. None when the test does not
    apply (not configured, or too few periods or samples yet)."""
    early = scene["shake"].get("early_stop") or {}
    window = early.get("stall_periods")
    if not window or arrived or periods_seen < window:
        return None
    t = np.asarray(time_periods, float)
    p = np.asarray(progress, float)
    inside = (t > periods_seen - window) & np.isfinite(p)
    if inside.sum() < max(4, window // 4):
        return None
    tw, pw = t[inside], p[inside]
    rate = float(np.polyfit(tw - tw.mean(), pw, 1)[0])
    left = float(target - pw[-max(1, len(pw) // 8):].mean())
    remaining = float(scene["shake"]["periods"] - periods_seen)
    reach = early["stall_margin"] * max(rate, 0.0) * remaining
    return {"stalled": bool(left > reach), "rate": rate, "left": left, "reach": reach,
            "window": int(window)}


def stall_of_samples(samples: Mapping, scene: Mapping, bed: Mapping,
                     periods_seen: float) -> dict | None:
    """:func:`stall` on the rest samples of either scene (the arrays of :func:`tracer_samples`
    or :func:`family_samples`, or the rest-sample rows of the trajectory table)."""
    flags = np.asarray(answer_flags(samples, scene), bool)
    if scene["scene"] == "tracer":
        surface = np.asarray(samples["surface_height"], float)
        recent = surface[np.isfinite(surface)][-8:]
        top = float(np.median(recent)) if len(recent) else float(bed["surface_height"])
        progress = np.asarray(samples["tracer_top"], float)
        target = top - scene["analysis"]["surface_tolerance"]
    else:
        # The large family's own rise, against where the small family's centre is now: a
        # loose bed compacting under shaking lowers the small family's centre, which moves
        # their separation without any large grain rising (Gamma 1 at full size: the
        # separation grew 0.006-0.010 d a period, the large centre moved 0.001 d a period).
        small = np.asarray(samples["small_zcm"], float)
        recent = small[np.isfinite(small)][-8:]
        progress = np.asarray(samples["large_zcm"], float)
        target = float(np.median(recent)) if len(recent) else 0.0
    return stall(samples["time_periods"], progress, target, bool(flags.any()), periods_seen,
                 scene)


def answer_flags(samples: Mapping, scene: Mapping) -> np.ndarray:
    """What the early stop waits for at each rest sample: the tracer at the surface, or the
    large family above the small one."""
    if scene["scene"] == "tracer":
        return samples["at_surface"]
    return samples["crossed"] if "crossed" in samples else (
        np.asarray(samples["large_zcm"], float) > np.asarray(samples["small_zcm"], float))


def record_surfaces(frames, series: Mapping, scene: Mapping, bed: Mapping,
                    only_steps=None) -> dict[int, float]:
    """Surface height per output step from the upper-layer record's frames (an iterable of
    readers.Frame with columns ``v_grain_height`` and ``radius``). ``only_steps`` limits the
    work to the steps that are needed (the rest samples)."""
    dt = scene["shake"]["timestep"]
    area = cross_section(scene["container"])
    times = np.asarray(series["time"], float)
    steps = np.rint(times / dt).astype(int)
    row_of = {int(s): i for i, s in enumerate(steps)}
    tracer_z = _heights(series, "z") if scene["scene"] == "tracer" else None
    offset = surface_window_offset(bed, scene["analysis"]["surface_window"])
    r_max = scene["bed"]["max_diameter"] / 2.0
    cm = _heights(series, "bed_zcm")
    out: dict[int, float] = {}
    for frame in frames:
        i = row_of.get(int(frame.step))
        if i is None or (only_steps is not None and frame.step not in only_steps):
            continue
        exclude = ((tracer_z[i], scene["tracer"]["radius"]) if tracer_z is not None else None)
        out[int(frame.step)] = surface_height(
            frame["v_grain_height"], frame["radius"], area, bed["solid_fraction_reference"],
            exclude, valid_from=cm[i] + offset + r_max)
    return out


def escaped_grains(series: Mapping, scene: Mapping) -> np.ndarray:
    """Grains that have left the container by each output: those the engine lost (the atom
    count, with checks.escapes 'remove') and those beyond the wall's radius."""
    outside = (np.asarray(series["n_outside"], float) if "n_outside" in series
               else np.zeros(len(series["time"])))
    if "n_atoms" in series:
        return scene["checks"]["atoms"] - np.asarray(series["n_atoms"], float) + outside
    return outside


def escape_routes(series: Mapping) -> dict[str, int]:
    """How the grains the engine lost (checks.escapes 'remove') left: over the rim, or
    otherwise (through the box's top).

    A grain beyond the wall's radius has passed over the rim (a closed side wall lets none
    through; the exact cylinder of the co-moving frame has no rim, so none passes it). It
    falls outside the container to the box's floor and is lost there, seconds later: a loss
    at an output where the count beyond the wall drops by as many is a grain lost over the
    rim. The other losses left through the box's top. Without an atom count (nothing
    removed) or an outside count, there is nothing to sort: zeros."""
    if "n_atoms" not in series or "n_outside" not in series or len(series["n_atoms"]) < 2:
        return {"lost": 0, "over_rim": 0, "through_top": 0}
    atoms = np.asarray(series["n_atoms"], float)
    outside = np.asarray(series["n_outside"], float)
    lost = np.maximum(0.0, -np.diff(atoms))
    over_rim = np.minimum(lost, np.maximum(0.0, -np.diff(outside)))
    return {"lost": int(lost.sum()), "over_rim": int(over_rim.sum()),
            "through_top": int((lost - over_rim).sum())}

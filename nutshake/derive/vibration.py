"""The vibration: the floor law z(t), its frequency and period, and its numbers for the decks.

The one home of the floor law. Both configured laws are written as

    z(t) = A (cos(omega t + cos_phase) - cos_offset),

``sine`` (LIGGGHTS's wiggle, z = A sin(omega t)) with cos_phase = -pi/2 and cos_offset = 0, and
``cosine`` (LIGGGHTS's viblin, LAMMPS's wiggle) with cos_phase = phase and cos_offset =
cos(phase), so the floor starts at z = 0. :func:`derive_vibration` computes the coefficients,
:func:`wall_height` evaluates the law for the analysis, and the decks print it through the one
macro ``floor_law`` of templates/common.j2 with these same coefficients.
"""
from __future__ import annotations

import math
from typing import Mapping, TypedDict

import numpy as np

from nutshake.derive.config import ConfigError

GRAVITY = 1.0   # reduced units: g = 1


class Vibration(TypedDict):
    gamma: float              # peak floor acceleration / g (recomputed from A and omega)
    amplitude: float          # A, d
    omega: float              # angular frequency, sqrt(g/d)
    frequency: float          # omega / 2 pi
    period: float             # 2 pi / omega, sqrt(d/g)
    phase: float              # the configured phase (law 'cosine'), rad
    law: str                  # 'sine' | 'cosine'
    frame: str                # 'lab' | 'comoving'
    cos_phase: float          # the floor law's coefficients (module docstring)
    cos_offset: float
    velocity_amplitude: float  # dz/dt = velocity_amplitude sin(omega t + cos_phase), = -A omega
    displacement_min: float   # lowest and highest floor heights, d
    displacement_max: float
    start_velocity: float     # floor velocity at t = 0 (and at every whole period)
    velocity_shift_start: float  # co-moving frame: added to the grains' vz when shaking starts
    velocity_shift_end: float    # ... and when it stops (back to the lab frame)
    wiggle_amplitude: float   # the signed amplitude of LAMMPS's wiggle (moves a - a cos): -A


def derive_vibration(vib: Mapping) -> Vibration:
    """The derived vibration of a resolved config's ``vibration`` section: two of Gamma, A and
    f give the third."""
    gamma, amp, freq = vib["gamma"], vib["amplitude"], vib["frequency"]
    if freq is None:
        omega = math.sqrt(gamma * GRAVITY / amp)
    elif amp is None:
        omega = 2.0 * math.pi * freq
        amp = gamma * GRAVITY / omega ** 2
    else:
        omega = 2.0 * math.pi * freq
    phase = float(vib["phase"])
    if vib["law"] == "sine":
        if phase != 0.0:
            raise ConfigError("vibration.phase", phase,
                              "the 'sine' law (LIGGGHTS wiggle) has no phase; use law 'cosine'")
        cos_phase, cos_offset = -0.5 * math.pi, 0.0
        start_velocity = amp * omega
    else:
        cos_phase, cos_offset = phase, math.cos(phase)
        start_velocity = -amp * omega * math.sin(phase)
    return Vibration(
        gamma=amp * omega ** 2 / GRAVITY, amplitude=amp, omega=omega,
        frequency=omega / (2.0 * math.pi), period=2.0 * math.pi / omega, phase=phase,
        law=vib["law"], frame=vib["frame"], cos_phase=cos_phase, cos_offset=cos_offset,
        velocity_amplitude=-amp * omega,
        displacement_min=amp * (-1.0 - cos_offset), displacement_max=amp * (1.0 - cos_offset),
        start_velocity=start_velocity, velocity_shift_start=-start_velocity,
        velocity_shift_end=start_velocity, wiggle_amplitude=-amp)


def displacement_range(vibration: Mapping) -> tuple[float, float]:
    """Lowest and highest floor positions of a derived vibration."""
    return vibration["displacement_min"], vibration["displacement_max"]


def wall_height(vibration: Mapping, t):
    """Height of the container's floor at time ``t`` since shaking began (the floor law)."""
    return vibration["amplitude"] * (np.cos(vibration["omega"] * np.asarray(t)
                                            + vibration["cos_phase"]) - vibration["cos_offset"])


def floor_in_run_frame(vibration: Mapping, t):
    """Height of the floor in the coordinates of the run's dumps at time ``t``: the law's
    height in the lab frame, 0 in the co-moving frame (where the container stands still)."""
    if vibration.get("frame", "lab") == "comoving":
        return np.zeros_like(np.asarray(t, dtype=float))
    return wall_height(vibration, t)


def floor_velocity(vibration: Mapping, t):
    """Vertical velocity of the container's floor at time ``t`` (the floor law's derivative:
    velocity_amplitude sin(omega t + cos_phase), velocity_amplitude = -A omega)."""
    return vibration["velocity_amplitude"] * np.sin(vibration["omega"] * np.asarray(t)
                                                    + vibration["cos_phase"])


def inelastic_flight(vibration: Mapping, samples: int = 20000) -> float:
    """The largest height above the floor (d) that a perfectly inelastic bed reaches on this
    floor: it leaves the floor where the floor, moving up, decelerates at g (cos(omega t +
    cos_phase) = 1/Gamma), with the floor's speed there, flies ballistically and lands on the
    floor again; the largest separation of the two on the way (0 at Gamma <= 1)."""
    gamma, a, w = vibration["gamma"], vibration["amplitude"], vibration["omega"]
    if gamma <= 1.0:
        return 0.0
    phase0 = 2.0 * math.pi - math.acos(1.0 / gamma)     # floor phase at take-off
    v0 = a * w * math.sqrt(1.0 - 1.0 / gamma ** 2)
    t = np.linspace(0.0, 2.0 * (v0 + a * w) / GRAVITY + 2.0 * math.pi / w, samples)
    floor = a * (np.cos(phase0 + w * t) - np.cos(phase0))
    bed = v0 * t - 0.5 * GRAVITY * t ** 2
    gap = bed - floor
    landed = np.flatnonzero((gap < 0) & (t > 1e-9))
    end = landed[0] if len(landed) else len(t)
    return float(gap[:end].max())


def _floor_acceleration(vibration: Mapping, t: float) -> float:
    return -vibration["amplitude"] * vibration["omega"] ** 2 * math.cos(
        vibration["omega"] * t + vibration["cos_phase"])


def _next_takeoff(vibration: Mapping, t: float) -> float:
    """The first time at or after ``t`` at which the floor's acceleration falls through -g
    (cos(omega t + cos_phase) rising through 1/Gamma): a body resting on it leaves there."""
    w, c = vibration["omega"], vibration["cos_phase"]
    if _floor_acceleration(vibration, t) < -GRAVITY:
        return t
    base = 2.0 * math.pi - math.acos(1.0 / vibration["gamma"])     # the phase of take-off
    turns = math.ceil(((w * t + c) - base) / (2.0 * math.pi) - 1e-12)
    return (base + 2.0 * math.pi * turns - c) / w


def inelastic_ball(vibration: Mapping, periods: float, *, resolution: int = 4000) -> dict:
    """A completely inelastic ball on this floor, from rest on it at t = 0: it leaves the floor
    where the floor decelerates faster than g, flies ballistically, and at each landing takes
    the floor's velocity (it leaves again at once if the floor still decelerates faster than
    g). Returns ``takeoff`` and ``landing`` times of each flight (landing found by bisection on
    the gap between ball and floor, to 1e-12 of a period) up to ``periods`` periods, and
    ``height(t)``, the ball's height above the floor at times t (0 on the floor). Gamma > 1."""
    if vibration["gamma"] <= 1.0:
        raise ValueError(f"Gamma {vibration['gamma']:g}: the ball never leaves a floor whose "
                         f"acceleration stays within g")
    period, end = vibration["period"], periods * vibration["period"]
    takeoffs, landings, launch = [], [], []
    t = _next_takeoff(vibration, 0.0)
    while t < end:
        z0 = float(wall_height(vibration, t))
        v0 = float(floor_velocity(vibration, t))

        def gap(s, t0=t, z0=z0, v0=v0):
            return z0 + v0 * (s - t0) - 0.5 * GRAVITY * (s - t0) ** 2 - float(
                wall_height(vibration, s))
        # March until the ball is under the floor, then bisect.
        step = period / resolution
        a, b = t + step, t + 2 * step
        while gap(b) > 0.0:
            a, b = b, b + step
        for _ in range(200):
            m = 0.5 * (a + b)
            a, b = (m, b) if gap(m) > 0.0 else (a, m)
            if b - a < 1e-12 * period:
                break
        land = 0.5 * (a + b)
        takeoffs.append(t)
        landings.append(land)
        launch.append((z0, v0))
        t = _next_takeoff(vibration, land)
    take, lands = np.asarray(takeoffs), np.asarray(landings)

    def height(times):
        times = np.asarray(times, float)
        out = np.zeros_like(times)
        i = np.searchsorted(take, times, side="right") - 1
        for j in np.unique(i[i >= 0]):
            sel = (i == j) & (times < lands[j])
            s = times[sel] - take[j]
            z0, v0 = launch[j]
            out[sel] = z0 + v0 * s - 0.5 * GRAVITY * s ** 2 - wall_height(vibration, times[sel])
        return np.maximum(out, 0.0)
    return {"takeoff": take, "landing": lands, "height": height}


def run_vibration(scene: Mapping) -> dict:
    """What the collapse needs of a run's derived scene: Gamma, A, omega and the tracer's
    diameter (the collapse rule's params and bench/collapse_runs.py both take it from here)."""
    return {**{k: scene["vibration"][k] for k in ("gamma", "amplitude", "omega")},
            "tracer_diameter": scene["tracer"]["diameter"]}

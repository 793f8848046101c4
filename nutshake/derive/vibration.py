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
    import numpy as np
    return vibration["amplitude"] * (np.cos(vibration["omega"] * np.asarray(t)
                                            + vibration["cos_phase"]) - vibration["cos_offset"])


def floor_in_run_frame(vibration: Mapping, t):
    """Height of the floor in the coordinates of the run's dumps at time ``t``: the law's
    height in the lab frame, 0 in the co-moving frame (where the container stands still)."""
    import numpy as np
    if vibration.get("frame", "lab") == "comoving":
        return np.zeros_like(np.asarray(t, dtype=float))
    return wall_height(vibration, t)


def floor_velocity(vibration: Mapping, t):
    """Vertical velocity of the container's floor at time ``t`` (the floor law's derivative:
    velocity_amplitude sin(omega t + cos_phase), velocity_amplitude = -A omega)."""
    import numpy as np
    return vibration["velocity_amplitude"] * np.sin(vibration["omega"] * np.asarray(t)
                                                    + vibration["cos_phase"])


def inelastic_flight(vibration: Mapping, samples: int = 20000) -> float:
    """The largest height above the floor (d) that a perfectly inelastic bed reaches on this
    floor: it leaves the floor where the floor, moving up, decelerates at g (cos(omega t +
    cos_phase) = 1/Gamma), with the floor's speed there, flies ballistically and lands on the
    floor again; the largest separation of the two on the way (0 at Gamma <= 1)."""
    import numpy as np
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

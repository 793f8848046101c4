"""Two-body checks of the contact law in the real engine.

One head-on collision of two mean bed grains (or of a grain with a flat mesh wall), with the
scene's contact law and no gravity, measured in LIGGGHTS: the contact lasts from the moment the
overlap becomes positive to the moment it returns to zero (both interpolated between steps), the
restitution is the ratio of the approach speeds after and before. Compared with the scene
derivation's closed forms (nutshake.derive.contact).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from nutshake.derive import mesh
from nutshake.run.engine import run_deck
from nutshake.io.readers import read_series
from nutshake.run.render import environment, template_name

PAIRS = ("grain-grain", "grain-wall")


def _crossing(t, y, i):
    """Time at which y crosses zero between samples i-1 and i (linear interpolation)."""
    return t[i - 1] + (t[i] - t[i - 1]) * y[i - 1] / (y[i - 1] - y[i])


def bodies(scene: Mapping, pair: str, gap: float, speed: float,
           slide: float = 0.0) -> list[dict]:
    """The bodies of the check, on the x axis, ``gap`` apart at ``speed`` of approach: a grain
    flying at a plate at x = 0 (grain-wall), or two grains flying at each other (grain-grain).
    YADE's grain hits its plate inside one facet, off the edge the two share (at an edge YADE
    makes a contact with each facet: twice the stiffness)."""
    r = 0.5 * scene["bed"]["mean_diameter"]
    if pair == "grain-wall":
        y, z = (0.4, -0.4) if scene["engine"] == "yade" else (0.0, 0.0)
        return [{"x": r + gap, "y": y, "z": z, "vx": -speed, "vy": slide}]
    return [{"x": -(r + 0.5 * gap), "y": 0.0, "z": 0.0, "vx": 0.5 * speed, "vy": 0.0},
            {"x": r + 0.5 * gap, "y": 0.0, "z": 0.0, "vx": -0.5 * speed, "vy": 0.0}]


def measure(scene: Mapping, pair: str, workdir: str | Path, *, steps_per_collision: int = 400,
            speed: float = 0.1, slide: float = 0.0, phase: float = 0.0) -> dict:
    """One collision of ``pair`` at ``speed`` of approach, against the scene's closed forms:
    the restitution and the contact duration. ``slide`` (grain-wall): the grain also moves
    along the plate at this speed, fast enough that it slides through the whole contact
    (more than 3.5 mu (1 + e) times the approach speed, for a sphere without spin): the
    tangential speed it loses over the normal impulse per unit mass is then the Coulomb
    friction coefficient of the contact, returned as ``friction``. ``phase``: the first touch
    falls this fraction of a step later (a coarse step's error depends on where in a step the
    contact begins)."""
    if slide and pair != "grain-wall":
        raise ValueError("the sliding check is of a grain on the wall")
    if pair not in PAIRS:
        raise ValueError(f"pair must be one of {PAIRS}")
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    predicted = next(p for p in scene["contact"]["pairs"] if p["name"] == pair)
    t_c = predicted["collision_time"]
    dt = t_c / steps_per_collision
    gap = 0.2 * speed * t_c * 5 + phase * speed * dt   # a collision time of free flight first
    steps = int(round((gap / speed + 3.0 * t_c) / dt))
    if pair == "grain-wall" and scene["engine"] == "liggghts":
        plate = np.array([[[0, -1, -1], [0, 1, -1], [0, 1, 1]], [[0, -1, -1], [0, 1, 1],
                                                                    [0, -1, 1]]], float)
        mesh.write_stl(workdir / "plate.stl", plate, "plate")
    deck = environment().get_template(template_name(scene["engine"], "twobody")).render(
        s=scene, pair=pair, predicted=predicted, dt=dt, steps_per_collision=steps_per_collision,
        bodies=bodies(scene, pair, gap, speed, slide), diameter=scene["bed"]["mean_diameter"],
        radius=0.5 * scene["bed"]["mean_diameter"], density=scene["bed"]["density"],
        steps=steps, mesh_file="plate.stl", series_out="collision.dat.part")
    run_deck(deck, workdir, engine=scene["engine"], stage="twobody", run=pair,
             outputs=["collision.dat"], total_steps=steps, poll=0.2)
    data = read_series(workdir / "collision.dat")
    t, g, v = (data[c].to_numpy() for c in ("time", "gap", "approach"))
    touching = np.flatnonzero(g < 0)
    if len(touching) == 0:
        raise RuntimeError(f"{pair}: the bodies never touched")
    start, end = touching[0], touching[-1] + 1
    if end >= len(g):
        raise RuntimeError(f"{pair}: the contact did not end within the run")
    duration = _crossing(t, g, end) - _crossing(t, g, start)
    restitution = -v[-1] / v[0]
    out = {}
    if slide:
        u = data["slide"].to_numpy()
        out = {"friction": (u[0] - u[-1]) / (v[0] - v[-1]),
               "predicted_friction": scene["contact"]["friction_grain_wall"],
               "slide_after": float(u[-1])}
        out["friction_error"] = out["friction"] / out["predicted_friction"] - 1.0
    return {**out, "pair": pair, "damping": scene["contact"]["damping"],
            "limit_force": scene["contact"]["limit_force"],
            "collision_time": duration, "restitution": restitution,
            "predicted_collision_time": t_c, "predicted_restitution": predicted["restitution"],
            "collision_time_error": duration / t_c - 1.0,
            "restitution_error": restitution / predicted["restitution"] - 1.0}

"""The extremes matrix: small real scenes at the edges of the parameter space.

Each case either runs clean (no lost or escaped grain, overlaps within the bound, kinetic energy
bounded, the tracer and the wall doing what the physics says), or is refused before anything runs,
or, where no up-front estimate is reliable (grains thrown over an open rim, collective impact
overlaps of soft contacts), is stopped by the run's own checks with a clear message. ``python -m
nutshake extremes`` runs them all and prints the table of docs/tradeoff.md.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.derive.config import ConfigError, deep_merge, resolve_config
from nutshake.io import layout
from nutshake.io.readers import read_series
from nutshake.derive.scene import derive_scene
from nutshake.derive.vibration import wall_height
from nutshake.run.local import run_scene
from nutshake.run.stages import PhysicsError
from nutshake.run.engine import EngineError

BASE = {
    "container": {"diameter": 8.0, "height": 30.0, "mesh_segments": 24, "headroom": 15.0},
    "bed": {"grain_count": 300},
    "tracer": {"diameter": 2.0},
    "vibration": {"gamma": 3.0, "amplitude": 1.0},
    "run": {"periods": 2, "relax_max_time": 100.0},
    # Every case at the largest time step allowed by default, t_c/10 of its own contacts (the
    # full-size study's step): the hardest test of stability, at a fifth of the default's steps.
    "numerics": {"timestep_fraction": 0.1},
    "seed": 11,
}
SEED_E, SEED_TC = 0.8914233, 7.0298489e-3     # the seed's grain-grain contact (limitForce on)


def _stiffness(factor: float) -> dict:
    """The seed's restitution with the stiffness times ``factor`` (collision time / sqrt)."""
    return {"contact": {"specify": "restitution", "restitution": SEED_E,
                        "collision_time": SEED_TC / math.sqrt(factor)}}


# name -> (config overrides, expected outcome)
CASES = {
    "reference (Gamma 3, A 1)": ({}, "clean"),
    # Grains take off at up to 2 A omega = 15 sqrt(gd): they fly ~100 d. An open cylinder
    # loses them (the run is stopped, tested below); a lid keeps them in.
    "Gamma 9, A 6, open top": ({"vibration": {"gamma": 9.0, "amplitude": 6.0},
                                "container": {"height": 45.0, "headroom": 40.0}}, "stopped"),
    "Gamma 9, A 6, lid": ({"vibration": {"gamma": 9.0, "amplitude": 6.0},
                           "container": {"height": 30.0, "lid": True}}, "clean"),
    "Gamma 1.1 (just above 1)": ({"vibration": {"gamma": 1.1, "amplitude": 1.0}}, "clean"),
    "Gamma 0.9 (just below 1)": ({"vibration": {"gamma": 0.9, "amplitude": 1.0}}, "clean"),
    "friction 0.1 (grain-grain and wall)": (
        {"contact": {"friction_grain_grain": 0.1, "friction_grain_wall": 0.1}}, "clean"),
    "friction 0.9 (grain-grain and wall)": (
        {"contact": {"friction_grain_grain": 0.9, "friction_grain_wall": 0.9}}, "clean"),
    "size ratio 4": ({"tracer": {"diameter": 4.0}}, "clean"),
    "size ratio 5": ({"tracer": {"diameter": 5.0}, "container": {"diameter": 10.0},
                      "bed": {"grain_count": 600}}, "clean"),
    "size ratio 5 in an 6 d cylinder": ({"tracer": {"diameter": 5.0},
                                         "container": {"diameter": 6.0}}, "refused"),
    "stiffness x10 (dt follows)": (_stiffness(10.0), "clean"),
    "stiffness /10 (dt follows)": (_stiffness(0.1), "clean"),
    # Impacts of the whole bed on the floor push soft contacts past the 10 % overlap bound.
    "stiffness /100 (dt follows)": (_stiffness(0.01), "stopped"),
    "polydispersity 0": ({"bed": {"size_spread": 0.0}}, "clean"),
    "polydispersity 40 %": ({"bed": {"size_spread": 0.4}}, "clean"),
    # thesis-fast's step in the exact cylinder, allowed by raising the limit to it.
    "time step t_c/6, the limit raised to it": (
        {"numerics": {"timestep_fraction": 1 / 6, "max_timestep_fraction": 1 / 6}}, "clean"),
    "time step above the limit (t_c/5)": ({"numerics": {"timestep_fraction": 0.2}}, "refused"),
}


def case_config(name: str) -> dict:
    over, _ = CASES[name]
    cfg = deep_merge(BASE, over)
    cfg["name"] = "extreme"
    return cfg


def physics_checks(scene: dict, series: pd.DataFrame) -> list[str]:
    """What the tracer and the wall must do; returns the problems found."""
    problems = []
    v = scene["vibration"]
    law = wall_height(v, series["time"].to_numpy())
    if not np.allclose(series["wall_z"], law, atol=1e-6 * max(1.0, v["amplitude"])):
        problems.append("the wall does not follow the configured law")
    rel = series["z"] - series["wall_z"]
    if v["gamma"] < 1.0:
        # Below Gamma = 1 nothing takes off: the tracer rides the floor.
        if np.ptp(rel) > 0.1 * scene["bed"]["mean_diameter"]:
            problems.append(f"below Gamma 1 the tracer moved {np.ptp(rel):.3g} d off the floor")
    elif v["gamma"] > 2.0:
        # Well above 1 the bed takes off every cycle: the tracer leaves the floor.
        if np.ptp(rel) < 0.05 * v["amplitude"]:
            problems.append("the bed never took off")
    return problems


def run_case(name: str, workdir: str | Path, beds: str | Path | None = None) -> dict:
    """One case of the matrix in ``workdir``; ``beds``: settled beds shared between the cases
    whose pack and relaxation are the same (the cases that change only the shaking)."""
    expected = CASES[name][1]
    row = {"case": name, "expected": expected}
    start = time.time()
    try:
        scene = derive_scene(resolve_config(case_config(name)), resolved=True)
    except ConfigError as exc:
        row.update(outcome="refused", detail=str(exc))
        return row
    try:
        out = run_scene(scene, workdir, beds=beds)
    except (PhysicsError, EngineError) as exc:
        row.update(outcome="stopped", detail=" ".join(ln.strip() for ln in
                                                     str(exc).splitlines()[:2]),
                   wall_time=time.time() - start)
        return row
    series = read_series(Path(workdir) / layout.SERIES)
    problems = physics_checks(scene, series)
    ke_scale = 0.5 * ((v := scene["vibration"])["amplitude"] * v["omega"]) ** 2
    row.update(
        outcome="clean" if not problems else "wrong physics",
        detail="; ".join(problems),
        dt_over_tc=scene["numerics"]["timestep_over_min_collision_time"],
        max_overlap=float(np.maximum(series["pair_overlap"], series["wall_overlap"]).max()
                          / scene["bed"]["mean_diameter"]),
        max_ke=float(series["ke_per_mass"].max() / ke_scale),
        escaped=int(series["n_outside"].max()),
        packing=out["bed"]["packing_fraction_bulk"],
        tracer_lift=float(np.ptp(series["z"] - series["wall_z"])),
        wall_time=time.time() - start,
    )
    return row


def table(rows: list[dict]) -> str:
    lines = ["| case | expected | outcome | dt / t_c | max overlap (d) "
             "| max KE per mass / ((A w)^2 / 2) "
             "| escaped | bulk packing | tracer lift (d) | wall time (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["outcome"] in ("refused", "stopped"):
            lines.append(f"| {r['case']} | {r['expected']} | {r['outcome']}: "
                         f"{r['detail'][:110]} | | | | | | | |")
        else:
            lines.append(f"| {r['case']} | {r['expected']} | {r['outcome']} | "
                         f"{r['dt_over_tc']:.3f} | {r['max_overlap']:.4f} | {r['max_ke']:.2f} | "
                         f"{r['escaped']} | {r['packing']:.3f} | {r['tracer_lift']:.2f} | "
                         f"{r['wall_time']:.0f} |")
    return "\n".join(lines)

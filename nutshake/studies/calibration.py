"""The plan's small-bed rates measured on this machine (``nutshake plan --calibrate``): a real
run of the calibration scene, apart from the plan so that planning a sweep (the workflow's
resources read the plan) loads no engine runner."""
from __future__ import annotations

import json
from pathlib import Path

import yaml

from nutshake.derive.config import resolve_config
from nutshake.derive.scene import derive_scene
from nutshake.io import layout
from nutshake.run.local import run_scene
from nutshake.studies.plan import (CALIBRATION_FILE, CALIBRATION_SCENE, load_calibration,
                                   n_atoms)


def calibrate(work: str | Path, out: str | Path = CALIBRATION_FILE) -> dict:
    """Measure the rest and shaken rates of LIGGGHTS with analytic walls for a small bed here: a
    600-grain thesis-mini bed settled, then shaken for 3 periods at Gamma 3 (about a minute).
    The large-bed rates stay the project's (measuring them takes a full-size run)."""

    cfg = yaml.safe_load(CALIBRATION_SCENE.read_text())
    scene = derive_scene(resolve_config(cfg), resolved=True)
    run_scene(scene, work)
    work = Path(work)
    grains = n_atoms(scene)
    relax = json.loads(layout.stage_progress(work, layout.RELAX).read_text())
    shake = json.loads(layout.stage_progress(work, layout.SHAKE).read_text())
    result = {"liggghts/analytic/small": {
        "rest": relax["step"] * grains / relax["cpu_time"],
        "shaken": shake["step"] * grains / shake["cpu_time"]}}
    # Over what the file holds (an answer model refitted with --calibrate-answers stays).
    stored = load_calibration(out) or {}
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps({**stored, **result}, indent=1) + "\n")
    return result

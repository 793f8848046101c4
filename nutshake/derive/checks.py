"""The relax and checks sections of the scene: the relaxation's kinetic-energy checks and the
health bounds of a shaken run."""
from __future__ import annotations

import math
from typing import Mapping

from nutshake.derive.config import ConfigError
from nutshake.derive.grains import Grains
from nutshake.derive.vibration import Vibration


def derive_relax(cfg: Mapping, timestep: float) -> dict:
    """The relaxation's checks of the kinetic energy (and the settling after a shake, which
    gets a quarter of them)."""
    run = cfg["run"]
    check_steps = math.ceil(run["relax_check_interval"] / timestep)
    max_checks = max(1, math.ceil(run["relax_max_time"] / run["relax_check_interval"]))
    for key, steps in (("run.relax_max_time", check_steps * max_checks),
                       ("run.relax_check_interval", check_steps)):
        if steps > cfg["limits"]["max_steps"]:
            raise ConfigError(key, run[key.split(".")[1]],
                              f"the relaxation would take up to {steps:.3g} steps of "
                              f"{timestep:.3g}, above limits.max_steps "
                              f"({cfg['limits']['max_steps']})")
    return {"check_steps": check_steps, "max_checks": max_checks,
            "ke_threshold": run["relax_ke_threshold"], "max_steps": check_steps * max_checks}


def derive_checks(cfg: Mapping, grains: Grains, vibration: Vibration) -> dict:
    """The health bounds of a shaken run (nutshake.run.stages.check_series)."""
    chk, bed = cfg["checks"], grains["bed"]
    n_big = 1 if grains["tracer"] is not None else grains["large"]["grain_count"]
    return {"max_overlap": chk["max_overlap"] * bed["mean_diameter"],
            "max_kinetic_energy": chk["max_kinetic_energy"] * 0.5
            * (vibration["amplitude"] * vibration["omega"]) ** 2,
            # No side wall to leave through in a periodic box (grains leave over the top only).
            "escape_radius": (None if cfg["container"]["shape"] == "periodic_box"
                              else 0.5 * cfg["container"]["diameter"]),
            "escapes": chk["escapes"],
            "max_escapes": chk["max_escapes"], "atoms": bed["grain_count"] + n_big}

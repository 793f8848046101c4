"""The numerics and shake sections of the scene: the time steps, the steps per period and per
output, the snapshots and the early stop (the shake plan)."""
from __future__ import annotations

import logging
import math
from typing import Mapping, TypedDict

from nutshake.derive.config import ConfigError
from nutshake.derive.contact import Contact
from nutshake.derive.vibration import Vibration

log = logging.getLogger("nutshake.derive.scene")


class Cadence(TypedDict):
    numerics: dict                # settling time step, its ratio to t_c, skin, ranks, grid
    shake: dict                   # the shake plan: time step, steps, outputs, early stop


def _warn_once(message: str, _seen: set[str] = set()) -> None:
    """A surprising value the physics allows: said once in the log, and the run goes on."""
    if message not in _seen:
        _seen.add(message)
        log.warning("%s", message)


def _check_run_size(cfg: Mapping, steps_per_period: int, outputs_per_period: int,
                    snapshot_every: int | None, mesh_every: int | None, dt_key: str) -> None:
    """Refuse a shake that would take more steps, or write more outputs, than the limits."""
    lim, run = cfg["limits"], cfg["run"]
    periods = run["periods"]
    steps = steps_per_period * periods
    if steps > lim["max_steps"]:
        if steps_per_period * 100 > lim["max_steps"]:
            # The time step itself is the problem (a very stiff contact or a tiny step).
            key = dt_key if dt_key == "numerics.timestep" else (
                "contact.kn" if cfg["contact"]["specify"] == "stiffness"
                else "contact.collision_time")
            value = (cfg["numerics"]["timestep"] if key == "numerics.timestep" else
                     cfg["contact"][key.split(".")[1]])
            raise ConfigError(key, value, f"a period takes {steps_per_period:.3g} time steps "
                              f"(the time step follows the collision time), so {periods} "
                              f"periods take {steps:.3g}, above limits.max_steps "
                              f"({lim['max_steps']})")
        raise ConfigError("run.periods", periods,
                          f"{periods} periods of {steps_per_period} steps are {steps:.3g} steps, "
                          f"above limits.max_steps ({lim['max_steps']}); raise it on purpose")
    checks = [("run.output_interval", outputs_per_period * periods, "series rows")]
    if snapshot_every:
        checks.append(("run.snapshot_interval", steps // snapshot_every, "snapshot frames"))
    if mesh_every:
        checks.append(("run.mesh_dump_interval", steps // mesh_every, "mesh files"))
    for key, count, what in checks:
        if count > lim["max_outputs"]:
            raise ConfigError(key, run[key.split(".")[1]],
                              f"{periods} periods would write {count:.3g} {what}, above "
                              f"limits.max_outputs ({lim['max_outputs']})")
    if run["checkpoint_interval"] > periods:
        _warn_once(f"run.checkpoint_interval = {run['checkpoint_interval']} is longer than the "
                   f"run ({periods} periods): the shake writes no checkpoint, a killed shake "
                   f"starts over")


def early_stop_rule(run: Mapping, analysis: Mapping | None = None) -> dict | None:
    """The early stop checked at the end of every period by nutshake.measure.early_stop, on the rest
    samples (nutshake.measure.sampling), the same test as the analysis; the stall test stops a run
    that has not arrived and, at its recent rate, cannot."""
    if run["early_stop_periods"] is None and run["stall_stop_periods"] is None:
        return None
    rule = {"stay_periods": run["early_stop_periods"]}
    window = (analysis or {}).get("after_arrival_periods")
    if run["early_stop_periods"] is not None and window is not None:
        # Followed after the arrival: the run ends `window` periods after it.
        rule["after_periods"] = window
    if run["stall_stop_periods"] is not None:
        if run["stall_stop_periods"] >= run["periods"]:
            raise ConfigError("run.stall_stop_periods", run["stall_stop_periods"],
                              f"the stall test needs a window shorter than the run "
                              f"({run['periods']} periods)")
        rule.update(stall_periods=run["stall_stop_periods"], stall_margin=run["stall_margin"])
    return rule


def derive_cadence(cfg: Mapping, contact: Contact, vibration: Vibration,
                   container: Mapping) -> Cadence:
    """The time steps and the shake plan. Settling (pack, relax) runs at the nominal time step,
    which does not depend on the vibration; shaking runs at the largest step not above it that
    divides the period into a whole number of steps and of outputs, so that samples fall at
    fixed phases."""
    num, run = cfg["numerics"], cfg["run"]
    t_c_min = contact["min_collision_time"]
    period = vibration["period"]
    per_output = run["output_interval"]
    outputs_per_period = round(1.0 / per_output)
    if abs(outputs_per_period * per_output - 1.0) > 1e-9:
        raise ConfigError("run.output_interval", per_output,
                          "1 / output_interval must be a whole number of outputs per period")
    if num["timestep"] is not None:
        dt, dt_key = num["timestep"], "numerics.timestep"
    else:
        dt, dt_key = num["timestep_fraction"] * t_c_min, "numerics.timestep_fraction"
    steps_per_output = max(1, math.ceil(period / dt / outputs_per_period))
    steps_per_period = steps_per_output * outputs_per_period
    if dt > num["max_timestep_fraction"] * t_c_min * (1 + 1e-12):
        raise ConfigError(dt_key, num["timestep"] if num["timestep"] is not None
                          else num["timestep_fraction"],
                          f"time step {dt:.4g} is {dt / t_c_min:.3g} of the smallest collision "
                          f"time {t_c_min:.4g} (smallest grain-grain pair); the limit "
                          f"numerics.max_timestep_fraction is {num['max_timestep_fraction']:g}")
    if steps_per_output < 4:
        raise ConfigError("run.output_interval", per_output,
                          f"an output every {steps_per_output} steps cannot resolve a period of "
                          f"{period:.4g}; use a longer period or a smaller time step")
    early_stop = early_stop_rule(run, cfg.get("analysis"))
    snapshot_every = None
    if run["snapshot_interval"] is not None:
        snapshot_every = max(1, round(run["snapshot_interval"] * steps_per_period))
    mesh_every = None
    if run["mesh_dump_interval"] is not None:
        if container["walls"] != "mesh":
            raise ConfigError("run.mesh_dump_interval", run["mesh_dump_interval"],
                              "the container has no mesh to dump: its walls are analytic "
                              f"(engine {cfg['engine']}, vibration.frame {vibration['frame']})")
        mesh_every = max(1, round(run["mesh_dump_interval"] * steps_per_period))
    _check_run_size(cfg, steps_per_period, outputs_per_period, snapshot_every, mesh_every,
                    dt_key)
    numerics = {"timestep": dt, "timestep_over_min_collision_time": dt / t_c_min,
                "skin": num["skin"], "mpi_ranks": num["mpi_ranks"], "processors": "* * 1"}
    shake = {"timestep": period / steps_per_period, "periods": run["periods"],
             "steps_per_period": steps_per_period, "outputs_per_period": outputs_per_period,
             "steps_per_output": steps_per_output, "steps": steps_per_period * run["periods"],
             "duration": period * run["periods"], "mesh_dump_every": mesh_every,
             "snapshot_every": snapshot_every, "early_stop": early_stop,
             "checkpoint_every": run["checkpoint_interval"] * steps_per_period}
    return Cadence(numerics=numerics, shake=shake)


# --- box, pack, relax, checks, seeds -------------------------------------------------------

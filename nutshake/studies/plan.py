"""A study's cost before it runs: steps and CPU hours of every simulation, and the wall time of
the whole study with ``snakemake -jN`` here or with the SLURM profile.

The cost model is throughput in particle-steps per CPU second, measured on this project's
machine (2 cores; LIGGGHTS 3.8 and LAMMPS 2021 from Debian), for a bed at rest (pack, relax,
the settling after the shake), for a bed shaken at Gamma <= 1 (it rides the floor, every
contact closed) and for a shaken bed (Gamma > 1: part of every period in flight, fewer
contacts), with analytic walls or a moving STL mesh. ``python -m nutshake plan --calibrate``
measures the two analytic small-bed rates again on this machine (a minute of short runs) and
stores them in ``results/calibration.json``, which the plan then uses.

Lengths: the pack in full; the relaxation for ``RELAX_TIME_EXPECTED`` time units (the beds of
this project settled within 8-30, checked every run.relax_check_interval); a shake as expected
with the early stop and the stall test (:func:`planned_periods`: the answer time model
``ANSWER_MODEL``, fitted on the full-size runs, where it applies; to its last period where it
does not; a shake at Gamma <= 1 to the stall test's window), and beside that the bound, every
shake to its last period. Given the results folder of a study under way, the plan counts every
simulation that has finished at its measured CPU seconds (and periods), the others as above:
the remaining time, re-planned as the study goes, with each finished shake printed against
what the plan would have planned for it.
"""
from __future__ import annotations

import csv
import heapq
import json
import math
from pathlib import Path
from typing import Mapping

import numpy as np
import yaml

from nutshake.derive.experiments import same_runs
from nutshake.io import layout
from nutshake.measure.after_arrival import arrival_stop_period

CALIBRATION = Path(__file__).resolve().parent / "data" / "calibration.yaml"
CALIBRATION_SCENE = CALIBRATION.with_name("calibration_scene.yaml")
"""The scene the machine's throughput is measured on (thesis-mini's, in the package)."""
"""The project's measured rates, size costs and answer time model, with their provenance."""


def _load_project_calibration(path: Path = CALIBRATION) -> dict:
    return yaml.safe_load(path.read_text())


_CAL = _load_project_calibration()
RATES = {tuple(key.split("/")): {k: v for k, v in entry.items() if k != "provenance"}
         for key, entry in _CAL["rates"].items()}
LARGE_BED = int(_CAL["large_bed"])
SHAKE_FIXED_CPU_S = float(_CAL.get("shake_fixed_cpu_s", 0.0))
STEP_COST = float(_CAL["step_cost"])
EFFICIENCY_PER_DOUBLING = float(_CAL["efficiency_per_doubling"])
RELAX_TIME_EXPECTED = float(_CAL["relax_time_expected"])
LARGE_GRAIN_PAIRS = float(_CAL["large_grain_pairs"])
SIZE_COST = {(kind, float(size)): float(v) for kind, table in _CAL["size_cost"].items()
             for size, v in table.items()}
# The answer time model: refitted on measured runs by bench/plan_check.py --write (the file it
# writes, answer_model.yaml, says which runs), else calibration.yaml's.
ANSWER_MODEL_FILE = CALIBRATION.parent / "answer_model.yaml"
_ANSWERS = (_load_project_calibration(ANSWER_MODEL_FILE)["answer_model"]
            if ANSWER_MODEL_FILE.exists() else _CAL["answer_model"])
ANSWER_MODEL = {key: ({k: v for k, v in entry.items() if k != "provenance"}
                      if isinstance(entry, dict) else entry)
                for key, entry in _ANSWERS.items()}
for _law in ("tracer", "bidisperse"):
    ANSWER_MODEL[_law]["times"] = {float(k): float(v)
                                   for k, v in ANSWER_MODEL[_law]["times"].items()}
REST_FRACTION = tuple(tuple(map(float, pair)) for pair in _CAL["rest_fraction"])
CALIBRATION_FILE = Path(layout.CALIBRATION)


def rates(calibration: Mapping | None = None) -> dict:
    """The rate table, with a calibration's entries ("engine/walls/size": {state: rate}) over
    the project's."""
    out = {k: dict(v) for k, v in RATES.items()}
    for key, value in (calibration or {}).items():
        if key == "answer_model":       # not a rate: the refitted answer times
            continue
        k = tuple(key.split("/"))
        out[k] = {**out.get(k, {}), **value}
    return out


def load_calibration(path: str | Path = CALIBRATION_FILE) -> dict | None:
    path = Path(path)
    return json.loads(path.read_text()) if path.exists() else None


def n_atoms(scene: Mapping) -> int:
    big = 1 if scene["scene"] == "tracer" else scene["large"]["grain_count"]
    return int(scene["bed"]["grain_count"]) + int(big)


def measured_at(table: Mapping, key):
    """A measured table's value at ``key`` (a size in d, or a tuple ending in one), sizes
    compared to 1e-9; None if it was not measured there."""
    def same(a, b):
        a, b = (a, b) if isinstance(a, tuple) else ((a,), (b,))
        return a[:-1] == b[:-1] and abs(a[-1] - b[-1]) < 1e-9
    return next((v for k, v in table.items() if same(k, key)), None)


def cost_particles(scene: Mapping) -> float:
    """The particles a step costs: on a full-size bed its grains times SIZE_COST; else large
    grains weighted by their neighbours."""
    size = (scene["tracer"]["diameter"] if scene["scene"] == "tracer"
            else scene["large"]["mean_diameter"])
    factor = measured_at(SIZE_COST, (scene["scene"], size))
    if factor is not None and n_atoms(scene) >= LARGE_BED:
        return n_atoms(scene) * factor
    if scene["scene"] == "tracer":
        n_big, ratio = 1, scene["tracer"]["diameter"] / scene["bed"]["mean_diameter"]
    else:
        n_big = scene["large"]["grain_count"]
        ratio = scene["large"]["mean_diameter"] / scene["bed"]["mean_diameter"]
    return float(scene["bed"]["grain_count"]) + n_big * (1 + LARGE_GRAIN_PAIRS * ratio ** 2)


def stage_steps(scene: Mapping, stage: str, bound: bool = False) -> int:
    """Steps of a stage: the pack in full; the relaxation for RELAX_TIME_EXPECTED (``bound``:
    run.relax_max_time); the shake in full and its settling checks."""
    if stage == "pack":
        return int(scene["pack"]["steps"])
    if stage == "relax":
        if bound:
            return int(scene["relax"]["max_steps"])
        return min(int(scene["relax"]["max_steps"]),
                   int(math.ceil(RELAX_TIME_EXPECTED / scene["numerics"]["timestep"])))
    if stage == "shake":
        return int(scene["shake"]["steps"])
    if stage == "settle":
        # Expected: a sixteenth of the settling's budget (the relaxation's), as measured on
        # full-size beds (31 000 - 230 000 steps).
        return int(scene["shake"]["settle_checks"]) * int(scene["relax"]["check_steps"]) // 16
    raise ValueError(stage)


def speed(scene: Mapping, state: str, ranks: int | None = None,
          table: Mapping | None = None) -> float:
    """Particle-steps per second of a scene's engine, walls and state on ``ranks`` ranks."""
    table = table or RATES
    size = "large" if n_atoms(scene) >= LARGE_BED else "small"
    key = (scene["engine"], scene["container"]["walls"], size)
    entry = table.get(key, table[("liggghts", "analytic", size)])
    if state == "unlifted" and state not in entry:
        state = "rest"
    rate = entry[state]
    if state in ("shaken", "unlifted") and f"{state}_at" in entry:
        f = scene["numerics"]["timestep_over_min_collision_time"]
        rate *= (1 + STEP_COST * entry[f"{state}_at"]) / (1 + STEP_COST * f)
    ranks = int(ranks or scene["numerics"]["mpi_ranks"])
    return rate * ranks * EFFICIENCY_PER_DOUBLING ** math.log2(max(1, ranks))


# How long a shake runs with the early stop (docs/fullsize.md, "The plan"): a run ends at
# tau + stay if tau <= P, else where the stall test fires, p = (m P - tau) / (m - 1) (not before
# its window), else at P; tau from the answer time model (ANSWER_MODEL, calibration.yaml).


def rest_fraction(gamma: float) -> float:
    """The expected fraction of periods with a rest sample at ``gamma`` (REST_FRACTION of the
    calibration)."""
    g, f = zip(*REST_FRACTION)
    return float(np.interp(gamma, g, f))


def scaled_model(factor: float, model: Mapping | None = None) -> dict:
    """The answer time model with every measured answer time ``factor`` times as long: how
    much the plan leans on it."""
    model = model or ANSWER_MODEL
    return {k: ({**v, "times": {s: t * factor for s, t in v["times"].items()}}
                if isinstance(v, dict) and "times" in v else v) for k, v in model.items()}


def answer_time(scene: Mapping, model: Mapping | None = None) -> tuple[float | None, str]:
    """The periods a shake is expected to need to its answer (ANSWER_MODEL), or None and why
    not."""
    model = model or ANSWER_MODEL
    ref, kind = model["reference"], scene["scene"]
    con, vib = scene["contact"], scene["vibration"]
    if scene["container"].get("shape", "cylinder") != "cylinder" or abs(
            scene["container"].get("diameter", 0.0) - ref["container_diameter"]) > 1e-9:
        return None, "no full-size answer time for this container"
    if int(scene["bed"]["grain_count"]) != ref["grain_count"][kind]:
        return None, "no full-size answer time for this bed"
    if kind == "tracer":
        if scene["tracer"]["start"] != "floor" or scene["tracer"]["z"] > scene["tracer"][
                "radius"] + 1e-6:
            return None, "no full-size answer time for this tracer start"
        size = scene["tracer"]["diameter"]
    else:
        size = scene["large"]["mean_diameter"]
    law = model[kind]
    tau = measured_at(law["times"], size)
    if tau is None:
        return None, f"no full-size answer time for {size:g} d"
    factor, basis, grains_counted = 1.0, "answer time model", False
    for key in ("friction_grain_grain", "friction_grain_wall"):
        if (key == "friction_grain_wall" and grains_counted
                and abs(con[key] - con["friction_grain_grain"]) < 1e-9):
            continue    # the wall's friction is the grains' (materials_min): counted with it
        if con[key] < ref[key] - 1e-9:
            # The study's friction rule: the grain-wall contacts' friction is what a wall
            # sweep sets; measured runs at that friction give the factor on the time.
            measured = law.get("frictions", {}).get(key, {}).get(f"{float(con[key]):g}")
            if measured is None:
                return None, f"no full-size answer time below {key} {ref[key]:g}"
            factor *= float(measured["factor"])
            grains_counted = key == "friction_grain_grain"
            basis = (f"answer time model x {measured['factor']:.2f} at {key} "
                     f"{float(con[key]):g} (measured: {', '.join(measured['runs'])})")
    gamma, gamma_ref = vib["gamma"], ref["gamma"]
    if "gamma_saturation" in law:
        gamma = min(gamma, law["gamma_saturation"])
    if "critical_gamma" in law:
        if gamma <= law["critical_gamma"] + 1e-9:
            return None, f"no rise expected at Gamma <= {law['critical_gamma']:g}"
        gamma, gamma_ref = gamma - law["critical_gamma"], gamma_ref - law["critical_gamma"]
    tau *= ((gamma / gamma_ref) ** -law["gamma_exponent"]
            * (vib["amplitude"] / ref["amplitude"]) ** -law["amplitude_exponent"]) * factor
    return tau, basis


def planned_periods(scene: Mapping, expected: bool = True,
                    model: Mapping | None = None) -> tuple[float, str]:
    """Periods the plan counts for a shake, and why. A shake at Gamma <= 1 with the stall test
    is counted to the end of its window (and the period it needs to decide): a bed whose floor
    never pulls away from it faster than g does not move (tested on a real run). Else the
    expected length with the early stop (:func:`answer_time`, the stall test), or all of them
    where the model does not apply; ``expected=False``: all of them, the bound (an early stop
    can only shorten the run, and no stop is certain to come by a given period: the stall test
    at Gamma <= 1 fires at its window only if the tracer does not creep)."""
    early = scene["shake"]["early_stop"] or {}
    periods = int(scene["shake"]["periods"])
    window = early.get("stall_periods")
    if not expected:
        return periods, "early stop" if early.get("stay_periods") else "all"
    if window and scene["vibration"]["gamma"] <= 1.0 + 1e-6:
        return min(periods, int(window) + 1), "stall test, Gamma <= 1"
    if not expected or not early.get("stay_periods"):
        return periods, "early stop" if early.get("stay_periods") else "all"
    tau, why = answer_time(scene, model)
    if tau is None:
        return periods, f"all: {why}"
    if tau <= periods:
        if early.get("after_periods"):
            end = min(periods, arrival_stop_period(tau, early["after_periods"]))
            return end, f"answer at {tau:.0f} T, then {early['after_periods']} periods after it"
        end = min(periods, tau + early["stay_periods"] / rest_fraction(
            scene["vibration"]["gamma"]))
        return end, f"answer at {tau:.0f} T, then {early['stay_periods']} at rest"
    if window:
        m = early["stall_margin"]
        stall = max(float(window) + 1, (m * periods - tau) / (m - 1))
        if stall < periods:
            return stall, f"stalls (answer at {tau:.0f} T)"
    return periods, f"all: answer at {tau:.0f} T, after the run"


def stage_seconds(scene: Mapping, stage: str, table: Mapping | None = None,
                  ranks: int | None = None, bound: bool = False,
                  expected: bool = True, periods: float | None = None,
                  model: Mapping | None = None) -> float:
    """Wall seconds of one stage on its ranks (CPU seconds = this x ranks). ``bound``: every
    stage to its last step (the time a cluster job asks for); else the shake for
    ``periods``, or for :func:`planned_periods` (``expected``)."""
    # A bed at Gamma <= 1 never leaves the floor: "unlifted", every contact closed.
    shaken = stage == "shake" and scene["vibration"]["gamma"] > 1.0 + 1e-6
    steps = stage_steps(scene, stage, bound)
    if stage == "shake" and not bound:
        if periods is None:
            periods = planned_periods(scene, expected, model)[0]
        steps = periods * int(scene["shake"]["steps_per_period"])
    seconds = steps * cost_particles(scene) / speed(
        scene, "shaken" if shaken else "unlifted" if stage == "shake" else "rest", ranks,
        table)
    if stage == "shake":
        seconds += stage_steps(scene, "settle") * cost_particles(scene) / speed(
            scene, "rest", ranks, table)
        seconds += SHAKE_FIXED_CPU_S / int(ranks or scene["numerics"]["mpi_ranks"])
    return seconds


def schedule(jobs: list[tuple[str, float, str | None]], workers: int) -> float:
    """Makespan of jobs (name, seconds, the job it waits for) on ``workers`` slots: longest
    first among the jobs that are ready (the shakes of a bed once it has settled)."""
    done_at: dict[str, float] = {}
    pending = sorted(jobs, key=lambda j: -j[1])
    free = [0.0] * workers
    heapq.heapify(free)
    while pending:
        t = heapq.heappop(free)
        ready = [j for j in pending if j[2] is None or done_at.get(j[2], math.inf) <= t]
        if not ready:
            nxt = min(done_at[j[2]] for j in pending if j[2] in done_at)
            heapq.heappush(free, max(t, nxt))
            continue
        job = ready[0]
        pending.remove(job)
        done_at[job[0]] = t + job[1]
        heapq.heappush(free, t + job[1])
    return max(done_at.values()) if done_at else 0.0


def recorded_scene(stage_dir: Path) -> dict | None:
    """The scene a finished simulation ran: its run's ``scene.json``, or the scene its shake's
    early stop was given; None if neither is there."""
    for recorded, key in ((Path(stage_dir).parent / layout.SCENE, None),
                          (Path(stage_dir) / layout.EARLY_STOP_PLAN, "scene")):
        try:
            other = json.loads(recorded.read_text())
        except (OSError, ValueError):
            continue
        other = other.get(key) if key else other
        if isinstance(other, dict):
            return other
    return None


# What makes a recorded run another simulation than a planned one of the same name, for its
# cost: the steps, the bed, the time step, the frame and the walls.
SAME_COST = (("shake", "steps_per_period"), ("shake", "periods"), ("bed", "grain_count"),
             ("numerics", "timestep"), ("vibration", "frame"), ("container", "walls"),
             ("engine", None))


def measured(stage_dir: Path, scene: Mapping | None = None) -> dict | None:
    """A finished simulation's CPU seconds (and, for a shake, the periods it ran) from its
    ``progress.json`` (and the run's ``post/segregation.csv``); None if it has not finished,
    or if the run's recorded scene (:func:`recorded_scene`) is not that of ``scene`` in its
    steps, bed, time step, frame, walls or engine (another config's run of the same name:
    thesis and thesis-mini share their experiments' names)."""
    progress = stage_dir / layout.PROGRESS
    if not progress.exists():
        return None
    if scene is not None:
        other = recorded_scene(stage_dir)
        if other is None:
            return None

        def value(sc, a, b):
            return sc.get(a) if b is None else (sc.get(a) or {}).get(b)
        if any(value(other, a, b) != value(scene, a, b) for a, b in SAME_COST):
            return None
    try:
        p = json.loads(progress.read_text())
    except ValueError:
        return None
    if p.get("status") != "done" or p.get("cpu_time") is None:
        return None
    out = {"cpu_s": float(p["cpu_time"])}
    if p.get("steps_per_period"):
        out["periods"] = min(p["step"], p["total_steps"]) / p["steps_per_period"]
        row = stage_dir.parent / layout.SEGREGATION
        if row.exists():
            with open(row) as fh:
                first = next(csv.DictReader(fh), None)
            if first and first.get("periods_run"):
                out["periods"] = float(first["periods_run"])
    return out


def plan(experiments: Mapping, table: Mapping | None = None,
         results: str | Path | None = None, model: Mapping | None = None) -> dict:
    """Every simulation of the experiments with its steps and CPU hours, and the totals: the
    shakes as expected with the early stop (:func:`planned_periods`; ``cpu_h``, ``jobs``) and
    to their last period (``bound_cpu_h``, ``bound_jobs``). ``results``: the results folder of
    the study under way; finished simulations count at their measured CPU seconds. ``model``:
    another answer time model (default ANSWER_MODEL)."""
    rows, jobs, bound_jobs = [], [], []
    results = Path(results) if results is not None else None

    def done(*parts, scene=None) -> dict | None:
        return measured(results.joinpath(*parts), scene) if results is not None else None

    same = same_runs(experiments)
    for exp in experiments.values():
        simulated = {r.bed for r in exp.runs if (exp.name, r.name) not in same}
        for bed_name, bed in exp.beds.items():
            if bed_name not in simulated:   # every run on it is another run's simulation
                continue
            total = 0.0
            for stage in ("pack", "relax"):
                ranks = int(bed["numerics"]["mpi_ranks"])
                m = done(exp.name, "beds", bed_name, stage)
                sec = m["cpu_s"] / ranks if m else stage_seconds(bed, stage, table)
                total += sec
                rows.append({"experiment": exp.name, "run": bed_name, "stage": stage,
                             "grains": n_atoms(bed), "steps": stage_steps(bed, stage),
                             "ranks": ranks, "wall_h": sec / 3600, "measured": bool(m),
                             "cpu_h": sec * ranks / 3600, "bound_cpu_h": sec * ranks / 3600})
            job = (f"{exp.name}/{bed_name}", 0.0 if results is not None and all(
                done(exp.name, "beds", bed_name, st) for st in ("pack", "relax")) else total,
                None)
            jobs.append(job)
            bound_jobs.append(job)
        for run in exp.runs:
            s = run.scene
            ranks = int(s["numerics"]["mpi_ranks"])
            if (exp.name, run.name) in same:
                rows.append({"experiment": exp.name, "run": run.name, "stage": "shake",
                             "grains": n_atoms(s), "steps": 0, "periods": 0,
                             "of_periods": int(s["shake"]["periods"]),
                             "basis": "the same simulation as " + "/".join(
                                 same[(exp.name, run.name)]),
                             "ranks": ranks, "early_stop": bool(s["shake"]["early_stop"]),
                             "wall_h": 0.0, "measured": False, "cpu_h": 0.0,
                             "bound_cpu_h": 0.0, "planned": None, "same_as": True})
                continue
            m = done(exp.name, "runs", run.name, "shake", scene=s)
            periods, basis = planned_periods(s, model=model)
            bound_sec = stage_seconds(s, "shake", table, expected=False)
            sec = stage_seconds(s, "shake", table, model=model)
            check = None
            if m:
                # The plan beside the measurement: its length and cost as expected, and its
                # cost for the periods the run did shake (the throughput alone).
                check = {"periods": periods, "basis": basis, "cpu_h": sec * ranks / 3600}
                if "periods" in m:
                    check["cpu_h_for_periods"] = ranks / 3600 * stage_seconds(
                        s, "shake", table, periods=m["periods"])
                sec, periods, basis = m["cpu_s"] / ranks, m.get("periods", periods), "measured"
                bound_sec = sec
            rows.append({"experiment": exp.name, "run": run.name, "stage": "shake",
                         "grains": n_atoms(s),
                         "steps": int(round(periods * s["shake"]["steps_per_period"])),
                         "periods": periods, "of_periods": int(s["shake"]["periods"]),
                         "basis": basis, "ranks": ranks,
                         "early_stop": bool(s["shake"]["early_stop"]), "wall_h": sec / 3600,
                         "measured": bool(m), "cpu_h": sec * ranks / 3600,
                         "bound_cpu_h": bound_sec * ranks / 3600, "planned": check})
            jobs.append((f"{exp.name}/{run.name}", 0.0 if m else sec, f"{exp.name}/{run.bed}"))
            bound_jobs.append((f"{exp.name}/{run.name}", 0.0 if m else bound_sec,
                               f"{exp.name}/{run.bed}"))
    return {"rows": rows, "jobs": jobs, "bound_jobs": bound_jobs,
            "cpu_h": sum(r["cpu_h"] for r in rows),
            "bound_cpu_h": sum(r["bound_cpu_h"] for r in rows),
            "measured_cpu_h": sum(r["cpu_h"] for r in rows if r["measured"]),
            "shake_cpu_h": sum(r["cpu_h"] for r in rows if r["stage"] == "shake")}


def wall_hours(result: Mapping, cores: int, ranks: int = 1, bound: bool = False) -> float:
    """Wall hours of the study with ``snakemake -j cores`` (each job takes ``ranks`` cores):
    as expected, or (``bound``) with every shake to its last period."""
    jobs = result["bound_jobs" if bound else "jobs"]
    return schedule(jobs, max(1, cores // max(1, ranks))) / 3600


def cluster_hours(result: Mapping, jobs_limit: int = 200, bound: bool = False) -> float:
    """Wall hours with the SLURM profile: up to ``jobs_limit`` jobs at once, each on its own
    cores (queue waits not counted)."""
    return schedule(result["bound_jobs" if bound else "jobs"], jobs_limit) / 3600

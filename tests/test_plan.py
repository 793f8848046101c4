"""The plan: steps and CPU hours per simulation, the study's wall time with -jN and on SLURM."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nutshake.studies import calibration
from nutshake.studies import plan as planning
from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import expand

ROOT = Path(__file__).resolve().parent.parent


def test_schedule_is_a_list_schedule_with_dependencies():
    jobs = [("bed", 2.0, None), ("a", 5.0, "bed"), ("b", 3.0, "bed"), ("c", 4.0, None)]
    # Two workers: bed and c start at 0; a starts at 2 (its bed done), b when c ends at 4.
    assert planning.schedule(jobs, 2) == pytest.approx(7.0)
    assert planning.schedule(jobs, 1) == pytest.approx(14.0)
    assert planning.schedule(jobs, 10) == pytest.approx(7.0)      # the bed-a chain


def _thesis_fast_lab() -> dict:
    """thesis-fast with the study's moving 64-facet cylinder everywhere (its former frame;
    now at Gamma 9 and A = 6 d only): the cost model's measured rates
    are the moving mesh's."""
    cfg = load_yaml(ROOT / "config" / "thesis-fast.yaml")
    cfg["vibration"]["frame"] = "lab"
    return cfg


def test_cost_follows_steps_grains_and_state():
    exp = expand(_thesis_fast_lab())["tracer_gamma"]
    runs = {r.name: r.scene for r in exp.runs}
    g1, g3 = runs["tracer4_gamma1"], runs["tracer4_gamma3"]
    # Gamma 1: the bed rides the floor, every contact closed; Gamma 3: shaken, part of every
    # period in flight. On the large bed with its moving mesh at t_c/10 the bed at Gamma 1 costs
    # more per particle-step (measured: 4.9e6 against 6.3e6 particle-steps/s); on the small,
    # shallow one with analytic walls too (7.6e6 against 1.4e7): the measured rates.
    def per_step(s):          # without the fixed cost of a shake (its start, its checks)
        return ((planning.stage_seconds(s, "shake", bound=True) - planning.SHAKE_FIXED_CPU_S)
                / planning.stage_steps(s, "shake"))
    assert per_step(g1) > 1.2 * per_step(g3)
    assert planning.n_atoms(g3) == 6401
    mini = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-mini.yaml"))["tracer_gamma"].runs}
    assert per_step(mini["tracer4_gamma1"]) > 1.5 * per_step(mini["tracer4_gamma3"])


def test_cost_model_known_answers():
    """The cost model's parts by hand, with the calibration's numbers written out: a change of
    a rate, of the size or step cost, of the large-grain weighting or of the MPI efficiency
    moves one of these."""
    runs = {r.name: r.scene for r in expand(_thesis_fast_lab())["tracer_gamma"].runs}
    g3 = runs["tracer4_gamma3"]
    # A full-size bed: its 6401 atoms times the measured size cost of a 4 d tracer, 1.05.
    assert planning.cost_particles(g3) == pytest.approx(6401 * 1.05)
    assert planning.cost_particles(runs["tracer2_gamma3"]) == pytest.approx(6401 * 0.83)
    # A small bed (no size cost measured there): 600 grains and a 3 d tracer that counts as
    # 1 + 1.69 (D/d)^2 grains.
    mini = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-mini.yaml"))["tracer_gamma"].runs}
    small = mini["tracer3_gamma3"]
    ratio = small["tracer"]["diameter"] / small["bed"]["mean_diameter"]
    assert planning.cost_particles(small) == pytest.approx(
        small["bed"]["grain_count"] + 1 + 1.69 * ratio ** 2)
    # The large moving-mesh rate, 5.47e6 particle-steps/s at t_c/10 (6.3e6 measured by the
    # validation, refitted by 1/1.152 on the 138 finished full-size shakes: docs/study/
    # plan-refit), scaled by the step cost 5.6 per unit of dt / t_c: (1 + 5.6 x 0.1) / (1 + 5.6 f).
    f = g3["numerics"]["timestep_over_min_collision_time"]
    rate = 5.47e6 * (1 + 5.6 * 0.1) / (1 + 5.6 * f)
    assert planning.speed(g3, "shaken", ranks=1) == pytest.approx(rate)
    # Two ranks: 2 x 0.9 (the efficiency per doubling); four: 4 x 0.81.
    assert planning.speed(g3, "shaken", ranks=2) == pytest.approx(2 * 0.9 * rate)
    assert planning.speed(g3, "shaken", ranks=4) == pytest.approx(4 * 0.81 * rate)
    # At rest the large mesh bed runs at 1.3e7 with no step cost; at Gamma 1 at 4.25e6 (t_c/10).
    assert planning.speed(g3, "rest", ranks=1) == pytest.approx(1.3e7)
    g1 = runs["tracer4_gamma1"]
    assert planning.speed(g1, "unlifted", ranks=1) == pytest.approx(
        4.25e6 * (1 + 5.6 * 0.1) / (1 + 5.6 * f))
    # 24 periods of the shake, the settling after it (a sixteenth of its check budget) and the
    # fixed 31 CPU s a shake costs beyond its steps.
    steps = 24 * g3["shake"]["steps_per_period"]
    settle = g3["shake"]["settle_checks"] * g3["relax"]["check_steps"] // 16
    assert planning.SHAKE_FIXED_CPU_S == 31.0
    assert planning.stage_seconds(g3, "shake", periods=24) == pytest.approx(
        steps * 6401 * 1.05 / rate + settle * 6401 * 1.05 / 1.3e7 + 31.0)
    # thesis-fast itself (the co-moving frame, the exact cylinder): 6.86e6 shaken, 1.5e7 at
    # rest, 5.30e6 riding the floor (refitted as above).
    fast = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))["tracer_gamma"].runs}
    assert fast["tracer4_gamma3"]["container"]["walls"] == "analytic"
    assert planning.speed(fast["tracer4_gamma3"], "shaken", ranks=1) == pytest.approx(
        6.86e6 * (1 + 5.6 * 0.1) / (1 + 5.6 * f))
    assert planning.speed(fast["tracer4_gamma3"], "rest", ranks=1) == pytest.approx(1.5e7)
    assert planning.speed(fast["tracer4_gamma1"], "unlifted", ranks=1) == pytest.approx(
        5.30e6 * (1 + 5.6 * 0.1) / (1 + 5.6 * f))


# The study's full-size runs committed in the results layout (bench/collect_study.py), each
# with the CPU seconds its engine measured.
COMMITTED_RUNS = [ROOT / "docs" / "study" / "thesis-fast-seed1-facets"]


def test_the_plan_costs_the_committed_full_size_runs_as_measured():
    """An independent reference for the cost model: every full-size shake committed under
    docs/study/thesis-fast-seed1-facets, its measured CPU seconds against the plan's for the periods
    it ran. Those runs shared the two cores with other work (the rates count two jobs on two
    cores; batch 2 ran beside test runs at a load of 4-6), so their engines' CPU seconds came
    out higher than the plan's rates give: planned/measured 0.48-0.95, median 0.61. Each run must be within 0.4-2 and the median within 0.5-1.1, so that a rate, a
    size cost or a step cost wrong by a factor of 2 either way fails it."""
    ratios = {}
    for folder in COMMITTED_RUNS:
        for shake in sorted(folder.glob("*/runs/*/shake")):
            # Each run planned as the scene it recorded (the config has changed since some ran).
            scene = planning.recorded_scene(shake)
            m = planning.measured(shake, scene)
            if m is None:
                continue
            planned = planning.stage_seconds(scene, "shake", periods=m["periods"])
            ratios[f"{shake.parent.parent.parent.name}/{shake.parent.name}"] = planned / m["cpu_s"]
    assert len(ratios) >= 12, sorted(ratios)
    assert all(0.4 <= r <= 2.0 for r in ratios.values()), ratios
    assert 0.5 <= float(np.median(list(ratios.values()))) <= 1.1, ratios


def test_thesis_fast_is_several_times_cheaper_than_the_study_settings():
    fast = planning.plan(expand(load_yaml(ROOT / "config" / "thesis-fast.yaml")))
    study = planning.plan(expand(load_yaml(ROOT / "config" / "thesis.yaml")))
    assert len([r for r in fast["rows"] if r["stage"] == "shake"]) == 78
    # Upper bounds (every shake to its last period): 43 h against 191 h with -j2 here.
    assert planning.wall_hours(fast, 2, bound=True) < 48.0
    assert planning.wall_hours(study, 2, ranks=2, bound=True) > 4 * planning.wall_hours(
        fast, 2, bound=True)
    assert planning.cluster_hours(fast) < planning.wall_hours(fast, 2)
    # As expected with the early stop (#11: the full-size study in a day on this machine).
    assert planning.wall_hours(fast, 2) <= 24.0
    assert planning.wall_hours(fast, 2) < 0.6 * planning.wall_hours(fast, 2, bound=True)
    assert fast["cpu_h"] < fast["bound_cpu_h"]


def test_shakes_at_gamma_1_count_the_stall_window_only():
    runs = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))["tracer_gamma"].runs}
    window = runs["tracer4_gamma1"]["shake"]["early_stop"]["stall_periods"]
    assert planning.planned_periods(runs["tracer4_gamma1"]) == (window + 1,
                                                                 "stall test, Gamma <= 1")
    assert planning.planned_periods(runs["tracer4_gamma3"], expected=False) == (512,
                                                                                "early stop")
    full = planning.stage_seconds(runs["tracer4_gamma1"], "shake", bound=True)
    assert planning.stage_seconds(runs["tracer4_gamma1"], "shake") < 0.15 * full   # 33 of 512
    # The bound counts them to their last period: a tracer that creeps would be stalled later.
    assert planning.planned_periods(runs["tracer4_gamma1"], expected=False) == (512,
                                                                                "early stop")


def test_a_run_that_is_another_runs_simulation_costs_nothing():
    fast = planning.plan(expand(load_yaml(ROOT / "config" / "thesis-fast.yaml")))
    same = [r for r in fast["rows"] if r.get("same_as")]
    # 13 under the friction rule, and the amplitude sweeps' A = 2 (the co-moving frame's box
    # does not follow the amplitude): 17.
    assert len(same) == 17 and all(r["cpu_h"] == r["bound_cpu_h"] == 0.0 for r in same)
    assert {r["basis"] for r in same if r["run"] == "tracer4_mu_gw0.9"} == {
        "the same simulation as tracer_gamma/tracer4_gamma3"}
    # Nor are the beds only they would shake settled: 22 of the 35, and one bed of its own for
    # each of the 10 runs in the lab frame (Gamma 9, A = 6: the study's moving facets).
    assert len([r for r in fast["rows"] if r["stage"] == "relax"]) == 22 + 10
    assert len(fast["jobs"]) == 22 + 10 + 61


def _scenes(config, exp):
    return {r.name: r.scene for r in expand(load_yaml(ROOT / "config" / config))[exp].runs}


def test_the_answer_time_model_meets_the_committed_full_size_runs():
    """The plan's expected answer time of experiment 1 against the rise times measured at full
    size on seeds 1-3 (docs/study/thesis-fast-seed1..3, surface rule): within 25 % of their
    mean for every size at Gamma 2, 3 and 4.70, and the plan's length of a run (answer time,
    then the rest samples of the early stop) at least the measured periods less 25 %."""
    import pandas as pd
    runs = _scenes("thesis-fast.yaml", "tracer_gamma")
    measured = pd.concat([pd.read_csv(ROOT / "docs" / "study" / f"thesis-fast-seed{k}" /
                                      "tracer_gamma" / "segregation.csv") for k in (1, 2, 3)])
    for size in (2, 3, 4):
        for gamma in (2, 3, 4.7008):
            name = f"tracer{size}_gamma{gamma:g}"
            rows = measured[measured["run"] == name]
            arrived = rows[rows["arrived_surface"].astype(bool)]
            assert len(arrived) == 3, name
            tau = planning.answer_time(runs[name])[0]
            mean = arrived["rise_time_surface_periods"].mean()
            assert abs(tau / mean - 1) < 0.25, (name, tau, mean)
            assert planning.planned_periods(runs[name])[0] >= 0.75 * rows["periods_run"].mean()


def test_expected_stall_period_is_where_the_stall_test_fires_on_a_steady_climb():
    """The plan's closed form for a run that would arrive after its last period against
    sampling.stall, the function the early stop calls, on a steady climb."""
    from nutshake.measure import sampling
    scene = _scenes("thesis-fast.yaml", "tracer_gamma")["tracer4_gamma3"]
    early = scene["shake"]["early_stop"]
    P = scene["shake"]["periods"]
    for tau in (600.0, 900.0, 1400.0, 5000.0):
        model = {**planning.ANSWER_MODEL,
                 "tracer": {**planning.ANSWER_MODEL["tracer"], "times": {4.0: tau}}}
        expected, basis = planning.planned_periods(scene, model=model)
        assert basis.startswith("stalls") or expected == P
        # One rest sample a period, climbing from 0 to the target 15 d in tau periods.
        fired = None
        for seen in range(1, P + 1):
            t = np.arange(1, seen + 1, dtype=float)
            verdict = sampling.stall(t, 15.0 * t / tau, 15.0, False, float(seen), scene)
            if verdict and verdict["stalled"]:
                fired = seen
                break
        fired = P if fired is None else fired
        # The test decides once a period: the closed form's period, rounded up.
        assert fired == pytest.approx(math.ceil(expected), abs=1), (tau, expected, fired)
    assert early["stall_margin"] > 1


def _finished(root, exp, run, scene, cpu_s, periods):
    import pandas as pd
    shake = root / exp / "runs" / run / "shake"
    shake.mkdir(parents=True)
    (shake.parent / "scene.json").write_text(json.dumps(scene))
    spp = scene["shake"]["steps_per_period"]
    (shake / "progress.json").write_text(json.dumps({
        "status": "done", "cpu_time": cpu_s, "step": int(periods * spp) + 1000,
        "total_steps": scene["shake"]["steps"], "steps_per_period": spp}))
    (shake.parent / "post").mkdir()
    pd.DataFrame([{"run": run, "periods_run": periods}]).to_csv(
        shake.parent / "post" / "segregation.csv", index=False)


def test_a_study_under_way_is_replanned_from_its_measured_runs(tmp_path):
    exps = expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))
    runs = {r.name: r.scene for r in exps["tracer_gamma"].runs}
    _finished(tmp_path, "tracer_gamma", "tracer4_gamma3", runs["tracer4_gamma3"], 639.0, 59)
    # A run of another config under the same name (thesis-mini's) is not taken for this one.
    mini = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-mini.yaml"))["tracer_gamma"].runs}
    _finished(tmp_path, "tracer_gamma", "tracer4_gamma5", mini["tracer4_gamma5"], 60.0, 30)
    base = planning.plan(exps)
    under_way = planning.plan(exps, results=tmp_path)
    rows = {(r["run"], r["stage"]): r for r in under_way["rows"]}
    g3 = rows[("tracer4_gamma3", "shake")]
    assert g3["measured"] and g3["basis"] == "measured" and g3["periods"] == 59
    assert g3["cpu_h"] == pytest.approx(639.0 / 3600)
    assert not rows[("tracer4_gamma5", "shake")]["measured"]
    assert under_way["measured_cpu_h"] == pytest.approx(639.0 / 3600)
    bound_g3 = next(r for r in base["rows"] if (r["run"], r["stage"]) == ("tracer4_gamma3",
                                                                         "shake"))
    assert under_way["cpu_h"] == pytest.approx(base["cpu_h"] - bound_g3["cpu_h"] + 639.0 / 3600)
    # What is left: the finished run no longer takes a slot.
    assert planning.wall_hours(under_way, 2) < planning.wall_hours(base, 2)


def test_plan_command_prints_the_totals(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "nutshake", "plan",
                           str(ROOT / "config" / "thesis-fast.yaml"), "--calibration",
                           str(tmp_path / "none.json")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "| tracer_gamma | tracer4_gamma3 | shake | 6401 |" in proc.stdout
    assert "wall time with snakemake -j2 here:" in proc.stdout
    assert "wall time with the SLURM profile" in proc.stdout


def test_a_stored_calibration_is_used(tmp_path, monkeypatch):
    # Rates ten times slower, the shakes' fixed cost left out: ten times the CPU.
    monkeypatch.setattr(planning, "SHAKE_FIXED_CPU_S", 0.0)
    cal = tmp_path / "cal.json"
    cal.write_text(json.dumps({"liggghts/mesh/large": {"rest": 1.3e6, "shaken": 5.47e5,
                                                     "unlifted": 4.25e5}}))
    exps = expand(_thesis_fast_lab())
    slow = planning.plan(exps, planning.rates(planning.load_calibration(cal)))
    base = planning.plan(exps)
    assert slow["cpu_h"] == pytest.approx(10 * base["cpu_h"], rel=1e-6)


@pytest.mark.engine
def test_calibration_measures_this_machine(tmp_path):
    out = calibration.calibrate(tmp_path / "work", tmp_path / "cal.json")
    rates = out["liggghts/analytic/small"]
    # Within a factor of three of the rates measured for the project (a loaded machine is
    # slower, a faster one quicker).
    for state in ("rest", "shaken"):
        ref = planning.RATES[("liggghts", "analytic", "small")][state]
        assert ref / 3 < rates[state] < 3 * ref, rates
    assert json.loads((tmp_path / "cal.json").read_text()) == out


def test_a_run_of_another_frame_or_walls_is_not_counted_as_measured(tmp_path):
    """`nutshake plan --results` counts a finished run at its measured CPU only if it ran the
    planned simulation's steps, bed, time step, frame, walls and engine."""
    import json
    scene = _scenes("thesis-fast.yaml", "tracer_gamma")["tracer4_gamma3"]
    shake = tmp_path / "runs" / "tracer4_gamma3" / "shake"
    shake.mkdir(parents=True)
    (shake / "progress.json").write_text(json.dumps(
        {"status": "done", "cpu_time": 1234.0, "step": 10, "total_steps": 10,
         "steps_per_period": 5}))
    (shake.parent / "scene.json").write_text(json.dumps(scene, default=str))
    assert planning.measured(shake, scene) == {"cpu_s": 1234.0, "periods": 2.0}
    for key, sub, other in (("vibration", "frame", "comoving" if scene["vibration"]["frame"]
                             == "lab" else "lab"), ("container", "walls", "other"),
                            ("numerics", "timestep", 1e-5)):
        changed = {**scene, key: {**scene[key], sub: other}}
        assert planning.measured(shake, changed) is None, key
    assert planning.measured(shake, {**scene, "engine": "lammps"}) is None
    assert planning.recorded_scene(shake)["name"] == scene["name"]


def test_the_calibration_scene_is_thesis_minis_in_the_package():
    """`plan --calibrate` reads its scene from the package (no checkout needed): the base
    scene of config/thesis-mini.yaml, shaken 3 periods without an early stop."""
    import yaml

    from nutshake.studies.plan import CALIBRATION_SCENE
    root = Path(__file__).resolve().parent.parent
    mini = yaml.safe_load((root / "config" / "thesis-mini.yaml").read_text())
    cal = yaml.safe_load(CALIBRATION_SCENE.read_text())
    mini.pop("experiments")
    mini["run"].update(periods=3, early_stop_periods=None, checkpoint_interval=3)
    assert {**mini, "name": "calibration"} == cal
    assert "nutshake/studies/data" in CALIBRATION_SCENE.as_posix()

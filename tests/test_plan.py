"""The plan: steps and CPU hours per simulation, the study's wall time with -jN and on SLURM."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from nutshake import plan as planning
from nutshake.config import load_yaml
from nutshake.experiments import expand

ROOT = Path(__file__).resolve().parent.parent


def test_schedule_is_a_list_schedule_with_dependencies():
    jobs = [("bed", 2.0, None), ("a", 5.0, "bed"), ("b", 3.0, "bed"), ("c", 4.0, None)]
    # Two workers: bed and c start at 0; a starts at 2 (its bed done), b when c ends at 4.
    assert planning.schedule(jobs, 2) == pytest.approx(7.0)
    assert planning.schedule(jobs, 1) == pytest.approx(14.0)
    assert planning.schedule(jobs, 10) == pytest.approx(7.0)      # the bed-a chain


def test_cost_follows_steps_grains_and_state():
    exp = expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))["tracer_gamma"]
    runs = {r.name: r.scene for r in exp.runs}
    g1, g3 = runs["tracer4_gamma1"], runs["tracer4_gamma3"]
    # Gamma 1: a bed at rest; Gamma 3: shaken. On the large bed at t_c/10 the shaken bed costs
    # more per particle-step (neighbour lists rebuilt more often), on the small, shallow one
    # less (much of a period in flight, few contacts): the measured rates.
    def per_step(s):
        return planning.stage_seconds(s, "shake", bound=True) / planning.stage_steps(s, "shake")
    assert per_step(g3) > 1.5 * per_step(g1)
    assert planning.n_atoms(g3) == 6401
    mini = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-mini.yaml"))["tracer_gamma"].runs}
    assert per_step(mini["tracer4_gamma1"]) > 1.5 * per_step(mini["tracer4_gamma3"])


def test_thesis_fast_is_several_times_cheaper_than_the_study_settings():
    fast = planning.plan(expand(load_yaml(ROOT / "config" / "thesis-fast.yaml")))
    study = planning.plan(expand(load_yaml(ROOT / "config" / "thesis.yaml")))
    assert len([r for r in fast["rows"] if r["stage"] == "shake"]) == 75
    # Upper bounds (every shake to its last period): 41 h against 191 h with -j2 here.
    assert planning.wall_hours(fast, 2) < 48.0
    assert planning.wall_hours(study, 2, ranks=2) > 4 * planning.wall_hours(fast, 2)
    assert planning.cluster_hours(fast) < planning.wall_hours(fast, 2)


def test_shakes_at_gamma_1_count_the_stall_window_only():
    runs = {r.name: r.scene for r in
            expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))["tracer_gamma"].runs}
    window = runs["tracer4_gamma1"]["shake"]["early_stop"]["stall_periods"]
    assert planning.planned_periods(runs["tracer4_gamma1"]) == (window + 1,
                                                                 "stall test, Gamma <= 1")
    assert planning.planned_periods(runs["tracer4_gamma3"]) == (512, "early stop")
    full = planning.stage_seconds(runs["tracer4_gamma1"], "shake", bound=True)
    assert planning.stage_seconds(runs["tracer4_gamma1"], "shake") < 0.15 * full   # 65 of 512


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


def test_a_stored_calibration_is_used(tmp_path):
    cal = tmp_path / "cal.json"
    cal.write_text(json.dumps({"liggghts/mesh/large": {"rest": 1.3e6, "shaken": 6.3e5}}))
    exps = expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))
    slow = planning.plan(exps, planning.rates(planning.load_calibration(cal)))
    base = planning.plan(exps)
    assert slow["cpu_h"] == pytest.approx(10 * base["cpu_h"], rel=1e-6)


@pytest.mark.engine
def test_calibration_measures_this_machine(tmp_path):
    out = planning.calibrate(tmp_path / "work", tmp_path / "cal.json")
    rates = out["liggghts/analytic/small"]
    # Within a factor of three of the rates measured for the project (a loaded machine is
    # slower, a faster one quicker).
    for state in ("rest", "shaken"):
        ref = planning.RATES[("liggghts", "analytic", "small")][state]
        assert ref / 3 < rates[state] < 3 * ref, rates
    assert json.loads((tmp_path / "cal.json").read_text()) == out

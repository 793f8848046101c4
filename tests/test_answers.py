"""The plan's answer time model refitted on measured runs and checked on others
(nutshake.studies.answers, ``nutshake plan --calibrate-answers``)."""
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.studies import answers
from nutshake.studies import plan as planning

from conftest import ROOT


def synthetic(model, rows, role):
    out = []
    for kind, size, gamma, amp in rows:
        out.append({"run": f"{kind}{size}_g{gamma}_A{amp}", "scene": kind, "size": size,
                    "gamma": gamma, "amplitude": amp, "friction_grain_wall": 0.5,
                    "friction_grain_grain": 0.5, "role": role,
                    "answer_periods": answers.predict(model, kind, size, gamma, amp)})
    return pd.DataFrame(out)


def test_the_fit_recovers_the_law_it_is_given():
    truth = answers.from_calibration(answers.to_calibration(planning.ANSWER_MODEL))
    truth["tracer"]["times"] = {2.0: 120.0, 3.0: 70.0, 4.0: 40.0}
    truth["tracer"]["gamma_exponent"] = truth["tracer"]["amplitude_exponent"] = 1.1
    truth["bidisperse"]["times"] = {4.0: 11.0}
    table = synthetic(truth, [("tracer", s, g, a) for s in (2.0, 3.0, 4.0)
                              for g, a in ((3.0, 2.0), (5.0, 2.0), (9.0, 0.7))]
                      + [("bidisperse", 4.0, 3.0, 2.0), ("bidisperse", 4.0, 5.0, 1.2)], "fit")
    model = answers.fit(table, planning.ANSWER_MODEL)
    assert_allclose([model["tracer"]["times"][s] for s in (2.0, 3.0, 4.0)], [120, 70, 40],
                    rtol=1e-9)
    assert_allclose(model["tracer"]["gamma_exponent"], 1.1, rtol=1e-9)
    assert_allclose(model["bidisperse"]["times"][4.0], 11.0, rtol=1e-9)
    # Sizes the fit has no runs of keep the base model's times.
    assert model["bidisperse"]["times"][2.0] == planning.ANSWER_MODEL["bidisperse"]["times"][2.0]
    check = synthetic(truth, [("tracer", 4.0, 2.0, 2.0), ("tracer", 3.0, 4.7, 2.0)], "check")
    checked = answers.check(model, pd.concat([table, check]))
    assert len(checked) == 2
    assert_allclose(checked["error"], 0.0, atol=1e-9)
    assert answers.total_error(checked) == pytest.approx(0.0, abs=1e-9)


def test_runs_off_the_reference_frictions_are_neither_fitted_nor_checked():
    table = synthetic(planning.ANSWER_MODEL, [("tracer", 4.0, 3.0, 2.0)], "check")
    table.loc[0, "friction_grain_wall"] = 0.3
    assert len(answers.check(planning.ANSWER_MODEL, table)) == 0


def test_a_table_without_its_columns_is_refused(tmp_path):
    bad = tmp_path / "bad.csv"
    pd.DataFrame([{"run": "a", "scene": "tracer"}]).to_csv(bad, index=False)
    with pytest.raises(ValueError, match="lacks the columns size, gamma"):
        answers.read_table(bad)
    table = synthetic(planning.ANSWER_MODEL, [("tracer", 4.0, 3.0, 2.0)], "fitted")
    table.to_csv(bad, index=False)
    with pytest.raises(ValueError, match="role must be 'fit' or 'check', not fitted"):
        answers.read_table(bad)


def test_plan_refits_the_answers_and_plans_with_them(tmp_path):
    truth = answers.from_calibration(answers.to_calibration(planning.ANSWER_MODEL))
    truth["tracer"]["times"] = {2.0: 200.0, 3.0: 150.0, 4.0: 100.0}
    table = synthetic(truth, [("tracer", s, g, 2.0) for s in (2.0, 3.0, 4.0)
                              for g in (3.0, 5.0)], "fit")
    path = tmp_path / "answers.csv"
    table.to_csv(path, index=False)
    cal = tmp_path / "cal.json"

    def plan(*extra):
        proc = subprocess.run([sys.executable, "-m", "nutshake", "plan",
                               str(ROOT / "config" / "thesis-fast.yaml"), "--quiet",
                               "--calibration", str(cal), *extra],
                              capture_output=True, text=True, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout

    before = plan()
    after = plan("--calibrate-answers", str(path))
    assert "answer time model fitted on 6 runs" in after and "4 d 100.0 T" in after
    stored = json.loads(cal.read_text())["answer_model"]
    assert stored["tracer"]["times"]["4"] == pytest.approx(100.0)
    # Twice the answer times: more hours, and the plan says its model was refitted.
    hours = [float(t.split("total CPU, as expected: ")[1].split(" h")[0])
             for t in (before, after)]
    assert hours[1] > hours[0] and "answer times refitted" in after
    assert "answer times refitted" in plan()      # stored: used again without refitting


def test_a_measured_low_friction_run_gives_the_plan_its_factor():
    base = answers.from_calibration(answers.to_calibration(planning.ANSWER_MODEL))
    base["tracer"].pop("frictions", None)           # a model with no friction measured yet
    table = synthetic(base, [("tracer", 4.0, 3.0, 2.0), ("tracer", 3.0, 3.0, 2.0)], "fit")
    low = table.copy()
    low["friction_grain_wall"] = 0.3
    low["answer_periods"] *= 0.65
    low["run"] += "_mu_gw0.3"
    ended = table.iloc[[0]].copy()          # no answer: ended by its lost grains at 1.2 tau
    ended["friction_grain_wall"] = 0.1
    ended["ended_periods"] = 1.2 * ended["answer_periods"]
    ended["answer_periods"] = float("nan")
    model = answers.fit(pd.concat([table, low, ended], ignore_index=True), base)
    f = model["tracer"]["frictions"]["friction_grain_wall"]
    assert f["0.3"]["factor"] == pytest.approx(0.65) and len(f["0.3"]["runs"]) == 2
    assert f["0.1"]["factor"] == pytest.approx(1.2)
    runs = {r.name: r.scene for r in planning_runs("tracer_wall_friction")}
    tau, why = planning.answer_time(runs["tracer4_mu_gw0.3"], model)
    ref, _ = planning.answer_time(runs["tracer4_mu_gw0.5"], model)
    assert tau == pytest.approx(0.65 * ref) and "x 0.65 at friction_grain_wall 0.3" in why
    # Without a measurement at that friction: no answer time, the run counted to its end.
    assert planning.answer_time(runs["tracer4_mu_gw0.3"], base)[0] is None


def planning_runs(exp):
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    return expand(load_yaml(ROOT / "config" / "thesis-fast.yaml"))[exp].runs

"""Runs that are the very simulation of another are shaken once (nutshake.derive.experiments
.same_runs), and every experiment's table reads the one that was."""
import copy

import pandas as pd
import pytest

from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import (expand, run_files, run_fingerprint, same_runs,
                                         simulated_as, table_rows)
from nutshake.measure import tables

from conftest import ROOT


@pytest.fixture(scope="module")
def thesis_fast():
    return load_yaml(ROOT / "config" / "thesis-fast.yaml")


def test_the_friction_rule_makes_the_wall_sweep_at_and_above_the_grains_one_run(thesis_fast):
    same = same_runs(expand(thesis_fast))
    assert len(same) == 17
    for tracer in (2, 3, 4):
        for mu in ("0.5", "0.7", "0.9"):
            assert same[("tracer_wall_friction", f"tracer{tracer}_mu_gw{mu}")] == (
                "tracer_gamma", f"tracer{tracer}_gamma3")
    for exp, run in (("bidisperse_wall_friction", "mu_gw0.5"),
                     ("bidisperse_wall_friction", "mu_gw0.9"),
                     ("bidisperse_grain_friction", "mu_gg0.5")):
        assert same[(exp, run)] == ("bidisperse_gamma", "large4_gamma3")
    # Below the grains' friction the wall friction is the contacts' own: simulated.
    assert ("tracer_wall_friction", "tracer4_mu_gw0.3") not in same
    # In the co-moving frame the box does not follow the amplitude: the amplitude sweep's A = 2
    # is the Gamma sweep's Gamma 3 run (tracer and bidisperse).
    for tracer in (2, 3, 4):
        assert same[("tracer_amplitude", f"tracer{tracer}_A2")] == ("tracer_gamma",
                                                                   f"tracer{tracer}_gamma3")
    assert same[("bidisperse_amplitude", "A2")] == ("bidisperse_gamma", "large4_gamma3")
    # The grain sweep's 0.7 changes the grain-grain contacts.
    assert ("bidisperse_grain_friction", "mu_gg0.7") not in same


def test_a_table_reads_a_shared_run_from_the_run_it_is_simulated_as(thesis_fast):
    """The pipeline's table rule and bench/collect_study.py --tables take their rows from
    table_rows and their files from run_files (through simulated_as)."""
    experiments = expand(thesis_fast)
    same = same_runs(experiments)
    wall = experiments["tracer_wall_friction"]
    rows = {row[0]: row for row in table_rows(wall, same)}
    assert [r.name for r in wall.runs] == list(rows)
    assert rows["tracer3_mu_gw0.7"][3] == "tracer_gamma/tracer3_gamma3"
    assert rows["tracer3_mu_gw0.3"][3] is None
    assert rows["tracer3_mu_gw0.3"][2] == wall.runs[[r.name for r in wall.runs]
                                                     .index("tracer3_mu_gw0.3")].values
    assert simulated_as(wall, "tracer3_mu_gw0.7", same) == ("tracer_gamma", "tracer3_gamma3")
    assert simulated_as(wall, "tracer3_mu_gw0.3", same) == ("tracer_wall_friction",
                                                            "tracer3_mu_gw0.3")
    files = run_files("R", wall, same, "post/segregation.csv")
    assert len(files) == len(wall.runs)
    by_run = dict(zip((r.name for r in wall.runs), files))
    assert by_run["tracer3_mu_gw0.7"] == "R/tracer_gamma/runs/tracer3_gamma3/post/segregation.csv"
    assert by_run["tracer3_mu_gw0.3"] == ("R/tracer_wall_friction/runs/tracer3_mu_gw0.3/"
                                          "post/segregation.csv")


def test_in_the_lab_frame_the_amplitude_sweeps_box_makes_another_simulation(thesis_fast):
    """With the moving container the box is sized for the sweep's largest amplitude (A = 6):
    its A = 2 bed is another simulation than the Gamma sweep's, and is kept."""
    cfg = copy.deepcopy(thesis_fast)
    cfg["vibration"]["frame"] = "lab"
    same = same_runs(expand(cfg))
    assert len(same) == 13
    assert ("tracer_amplitude", "tracer4_A2") not in same
    assert same[("tracer_wall_friction", "tracer4_mu_gw0.9")] == ("tracer_gamma",
                                                                  "tracer4_gamma3")


def test_with_pair_friction_every_wall_friction_is_its_own_run(thesis_fast):
    cfg = copy.deepcopy(thesis_fast)
    cfg["contact"]["friction_rule"] = "pair"
    same = same_runs(expand(cfg))
    assert not any(exp.endswith("wall_friction") and "0.5" not in run
                   for exp, run in same)
    # The 0.5 runs are still the Gamma sweep's Gamma 3 run.
    assert same[("tracer_wall_friction", "tracer4_mu_gw0.5")] == ("tracer_gamma",
                                                                  "tracer4_gamma3")


def test_the_fingerprint_sees_every_physical_value(thesis_fast):
    cfg = copy.deepcopy(thesis_fast)
    exps = expand(cfg)
    exp = exps["tracer_gamma"]
    run = exp.runs[0]
    before = run_fingerprint(exp, run)
    cfg["contact"]["gamma_n"] *= 1.01
    exp2 = expand(cfg)["tracer_gamma"]
    assert run_fingerprint(exp2, exp2.runs[0]) != before
    cfg = copy.deepcopy(thesis_fast)
    cfg["seed"] = 2
    exp3 = expand(cfg)["tracer_gamma"]
    assert run_fingerprint(exp3, exp3.runs[0]) != before


def test_a_shared_run_appears_in_the_table_under_its_own_name(tmp_path):
    result = tmp_path / "segregation.csv"
    pd.DataFrame([{"run": "tracer4_gamma3", "periods_run": 40, "arrived_surface": True,
                   "rise_time_surface_periods": 35.0}]).to_csv(result, index=False)
    table = tables.experiment_table(
        [str(result), str(result)],
        [["tracer4_mu_gw0.5", "tracer4_mu_gw0.5", {"contact.friction_grain_wall": 0.5},
          "tracer_gamma/tracer4_gamma3"],
         ["tracer4_mu_gw0.9", "tracer4_mu_gw0.9", {"contact.friction_grain_wall": 0.9},
          "tracer_gamma/tracer4_gamma3"]],
        ["contact.friction_grain_wall"], tmp_path / "t.csv", tmp_path / "s.csv")
    assert table["run"].tolist() == ["tracer4_mu_gw0.5", "tracer4_mu_gw0.9"]
    assert table["simulated_as"].tolist() == ["tracer_gamma/tracer4_gamma3"] * 2
    assert table["rise_time_surface_periods"].tolist() == [35.0, 35.0]
    assert table["contact.friction_grain_wall"].tolist() == [0.5, 0.9]

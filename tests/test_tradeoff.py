"""The trade-off study: variants expanded from config, the per-variant table, the Pareto front
and the recommended setting, the `tradeoff` target's plan."""
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from nutshake.derive.config import ConfigError
from nutshake.derive.experiments import expand
from nutshake.studies.tradeoff import pareto_front, recommended, run_rows, variant_table

ROOT = Path(__file__).resolve().parent.parent


def test_tradeoff_config_expands_one_knob_at_a_time():
    exp = expand(yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text()))["tradeoff"]
    assert exp.reference == "reference" and exp.swept == ["variant", "seed"]
    runs = {r.name: r for r in exp.runs}
    ref = runs["reference_seed1"].scene
    assert len(runs) == 3 * len({r.values["variant"] for r in exp.runs})
    # One knob each: the time step follows the fraction, stiffness keeps the restitution.
    dt = runs["dt_1_100_seed1"].scene
    assert dt["numerics"]["timestep"] == pytest.approx(ref["numerics"]["timestep"] / 4)
    soft = runs["stiffness_1_16_seed1"].scene
    assert soft["contact"]["kn"] == pytest.approx(ref["contact"]["kn"] / 16)
    for p_soft, p_ref in zip(soft["contact"]["pairs"], ref["contact"]["pairs"]):
        assert p_soft["restitution"] == pytest.approx(p_ref["restitution"], rel=1e-9)
        assert p_soft["collision_time"] == pytest.approx(4 * p_ref["collision_time"], rel=1e-9)
    assert runs["comoving_seed1"].scene["container"]["walls"] == "analytic"
    assert runs["mesh_16_seed1"].scene["container"]["mesh_segments"] == 16
    # The output cadence changes only the shake: those runs shake the reference's beds.
    assert runs["cadence_4_seed2"].bed == runs["reference_seed2"].bed
    assert runs["skin_0.4_seed2"].bed != runs["reference_seed2"].bed
    # Runs keep the configured order of the variants.
    assert [r.values["variant"] for r in exp.runs][:3] == ["reference"] * 3


def test_a_reference_must_be_a_variant():
    cfg = {"experiments": {"t": {"variants": {"a": {}}, "reference": "b", "sweep": {}}}}
    with pytest.raises(ConfigError, match="experiments.t.reference"):
        expand(cfg)
    with pytest.raises(ConfigError, match="experiments.t.variants"):
        expand({"experiments": {"t": {"variants": ["a"], "sweep": {}}}})


def rows(spec):
    """Rows as run_rows makes them, from (variant, cpu, time or nan, packing) tuples."""
    out = []
    for i, (v, cpu, t, phi) in enumerate(spec):
        out.append({"run": f"{v}_{i}", "variant": v, "seed": i % 3 + 1, "cpu_time": cpu,
                    "shake_cpu_time": 0.8 * cpu, "answered": not math.isnan(t),
                    "time_periods": t, "packing_fraction": phi,
                    "packing_fraction_bulk": np.nan, "bed_height": 10.0})
    return pd.DataFrame(out)


def test_variant_table_errors_against_the_reference_spread():
    table = variant_table(rows([
        ("ref", 100, 10.0, 0.60), ("ref", 110, 12.0, 0.61), ("ref", 90, 14.0, 0.59),
        ("fast", 50, 13.0, 0.605), ("fast", 50, 14.0, 0.60), ("fast", 50, 12.0, 0.60),
        ("wrong", 20, 20.0, 0.60), ("wrong", 20, 21.0, 0.60), ("wrong", 20, 19.0, 0.60),
        ("lost", 10, np.nan, 0.60), ("lost", 10, 12.0, 0.60), ("lost", 10, 12.0, 0.60),
        ("slow", 400, 12.0, 0.60), ("slow", 400, 12.1, 0.60), ("slow", 400, 11.9, 0.60),
    ]), "ref").set_index("variant")
    assert table.loc["ref", "reference_spread"] == pytest.approx(2.0)
    assert table.loc["fast", "time_error"] == pytest.approx(1.0)
    assert table.loc["fast", "speedup"] == pytest.approx(2.0)
    assert table.loc["fast", "packing_measure"] == "packing_fraction"   # no bulk estimate
    assert table.loc["fast", "inside_spread"]
    assert not table.loc["wrong", "inside_spread"]            # 8 periods off
    assert not table.loc["lost", "inside_spread"]             # a seed gave no answer
    assert table.loc["slow", "inside_spread"]
    assert table.loc["fast", "packing_inside_spread"]
    assert table.loc["ref", "packing_reference_spread"] == pytest.approx(0.01)
    assert table.loc["lost", "answered"] == 2
    best = recommended(table.reset_index(), "ref")
    assert best["variant"] == "fast"


def test_pareto_front():
    cost = np.array([1.0, 0.5, 0.2, 2.0, 0.5])
    err = np.array([0.0, 1.0, 5.0, 0.5, 2.0])
    assert pareto_front(cost, err).tolist() == [True, True, True, False, False]
    assert not pareto_front(np.array([1.0]), np.array([np.nan]))[0]


def test_no_variant_inside_the_spread_recommends_none():
    table = variant_table(rows([("ref", 100, 10.0, 0.6), ("ref", 100, 10.5, 0.6),
                                ("x", 10, 30.0, 0.6), ("x", 10, 31.0, 0.6)]), "ref")
    assert recommended(table, "ref") is None
    with pytest.raises(ValueError, match="reference variant 'nope'"):
        variant_table(rows([("ref", 1, 1.0, 0.6)]), "nope")


def test_run_rows_read_the_benchmarks_beds_and_results(tmp_path):
    bench = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    files = {}
    for stage, cpu in (("pack", 3.0), ("relax", 4.0), ("shake", 20.0)):
        files[stage] = tmp_path / f"{stage}.tsv"
        files[stage].write_text(bench + f"{cpu + 1}\t0:00:0{cpu:.0f}\t1\t1\t1\t1\t0\t0\t90\t{cpu}\n")
    (tmp_path / "bed.json").write_text('{"packing_fraction": 0.55, "packing_fraction_bulk": '
                                       '0.6, "bed_height": 9.5}')
    pd.DataFrame([{"crossed": True, "crossing_time_periods": 12.5, "periods_run": 25}]).to_csv(
        tmp_path / "seg.csv", index=False)
    df = run_rows([{"run": "r", "variant": "v", "seed": 1, "result": tmp_path / "seg.csv",
                    "bed": tmp_path / "bed.json", "benchmarks": files,
                    "settings": {"setting_kn": 1e5}}])
    row = df.iloc[0]
    assert row["cpu_time"] == pytest.approx(27.0) and row["shake_wall_time"] == pytest.approx(21)
    assert row["answered"] and row["time_periods"] == 12.5 and row["setting_kn"] == 1e5


def test_tradeoff_target_plans_every_variant(tmp_path):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d",
           str(tmp_path), "tradeoff", "-n", "--configfile", str(ROOT / "config" / "params.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    exp = expand(yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text()))["tradeoff"]
    assert re.search(rf"^shake\s+{len(exp.runs)}$", proc.stdout, re.M)
    assert re.search(rf"^pack\s+{len(exp.beds)}$", proc.stdout, re.M)
    assert re.search(r"^tradeoff_report\s+1$", proc.stdout, re.M)
    # `all` of the default config does not run the study.
    proc = subprocess.run([c if c != "tradeoff" else "all" for c in cmd], capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "tradeoff_report" not in proc.stdout

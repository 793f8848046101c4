"""Seeds until each answer is decided (config `seeds`, nutshake.studies.seeds): the intervals
against known answers, their coverage over many synthetic draws, the adaptive loop driven by
a synthetic answer generator (it stops where it should, never runs a seed twice), the stable
names of the beds as seeds are added, and the loop end to end on the tiny scene."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.config import ConfigError
from nutshake.derive.experiments import Experiment, Run, expand, run_name_of
from nutshake.io import layout
from nutshake.io.readers import read_seed_counts
from nutshake.measure.intervals import answer_interval, seeds_needed, t975, target_met
from nutshake.run.workflow import load_experiments
from nutshake.studies import seeds as seeded

ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent
SEEDING = {"min": 3, "max": 10, "target": 4.0, "target_unit": "periods", "answer": "surface"}


def test_t_quantiles_and_the_interval_of_three_seeds():
    assert_allclose([t975(1), t975(2), t975(10), t975(30)], [12.706, 4.303, 2.228, 2.042],
                    atol=1e-3)
    assert_allclose(t975(60), 2.000, atol=2e-3)           # the series beyond the table
    iv = answer_interval([10.0, 12.0, 14.0], [True, True, True])
    assert iv["method"] == "t" and iv["n"] == 3
    assert_allclose(iv["estimate"], 12.0)
    assert_allclose(iv["half_width"], 4.3027 * 2.0 / math.sqrt(3), rtol=1e-4)
    assert_allclose([iv["low"], iv["high"]], [12.0 - iv["half_width"], 12.0 + iv["half_width"]])
    assert target_met(iv, 5.0) and not target_met(iv, 4.0)
    assert target_met(iv, 0.42, "relative") and not target_met(iv, 0.41, "relative")
    one = answer_interval([10.0], [True])
    assert one["method"] == "none" and math.isinf(one["half_width"])


def test_censored_seeds_are_not_before_their_end_never_an_arrival():
    some = answer_interval([20.0, 24.0, 60.0], [True, True, False])
    assert some["method"] == "kaplan-meier" and some["censored"] == 1
    assert_allclose(some["estimate"], 24.0)               # the Kaplan-Meier median
    most = answer_interval([20.0, 60.0, 60.0], [True, False, False])
    assert math.isnan(most["estimate"]) and math.isinf(most["half_width"])
    assert not target_met(most, 1e9)


def test_the_seeds_a_spread_needs():
    # t(n-1) sd / sqrt(n) <= 3 T at sd = 2 T: n = 5 (2.48 T; at 4 seeds 3.18 T).
    assert seeds_needed(2.0, 3.0, 2, 12) == 5
    assert seeds_needed(10.0, 3.0, 2, 12) == 12           # the maximum, never met
    assert seeds_needed(2.0, 3.0, 7, 12) == 7             # never fewer than run already
    assert seeds_needed(float("nan"), 3.0, 3, 8) == 8


def test_t_intervals_cover_the_true_mean_95_percent_of_the_time():
    rng = np.random.default_rng(46)
    for n in (3, 5):
        draws = rng.normal(50.0, 6.0, size=(4000, n))
        hits = 0
        for d in draws:
            iv = answer_interval(d, np.ones(n, bool))
            hits += iv["low"] <= 50.0 <= iv["high"]
        assert 0.94 <= hits / len(draws) <= 0.96, (n, hits / len(draws))


# --- the loop, driven by a synthetic answer generator ------------------------------------------

class Generator:
    """Known answers: setting -> (mean, sd) in T, a seed's answer drawn from its own random
    stream (the same seed always gives the same answer); above ``end`` T it is censored."""

    def __init__(self, settings, end=math.inf, draw=0):
        self.settings, self.end, self.draw = settings, end, draw
        self.simulated = []

    def answer(self, setting, seed):
        mean, sd = self.settings[setting]
        rng = np.random.default_rng([self.draw, seed, sum(map(ord, setting))])
        return float(rng.normal(mean, sd))

    def experiment(self, counts, seeding):
        runs = []
        for setting in self.settings:
            n = min(max(counts.get(key(setting), seeding["min"]), seeding["min"]),
                    seeding["max"])
            runs += [Run("synthetic", f"{setting}_seed{k}", f"seed{k}",
                         {"x": setting, "seed": k}, {}) for k in range(1, n + 1)]
        return {"synthetic": Experiment("synthetic", "", "tracer", ["x", "seed"], runs=runs)}

    def run_round(self, results, experiments):
        rows = []
        folder = results / "synthetic"
        done = set()
        old = folder / layout.EXPERIMENT_TABLE
        if old.exists():
            done = set(pd.read_csv(old)["run"])
        for run in experiments["synthetic"].runs:
            if run.name not in done:
                self.simulated.append(run.name)
            t = self.answer(run.values["x"], run.values["seed"])
            arrived = t <= self.end
            rows.append({"run": run.name, "x": run.values["x"], "seed": run.values["seed"],
                         "periods_run": t if arrived else self.end,
                         "arrived_surface": arrived,
                         "rise_time_surface_periods": t if arrived else float("nan")})
        folder.mkdir(parents=True, exist_ok=True)
        pd.DataFrame(rows).to_csv(old, index=False)
        return 0


def _loop(tmp_path, gen, seeding):
    return seeded.run_rounds(lambda counts: gen.experiment(counts.get("synthetic", {}), seeding),
                             seeding, lambda exps: gen.run_round(tmp_path, exps), tmp_path,
                             say=lambda line: None)


def key(setting):
    """A synthetic setting's name as the loop names it (its swept value x)."""
    return run_name_of({"x": setting})


def setting_rows(rows):
    return {r["setting"]: r for r in rows if "state" not in r}


def test_the_loop_stops_where_it_should_and_runs_each_seed_once(tmp_path):
    gen = Generator({"calm": (40.0, 1.5), "wild": (40.0, 12.0)})
    rows = setting_rows(_loop(tmp_path, gen, SEEDING))
    counts = read_seed_counts(tmp_path)["synthetic"]
    # calm: decided with few seeds; wild: its interval stays wider than 4 T up to seeds.max.
    calm, wild = rows[key("calm")], rows[key("wild")]
    assert calm["decision"] == "decided" and calm["half_width"] <= 4.0
    assert counts[key("calm")] < 6
    assert wild["decision"].startswith("undecided at seeds.max") and counts[key("wild")] == 10
    assert wild["half_width"] > 4.0
    assert len(gen.simulated) == len(set(gen.simulated)) == \
        counts[key("calm")] + counts[key("wild")]
    # Resumed (run again on the same folder): nothing more runs, nothing is re-run.
    before = list(gen.simulated)
    _loop(tmp_path, gen, SEEDING)
    assert gen.simulated == before


def test_censored_settings_get_seeds_until_their_median_is_bounded(tmp_path):
    # Half the seeds answer after the runs' end (60 T): no median from 3 seeds.
    gen = Generator({"late": (60.0, 8.0)}, end=60.0)
    late = setting_rows(_loop(tmp_path, gen, {**SEEDING, "max": 6}))[key("late")]
    assert late["method"] == "kaplan-meier"
    assert late["censored"] >= 1
    assert read_seed_counts(tmp_path)["synthetic"][key("late")] == 6


def test_the_adaptive_loop_covers_the_true_mean_about_95_percent_of_the_time(tmp_path):
    """Over 300 independent studies of one setting (mean 50 T, sd 6 T, target 4 T, 3-16
    seeds: about 12 seeds meet it at the true spread), the final interval holds the true mean
    in about 95 % of them."""
    hits, decided, seeds = 0, 0, []
    for draw in range(300):
        gen = Generator({"s": (50.0, 6.0)}, draw=draw)
        row = setting_rows(_loop(tmp_path / str(draw), gen, {**SEEDING, "max": 16}))[key("s")]
        hits += row["low"] <= 50.0 <= row["high"]
        decided += row["decision"] == "decided"
        seeds.append(row["seeds"])
    assert 0.90 <= hits / 300 <= 0.99, hits / 300
    assert decided >= 270, decided
    assert 8 <= np.median(seeds) <= 14, np.median(seeds)


def test_a_damaged_record_is_named(tmp_path, tiny_config):
    (tmp_path / "e").mkdir()
    (tmp_path / "e" / layout.SEED_RECORD).write_text("{not json")
    with pytest.raises(ValueError, match="seeds.json.*unreadable"):
        read_seed_counts(tmp_path)
    cfg = tiny_config(seeds={"min": 2, "max": 3})
    with pytest.raises(ConfigError, match="seeds"):
        load_experiments(cfg, results=tmp_path)


def test_beds_keep_their_names_as_seeds_are_added(tiny_config):
    cfg = tiny_config(seeds={"min": 2, "max": 4})
    cfg["experiments"] = {"g": {"sweep": {"vibration.gamma": [3.0, 4.0],
                                          "vibration.amplitude": [1.0, 1.5]}}}
    first = {r.name: r.bed for r in expand(cfg)["g"].runs}
    assert sorted(first) == sorted(f"gamma{g}_A{a}_seed{s}" for g in (3, 4) for a in (1, 1.5)
                                   for s in (1, 2))
    more = {r.name: r.bed for r in expand(cfg, {"g": {"gamma3_A1": 4}})["g"].runs}
    assert {k: v for k, v in more.items() if k in first} == first
    assert more["gamma3_A1_seed3"] == first["gamma3_A1_seed1"].replace("seed1", "seed3")
    assert "gamma4_A1_seed3" not in more
    with pytest.raises(ConfigError, match="seeds.min"):
        expand(tiny_config(seeds={"min": 5, "max": 4}))


@pytest.mark.engine
def test_the_loop_end_to_end_on_the_tiny_scene(tmp_path, tiny_config):
    """`nutshake seeds` on the tiny scene (3 periods: the tracer does not arrive, every seed is
    censored): round 1 runs seeds 1 and 2, no median, one seed added; round 2 runs seed 3 and
    stops at seeds.max. The first seeds' shakes are not run again."""
    import yaml
    cfg = tiny_config(seeds={"min": 2, "max": 3, "target": 1.0})
    cfg["experiments"] = {"tiny_seeds": {"description": "seeds of the tiny scene",
                                         "sweep": {"vibration.gamma": [3.0]}}}
    (tmp_path / "seeds.yaml").write_text(yaml.safe_dump(cfg))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "nutshake", "seeds", "seeds.yaml", "-j2"],
                          cwd=tmp_path, capture_output=True, text=True, env=env, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-3000:]
    record = json.loads((tmp_path / "results" / "tiny_seeds" / layout.SEED_RECORD).read_text())
    assert record["seeds"] == {"gamma3": 3}
    table = pd.read_csv(tmp_path / "results" / "tiny_seeds" / layout.EXPERIMENT_TABLE)
    assert sorted(table["run"]) == ["gamma3_seed1", "gamma3_seed2", "gamma3_seed3"]
    assert "round 1: 1 setting(s) given more seeds" in proc.stderr
    assert "round 2: 0 setting(s) given more seeds" in proc.stderr
    assert "undecided at seeds.max (3)" in proc.stdout
    series = tmp_path / "results" / "tiny_seeds" / "runs" / "gamma3_seed1" / layout.SERIES
    stamp = series.stat().st_mtime_ns
    again = subprocess.run([sys.executable, "-m", "nutshake", "seeds", "seeds.yaml", "-j2"],
                           cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    assert series.stat().st_mtime_ns == stamp
    report = subprocess.run([sys.executable, "-m", "nutshake", "seeds", "seeds.yaml",
                             "--report"], cwd=tmp_path, capture_output=True, text=True, env=env)
    assert "| tiny_seeds | gamma3 |  | 3 |" in report.stdout


def test_the_plan_of_a_seeded_config_counts_the_seeds_given(tmp_path, tiny_config):
    """`nutshake plan` on a config with seeds: the runs of the seeds recorded so far (min where
    none is), and a line saying what the measured spreads ask for next."""
    import yaml
    cfg = tiny_config(seeds={"min": 2, "max": 4})
    cfg["experiments"] = {"s": {"sweep": {"vibration.gamma": [3.0, 4.0]}}}
    (tmp_path / "seeded.yaml").write_text(yaml.safe_dump(cfg))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def plan():
        proc = subprocess.run([sys.executable, "-m", "nutshake", "plan", "seeded.yaml",
                               "--calibration", str(tmp_path / "none.json")], cwd=tmp_path,
                              capture_output=True, text=True, env=env)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout
    out = plan()
    assert "# plan for seeded.yaml: 4 runs" in out
    assert "seeds: 2 to 4 a setting" in out and "ask for 0 run(s) more" in out
    seeded.write_counts(tmp_path / "results", "s", {"gamma3": 4})
    assert "# plan for seeded.yaml: 6 runs" in plan()

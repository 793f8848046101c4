"""The rest test's velocity condition and the tracer-in-flight logic on real engine output: a
committed full-size LIGGGHTS run (docs/study/thesis-fast-seed1, the 2 d tracer at Gamma 3,
seed 1: 100 periods, 16 outputs a period) whose series has bed_vz and one rest sample with the
tracer in flight above the resting bed. The rest samples and the in-flight flags are made
again from its series and set against the committed trajectory table. Offline: no engine."""
from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import expand
from nutshake.io.readers import read_series, read_table
from nutshake.measure import sampling

from conftest import ROOT

RUN = ROOT / "docs" / "study" / "thesis-fast-seed1" / "tracer_gamma"


@pytest.fixture(scope="module")
def real():
    cfg = load_yaml(ROOT / "config" / "thesis-fast.yaml")
    cfg["seed"] = 1
    run = next(r for r in expand(cfg)["tracer_gamma"].runs if r.name == "tracer2_gamma3")
    series = read_series(RUN / "runs" / run.name / "shake" / "series.dat")
    bed = json.loads((RUN / "beds" / run.bed / "relax" / "bed.json").read_text())
    table = read_table(RUN / "runs" / run.name / "post" / "trajectory.csv")
    return run.scene, series, bed, table


def test_the_series_is_real_and_has_the_bed_velocity(real):
    scene, series, bed, table = real
    assert "bed_vz" in series and len(series) == len(table) == 16 * 100
    assert table["tracer_in_flight"].astype(bool).sum() == 1


def test_the_rest_samples_made_again_are_the_committed_ones(real):
    scene, series, bed, table = real
    # The committed surface at each rest sample, keyed by the step of the series' own time
    # (the table's times are rounded to 6 digits).
    steps = np.rint(series["time"].to_numpy() / scene["shake"]["timestep"]).astype(int)
    surfaces = {int(k): s for k, s in zip(steps, table["surface_height"]) if np.isfinite(s)}
    samples = sampling.tracer_samples(series, surfaces, scene, bed)
    committed = np.flatnonzero(table["rest_sample"].astype(bool).to_numpy())
    assert list(samples["index"]) == list(committed)
    in_flight = ~samples["known"]
    assert list(samples["index"][in_flight]) == list(
        np.flatnonzero(table["tracer_in_flight"].astype(bool).to_numpy()))
    assert_allclose(samples["z"], table["z"].to_numpy()[committed], rtol=1e-5)   # 6 digits


def test_the_velocity_condition_decides_real_periods(real):
    """Without the bed's velocity the lowest output of some periods is taken at the impact,
    the bed still moving relative to the floor: the condition changes real rest samples."""
    scene, series, bed, table = real
    with_v = sampling._rest(series, scene, "bed_zcm", bed["bed_zcm"],
                            scene["bed"]["max_diameter"] / 2)
    no_v = sampling._rest(series.drop(columns=["bed_vz"]), scene, "bed_zcm", bed["bed_zcm"],
                          scene["bed"]["max_diameter"] / 2)
    moved = int((with_v["candidate"] != no_v["candidate"]).sum())
    assert moved > 0
    assert "moving relative to the floor" not in set(with_v["reason"][with_v["rests"]])


def test_the_in_flight_sample_fails_both_known_tests(real):
    scene, series, bed, table = real
    row = table[table["tracer_in_flight"].astype(bool)].iloc[0]
    tol = sampling.velocity_tolerance(scene)
    i = int(row.name)
    assert abs(series["vz"].iloc[i] - series["bed_vz"].iloc[i]) > tol
    bottom = row["z"] - scene["tracer"]["radius"]
    assert bottom > row["surface_height"] + scene["analysis"]["surface_tolerance"]

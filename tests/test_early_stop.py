"""Early stop on a real run: the shake ends once the tracer has stayed at the surface for the
configured number of checks, well before run.periods, and the tables say how long it ran."""
import shutil
from pathlib import Path

import pytest

from nutshake.derive.config import load_config
from nutshake.io.readers import read_series
from nutshake.derive.scene import derive_scene
from nutshake.run.local import run_scene

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


def test_tracer_run_stops_once_the_answer_is_known(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    scene = derive_scene(load_config(ROOT / "tests" / "configs" / "early_stop.yaml"))
    out = run_scene(scene, tmp_path)
    stopped = out["shake"]["stopped_early_at_period"]
    assert stopped < scene["shake"]["periods"] - 10
    # Checks fall at the end of a period, on the rest samples so far.
    assert stopped == int(stopped)
    row = out["result"]
    assert row["arrived_surface"] and row["stays"]
    # The stall test is on as well: a run that arrives stops because its answer held.
    assert out["shake"]["stop_reason"] == "the answer held" and not row["stalled"]
    assert row["periods_run"] == pytest.approx(stopped)
    # The check and the analysis read the same samples: the run stopped at the rest sample
    # that made the configured number in a row at the surface.
    import pandas as pd
    table = pd.read_csv(tmp_path / "post" / "trajectory.csv")
    at = table.loc[table["rest_sample"], "at_surface"].to_numpy()
    need = scene["shake"]["early_stop"]["stay_periods"]
    from nutshake.measure.sampling import first_streak
    assert first_streak(at, need) == len(at) - 1
    assert row["rise_time_surface_periods"] < stopped
    series = read_series(tmp_path / "shake" / "series.dat")
    assert len(series) == round(stopped * scene["shake"]["outputs_per_period"])
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE shake stopped early" in log and "NUTSHAKE settle final" in log
    assert "NUTSHAKE early_stop period" in log and "early_stop failed" not in log


def test_stalled_run_stops_after_its_window(tmp_path):
    """Below Gamma 1 nothing rises: the stall test (run.stall_stop_periods) ends the run soon
    after its window, and the result says it stalled rather than ran out of periods."""
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    scene = derive_scene(load_config(ROOT / "tests" / "configs" / "stall.yaml"))
    window = scene["shake"]["early_stop"]["stall_periods"]
    out = run_scene(scene, tmp_path)
    stopped = out["shake"]["stopped_early_at_period"]
    assert window <= stopped <= window + 2
    assert out["shake"]["stop_reason"].startswith("the run had stalled")
    row = out["result"]
    assert not row["arrived_surface"] and row["stalled"]
    assert "stalled" in row["result_surface"] and f"not within {stopped:g} periods" in row["result"]
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "stalled 1" in log and "NUTSHAKE shake stopped early" in log


def test_a_run_followed_after_its_arrival_stops_at_the_window(tmp_path):
    """With analysis.after_arrival_periods the early stop ends the shake that many periods
    after the arrival (the first rest sample at the surface), and the post stage judges the
    window: the same scene as above, its tracer followed 6 periods past its arrival."""
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    from nutshake.measure.after_arrival import VERDICTS, arrival_stop_period
    cfg = load_config(ROOT / "tests" / "configs" / "early_stop.yaml")
    cfg["analysis"]["after_arrival_periods"] = 6
    scene = derive_scene(cfg)
    assert scene["shake"]["early_stop"]["after_periods"] == 6
    out = run_scene(scene, tmp_path)
    row = out["result"]
    assert row["arrived_surface"]
    stopped = out["shake"]["stopped_early_at_period"]
    assert stopped == arrival_stop_period(row["rise_time_surface_periods"], 6)
    assert out["shake"]["stop_reason"].startswith("followed 6 periods after the arrival")
    assert row["after_verdict"] in VERDICTS and row["after_window_covered"]
    # The run ends at the end of a whole period, at or just past the window's end; the
    # verdict reads the window itself.
    assert 6 <= stopped - row["rise_time_surface_periods"] < 7
    assert row["after_periods_followed"] == pytest.approx(6.0)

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

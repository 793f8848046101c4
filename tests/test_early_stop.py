"""Early stop on a real run: the shake ends once the tracer has stayed at the surface for the
configured number of checks, well before run.periods, and the tables say how long it ran."""
import shutil
from pathlib import Path

import pytest

from nutshake.config import load_config
from nutshake.readers import read_series
from nutshake.scene import derive_scene
from nutshake.stages import run_scene

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


def test_tracer_run_stops_once_the_answer_is_known(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    scene = derive_scene(load_config(ROOT / "tests" / "configs" / "early_stop.yaml"))
    out = run_scene(scene, tmp_path)
    stopped = out["shake"]["stopped_early_at_period"]
    assert stopped < scene["shake"]["periods"] - 10
    # Checks fall at the compact phase, a whole number of outputs into the period.
    assert (stopped % 1) == pytest.approx(scene["shake"]["early_stop"]["check_phase"])
    row = out["result"]
    assert row["arrived"] and row["stays"]
    assert row["periods_run"] == pytest.approx(stopped)
    assert row["rise_time_periods"] < stopped
    series = read_series(tmp_path / "shake" / "series.dat")
    assert len(series) == round(stopped * scene["shake"]["outputs_per_period"])
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE shake stopped early" in log and "NUTSHAKE settle final" in log

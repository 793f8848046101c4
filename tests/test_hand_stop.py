"""`nutshake stop RUN`: a shake under way is stopped by hand at its next period check and keeps
everything it computed; its result is censored there and says why. A stop that cannot be made
is refused with the reason, before anything is written."""
import json
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from nutshake.derive.config import load_yaml, resolve_config
from nutshake.derive.scene import derive_scene, stage_view
from nutshake.io.readers import read_series
from nutshake.measure.early_stop import HAND_STOP
from nutshake.run.local import run_scene
from nutshake.measure.early_stop import hand_stop
from nutshake.run.stages import EARLY_STOP_PLAN, needs_mesh, shake

ROOT = Path(__file__).resolve().parent.parent


def stop(path, reason="a test"):
    return subprocess.run([sys.executable, "-m", "nutshake", "stop", str(path),
                           "--reason", reason], capture_output=True, text=True, cwd=ROOT)


def test_a_stop_that_cannot_be_made_is_refused_with_its_reason(tmp_path):
    folder = tmp_path / "runs" / "base" / "shake"
    proc = stop(tmp_path / "runs" / "base")
    assert proc.returncode == 2 and "no shake here" in proc.stderr
    folder.mkdir(parents=True)
    (folder / "progress.json").write_text("{}")
    proc = stop(folder)
    assert proc.returncode == 2 and "no check a period" in proc.stderr
    (folder / EARLY_STOP_PLAN).write_text("{}")
    proc = stop(tmp_path / "runs" / "base", reason="  ")
    assert proc.returncode == 2 and "reason" in proc.stderr
    assert not (folder / HAND_STOP).exists()
    proc = stop(tmp_path / "runs" / "base", reason="out of time")
    assert proc.returncode == 0, proc.stderr
    assert hand_stop(folder) == "out of time"
    (folder / "series.dat").write_text("")
    proc = stop(folder)
    assert proc.returncode == 2 and "has finished" in proc.stderr


@pytest.mark.engine
def test_a_shake_stopped_by_hand_ends_at_a_whole_period_with_a_censored_result(tmp_path):
    """The stall scene (below Gamma 1, nothing rises) with its stall test out of reach: it
    would shake 60 periods; stopped by hand after two, it ends at the next check."""
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    cfg = load_yaml(ROOT / "tests" / "configs" / "stall.yaml")
    cfg["run"]["stall_stop_periods"] = 55
    scene = derive_scene(resolve_config(cfg))
    spp = scene["shake"]["steps_per_period"]
    out = {}
    worker = threading.Thread(target=lambda: out.update(run_scene(scene, tmp_path)))
    worker.start()
    progress = tmp_path / "shake" / "progress.json"
    asked = None
    deadline = time.time() + 600
    while worker.is_alive() and time.time() < deadline:
        try:
            step = json.loads(progress.read_text()).get("step") or 0
        except (OSError, ValueError):
            step = 0
        if step >= 2 * spp and asked is None:
            proc = stop(tmp_path, reason="budget spent")
            assert proc.returncode == 0, proc.stderr
            asked = step / spp
        time.sleep(0.2)
    worker.join(timeout=60)
    assert asked is not None, "the shake ended before it could be stopped"
    shaken, row = out["shake"], out["result"]
    stopped = shaken["stopped_early_at_period"]
    assert stopped == int(stopped) and asked <= stopped <= asked + 2
    assert stopped < scene["shake"]["periods"] - 40
    assert shaken["stop_reason"] == "stopped by hand (budget spent)"
    # Every output is written, as at an early stop: the series to the stop, the final dump.
    series = read_series(tmp_path / "shake" / "series.dat")
    assert len(series) == round(stopped * scene["shake"]["outputs_per_period"])
    assert (tmp_path / "shake" / "final.dump").stat().st_size > 0
    # The result: censored at the period it stopped, and saying so.
    assert row["stopped_by_hand"] and not row["arrived_surface"] and not row["stalled"]
    assert row["periods_run"] == pytest.approx(stopped)
    assert f"stopped by hand at {stopped:g} periods (budget spent)" in row["result"]
    table = pd.read_csv(tmp_path / "post" / "segregation.csv")
    assert bool(table["stopped_by_hand"].iloc[0])
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE shake stopped early" in log and "early_stop failed" not in log

    # Shaken again from its bed (as Snakemake does when a shake's outputs are deleted), the
    # run is a new try: the stop asked of the earlier one is forgotten before the engine starts,
    # and this one ends by its own stall test.
    assert hand_stop(tmp_path / "shake") == "budget spent"
    for name in ("series.dat", "final.dump", "shake.restart", "surface.dump.gz"):
        (tmp_path / "shake" / name).unlink(missing_ok=True)
    cfg["run"]["stall_stop_periods"] = 8
    again = derive_scene(resolve_config(cfg))
    relax = tmp_path / "relax"
    mesh = tmp_path / "container.stl" if needs_mesh(again) else None
    second = shake(stage_view(again, "shake"), mesh, relax / "relax.restart",
                   tmp_path / "shake" / "series.dat", tmp_path / "shake" / "final.dump",
                   tmp_path / "shake" / "shake.restart", bed_file=relax / "bed.json")
    assert hand_stop(tmp_path / "shake") is None
    assert second["stop_reason"].startswith("the run had stalled")

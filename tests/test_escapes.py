"""Grains leaving an open container (checks.escapes): 'remove' counts them and goes on, and
ends the run once more than checks.max_escapes have left, with a result that says so; 'stop'
(the default) fails it at the first. A real scene: Gamma 9 at A = 6 d throws grains over the rim of a short open cylinder."""
import shutil

import pytest

from nutshake.derive.config import deep_merge
from nutshake.studies.extremes import BASE
from nutshake.io.readers import read_series
from nutshake.measure import sampling
from nutshake.derive.scene import derive_scene
from nutshake.run.local import run_scene
from nutshake.run.stages import PhysicsError

pytestmark = pytest.mark.engine


def scene(**checks):
    cfg = deep_merge(BASE, {"vibration": {"gamma": 9.0, "amplitude": 6.0},
                        "container": {"height": 20.0, "headroom": 10.0},
                        "run": {"periods": 3, "checkpoint_interval": 3},
                        "checks": checks})
    return derive_scene(cfg)


@pytest.fixture(autouse=True)
def engine():
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")


def test_removed_grains_are_counted_and_the_run_goes_on(tmp_path):
    s = scene(escapes="remove", max_escapes=300)
    out = run_scene(s, tmp_path)
    series = read_series(tmp_path / "shake" / "series.dat")
    assert "n_atoms" in series
    assert series["n_atoms"].iloc[0] <= s["checks"]["atoms"]
    lost = s["checks"]["atoms"] - series["n_atoms"].min()
    assert lost > 0                          # grains did leave over the rim
    row = out["result"]
    assert row["escaped_grains"] >= lost and row["periods_run"] == 3
    # The short open cylinder's grains leave over its rim (beyond the wall, then lost).
    routes = sampling.escape_routes(series)
    assert 0 < routes["over_rim"] <= routes["lost"] <= lost
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE early_stop period" in log and "lost ignore" in log


def test_more_escapes_than_the_bound_end_the_run_with_a_censored_result(tmp_path):
    s = scene(escapes="remove", max_escapes=0)
    out = run_scene(s, tmp_path)
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    # It stopped at the first check after the escape, before the run's end, and that is a
    # result (a study goes on), which says so.
    assert "NUTSHAKE shake stopped early" in log
    row = out["result"]
    assert row["escape_stop"] and row["escaped_grains"] > 0
    assert row["periods_run"] < s["shake"]["periods"]
    assert "more than checks.max_escapes (0)" in row["result"]
    assert "grains had left the container" in out["shake"]["stop_reason"]
    series = read_series(tmp_path / "shake" / "series.dat")
    assert series["n_atoms"].min() < s["checks"]["atoms"]


def test_a_failed_shake_keeps_what_it_computed_beside_its_outputs(tmp_path):
    # An overlap bound no contact can meet: the checks fail the run after the engine ends.
    s = scene(escapes="remove", max_escapes=1000, max_overlap=1e-9)
    with pytest.raises(PhysicsError, match="exceeds checks.max_overlap"):
        run_scene(s, tmp_path)
    assert not (tmp_path / "shake" / "series.dat").exists()
    # Not an output (nothing downstream takes it for a finished run), but kept for a look.
    kept = read_series(tmp_path / "shake" / "series.dat.failed")
    assert len(kept) > 0

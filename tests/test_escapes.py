"""Grains leaving an open container (checks.escapes): 'remove' counts them and goes on, and
stops the run once more than checks.max_escapes have left; 'stop' (the default) stops at the
first. A real scene: Gamma 9 at A = 6 d throws grains over the rim of a short open cylinder."""
import shutil

import pytest

from nutshake.config import deep_merge
from nutshake.extremes import BASE
from nutshake.readers import read_series
from nutshake.scene import derive_scene
from nutshake.stages import PhysicsError, run_scene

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
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE early_stop period" in log and "lost ignore" in log


def test_more_escapes_than_the_bound_stop_the_run(tmp_path):
    s = scene(escapes="remove", max_escapes=0)
    with pytest.raises(PhysicsError, match=r"checks.max_escapes \(0\)"):
        run_scene(s, tmp_path)
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    # It stopped at the first check after the escape, before the run's end.
    assert "NUTSHAKE shake stopped early" in log
    assert not (tmp_path / "shake" / "series.dat").exists()
    # What it computed is kept beside, for a look: the series up to the stop, the lost grains.
    kept = read_series(tmp_path / "shake" / "series.dat.failed")
    assert len(kept) > 0 and kept["n_atoms"].min() < s["checks"]["atoms"]

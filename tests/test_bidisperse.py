"""A small real bidisperse bed, through the Snakemake pipeline: the centres of mass invert at
Gamma 3 (the large family ends above the small one), as the reference study finds for
Gamma >= 2."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from nutshake.io.readers import DumpReader

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


def test_bidisperse_bed_inverts_at_gamma_3(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    (tmp_path / "config").mkdir()
    shutil.copy(ROOT / "tests" / "configs" / "bidisperse.yaml",
                tmp_path / "config" / "params.yaml")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                           "-d", str(tmp_path), "-j2", "all"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    res = tmp_path / "results" / "bidisperse"
    row = pd.read_csv(res / "segregation.csv").iloc[0]
    assert row["initial_separation"] < -2.0          # large family at the bottom at first
    assert bool(row["crossed"]) and bool(row["inverted"]), row.to_dict()
    assert 0 < row["crossing_time_periods"] < 35
    assert row["final_separation"] > 0.5
    traj = pd.read_csv(res / "runs" / "base" / "post" / "trajectory.csv")
    s = traj[traj["rest_sample"]]
    assert s["separation"].iloc[:3].mean() < 0 < s["separation"].iloc[-3:].mean()
    # Both families are kept whole: 600 small and 22 large grains before and after.
    for dump in (res / "beds" / "base" / "relax" / "bed.dump",
                 res / "runs" / "base" / "shake" / "final.dump"):
        f = DumpReader(dump)[-1]
        assert np.sum(f["type"] == 1) == 600 and np.sum(f["type"] == 2) == 22
    for fig in ("figures/trajectories.png", "runs/base/plots/slice.png",
                "runs/base/plots/trajectory.png"):
        assert (res / fig).stat().st_size > 0

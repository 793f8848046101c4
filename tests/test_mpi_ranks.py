"""MPI ranks per simulation: the statistics of a scene agree between 1 and 2 ranks.

Two ranks split the box (``processors * * 1``: along x and y, never along the tall z) and sum
forces in another order, so trajectories part after a while; what a scene measures must not
depend on it. The tiny scene is settled and shaken for 4 periods on 1 and on 2 ranks (each
from its own pour): the settled bulk packing fraction agrees within 3 % and the shaken bed's
mean dilation (centre of mass above the floor, over the run) within 3 %; the tracer's mean
height within 0.3 d.
"""
import shutil

import numpy as np
import pytest

from nutshake.io.readers import read_series
from nutshake.derive.scene import derive_scene
from nutshake.run.local import run_scene

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
pytestmark = [pytest.mark.engine, pytest.mark.alone]


@pytest.fixture
def scene(tiny_config):
    def make(ranks):
        cfg = tiny_config(run={"periods": 4, "snapshot_interval": None},
                          vibration={"frame": "comoving"})
        cfg["numerics"] = {"mpi_ranks": ranks}
        return derive_scene(cfg)
    return make


def test_one_and_two_ranks_give_the_same_statistics(tmp_path, scene):
    if shutil.which("mpirun") is None:
        pytest.fail("Open MPI is not installed: run `bash scripts/setup.sh`")
    out, series = {}, {}
    for ranks in (1, 2):
        out[ranks] = run_scene(scene(ranks), tmp_path / f"ranks{ranks}", ranks=ranks)
        series[ranks] = read_series(tmp_path / f"ranks{ranks}" / "shake" / "series.dat")
    log2 = (tmp_path / "ranks2" / "shake" / "liggghts.log").read_text()
    assert "on 2 procs" in log2           # really two ranks
    a, b = out[1]["bed"], out[2]["bed"]
    assert a["n_bed"] == b["n_bed"] == 250
    assert abs(a["packing_fraction_bulk"] / b["packing_fraction_bulk"] - 1) < 0.03
    dil = {r: float((s["bed_zcm"] - s["wall_z"]).mean()) for r, s in series.items()}
    assert abs(dil[1] / dil[2] - 1) < 0.03, dil
    tz = {r: float((s["z"] - s["wall_z"]).mean()) for r, s in series.items()}
    print({"packing_bulk": (a["packing_fraction_bulk"], b["packing_fraction_bulk"]),
           "dilation": dil, "tracer_height": tz})
    assert abs(tz[1] - tz[2]) < 0.3, tz
    assert not np.allclose(series[1]["bed_zcm"], series[2]["bed_zcm"])   # not one run twice

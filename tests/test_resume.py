"""A shake killed with SIGKILL resumes from its last checkpoint when the pipeline is started again."""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from nutshake.derive.config import resolve_config
from nutshake.derive.mesh import read_stl
from nutshake.io.readers import read_series
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine


def snakemake_cmd(work, *args):
    return [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(work),
            *args]


def test_killed_shake_resumes_without_gap_or_duplicate(tmp_path, raw_config):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    cfg = raw_config("tiny")
    cfg["name"] = "resume"
    cfg["run"].update(periods=6, checkpoint_interval=1, mesh_dump_interval=0.25)
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "params.yaml").write_text(yaml.safe_dump(cfg))
    scene = derive_scene(resolve_config(cfg))
    shake = tmp_path / "results" / "resume" / "runs" / "base" / "shake"
    spp = scene["shake"]["steps_per_period"]

    proc = subprocess.Popen(snakemake_cmd(tmp_path, "-j1", "all"), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    killed_at = None
    deadline = time.time() + 240
    try:
        while time.time() < deadline and proc.poll() is None:
            # A checkpoint counts once the shake's monitor has recorded its checksum (the
            # engine had gone past it: the file is whole).
            try:
                steps = [int(k) for k in json.loads((shake / "checkpoint.json").read_text())
                         .get("checkpoints", {})]
            except (OSError, ValueError):
                steps = []
            if steps and max(steps) >= 2 * spp:
                progress = json.loads((shake / "progress.json").read_text())
                engine_pid = progress["pid"]
                os.killpg(proc.pid, signal.SIGKILL)      # snakemake and its job script
                killed_at = max(steps)
                break
            time.sleep(0.3)
    finally:
        if proc.poll() is None and killed_at is None:
            os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert killed_at is not None, "the shake never reached its second checkpoint"
    assert killed_at < scene["shake"]["steps"], "the shake finished before it could be killed"
    # The engine dies with its parent: no simulation is left running on its own.
    for _ in range(100):
        try:
            os.kill(engine_pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(engine_pid, signal.SIGKILL)
        pytest.fail("the engine outlived the killed pipeline")
    assert not (shake / "series.dat").exists()

    subprocess.run(snakemake_cmd(tmp_path, "--unlock"), check=True, capture_output=True)
    done = subprocess.run(snakemake_cmd(tmp_path, "-j1", "all"), capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    log = (shake / "rule.log").read_text()
    m = re.search(r"resuming the shake from its checkpoint at step (\d+)", log)
    assert m, log
    assert int(m.group(1)) == killed_at
    assert "pack" not in re.findall(r"^rule (\w+):", done.stdout, re.M)   # finished work kept

    series = read_series(shake / "series.dat")
    n = scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    assert len(series) == n
    # Times are exactly the output times: no gap, no duplicate.
    expected = np.arange(1, n + 1) * scene["shake"]["steps_per_output"] * \
        scene["shake"]["timestep"]
    assert_allclose(series["time"].to_numpy(), expected, rtol=1e-9)
    with open(shake / "series.dat") as fh:
        data_lines = [ln for ln in fh if ln.strip() and not ln.startswith("#")]
    assert len(data_lines) == n
    # The wall keeps its phase across the restart: mesh dumps against the law, after it too.
    v = scene["vibration"]
    after = 0
    for p in (shake / "mesh").glob("container_*.stl"):
        step = int(re.findall(r"(\d+)", p.stem)[-1])
        tris = read_stl(p)
        flat = np.ptp(tris[:, :, 2], axis=1) < 1e-9
        t = step * scene["shake"]["timestep"]
        law = v["amplitude"] * (np.cos(v["omega"] * t) - 1.0)
        assert_allclose(tris[flat][:, :, 2].mean(), law, atol=1e-3 * v["amplitude"])
        after += step > int(m.group(1))
    assert after >= 4
    assert not list(shake.glob("checkpoint.*.restart"))
    # Snapshots: one per period and the start, each once, although the run was cut.
    from nutshake.io.readers import DumpReader
    steps = [f.step for f in DumpReader(shake / "snapshots.dump.gz")]
    assert steps == [k * spp for k in range(scene["shake"]["periods"] + 1)]

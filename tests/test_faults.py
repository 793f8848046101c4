"""Faults injected into a real small run (LIGGGHTS on the tiny scene), and what is kept: a torn
series line, a truncated or corrupted checkpoint, an engine killed with SIGSEGV, an engine that
hangs, two pipelines on one results folder (docs/reliability.md).

Each fault is injected into a shake that has written checkpoints (one a period) and whose
monitor has recorded their checksums; the shake is then run again, as a user would, and the
test asserts which checkpoint it resumed from and that the finished series has every output
once."""
import json
import logging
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

from nutshake.derive.scene import derive_scene, stage_view
from nutshake.io.readers import read_series
from nutshake.run import stages
from nutshake.run.engine import EngineError

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine
PERIODS = 6


@pytest.fixture(scope="module")
def settled(tmp_path_factory):
    """The tiny scene packed and relaxed once; each test shakes a copy of the bed."""
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    cfg = yaml.safe_load((ROOT / "tests" / "configs" / "tiny.yaml").read_text())
    cfg["run"].update(periods=PERIODS, checkpoint_interval=1, snapshot_interval=None)
    cfg["run"].pop("mesh_dump_interval")
    scene = derive_scene(cfg)
    root = tmp_path_factory.mktemp("settled")
    for sub in ("pack", "relax"):
        (root / sub).mkdir()
    stages.write_mesh(scene, root / "container.stl")
    stages.pack(stage_view(scene, "pack"), root / "container.stl", root / "pack" / "pack.restart")
    stages.relax(stage_view(scene, "relax"), root / "container.stl", root / "pack" / "pack.restart",
                 root / "relax" / "relax.restart", root / "relax" / "bed.dump",
                 root / "relax" / "bed.json")
    return scene, root


def shake_files(root: Path, shake: Path) -> dict:
    return {"mesh_file": root / "container.stl", "restart_in": root / "relax" / "relax.restart",
            "series_out": shake / "series.dat", "final_dump": shake / "final.dump",
            "restart_out": shake / "shake.restart", "bed_file": root / "relax" / "bed.json"}


def shake_in_process(scene, root, shake):
    f = shake_files(root, shake)
    return stages.shake(stage_view(scene, "shake"), f["mesh_file"], f["restart_in"],
                        f["series_out"], f["final_dump"], f["restart_out"],
                        bed_file=f["bed_file"])


def start_shake(scene, root, shake, env=None) -> subprocess.Popen:
    """The shake stage in a process of its own (its own session, so that a kill reaches the
    engine too); its log in shake/stage.log."""
    shake.mkdir(parents=True, exist_ok=True)
    job = shake / "job.json"
    job.write_text(json.dumps({"scene": stage_view(scene, "shake"),
                               "files": {k: str(v) for k, v in shake_files(root, shake).items()}}))
    code = ("import json, logging, sys; from nutshake.run import stages\n"
            "logging.basicConfig(filename=sys.argv[2], level=logging.INFO)\n"
            "j = json.load(open(sys.argv[1])); f = j['files']\n"
            "stages.shake(j['scene'], f['mesh_file'], f['restart_in'], f['series_out'],"
            " f['final_dump'], f['restart_out'], bed_file=f['bed_file'])\n")
    return subprocess.Popen([sys.executable, "-c", code, str(job), str(shake / "stage.log")],
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **(env or {})})


def recorded(shake: Path) -> list[int]:
    try:
        return sorted(int(k) for k in json.loads((shake / "checkpoint.json").read_text())
                      .get("checkpoints", {}))
    except (OSError, ValueError):
        return []


def wait_for(shake: Path, proc, checkpoints: int, timeout=240.0) -> list[int]:
    """Until the monitor has recorded ``checkpoints`` checksums (the engine went past them)."""
    deadline = time.time() + timeout
    while time.time() < deadline and proc.poll() is None:
        if len(recorded(shake)) >= checkpoints:
            return recorded(shake)
        time.sleep(0.1)
    pytest.fail(f"the shake did not pass {checkpoints} checkpoints "
                f"(exit {proc.poll()}: {proc.stderr.read() if proc.poll() is not None else ''})")


def kill(proc):
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def assert_whole_series(scene, shake):
    series = read_series(shake / "series.dat")
    n = scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    expected = np.arange(1, n + 1) * scene["shake"]["steps_per_output"] * scene["shake"]["timestep"]
    assert_allclose(series["time"].to_numpy(), expected, rtol=1e-9)   # no gap, no duplicate
    # The resume kit stays until the next stage (post) releases it.
    assert list(shake.glob("checkpoint.*.restart"))
    from nutshake.run.resume import release
    release(shake)
    assert not list(shake.glob("checkpoint.*.restart")) and not list(shake.glob("*.part"))


def resumed_from(caplog) -> int | None:
    m = re.search(r"resuming from checkpoint\.(\d+)\.restart", caplog.text)
    return int(m.group(1)) if m else None


def test_a_torn_series_line_keeps_the_periods_run(settled, tmp_path, caplog):
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake)
    steps = wait_for(shake, proc, 3)
    kill(proc)
    part = shake / "series.dat.part"
    whole = read_series(part)
    # The engine killed while it wrote a row: half a line, no newline.
    with open(part, "a") as fh:
        fh.write("9.87654 0.1 -0.2 3.3")
    caplog.set_level(logging.INFO)
    out = shake_in_process(scene, root, shake)
    spo, dt = scene["shake"]["steps_per_output"], scene["shake"]["timestep"]
    last_whole_step = round(whole["time"].iloc[-1] / dt)
    expect = max(s for s in steps if s < last_whole_step)
    assert out["resumed_from"] == expect == resumed_from(caplog)
    assert expect >= 2 * scene["shake"]["steps_per_period"]          # periods kept
    assert_whole_series(scene, shake)
    assert spo > 0


@pytest.mark.parametrize("fault", ["truncated", "corrupted"])
def test_a_bad_checkpoint_falls_back_to_the_previous(settled, tmp_path, caplog, fault):
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake)
    wait_for(shake, proc, 3)
    kill(proc)
    steps = recorded(shake)
    newest = shake / f"checkpoint.{steps[-1]}.restart"
    data = newest.read_bytes()
    if fault == "truncated":
        newest.write_bytes(data[:len(data) // 2])
    else:       # the same size, bytes flipped in the middle
        mid = len(data) // 2
        newest.write_bytes(data[:mid] + bytes(b ^ 0xFF for b in data[mid:mid + 64])
                           + data[mid + 64:])
    caplog.set_level(logging.INFO)
    out = shake_in_process(scene, root, shake)
    assert out["resumed_from"] == steps[-2] == resumed_from(caplog)
    reason = "truncated" if fault == "truncated" else "corrupted"
    assert re.search(rf"checkpoint\.{steps[-1]}\.restart passed over: .*{reason}", caplog.text)
    assert_whole_series(scene, shake)


def test_an_engine_killed_by_sigsegv_fails_clearly_and_resumes(settled, tmp_path, caplog):
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake)
    steps = wait_for(shake, proc, 2)
    engine = json.loads((shake / "progress.json").read_text())["pid"]
    os.kill(engine, signal.SIGSEGV)
    proc.wait(timeout=60)
    err = proc.stderr.read()
    assert proc.returncode != 0
    assert "EngineError: liggghts shake failed (exit code -11)" in err, err[-2000:]
    assert f"engine log: {shake / 'liggghts.log'}" in err
    # What the failed job kept: its series so far and its checkpoints (not outputs).
    assert (shake / "series.dat.part").exists() and not (shake / "series.dat").exists()
    kept = [s for s in recorded(shake) if (shake / f"checkpoint.{s}.restart").exists()]
    assert kept[:len(steps)] == steps
    caplog.set_level(logging.INFO)
    out = shake_in_process(scene, root, shake)
    assert out["resumed_from"] is not None and out["resumed_from"] >= steps[-1]
    assert_whole_series(scene, shake)


def test_an_engine_that_hangs_is_stopped_and_resumes(settled, tmp_path, caplog):
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake, env={"NUTSHAKE_HANG_TIMEOUT": "6"})
    steps = wait_for(shake, proc, 2)
    engine = json.loads((shake / "progress.json").read_text())["pid"]
    stopped = time.time()
    os.kill(engine, signal.SIGSTOP)        # alive, making no progress
    proc.wait(timeout=90)
    err = proc.stderr.read()
    assert proc.returncode != 0
    assert "made no progress for 6 s" in err and "run it again to resume" in err, err[-2000:]
    assert time.time() - stopped < 60
    try:
        os.kill(engine, 0)
        os.kill(engine, signal.SIGKILL)
        pytest.fail("the hung engine was left running")
    except ProcessLookupError:
        pass
    caplog.set_level(logging.INFO)
    out = shake_in_process(scene, root, shake)
    assert out["resumed_from"] is not None and out["resumed_from"] >= steps[-1]
    assert_whole_series(scene, shake)


def test_a_second_pipeline_on_the_same_results_is_refused(tmp_path, raw_config):
    cfg = raw_config("tiny")
    cfg["run"].update(periods=2)
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "params.yaml").write_text(yaml.safe_dump(cfg))
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path),
           "-j1", "all"]
    first = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not list((tmp_path / ".snakemake" / "locks").glob("*")):
        time.sleep(0.1)
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert second.returncode != 0
    assert "Directory cannot be locked" in second.stdout + second.stderr
    assert first.wait(timeout=600) == 0                  # the first finishes unharmed
    assert (tmp_path / "results" / "tiny" / "runs" / "base" / "post" / "segregation.csv").exists()


@pytest.fixture
def small_disk(tmp_path):
    """A 16 MB tmpfs (root only: skipped where mounting is not allowed), unmounted after."""
    disk = tmp_path / "disk"
    disk.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16m", "tmpfs", str(disk)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.strip()[:80]}): run as root")
    yield disk
    subprocess.run(["umount", "-l", str(disk)], check=False)


def test_a_full_disk_fails_clearly_keeps_the_bed_and_resumes(settled, small_disk):
    """The shake on a filesystem with room for less than two checkpoints: it fails saying
    there is no space and naming the stage; the settled bed beside it is intact; once space
    is freed the same shake finishes with a whole series."""
    import hashlib
    scene, root = settled
    bed = small_disk / "bed"
    for rel in ("container.stl", "relax/relax.restart", "relax/bed.json"):
        (bed / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, bed / rel)
    sums = {rel: hashlib.sha256((bed / rel).read_bytes()).hexdigest()
            for rel in ("relax/relax.restart", "relax/bed.json")}
    restart = (bed / "relax" / "relax.restart").stat().st_size
    room = int(1.5 * restart) + 2 * 256 * 1024
    filler = small_disk / "filler"
    filler.write_bytes(b"\0" * (shutil.disk_usage(small_disk).free - room))
    shake = small_disk / "shake"
    with pytest.raises(EngineError) as err:
        shake_in_process(scene, bed, shake)
    text = str(err.value)
    assert "liggghts shake failed: no space left on the device of" in text, text
    assert "run it again" in text
    assert {rel: hashlib.sha256((bed / rel).read_bytes()).hexdigest() for rel in sums} == sums
    assert not (shake / "series.dat").exists()
    filler.unlink()
    shake_in_process(scene, bed, shake)
    assert_whole_series(scene, shake)


OUTPUTS = ("series.dat", "final.dump", "shake.restart", "surface.dump.gz", "snapshots.dump.gz")


@pytest.mark.parametrize("point", ["compressed", "linked"])
def test_a_kill_at_the_end_of_a_shake_loses_only_the_periods_after_its_last_checkpoint(
        settled, tmp_path, caplog, point):
    """The end of a shake (compress, link the outputs; nutshake.run.resume.finish) killed at
    each of its points, then what Snakemake does with a job it saw interrupted (it removes the
    outputs there are), then the shake again: it resumes from its last checkpoint, not from
    the start, and its outputs are whole."""
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake, env={"NUTSHAKE_PAUSE_FINISH": point})
    deadline = time.time() + 300
    while not (shake / f"paused.{point}").exists():
        if proc.poll() is not None or time.time() > deadline:
            pytest.fail(f"the shake never reached '{point}': {proc.stderr.read()}")
        time.sleep(0.2)
    kept = recorded(shake)
    assert len(kept) >= PERIODS - 1
    kill(proc)
    for name in OUTPUTS:
        (shake / name).unlink(missing_ok=True)          # Snakemake's cleanup of the job
    caplog.set_level(logging.INFO, logger="nutshake")
    shake_in_process(scene, root, shake)
    # The last checkpoint before the run's end (one at the very end resumes nothing).
    end = scene["shake"]["steps"]
    before_end = max(int(k) for k in kept if int(k) < end)
    assert resumed_from(caplog) == before_end
    assert before_end >= end - scene["shake"]["checkpoint_every"]
    assert_whole_series(scene, shake)
    for name in ("series.dat", "final.dump", "shake.restart", "surface.dump.gz"):
        assert (shake / name).stat().st_size > 0


def test_a_touched_or_copied_bed_keeps_the_checkpoints(settled, tmp_path, caplog):
    """The checkpoints belong to the settled bed by its content: after a `touch` of the bed's
    restart (as `cp -r` or an rsync without -t leave it), an interrupted shake resumes."""
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake)
    kept = wait_for(shake, proc, 3)
    kill(proc)
    restart = root / "relax" / "relax.restart"
    st = restart.stat()
    os.utime(restart, ns=(st.st_atime_ns, st.st_mtime_ns + 10**10))
    caplog.set_level(logging.INFO, logger="nutshake")
    shake_in_process(scene, root, shake)
    assert resumed_from(caplog) in kept and resumed_from(caplog) > 0
    assert_whole_series(scene, shake)



def test_a_longer_run_periods_continues_an_interrupted_shake(settled, tmp_path, caplog):
    """run.periods raised on an interrupted shake: it continues from its checkpoint (the deck
    runs up to the last step), says so on the terminal, and its series is whole to the new
    end."""
    scene, root = settled
    shake = tmp_path / "shake"
    proc = start_shake(scene, root, shake)
    kept = wait_for(shake, proc, 3)
    kill(proc)
    cfg = yaml.safe_load((ROOT / "tests" / "configs" / "tiny.yaml").read_text())
    cfg["run"].update(periods=PERIODS + 2, checkpoint_interval=1, snapshot_interval=None)
    cfg["run"].pop("mesh_dump_interval")
    longer = derive_scene(cfg)
    caplog.set_level(logging.INFO, logger="nutshake")
    shake_in_process(longer, root, shake)
    assert resumed_from(caplog) in kept and resumed_from(caplog) > 0
    said = [r.getMessage() for r in caplog.records if r.name == "nutshake.progress"]
    assert any("shake resumes from its checkpoint at period" in m for m in said), said
    assert_whole_series(longer, shake)

"""Profiles and resources: the SLURM profile parses and plans the right resources (no cluster is
reachable here), runtime estimates follow the scene, and the MPI command line is right."""
import re
import subprocess
import sys
from pathlib import Path

import pytest

from nutshake.run.engine import ranks_for_job
from nutshake.studies.resources import mem_mb, runtime_minutes
from nutshake.derive.config import load_config
from nutshake.run.engine import command_line
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent


def dry_run(tmp_path, *args):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d",
           str(tmp_path), "all", "-n", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def test_slurm_profile_plans_mpi_tasks_and_runtimes(tmp_path):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    proc = dry_run(tmp_path, "--profile", str(ROOT / "profiles" / "slurm"), "--configfile",
                   str(ROOT / "config" / "thesis.yaml"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    blocks = [(m.group(1), m.group(2)) for m in
              re.finditer(r"^rule (\w+):\n(.*?)(?=^\[|^rule |\Z)", proc.stdout, re.S | re.M)]
    shakes = [b for name, b in blocks if name in ("shake", "shake_tracer")]
    assert len(shakes) == 65         # 78 runs, 13 of them another run's simulation
    scene = derive_scene(load_config(ROOT / "config" / "thesis.yaml"))
    for b in shakes:
        res = re.search(r"resources: (.*)", b).group(1)
        assert "tasks=2" in res and "mpi=srun" in res and "slurm_partition=" in res
        runtime = int(re.search(r"runtime=(\d+)", res).group(1))
        assert runtime > 60          # full-size runs take hours
    packs = [b for name, b in blocks if name == "pack"]
    assert len(packs) == 22 and all("tasks=2" in b and "mpi=srun" in b for b in packs)
    # A one-rank config (thesis-mini): plain one-task jobs, no MPI job of one task (which the
    # executor refuses).
    proc = dry_run(tmp_path, "--profile", str(ROOT / "profiles" / "slurm"), "--configfile",
                   str(ROOT / "config" / "thesis-mini.yaml"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    shakes = re.findall(r"^rule shake(?:_tracer)?:\n.*?resources: ([^\n]*)", proc.stdout,
                        re.S | re.M)
    assert len(shakes) == 75 - 9 and all("tasks=1" in r and "mpi=srun" not in r for r in shakes)
    assert runtime_minutes(scene, "shake") > runtime_minutes(scene, "relax")


def test_default_profile_is_loaded_without_asking(tmp_path):
    """`make run` and a bare `snakemake -j2 all` get profiles/default (resume after an
    interruption, keep going past a failed run) without naming it."""
    proc = dry_run(tmp_path, "-j2", "--configfile", str(ROOT / "config" / "params.yaml"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    assert re.search(r"Using workflow specific profile \S*profiles/default", out), out[-2000:]


def test_runtime_grows_with_steps_and_grains():
    small = derive_scene({"run": {"periods": 10}})
    long = derive_scene({"run": {"periods": 100}})
    big = derive_scene({"run": {"periods": 10}, "bed": {"grain_count": 5000},
                        "container": {"diameter": 20.0}})
    assert runtime_minutes(long, "shake") > runtime_minutes(small, "shake")
    assert runtime_minutes(big, "shake") > runtime_minutes(small, "shake")
    assert mem_mb(big) > mem_mb(small)


def test_ranks_follow_threads_locally_and_tasks_on_slurm(monkeypatch):
    monkeypatch.delenv("SLURM_JOB_ID", raising=False)
    assert ranks_for_job(2, 2) == 2
    assert ranks_for_job(2, 1) == 1          # -j1: never more ranks than the job's cores
    assert ranks_for_job(4, None) == 4
    monkeypatch.setenv("SLURM_JOB_ID", "8")      # a SLURM job asked for its ranks as tasks
    assert ranks_for_job(2, 1) == 2


def test_inside_a_slurm_job_the_engine_runs_under_srun(monkeypatch):
    monkeypatch.delenv("NUTSHAKE_MPI_LAUNCHER", raising=False)
    monkeypatch.setenv("SLURM_JOB_ID", "42")
    assert command_line("liggghts", "in.shake", "liggghts.log", 2)[:3] == ["srun", "-n", "2"]
    assert "srun" not in command_line("liggghts", "in.shake", "liggghts.log", 1)
    monkeypatch.delenv("SLURM_JOB_ID")
    assert "srun" not in command_line("liggghts", "in.shake", "liggghts.log", 2)


def test_a_retry_asks_for_four_times_the_runtime(monkeypatch):
    scene = derive_scene({"run": {"periods": 10}})
    first = runtime_minutes(scene, "shake")
    assert runtime_minutes(scene, "shake", attempt=2) == 4 * first
    monkeypatch.setenv("NUTSHAKE_RUNTIME_SCALE", "0.001")
    assert runtime_minutes(scene, "shake") == 1      # at least a minute


@pytest.mark.engine
def test_srun_command_line(monkeypatch):
    import shutil
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    cmd = command_line("liggghts", "in.shake", "liggghts.log", 4, launcher="srun")
    assert cmd[:3] == ["srun", "-n", "4"] and cmd[4:6] == ["-in", "in.shake"]
    one = command_line("liggghts", "in.shake", "liggghts.log", 1, launcher="srun")
    assert "srun" not in one

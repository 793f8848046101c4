"""The cluster path for real: the SLURM profile against a one-node SLURM started on this
machine by tests/cluster/start-slurm.sh (skipped, with the reason, where it cannot start; in
CI it must run, and fails instead).

One pipeline run of tests/configs/slurm.yaml (the tiny scene on 2 MPI ranks) through
profiles/slurm, with the site's values the profile asks for given on the command line. While
it runs, the test watches the shake's own progress and cancels its SLURM job (`scancel`) once
the shake has passed period CANCEL_AT: the kill comes at a known period whatever the machine's
speed, with no time limit to race. Checked: every simulation ran as a SLURM job and the light
jobs did not; the engine ran under `srun -n 2`; Snakemake resubmitted the cancelled shake once
with 4 times the runtime, and the shake resumed from a checkpoint at most one period before
the cancel; the series has every output once; the settled bed matches a local run of the same
config; the runtime estimates are printed beside the measured job times.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from conftest import unavailable
from nutshake.studies.resources import runtime_minutes
from nutshake.derive.config import load_config
from nutshake.derive.scene import derive_scene, stage_view

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "tests" / "configs" / "slurm.yaml"
START = ROOT / "tests" / "cluster" / "start-slurm.sh"
STOP = ROOT / "tests" / "cluster" / "stop-slurm.sh"

# `slurm`: make test runs these alone, after the rest (the job runs two ranks; its cancel comes at a
# period of its own progress, so the machine's load changes its time, not its outcome).
pytestmark = [pytest.mark.engine, pytest.mark.slurm]


@pytest.fixture(scope="module")
def cluster():
    if os.environ.get("NUTSHAKE_NO_SLURM"):
        pytest.skip("NUTSHAKE_NO_SLURM is set")
    if os.geteuid() != 0:
        unavailable("starting a SLURM cluster needs root (apt-get and the daemons)")
    if shutil.which("apt-get") is None and shutil.which("slurmctld") is None:
        unavailable("no apt-get to install SLURM, and no SLURM installed")
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        unavailable("the snakemake SLURM executor plugin is not installed")
    start = subprocess.run(["bash", str(START)], capture_output=True, text=True, timeout=900)
    if start.returncode != 0:
        unavailable(f"a one-node SLURM could not start here: {start.stderr.strip()[-500:]}")
    yield start.stdout.strip()
    subprocess.run(["bash", str(STOP)], capture_output=True, text=True, timeout=120)


def scontrol(job: str) -> dict:
    out = subprocess.run(["scontrol", "show", "job", job], capture_output=True,
                         text=True).stdout
    return dict(re.findall(r"(\w+)=(\S+)", out))


def minutes(text: str) -> float:
    """A SLURM duration (days-hh:mm:ss, hh:mm:ss or mm:ss) in minutes."""
    days, _, rest = text.rpartition("-")
    parts = [int(p) for p in rest.split(":")]
    while len(parts) < 3:
        parts.insert(0, 0)
    h, m, s = parts
    return (int(days or 0) * 24 + h) * 60 + m + s / 60


# The shake is cancelled once its progress has passed this period (of 32; a checkpoint every
# period), whatever the machine's speed.
CANCEL_AT = 8


def _progress_periods(shake: Path) -> float:
    try:
        p = json.loads((shake / "progress.json").read_text())
        return float(p["step"]) / float(p["steps_per_period"])
    except (OSError, ValueError, KeyError, TypeError, ZeroDivisionError):
        return 0.0


def _cancel_at_period(proc, out: Path, shake: Path, period: float, deadline: float) -> str:
    """Wait until the shake's own progress passes ``period``, then scancel its SLURM job;
    the job id, from the Snakemake log."""
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError("the pipeline ended before the shake reached period "
                                 f"{period}:\n" + out.read_text()[-4000:])
        jobs = submitted(out.read_text()).get("shake_tracer", [])
        if jobs and _progress_periods(shake) >= period:
            subprocess.run(["scancel", jobs[0]], check=True)
            return jobs[0]
        time.sleep(0.5)
    raise AssertionError(f"the shake did not reach period {period} in time")


@pytest.fixture(scope="module")
def run(cluster, tmp_path_factory):
    work = tmp_path_factory.mktemp("slurm")
    (work / "config").mkdir()
    shutil.copy(CONFIG, work / "config" / "params.yaml")
    scene = derive_scene(load_config(CONFIG))
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(work),
           "--profile", str(ROOT / "profiles" / "slurm"),
           "--default-resources", "slurm_account=nutshake", "slurm_partition=debug",
           "mem_mb=500", "runtime=5",
           "--slurm-init-seconds-before-status-checks", "5",
           "--slurm-logdir", str(work / "slurm-logs"), "all"]
    env = {k: v for k, v in os.environ.items() if k != "NUTSHAKE_RUNTIME_SCALE"}
    out = work / "snakemake.out"
    deadline = time.monotonic() + 1500
    with open(out, "w") as fh:
        proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, text=True, env=env,
                                cwd=work)
        try:
            shake = work / "results" / scene["name"] / "runs" / "base" / "shake"
            cancelled = _cancel_at_period(proc, out, shake, CANCEL_AT, deadline)
            proc.wait(timeout=max(1.0, deadline - time.monotonic()))
        finally:
            if proc.poll() is None:
                proc.kill()
    log = out.read_text()
    assert proc.returncode == 0, log[-4000:]
    return work, log, scene, cancelled


def submitted(log: str) -> dict[str, list[str]]:
    """SLURM job ids per rule, in submission order, from the Snakemake log."""
    jobs: dict[str, list[str]] = {}
    for rule, job in re.findall(r"rule_(\w+)/\S+?/(\d+)\.log", log):
        if job not in jobs.setdefault(rule, []):
            jobs[rule].append(job)
    return jobs


def failed_attempts(work: Path, log: str) -> str:
    """The SLURM jobs of the run that failed, each with the tail of its SLURM log and of its
    stage's rule log: what a failed assertion shows."""
    out = []
    for rule, ids in submitted(log).items():
        for job in ids:
            if scontrol(job).get("JobState") not in ("FAILED", "TIMEOUT", "OUT_OF_MEMORY"):
                continue
            logs = sorted(work.glob(f"slurm-logs/**/{job}.log"))
            logs += sorted(work.glob(f"results/**/{rule.removesuffix('_tracer')}/rule.log"))
            out.append(f"{rule}, SLURM job {job} ({scontrol(job).get('JobState')}):\n"
                       + "\n".join(f"--- {p}\n{p.read_text()[-3000:]}" for p in logs))
    return "\n".join(out)


def test_every_simulation_is_a_slurm_job_and_the_light_jobs_are_not(run):
    work, log, _, _ = run
    jobs = submitted(log)
    assert set(jobs) == {"pack", "relax", "shake_tracer"}, jobs
    # Four submissions: the shake twice (cancelled once). A job failed otherwise is shown.
    assert len(re.findall(r"has been submitted with SLURM jobid", log)) == 4, \
        failed_attempts(work, log) or log[-4000:]
    # (The scene writes no snapshots: its post is the rule without the ParaView series.)
    for rule in ("container_mesh", "post", "experiment_table"):
        assert re.search(rf"localrule {rule}:", log), rule
    for rule, ids in jobs.items():
        for job in ids:
            info = scontrol(job)
            assert info.get("JobId") == job, f"scontrol does not know job {job} ({rule})"
            assert info["NumTasks"] == "2" and info["Partition"] == "debug"


def test_the_engine_ran_its_two_ranks_under_srun(run):
    work, _, scene, _ = run
    shake = work / "results" / scene["name"] / "runs" / "base" / "shake"
    rule_log = (shake / "rule.log").read_text()
    assert re.search(r"running shake in \S+: srun -n 2 \S*liggghts", rule_log), rule_log[-2000:]
    assert "1 by 2 by 1 MPI processor grid" in (shake / "liggghts.log").read_text() or \
        "2 by 1 by 1 MPI processor grid" in (shake / "liggghts.log").read_text()


def test_a_cancelled_shake_is_retried_with_more_time_and_resumes(run):
    work, log, scene, cancelled = run
    first, second = submitted(log)["shake_tracer"]
    assert first == cancelled
    a, b = scontrol(first), scontrol(second)
    assert a["JobState"] == "CANCELLED", a
    assert b["JobState"] == "COMPLETED", b
    assert minutes(b["TimeLimit"]) == 4 * minutes(a["TimeLimit"])       # the retry's time
    assert minutes(a["TimeLimit"]) == runtime_minutes(scene, "shake")
    shake = work / "results" / scene["name"] / "runs" / "base" / "shake"
    resumed = re.findall(r"resuming the shake from its checkpoint at step (\d+)",
                         (shake / "rule.log").read_text())
    assert len(resumed) == 1, (shake / "rule.log").read_text()[-2000:]
    # From a checkpoint at most one period (the checkpoint interval) before the cancel.
    at = int(resumed[0]) / scene["shake"]["steps_per_period"]
    assert CANCEL_AT - 1 - 1e-6 <= at < scene["shake"]["periods"], at
    # Nothing lost or doubled: one row per output, in time order.
    series = pd.read_csv(shake / "series.dat", sep=r"\s+", comment="#", header=None)
    assert len(series) == scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    assert series[0].is_monotonic_increasing


def test_outputs_match_a_local_run(run, tmp_path):
    """The same config run here without SLURM (pack and relaxation, 2 ranks): the same grain
    count, and the settled bed's height within the cross-engine tests' 2 %."""
    from nutshake.run import stages
    work, _, scene, _ = run
    bed = json.loads((work / "results" / scene["name"] / "beds" / "base" / "relax"
                      / "bed.json").read_text())
    stages.write_mesh(scene, tmp_path / "container.stl")
    stages.pack(stage_view(scene, "pack"), tmp_path / "container.stl",
                tmp_path / "pack" / "pack.restart", ranks=2)
    stages.relax(stage_view(scene, "relax"), tmp_path / "container.stl",
                 tmp_path / "pack" / "pack.restart", tmp_path / "relax" / "relax.restart",
                 tmp_path / "relax" / "bed.dump", tmp_path / "relax" / "bed.json", ranks=2)
    local = json.loads((tmp_path / "relax" / "bed.json").read_text())
    assert bed["n_bed"] == local["n_bed"] == scene["bed"]["grain_count"]
    assert abs(bed["bed_height"] / local["bed_height"] - 1) < 0.02
    result = pd.read_csv(work / "results" / scene["name"] / "runs" / "base" / "post"
                         / "segregation.csv").iloc[0]
    assert result["periods_run"] == scene["shake"]["periods"]


def test_runtime_estimates_beside_the_measured_job_times(run, capsys):
    work, log, scene, _ = run
    rows = []
    for rule, ids in submitted(log).items():
        stage = "shake" if rule.startswith("shake") else rule
        for attempt, job in enumerate(ids, start=1):
            info = scontrol(job)
            est = runtime_minutes(scene, stage, attempt)
            rows.append((rule, job, attempt, info["JobState"], minutes(info["RunTime"]),
                         est, minutes(info["TimeLimit"])))
    table = "\n".join(
        ["SLURM jobs of the test run: measured against nutshake.studies.resources's estimates",
         "| rule | SLURM job | attempt | state | run time (min) | nutshake.studies.resources estimate, "
         "unscaled (min) | time limit given (min) |"]
        + [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.2f} | {r[5]} | {r[6]:.0f} |"
           for r in rows])
    (work / "estimates.md").write_text(table + "\n")
    with capsys.disabled():
        print("\n" + table)
    # Also in the warnings summary, which pytest shows however the tests were distributed.
    import warnings
    warnings.warn(UserWarning(table))
    for rule, job, attempt, state, used, est, limit in rows:
        if state == "COMPLETED":
            assert used <= limit
            assert used < est        # the unscaled estimate bounds the job (2x + 10 min)

"""Running a simulator deck: the command line, progress reporting, atomic outputs.

A stage's deck writes its outputs under temporary names (``<name>.part``); only when the engine
exits cleanly and its log has no ERROR are they renamed to their final names. A failed or killed
run therefore never leaves a plausible-looking output behind, and never overwrites one.

While the engine runs, :func:`run_deck` follows its log file and reports progress (steps, and
periods for the shake stage) with an estimate of the time left, both to the Python logger (the
rule's log) and to ``progress.json`` beside the outputs, which ``python -m nutshake status``
reads.
"""
from __future__ import annotations

import logging
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from nutshake.io import layout
from nutshake.io.files import PART, atomic_write_json, format_duration

log = logging.getLogger("nutshake.run.engine")

# engine -> (environment variable that may name its executable, default executable)
ENGINE_BINARIES = {"liggghts": ("NUTSHAKE_LIGGGHTS", "liggghts"),
                   "lammps": ("NUTSHAKE_LAMMPS", "lmp"), "yade": ("NUTSHAKE_YADE", "yade")}
# Warnings the engine prints that say nothing about the run (checked by hand, see docs/engines.md).
# Errors of the engine, and what to do about them.
HINTS = {
    "Lost atoms": "a grain left the simulation box (thrown above it, or out through the "
                  "container): raise container.headroom, or close the container with "
                  "container.lid",
    "Mesh elements have been lost": "the container moved out of the simulation box",
}
SPURIOUS_WARNINGS = (
    # LIGGGHTS 3.8 counts viblin's arguments with wiggle's rule; the motion is right (tested).
    "Movement type wiggle requires only",
)


class EngineError(RuntimeError):
    """The simulator failed; the message says how, with the lines of its log that tell why."""


class Hung(EngineError):
    """The engine made no progress for the hang timeout and was stopped."""


def engine_binary(engine: str) -> str:
    if engine not in ENGINE_BINARIES:
        raise ValueError(f"unknown engine {engine!r}")
    env, default = ENGINE_BINARIES[engine]
    exe = os.environ.get(env, default)
    path = shutil.which(exe)
    if path is None and env not in os.environ:
        # An engine installed into this environment by pip (the PyPI lammps package that
        # scripts/setup.sh installs without root) is beside the interpreter.
        path = shutil.which(exe, path=str(Path(sys.executable).parent))
    if path is None:
        raise EngineError(f"the {engine} executable '{exe}' is not on PATH "
                          f"(install it with `bash scripts/setup.sh`, or set {env})")
    return path


def command_line(engine: str, deck: str, log_file: str, ranks: int = 1,
                 launcher: str | None = None) -> list[str]:
    """The engine's command line; ``ranks > 1`` runs it under ``mpirun -np ranks`` (or
    ``srun -n ranks`` when the launcher, e.g. a SLURM profile's ``mpi`` resource, is srun)."""
    if engine == "yade":
        # YADE runs the script in its Python (-n: no GUI, -x: exit at its end) on `ranks`
        # OpenMP threads; the script writes its own log (yade.log) and reads NUTSHAKE_PYTHON.
        return [engine_binary(engine), "-n", "-x", "-j", str(max(1, ranks)), deck]
    # -screen none crashes LIGGGHTS 3.8 when it reads a mesh (it prints to a NULL screen).
    screen = "/dev/null" if engine == "liggghts" else "none"
    # The shake's early-stop check runs nutshake in this interpreter (deck: ${nutshake_python}).
    cmd = [engine_binary(engine), "-in", deck, "-log", log_file, "-screen", screen,
           "-var", "nutshake_python", sys.executable]
    # The MPI launcher: as given (a profile's `mpi` resource), NUTSHAKE_MPI_LAUNCHER, srun inside
    # a SLURM job (its allocation holds the ranks as tasks), mpirun elsewhere.
    launcher = (launcher or os.environ.get("NUTSHAKE_MPI_LAUNCHER")
                or ("srun" if os.environ.get("SLURM_JOB_ID") else "mpirun"))
    if ranks > 1 and Path(launcher).name == "srun":
        return [launcher, "-n", str(ranks), *cmd]
    if ranks > 1:
        mpirun = shutil.which(launcher)
        if mpirun is None:
            raise EngineError("mpirun is not on PATH (Debian package openmpi-bin)")
        extra = ["--allow-run-as-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else []
        cmd = [mpirun, "-np", str(ranks), "--bind-to", "none", *extra, *cmd]
    return cmd


def _die_with_parent() -> None:
    """In the engine's process: get SIGTERM when the Python parent dies, even by SIGKILL, so that
    a killed pipeline leaves no simulation running on its own (Linux prctl PR_SET_PDEATHSIG)."""
    try:
        import ctypes
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except (OSError, AttributeError):
        pass


class Terminated(BaseException):
    """SIGTERM reached the stage (Snakemake cancelling the job): the engine is stopped."""


def _raise_on_sigterm():
    def handler(signum, frame):
        raise Terminated(f"signal {signum}")
    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:      # not the main thread
        return None


def _restore_sigterm(previous) -> None:
    if previous is not None:
        signal.signal(signal.SIGTERM, previous)


def last_thermo_step(log_text: str) -> int | None:
    """The step of the last thermo line (a line whose first two fields are integers)."""
    for line in reversed(log_text.splitlines()):
        parts = line.split()
        if len(parts) >= 2 and parts[0].isdigit() and parts[1].isdigit():
            return int(parts[0])
    return None


def error_lines(log_text: str) -> list[str]:
    return [ln.strip() for ln in log_text.splitlines() if ln.lstrip().startswith("ERROR")]


def warning_lines(log_text: str) -> list[str]:
    return [ln.strip() for ln in log_text.splitlines() if ln.lstrip().startswith("WARNING")]


# Progress lines: to the rule's log like every other line, and to the terminal of a pipeline run
# (nutshake.run.workflow.rule_logging gives this logger a handler on the job's stderr).
progress_log = logging.getLogger("nutshake.progress")


def _where(workdir: Path) -> str:
    """The stage's folder as the user knows it: relative to the working directory if inside."""
    try:
        return str(workdir.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(workdir)


@dataclass
class Progress:
    """What a running stage reports; written as JSON to ``progress.json``."""
    stage: str
    run: str
    total_steps: int
    steps_per_period: int | None = None
    status: str = "running"
    step: int = 0
    started: float = field(default_factory=time.time)
    updated: float = 0.0
    pid: int | None = None
    message: str = ""
    cpu_time: float | None = None     # CPU seconds of the engine, once it has ended
    may_stop_early: bool = False       # an early stop may end it before its last step

    @property
    def elapsed(self) -> float:
        return (self.updated or time.time()) - self.started

    @property
    def fraction(self) -> float:
        return min(1.0, self.step / self.total_steps) if self.total_steps else 0.0

    @property
    def eta(self) -> float | None:
        if self.status != "running" or self.step <= 0 or self.step >= self.total_steps:
            return None     # past the planned steps (the bed settling after a shake): unknown
        return self.elapsed * (self.total_steps - self.step) / self.step

    def line(self) -> str:
        if self.total_steps and self.step > self.total_steps:
            return (f"{self.stage}: the {self.total_steps} steps done, the bed settling (step "
                    f"{self.step}), elapsed {format_duration(self.elapsed)}")
        text = f"{self.stage}: step {self.step}/{self.total_steps} ({100 * self.fraction:.1f} %)"
        if self.steps_per_period:
            text += (f", {self.step / self.steps_per_period:.2f}/"
                     f"{self.total_steps / self.steps_per_period:.0f} periods")
        text += f", elapsed {format_duration(self.elapsed)}, time left "
        if self.may_stop_early and self.eta is not None:
            text += f"at most {format_duration(self.eta)} (the early stop may end it sooner)"
        else:
            text += format_duration(self.eta)
        return text

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("stage", "run", "total_steps", "steps_per_period",
                                           "status", "step", "started", "updated", "pid",
                                           "message", "cpu_time")}
        d["elapsed"] = self.elapsed
        d["eta"] = self.eta
        d["host"] = socket.gethostname()     # a pid means something on its own host only
        return d

    def write(self, path: Path) -> None:
        self.updated = time.time()
        atomic_write_json(path, self.to_dict(), sort_keys=False)


def _drop_partials(workdir: Path, outputs, keep_partial) -> None:
    """Remove the partial outputs of a run that did not finish (but those to keep)."""
    for name in outputs:
        if name not in keep_partial:
            (workdir / (name + PART)).unlink(missing_ok=True)


def _launch(cmd, workdir: Path, engine: str) -> subprocess.Popen:
    """Start the engine. Its own output (LIGGGHTS and LAMMPS log to their -log file; YADE's
    banner and a script's traceback; mpirun's messages) goes to a file, never to a pipe that
    could fill."""
    out_file = open(workdir / f"{engine}.out", "wb")
    env = {**os.environ, "NUTSHAKE_PYTHON": sys.executable}
    try:
        return subprocess.Popen(cmd, cwd=workdir, stdout=out_file, stderr=subprocess.STDOUT,
                                preexec_fn=_die_with_parent, env=env)
    finally:
        out_file.close()


def _watch(proc, progress: Progress, progress_path: Path, engine_log: Path, *, engine: str,
           stage: str, where: str, poll: float, report_every: float,
           on_poll: Callable[[int], None] | None, hang_timeout: float | None):
    """Poll the engine until it exits; returns its resource usage. wait4: this child's own CPU
    time (and that of the processes it waited for: MPI ranks, the early-stop checks), whatever
    other threads of this process run. Raises :class:`Hung` when the reported step has not
    moved for ``hang_timeout`` seconds."""
    last_report = moved = time.time()
    while True:
        until = time.time() + poll
        while time.time() < until:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                proc.returncode = os.waitstatus_to_exitcode(status)
                return usage
            time.sleep(min(0.05, poll))
        text = engine_log.read_text(errors="replace") if engine_log.exists() else ""
        step = last_thermo_step(text)
        if step is not None and step != progress.step:
            progress.step, moved = step, time.time()
        progress.write(progress_path)
        if on_poll is not None:
            on_poll(progress.step)
        if hang_timeout and time.time() - moved > hang_timeout:
            raise Hung(f"{engine} {stage} made no progress for {hang_timeout:g} s (last "
                       f"step {progress.step}): stopped; run it again to resume\n"
                       f"  (engine log: {engine_log})")
        if time.time() - last_report >= report_every:
            progress_log.info("%s: %s", where, progress.line())
            last_report = time.time()


def _stop(proc) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


# A run that leaves less than this free on its folder's filesystem has (most likely) filled it:
# the engines' C stdio writes fail silently, so the series or a restart may be short.
LOW_SPACE = 256 * 1024


def _no_space(workdir: Path, text: str, stdout: str) -> str | None:
    """Why a run could not write: the filesystem of its folder is full (or the engine said
    so), else None."""
    free = shutil.disk_usage(workdir).free
    said = "No space left on device" in text or "No space left on device" in stdout
    if free < LOW_SPACE or said:
        return (f"no space left on the device of {workdir} ({free / 1024:.0f} KiB free): free "
                f"some space and run it again (the checkpoints and series written so far are "
                f"kept and the stage resumes)")
    return None


def _failure(text: str, stdout: str, returncode: int, missing: list, *, engine: str,
             stage: str, workdir: Path | None = None) -> tuple[str, list[str]] | None:
    """Why a finished run failed (the reason and the lines that show it), or None: a full
    disk, a non-zero exit, error lines in the log or the output, a missing output, dangerous
    builds."""
    full = _no_space(workdir, text, stdout) if workdir is not None else None
    if full:
        return f"{engine} {stage} failed: {full}", error_lines(text)[:3]
    errors = error_lines(text) + error_lines(stdout)
    dangerous = [int(n) for n in re.findall(r"^Dangerous builds = (\d+)", text, re.M)]
    if any(dangerous) and not errors:
        errors = [f"ERROR (nutshake): {sum(dangerous)} dangerous neighbour-list builds: grains "
                  f"moved more than half the skin between two checks, contacts may be missed "
                  f"(raise numerics.skin or lower the time step)"]
    if returncode == 0 and not errors and not missing:
        return None
    why = errors[:5] or [ln for ln in (stdout.strip().splitlines()[-10:])] or []
    why += [f"hint: {hint}" for key, hint in HINTS.items() if any(key in e for e in errors)]
    reason = (f"{engine} {stage} failed (exit code {returncode})"
              + (f", missing outputs {missing}" if missing and returncode == 0
                 and not errors else ""))
    return reason, why


def _read(path: Path) -> str:
    return path.read_text(errors="replace") if path.exists() else ""


def _fail(progress: Progress, progress_path: Path, reason: str, why: list[str],
          engine_log: Path):
    """Record a failed run in its progress file and raise its EngineError."""
    progress.status = "failed"
    progress.message = "; ".join([reason] + why)[:2000]
    progress.write(progress_path)
    raise EngineError(reason + (":\n  " + "\n  ".join(why) if why else "")
                      + f"\n  (engine log: {engine_log})")


def _log_warnings(engine: str, text: str) -> list[str]:
    """The engine log's warnings, logged (the known spurious ones at info level)."""
    warnings = warning_lines(text)
    for w in warnings:
        if any(k in w for k in SPURIOUS_WARNINGS):
            log.info("%s (known spurious): %s", engine, w)
        else:
            log.warning("%s: %s", engine, w)
    return warnings


def _rename_outputs(workdir: Path, outputs, optional) -> None:
    """Each ``<output>.part`` to ``<output>`` (an optional one where it was written)."""
    for name in outputs:
        os.replace(workdir / (name + PART), workdir / name)
    for name in optional:
        if (workdir / (name + PART)).exists():
            os.replace(workdir / (name + PART), workdir / name)


def run_deck(deck_text: str, workdir: str | Path, *, engine: str, stage: str, run: str,
             outputs: Iterable[str], total_steps: int, steps_per_period: int | None = None,
             ranks: int = 1, deck_name: str | None = None, poll: float = 2.0,
             report_every: float = 30.0, keep_partial: Iterable[str] = (),
             optional: Iterable[str] = (), launcher: str | None = None,
             on_poll: Callable[[int], None] | None = None,
             hang_timeout: float | None = None, rename: bool = True,
             may_stop_early: bool = False) -> dict:
    """Write ``deck_text`` to ``workdir`` and run it; rename each ``<output>.part`` it writes to
    ``<output>`` on success. Returns a summary (wall time, steps, warnings).

    ``keep_partial`` names outputs whose partial file is kept when the run fails (a resumable
    stage's series), instead of being removed; ``optional`` outputs are renamed like the others
    but not required. ``on_poll(step)`` is called at every poll with the engine's last
    reported step (the shake records its checkpoints' checksums there). An engine whose
    reported step has not moved for ``hang_timeout`` seconds is stopped with an
    :class:`EngineError` (a hung run does not burn its allocation; it resumes like a killed
    one). ``rename=False``: the outputs are left as ``<output>.part`` (checked to be there),
    for a stage that finishes them itself (the shake: nutshake.run.resume.finish)."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    deck_name = deck_name or (f"{stage}.py" if engine == "yade" else f"in.{stage}")
    (workdir / deck_name).write_text(deck_text)
    engine_log = workdir / f"{engine}.log"
    progress_path = workdir / layout.PROGRESS
    outputs, keep_partial = list(outputs), set(keep_partial)
    _drop_partials(workdir, outputs, keep_partial)   # stale ones of an interrupted run

    cmd = command_line(engine, deck_name, engine_log.name, ranks, launcher)
    log.info("running %s in %s: %s", stage, workdir, " ".join(cmd))
    where = _where(workdir)
    progress_log.info("%s: %s started (%s steps%s)", where, stage, total_steps,
                      f", {total_steps / steps_per_period:.0f} periods" if steps_per_period
                      else "")
    progress = Progress(stage=stage, run=run, total_steps=total_steps,
                        steps_per_period=steps_per_period, may_stop_early=may_stop_early)
    start = time.time()
    proc = _launch(cmd, workdir, engine)
    previous = _raise_on_sigterm()
    progress.pid = proc.pid
    progress.write(progress_path)
    try:
        usage = _watch(proc, progress, progress_path, engine_log, engine=engine, stage=stage,
                       where=where, poll=poll, report_every=report_every, on_poll=on_poll,
                       hang_timeout=hang_timeout)
    except BaseException as exc:
        _stop(proc)
        progress.status = "failed"
        progress.message = str(exc) if isinstance(exc, Hung) else "interrupted"
        progress.write(progress_path)
        _drop_partials(workdir, outputs, keep_partial)
        raise
    finally:
        _restore_sigterm(previous)
    stdout = _read(workdir / f"{engine}.out")
    wall = time.time() - start
    # CPU seconds of the engine (every rank of it: waited-for descendants are counted).
    progress.cpu_time = usage.ru_utime + usage.ru_stime
    text = _read(engine_log)
    step = last_thermo_step(text)
    if step is not None:
        progress.step = step
    missing = [n for n in outputs if not (workdir / (n + PART)).exists()]
    failed = _failure(text, stdout, proc.returncode, missing, engine=engine, stage=stage,
                      workdir=workdir)
    if failed:
        _drop_partials(workdir, outputs, keep_partial)
        _fail(progress, progress_path, *failed, engine_log)
    if rename:
        _rename_outputs(workdir, outputs, optional)
    progress.status, progress.step = "done", max(progress.step, 0)
    progress.message = f"finished in {format_duration(wall)}"
    progress.write(progress_path)
    warnings = _log_warnings(engine, text)
    log.info("%s finished in %.1f s", stage, wall)
    progress_log.info("%s: %s finished in %s (%s steps)", where, stage, format_duration(wall),
                      progress.step)
    return {"wall_time": wall, "cpu_time": progress.cpu_time, "step": progress.step,
            "warnings": warnings, "command": cmd}


def ranks_for_job(configured: int, threads: int | None) -> int:
    """MPI ranks a job runs: inside a SLURM job, the configured ranks (the job asked for that
    many tasks; the executor's job step hides SLURM_NTASKS from the rule); elsewhere the
    configured ranks capped by the job's threads, so that `snakemake -j2` never oversubscribes
    2 cores."""
    if os.environ.get("SLURM_JOB_ID"):
        return max(1, int(configured))
    return max(1, min(int(configured), int(threads))) if threads else max(1, int(configured))

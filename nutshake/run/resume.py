"""Resuming a killed shake: its checkpoints, the manifest that says what they belong to and
what they hold, and the series cut back to the checkpoint it resumes from.

The shake deck writes a restart file (``checkpoint.<step>.restart``) every
``run.checkpoint_interval`` periods. While the engine runs, each checkpoint it has gone past
(so the file is whole) gets its size and SHA-256 in the manifest (``checkpoint.json``,
:func:`record_checkpoints`). A checkpoint is resumed from only if the manifest says it belongs
to this scene and settled bed, its size and checksum still match, it is not marked bad (an
engine failed on it), and the series' last whole row lies after it. Otherwise the next older
one is tried, then the start; each checkpoint passed over is logged with the reason. A torn
last row of the series (a shake killed while writing it) is dropped, not taken for a broken
series.

The end of a shake (:func:`finish`) never removes what a resume needs before the shake is known
to be complete: the compressed files are written from the partial ones, which stay; each output
is a hard link to its partial file; the checkpoints, the partial files and the manifest (the
*resume kit*) are released only by the next stage (:func:`release`, called by post), which runs
once Snakemake has recorded the shake as finished. A kill anywhere in that window, and
Snakemake's removal of the outputs of the job it saw interrupted, leave the kit: the next try
resumes from the last checkpoint and loses at most the periods after it.
"""
from __future__ import annotations

import gzip
import hashlib
import json
import logging
import os
import re
import shutil
import time
from pathlib import Path
from typing import Mapping

from nutshake.io import layout
from nutshake.io import readers
from nutshake.io.files import PART, atomic_path, atomic_write_json, file_sha256

log = logging.getLogger("nutshake.run.resume")
MANIFEST = layout.CHECKPOINT_MANIFEST

CHECKPOINT = layout.CHECKPOINT_GLOB


def checkpoint_key(scene: Mapping, restart_in: str | Path) -> str:
    """What a checkpoint belongs to: the shake stage's scene and the restart it started from,
    by its content (a ``touch``, ``cp -r`` or an rsync without -t leaves it the same bed)."""
    # The run's length is not part of it: the deck runs `upto` the last step, so a shake whose
    # run.periods changed continues from its checkpoints (those before the new end).
    shake = {k: v for k, v in (scene.get("shake") or {}).items()
             if k not in ("periods", "steps", "duration")}
    blob = json.dumps({"scene": {**scene, "shake": shake},
                       "restart_in": file_sha256(Path(restart_in))}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def checkpoints(workdir: Path) -> dict[int, Path]:
    found = {}
    for p in workdir.glob(CHECKPOINT):
        m = re.fullmatch(layout.CHECKPOINT_PATTERN, p.name)
        if m:
            found[int(m.group(1))] = p
    return found


def clear_checkpoints(workdir: Path) -> None:
    for p in checkpoints(workdir).values():
        p.unlink(missing_ok=True)
    (workdir / MANIFEST).unlink(missing_ok=True)


def _manifest(workdir: Path) -> dict:
    try:
        return json.loads((workdir / MANIFEST).read_text())
    except (OSError, json.JSONDecodeError):
        return {}



def series_step(series_part: Path, dt: float) -> int:
    """The step of the series' last whole row, from the file's tail (cheap enough to call at
    every poll while the engine runs); 0 when there is none."""
    try:
        with open(series_part, "rb") as fh:
            fh.seek(0, 2)
            size = fh.tell()
            fh.seek(max(0, size - 4096))
            tail = fh.read().decode(errors="replace")
    except OSError:
        return 0
    rows = [ln for ln in tail.split("\n")[:-1] if ln.strip() and not ln.startswith("#")]
    for line in reversed(rows[1:] if size > 4096 else rows):   # the first may be cut
        try:
            return round(float(line.split()[0]) / dt)
        except (ValueError, IndexError):
            continue
    return 0


def record_checkpoints(workdir: Path, engine_step: int) -> list[int]:
    """Put the size and checksum of every checkpoint the engine has gone past (its step below
    ``engine_step``, so the file is whole) into the manifest; returns the steps recorded now.
    Called while the engine runs, at each poll."""
    manifest = _manifest(workdir)
    if "key" not in manifest:
        return []
    sums = manifest.setdefault("checkpoints", {})
    new = []
    for step, path in sorted(checkpoints(workdir).items()):
        if step < engine_step and str(step) not in sums:
            sums[str(step)] = {"bytes": path.stat().st_size, "sha256": file_sha256(path)}
            new.append(step)
    if new:
        atomic_write_json(workdir / MANIFEST, manifest)
    return new


def mark_bad(workdir: Path, step: int, why: str) -> None:
    """Note in the manifest that checkpoint ``step`` must not be resumed from again."""
    manifest = _manifest(workdir)
    manifest.setdefault("bad", {})[str(step)] = why
    atomic_write_json(workdir / MANIFEST, manifest)


def whole_rows_end(series_part: Path) -> float | None:
    """The time of the series' last whole row (a torn last line, as a shake killed while
    writing it leaves, is not one), or None when no row is whole."""
    try:
        _, lines = readers.whole_series_lines(series_part.read_text())
    except OSError:
        return None
    rows = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
    return float(rows[-1].split()[0]) if rows else None


def resume_point(scene: Mapping, workdir: Path, restart_in: str | Path,
                 series_part: Path) -> int | None:
    """The step to resume a killed shake from, or None to start over (module docstring)."""
    manifest = _manifest(workdir)
    if not manifest or not series_part.exists():
        return None
    if manifest.get("key") != checkpoint_key(scene, restart_in):
        _say(workdir, "starting over: its checkpoints belong to another scene or settled bed")
        return None
    end = whole_rows_end(series_part)
    if end is None:
        log.info("not resuming: the series holds no whole row")
        return None
    last_step = round(end / scene["shake"]["timestep"])
    sums, bad = manifest.get("checkpoints", {}), manifest.get("bad", {})
    for step, path in sorted(checkpoints(workdir).items(), reverse=True):
        why = None
        if step >= scene["shake"]["steps"]:
            why = f"at or past the run's end (step {scene['shake']['steps']}, run.periods)"
        elif step >= last_step:
            why = f"the series' last whole row (step {last_step}) is not past it"
        elif str(step) in bad:
            why = f"marked bad: {bad[str(step)]}"
        elif str(step) not in sums:
            why = "no checksum recorded (the engine may have died while writing it)"
        elif path.stat().st_size != sums[str(step)]["bytes"]:
            why = (f"its size changed ({path.stat().st_size} bytes, recorded "
                   f"{sums[str(step)]['bytes']}): truncated")
        elif file_sha256(path) != sums[str(step)]["sha256"]:
            why = "its checksum changed: corrupted"
        if why is None:
            return step
        log.warning("checkpoint %s passed over: %s", path.name, why)
    _say(workdir, f"starting over: no usable checkpoint (the reasons are in its {layout.RULE_LOG})")
    return None


progress_log = logging.getLogger("nutshake.progress")


def _say(workdir: Path, text: str) -> None:
    """A resume decision, in the rule's log and on the terminal (the progress lines)."""
    log.warning("%s", text)
    progress_log.info("%s: shake %s", workdir, text)


def truncate_series(path: Path, upto_time: float, dt: float) -> None:
    """Keep the header and the whole rows up to ``upto_time`` (a torn or malformed row and
    everything after it go): a resumed run writes the rest."""
    _, lines = readers.whole_series_lines(path.read_text())
    keep = [ln for ln in lines if ln.startswith("#") or not ln.strip()
            or float(ln.split()[0]) <= upto_time + 0.5 * dt]
    path.write_text("".join(keep))


def prepare(scene: Mapping, workdir: Path, restart_in: str | Path, series_part: Path,
            partial_dumps: list[Path]) -> int | None:
    """Set the shake's folder up for its run: the resume step (the series and the partial
    dumps cut back to it, later checkpoints removed), or None after clearing every trace of an
    earlier try and writing a fresh manifest."""
    resume = resume_point(scene, workdir, restart_in, series_part)
    if resume is None:
        clear_checkpoints(workdir)
        series_part.unlink(missing_ok=True)
        for part in partial_dumps:
            part.unlink(missing_ok=True)
        atomic_write_json(workdir / MANIFEST, {"key": checkpoint_key(scene, restart_in),
                                               "checkpoints": {}, "bad": {}})
        return None
    dt = scene["shake"]["timestep"]
    truncate_series(series_part, resume * dt, dt)
    manifest = _manifest(workdir)
    for step, p in checkpoints(workdir).items():
        if step > resume:       # written again by the resumed run: forget what they held
            p.unlink()
            manifest.get("checkpoints", {}).pop(str(step), None)
    atomic_write_json(workdir / MANIFEST, manifest)
    log.info("resuming from %s", layout.checkpoint_name(resume))
    progress_log.info("%s: shake resumes from its checkpoint at period %.2f of %d", workdir,
                      resume / scene["shake"]["steps_per_period"], scene["shake"]["periods"])
    for part in partial_dumps:
        if part.exists():
            readers.truncate_dump(part, resume)
    return resume


PAUSE = "NUTSHAKE_PAUSE_FINISH"
"""A point of :func:`finish` (``compressed``, ``linked``) at which a test pauses the stage (it
writes ``paused.<point>`` in the shake's folder and sleeps), to kill it exactly there."""


def _pause(workdir: Path, point: str) -> None:
    if os.environ.get(PAUSE) == point:
        (workdir / f"paused.{point}").write_text(str(os.getpid()))
        time.sleep(600)


def _link(part: Path, out: Path) -> None:
    """``out`` as a second name of ``part`` (a copy where the file system has no links)."""
    out.unlink(missing_ok=True)
    try:
        os.link(part, out)
    except OSError:
        shutil.copy2(part, out)


def finish(workdir: Path, outputs: list[str], compressed: dict[str, Path]) -> None:
    """The outputs of a finished shake, in an order a kill cannot spoil (module docstring):
    ``compressed`` maps a partial file's name (without ``.part``) to its gzip output, written
    first from the partial file, which stays; then each of ``outputs`` is linked to its
    partial file. Nothing is removed: :func:`release` does that."""
    for name, out in compressed.items():
        part = workdir / (name + PART)
        if part.exists():
            with atomic_path(out) as tmp, open(part, "rb") as fin, gzip.open(tmp, "wb") as fout:
                shutil.copyfileobj(fin, fout)
    _pause(workdir, "compressed")
    for name in outputs:
        _link(workdir / (name + PART), workdir / name)
    _pause(workdir, "linked")


def release(workdir: Path) -> list[str]:
    """Remove a finished shake's resume kit (its checkpoints, partial files and manifest),
    once its outputs are recorded as whole: the post stage calls this. Returns what went
    (nothing in a folder without a manifest: not a shake's)."""
    if not (workdir / MANIFEST).exists():
        return []
    gone = [p.name for p in checkpoints(workdir).values()]
    gone += [p.name for p in workdir.glob("*" + PART) if p.is_file()]
    clear_checkpoints(workdir)
    for p in workdir.glob("*" + PART):
        if p.is_file():
            p.unlink()
    return gone

"""Resuming a killed shake: its checkpoints, the manifest that says what they belong to, and
the series cut back to the checkpoint it resumes from.

The shake deck writes a restart file (``checkpoint.<step>.restart``) every
``run.checkpoint_interval`` periods. A checkpoint counts only if the manifest
(``checkpoint.json``) says it belongs to this scene and settled bed, and the series written
after it proves that the engine went past it.
"""
from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Mapping

from nutshake.io import readers

CHECKPOINT = "checkpoint.*.restart"


def checkpoint_key(scene: Mapping, restart_in: str | Path) -> str:
    """What a checkpoint belongs to: the shake stage's scene and the restart it started from."""
    st = Path(restart_in).stat()
    blob = json.dumps({"scene": scene, "restart_in": [st.st_size, st.st_mtime_ns]},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def checkpoints(workdir: Path) -> dict[int, Path]:
    found = {}
    for p in workdir.glob(CHECKPOINT):
        m = re.fullmatch(r"checkpoint\.(\d+)\.restart", p.name)
        if m:
            found[int(m.group(1))] = p
    return found


def clear_checkpoints(workdir: Path) -> None:
    for p in checkpoints(workdir).values():
        p.unlink(missing_ok=True)
    (workdir / "checkpoint.json").unlink(missing_ok=True)


def resume_point(scene: Mapping, workdir: Path, restart_in: str | Path,
                 series_part: Path) -> int | None:
    """The step to resume a killed shake from, or None to start over.

    A checkpoint counts only if it belongs to this scene and restart, and the series written
    after it proves the engine went past it (so the file was written whole)."""
    manifest = workdir / "checkpoint.json"
    if not manifest.exists() or not series_part.exists():
        return None
    try:
        if json.loads(manifest.read_text()).get("key") != checkpoint_key(scene, restart_in):
            return None
        series = readers.read_series(series_part)
    except (ValueError, OSError, json.JSONDecodeError):
        return None
    if series.empty:
        return None
    dt = scene["shake"]["timestep"]
    last_step = round(series["time"].iloc[-1] / dt)
    good = [step for step in checkpoints(workdir) if step < last_step]
    return max(good) if good else None


def truncate_series(path: Path, upto_time: float, dt: float) -> None:
    """Keep the header and the rows up to ``upto_time``: a resumed run writes the rest."""
    keep = []
    for line in path.read_text().splitlines(keepends=True):
        if line.startswith("#") or not line.strip():
            keep.append(line)
        elif float(line.split()[0]) <= upto_time + 0.5 * dt:
            keep.append(line)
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
        (workdir / "checkpoint.json").write_text(
            json.dumps({"key": checkpoint_key(scene, restart_in)}) + "\n")
        return None
    dt = scene["shake"]["timestep"]
    truncate_series(series_part, resume * dt, dt)
    for step, p in checkpoints(workdir).items():
        if step > resume:
            p.unlink()
    for part in partial_dumps:
        if part.exists():
            readers.truncate_dump(part, resume)
    return resume

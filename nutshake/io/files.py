"""Writing results so that nothing half-written looks finished, and printing durations.

Every output of the package is written under a temporary name (``<name>.part``, or
``<stem>.part<suffix>`` where a library picks the format from the suffix) and renamed into place
only when it is whole: a failed or interrupted write leaves the previous file, or none.
"""
from __future__ import annotations

import contextlib
import gzip
import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Any, Iterator, Mapping

from nutshake.io import layout

PART = ".part"
# What a stage that failed its checks leaves of its outputs, for a look (never an input).
FAILED = ".failed"


def part_path(path: str | Path, keep_suffix: bool = False) -> Path:
    """The temporary name ``path`` is written under (``keep_suffix``: ``x.part.png`` for
    writers, such as matplotlib's, that choose the format from the file's suffix)."""
    path = Path(path)
    if keep_suffix and path.suffix:
        return path.with_name(path.stem + PART + path.suffix)
    return path.with_name(path.name + PART)


@contextlib.contextmanager
def atomic_path(path: str | Path, keep_suffix: bool = False) -> Iterator[Path]:
    """Yield the temporary path to write ``path`` through; rename it into place when the block
    ends normally, remove it when the block raises."""
    path = Path(path)
    tmp = part_path(path, keep_suffix)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def copy_gzipped(src: str | Path, dest: str | Path) -> Path:
    """Copy ``src`` to ``dest`` + ``.gz``, compressed without the header's time and name (the
    same file gives the same bytes, so a study collected again does not change its commit);
    returns the written path."""
    out = Path(str(dest) + ".gz")
    with open(src, "rb") as fh, atomic_path(out) as tmp:
        with open(tmp, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", filename="",
                                                   mtime=0) as gz:
            shutil.copyfileobj(fh, gz)
    shutil.copystat(src, out)
    return out


def copy_study_file(src: str | Path, dest: str | Path) -> Path:
    """Copy a run's file into a committed study's folder: gzipped (``copy_gzipped``) where the
    study keeps it so (its series and trajectory, ``nutshake.io.layout.PACKED``), else as it is
    (a plain copy left by an earlier collection is replaced)."""
    if Path(src).name in layout.PACKED:
        Path(dest).unlink(missing_ok=True)
        return copy_gzipped(src, dest)
    shutil.copy2(src, dest)
    return Path(dest)


def atomic_write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def atomic_write_json(path: str | Path, data: Mapping[str, Any] | list, **dump: Any) -> None:
    """JSON, indented and with sorted keys unless told otherwise, written atomically."""
    dump = {"indent": 1, "sort_keys": True, **dump}
    atomic_write_text(path, json.dumps(data, **dump) + "\n")


def format_duration(seconds: float | None, missing: str = "-") -> str:
    """``1h02m03s``, ``4m05s``, ``7s``; ``missing`` for an unknown duration."""
    if seconds is None:
        return missing
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m{s:02d}s" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


def file_sha256(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, read in 1 MiB blocks (a file's content, whatever its
    modification time says)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


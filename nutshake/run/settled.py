"""The settled bed's own record: the checksums its relax wrote, checked before a workflow
schedules anything.

A shake reads its settled bed (``relax/relax.restart``, ``bed.dump``, ``bed.json``). A bed
damaged on disk (a truncated copy, a full disk) or edited by hand is newer than the shakes
that read it, so Snakemake would first remove those finished shakes' outputs and then fail
(the engine's "Did not assign all atoms correctly", or a ``JSONDecodeError`` naming neither
file nor bed). The relax stage therefore writes ``settled.json`` beside its outputs: each
file's size and SHA-256. :func:`check_results` compares every recorded bed under a results
folder with its record at the workflow's start (``rules/common.smk``), before any job, and
names the file that differs and how to rebuild it.
"""
from __future__ import annotations

import json
from pathlib import Path

from nutshake.io import layout
from nutshake.io.files import atomic_write_json, file_sha256

RECORD = Path(layout.SETTLED_RECORD).name
FILES = layout.SETTLED_FILES


class DamagedBed(ValueError):
    """A settled bed whose files differ from what its relax recorded."""



def record(relax_dir: str | Path) -> dict:
    """Write the bed's record (its files' sizes and checksums) and return it."""
    relax_dir = Path(relax_dir)
    files = {name: {"bytes": (relax_dir / name).stat().st_size,
                    "sha256": file_sha256(relax_dir / name)}
             for name in FILES if (relax_dir / name).exists()}
    atomic_write_json(relax_dir / RECORD, {"files": files})
    return files


def check(relax_dir: str | Path) -> None:
    """Raise :class:`DamagedBed` naming the first file of a recorded bed that is missing or
    differs from its record (nothing for a bed without a record)."""
    relax_dir = Path(relax_dir)
    try:
        files = json.loads((relax_dir / RECORD).read_text())["files"]
    except FileNotFoundError:
        return
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise DamagedBed(f"{relax_dir / RECORD}: the settled bed's record is unreadable "
                         f"({exc}); {_rebuild(relax_dir)}") from None
    for name, want in files.items():
        path = relax_dir / name
        if not path.exists():
            why = "missing"
        elif path.stat().st_size != want["bytes"]:
            why = (f"{path.stat().st_size} bytes, its relax wrote {want['bytes']} "
                   f"(truncated or replaced)")
        elif file_sha256(path) != want["sha256"]:
            why = "its checksum differs from what its relax wrote (damaged or edited)"
        else:
            continue
        raise DamagedBed(f"{path}: {why}. The shakes on this settled bed were left as they "
                         f"are; {_rebuild(relax_dir)}")


def _rebuild(relax_dir: Path) -> str:
    return (f"restore the bed's files, or settle the bed again with "
            f"`snakemake {relax_dir.parent / layout.BED_SUMMARY} --forcerun relax` (its shakes "
            f"then run again)")


def check_results(results: str | Path) -> int:
    """Check every recorded settled bed under ``results``; returns how many were checked."""
    n = 0
    for rec in sorted(Path(results).glob(f"**/{layout.SETTLED_RECORD}")):
        check(rec.parent)
        n += 1
    return n

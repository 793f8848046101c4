"""Readers for the files the engines write.

:class:`DumpReader` reads LAMMPS/LIGGGHTS ``dump custom`` text files (plain or gzip) in the
manner of MDAnalysis's ``LAMMPSDUMP`` reader: the columns are mapped from each frame's
``ITEM: ATOMS`` header, frame offsets are found lazily on first use, and malformed files give a
``ValueError`` that says where. Unlike MDAnalysis it keeps positions in the box's own
coordinates (MDAnalysis shifts them by the box's lower corner) and accepts a changing atom count
between frames.

:func:`read_series` reads the tracer series the shake stage writes with ``fix print``.
"""
from __future__ import annotations

import gzip
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nutshake.io import layout


@dataclass
class Frame:
    step: int
    box: np.ndarray          # (3, 2) lower and upper bounds
    columns: dict            # name -> 1D array, rows sorted by id when an id column exists

    @property
    def n_atoms(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            raise KeyError(f"dump frame at step {self.step} has no column {name!r}; "
                           f"columns are {', '.join(self.columns)}") from None

    def positions(self) -> np.ndarray:
        return np.stack([self["x"], self["y"], self["z"]], axis=1)


def _open(path: Path):
    with open(path, "rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rb")
    return open(path, "rb")


class DumpReader:
    """Frames of a LAMMPS/LIGGGHTS text dump, read on demand.

    >>> reader = DumpReader("bed.dump")          # doctest: +SKIP
    >>> len(reader), reader[-1]["radius"].mean()  # doctest: +SKIP
    """

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if not self.path.exists():
            raise FileNotFoundError(self.path)
        self._offsets: list[int] | None = None

    # Offsets are byte positions of each "ITEM: TIMESTEP" line in the (decompressed) stream.
    @property
    def offsets(self) -> list[int]:
        if self._offsets is None:
            offsets, pos = [], 0
            with _open(self.path) as fh:
                for line in fh:
                    if line.startswith(b"ITEM: TIMESTEP"):
                        offsets.append(pos)
                    pos += len(line)
            if not offsets:
                raise ValueError(f"{self.path}: no 'ITEM: TIMESTEP' line; not a LAMMPS dump")
            self._offsets = offsets
        return self._offsets

    def __len__(self) -> int:
        return len(self.offsets)

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def frames_from(self, offset: int = 0):
        """(offset, frame) of every whole frame from byte ``offset`` on, for a file that is
        still being written: a frame cut short at the end is not yielded (read it later from
        its offset). Scans without building the offset list."""
        with _open(self.path) as fh:
            fh.seek(offset)
            while True:
                start = fh.tell()
                line = fh.readline()
                if not line:
                    return
                if not line.startswith(b"ITEM: TIMESTEP"):
                    raise ValueError(f"{self.path}: expected 'ITEM: TIMESTEP' at byte {start}, "
                                     f"got {line[:60]!r}")
                fh.seek(start)
                try:
                    frame = self._read_frame(fh, -1)
                except ValueError:
                    return          # the engine is still writing this frame
                # The frame's last line must be complete (the engine flushes whole frames).
                fh.seek(fh.tell() - 1)
                if fh.read(1) != b"\n":
                    return
                yield start, frame

    def __getitem__(self, index: int) -> Frame:
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError(f"frame {index} out of range for {n} frames in {self.path}")
        with _open(self.path) as fh:
            fh.seek(self.offsets[index])
            return self._read_frame(fh, index)

    def _read_frame(self, fh, index: int) -> Frame:
        where = f"{self.path}, frame {index}"

        def expect(prefix: bytes) -> bytes:
            line = fh.readline()
            if not line.startswith(prefix):
                raise ValueError(f"{where}: expected {prefix.decode()!r}, got {line[:60]!r}")
            return line

        expect(b"ITEM: TIMESTEP")
        try:
            step = int(fh.readline())
            expect(b"ITEM: NUMBER OF ATOMS")
            n_atoms = int(fh.readline())
        except ValueError as exc:
            raise ValueError(f"{where}: bad timestep or atom count ({exc})") from None
        expect(b"ITEM: BOX BOUNDS")
        box = np.array([[float(v) for v in fh.readline().split()[:2]] for _ in range(3)])
        header = expect(b"ITEM: ATOMS").decode().split()[2:]
        if not header:
            raise ValueError(f"{where}: 'ITEM: ATOMS' names no column")
        if len(set(header)) != len(header):
            raise ValueError(f"{where}: repeated column names in {header}")
        body = b"".join(fh.readline() for _ in range(n_atoms))
        data = np.loadtxt(io.BytesIO(body), ndmin=2) if n_atoms else np.empty((0, len(header)))
        if data.shape != (n_atoms, len(header)):
            raise ValueError(f"{where}: expected {n_atoms} rows of {len(header)} columns, "
                             f"got {data.shape[0]} rows of "
                             f"{data.shape[1] if data.ndim == 2 else 0}")
        columns = {name: data[:, i] for i, name in enumerate(header)}
        if "id" in columns:
            order = np.argsort(columns["id"], kind="stable")
            columns = {k: v[order] for k, v in columns.items()}
            columns["id"] = columns["id"].astype(int)
        if "type" in columns:
            columns["type"] = columns["type"].astype(int)
        return Frame(step=step, box=box, columns=columns)


def truncate_dump(path: str | Path, from_step: int) -> None:
    """Cut a plain dump file before its first frame at or after step ``from_step`` (a run
    resumed from that step writes it again, then the frames that follow)."""
    path = Path(path)
    reader = DumpReader(path)
    cut = None
    with open(path, "rb") as fh:
        for offset in reader.offsets:
            fh.seek(offset)
            fh.readline()
            if int(fh.readline()) >= from_step:
                cut = offset
                break
    if cut is not None:
        with open(path, "r+b") as fh:
            fh.truncate(cut)


def heights_from_floor(positions: np.ndarray, box_lower: np.ndarray | None, wall_z: float,
                       shifted: bool) -> np.ndarray:
    """Heights of grains above the container's floor. ``shifted`` positions are MDAnalysis's,
    which start at the box's lower corner; the nutshake reader keeps the box's own frame."""
    z = positions[:, 2] + (box_lower[2] if shifted else 0.0)
    return z - wall_z


SERIES_COLUMNS = ["time", "x", "y", "z", "vx", "vy", "vz", "bed_zcm", "wall_z"]


def whole_series_lines(text: str) -> tuple[list[str] | None, list[str]]:
    """The column names of a series' title line (None without one) and its lines up to the
    first row that is not whole: a row with the wrong number of values, a value that is no
    number, or a last line with no newline (a shake killed while writing it). Comment and
    blank lines are kept, each line with its newline."""
    columns, kept = None, []
    lines = text.splitlines(keepends=True)
    for line in lines:
        if line.startswith("#") or not line.strip():
            names = line[1:].split() if line.startswith("#") else []
            if columns is None and names and names[0] == "time":
                columns = names
            kept.append(line)
            continue
        parts = line.split()
        if not line.endswith("\n") or (columns is not None and len(parts) != len(columns)):
            break
        try:
            [float(x) for x in parts]
        except ValueError:
            break
        kept.append(line)
    return columns, kept


def read_series(path: str | Path):
    """A series written by ``fix print``: one row per output, as a pandas DataFrame (see
    :func:`read_series_arrays`)."""
    import pandas as pd     # here: the CLI imports the readers, and its start skips pandas
    return pd.DataFrame(read_series_arrays(path))


def read_table(path: str | Path):
    """A table (CSV) as pandas reads it, plain or stored gzipped (``trajectory.csv.gz``)."""
    import pandas as pd
    return pd.read_csv(layout.stored(path))


def read_series_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """A series written by ``fix print``: one row per output, as a column -> array mapping
    (numpy only: the early-stop check, which runs once a period inside the engine, imports no
    pandas).

    The columns are mapped from the title line (``# time x y z ...``) when the file has one,
    else they are :data:`SERIES_COLUMNS`. Rows are sorted by time; rows repeated by a resumed
    run (same time) keep the last copy. A row that is short, holds a word or a value that is
    not finite (nan, inf) is refused by file, line and column. A series stored gzipped
    (``series.dat.gz``, as a committed study keeps it) is read as well."""
    path = layout.stored(path)
    rows, columns = [], None
    with (gzip.open(path, "rt") if path.suffix == ".gz" else open(path)) as fh:
        for lineno, line in enumerate(fh, 1):
            if not line.strip():
                continue
            if line.startswith("#"):
                names = line[1:].split()
                if columns is None and names and names[0] == "time":
                    columns = names
                continue
            cols = columns or SERIES_COLUMNS
            parts = line.split()
            if len(parts) != len(cols):
                raise ValueError(f"{path}:{lineno}: expected {len(cols)} values "
                                 f"({' '.join(cols)}), got {len(parts)}")
            try:
                values = [float(p) for p in parts]
            except ValueError:
                raise ValueError(f"{path}:{lineno}: not a number in {line.strip()!r}") from None
            for name, value in zip(cols, values):
                if not math.isfinite(value):
                    raise ValueError(f"{path}:{lineno}: column {name} is {value}: a series "
                                     f"holds finite numbers only (the engine's run went wrong "
                                     f"at that output)")
            rows.append(values)
    names = columns or SERIES_COLUMNS
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    if "time" in names and len(data):
        t = data[:, names.index("time")]
        # Rows repeated by a resumed run (same time) keep the last copy.
        _, last = np.unique(t[::-1], return_index=True)
        keep = np.sort(len(t) - 1 - last)
        data = data[keep][np.argsort(t[keep], kind="stable")]
        # LAMMPS's fix print also writes at the setup of the run (t = 0), LIGGGHTS's does not:
        # the series starts at the first output after the start, whatever the engine.
        data = data[data[:, names.index("time")] > 0]
    return {name: data[:, i].copy() for i, name in enumerate(names)}


def read_seed_counts(results: str | Path) -> dict[str, dict[str, int]]:
    """The seeds each setting has been given, per experiment, from the records under
    ``results`` (an experiment without a record: none given yet). A damaged record is refused,
    naming it."""
    out = {}
    for path in sorted(Path(results).glob(f"*/{layout.SEED_RECORD}")):
        try:
            record = json.loads(path.read_text())
            counts = {str(k): int(v) for k, v in record["seeds"].items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            raise ValueError(f"{path}: the record of the seeds given is unreadable ({exc}); "
                             f"restore it, or remove it to start again from seeds.min (no "
                             f"finished seed is lost: they are results)") from None
        out[path.parent.name] = counts
    return out

"""Snapshots as legacy VTK polydata (points with radius, type, id and velocity), which ParaView
and OVITO read; in ParaView, a Glyph filter with 'radius' as scale draws the grains."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .readers import DumpReader, Frame


def write_vtk(frame: Frame, out: str | Path) -> None:
    n = frame.n_atoms
    pos = frame.positions()
    lines = ["# vtk DataFile Version 3.0", f"nutshake snapshot step {frame.step}", "ASCII",
             "DATASET POLYDATA", f"POINTS {n} double"]
    lines += [f"{x:.9g} {y:.9g} {z:.9g}" for x, y, z in pos]
    lines += [f"VERTICES {n} {2 * n}"] + [f"1 {i}" for i in range(n)]
    lines += [f"POINT_DATA {n}"]
    for name in ("radius", "type", "id"):
        if name in frame.columns:
            kind = "double" if name == "radius" else "int"
            fmt = "{:.9g}" if name == "radius" else "{:d}"
            lines += [f"SCALARS {name} {kind} 1", "LOOKUP_TABLE default"]
            lines += [fmt.format(v if name == "radius" else int(v)) for v in frame[name]]
    if all(c in frame.columns for c in ("vx", "vy", "vz")):
        lines += ["VECTORS velocity double"]
        lines += [f"{a:.9g} {b:.9g} {c:.9g}" for a, b, c in
                  np.stack([frame["vx"], frame["vy"], frame["vz"]], axis=1)]
    tmp = Path(str(out) + ".part")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, out)


def dump_to_vtk(dump: str | Path, out: str | Path, frame: int = -1) -> None:
    write_vtk(DumpReader(dump)[frame], out)

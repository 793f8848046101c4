"""Snapshots for ParaView and OVITO: one frame as legacy VTK polydata (points with radius, type,
id and velocity), and a whole snapshot dump as a ParaView time series (a .pvd collection of VTK
XML PolyData files, one a frame, each at its time). In ParaView, a Glyph filter (sphere, scale
by 'radius', factor 2) draws the grains; the time series plays with the animation controls."""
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


def write_vtp(frame: Frame, out: str | Path) -> None:
    """One frame as VTK XML PolyData (ASCII): the grains as vertices, with radius, type, id and
    velocity; the format ParaView's .pvd time series reads."""
    n = frame.n_atoms
    pos = frame.positions()

    def array(name, kind, values, components=1):
        body = " ".join(values)
        comp = f' NumberOfComponents="{components}"' if components > 1 else ""
        return (f'<DataArray type="{kind}" Name="{name}"{comp} format="ascii">{body}'
                f'</DataArray>')

    point_data = []
    if "radius" in frame.columns:
        point_data.append(array("radius", "Float64", (f"{v:.9g}" for v in frame["radius"])))
    for name in ("type", "id"):
        if name in frame.columns:
            point_data.append(array(name, "Int32", (str(int(v)) for v in frame[name])))
    if all(c in frame.columns for c in ("vx", "vy", "vz")):
        vel = np.stack([frame["vx"], frame["vy"], frame["vz"]], axis=1).ravel()
        point_data.append(array("velocity", "Float64", (f"{v:.9g}" for v in vel), 3))
    text = "\n".join([
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="0.1" byte_order="LittleEndian">',
        "<PolyData>",
        f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="0" '
        f'NumberOfStrips="0" NumberOfPolys="0">',
        '<PointData Scalars="radius">', *point_data, "</PointData>",
        "<Points>", array("Points", "Float64", (f"{v:.9g}" for v in pos.ravel()), 3),
        "</Points>",
        "<Verts>", array("connectivity", "Int64", (str(i) for i in range(n))),
        array("offsets", "Int64", (str(i + 1) for i in range(n))), "</Verts>",
        "</Piece>", "</PolyData>", "</VTKFile>", ""])
    tmp = Path(str(out) + ".part")
    tmp.write_text(text)
    os.replace(tmp, out)


def dump_to_pvd(dump: str | Path, out: str | Path, timestep: float) -> list[float]:
    """Every frame of a (gzip) dump as a ParaView time series: ``out`` (a .pvd collection) and
    one .vtp file a frame in the folder ``<out without .pvd>/``, each at its time (step x
    ``timestep``, in sqrt(d/g)). Returns the times."""
    out = Path(out)
    folder = out.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    entries, times = [], []
    for frame in DumpReader(dump):
        name = f"frame_{frame.step:010d}.vtp"
        write_vtp(frame, folder / name)
        t = frame.step * timestep
        times.append(t)
        entries.append(f'<DataSet timestep="{t:.9g}" group="" part="0" '
                       f'file="{folder.name}/{name}"/>')
    text = "\n".join(['<?xml version="1.0"?>',
                      '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                      "<Collection>", *entries, "</Collection>", "</VTKFile>", ""])
    tmp = Path(str(out) + ".part")
    tmp.write_text(text)
    os.replace(tmp, out)
    return times

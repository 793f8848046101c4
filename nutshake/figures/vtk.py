"""Snapshots for ParaView and OVITO, written with meshio (no hand-written VTK):

* one frame (the settled bed, the bed after shaking) as a legacy ``.vtk`` file: the grains as
  vertices with radius, type, id and velocity;
* a whole snapshot dump (``run.snapshot_interval``) as a ParaView time series: ``.pvd`` (the
  collection index) over one ``.vtu`` file of grains and one of the container a frame, both in
  the lab frame (a co-moving run's grains are moved back by the floor's height), the container
  at the floor's height at that time (nutshake.derive.vibration.wall_height, as in the series).

In ParaView, open the ``.pvd``, add a Glyph filter (sphere, scale by 'radius', factor 2) to the
grains; the animation controls play the shake with the container moving.
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from nutshake.io.files import atomic_path, atomic_write_text
from nutshake.derive.mesh import cylinder_facets
from nutshake.io.readers import DumpReader, Frame
from nutshake.derive.vibration import floor_in_run_frame, wall_height

# Facets of the container drawn for analytic (exact) walls, which have no mesh of their own.
DISPLAY_SEGMENTS = 64


def grains_mesh(frame: Frame, dz: float = 0.0) -> meshio.Mesh:
    """The grains of a frame as vertices, ``dz`` added to their heights."""
    n = frame.n_atoms
    pos = np.array(frame.positions(), float)
    pos[:, 2] += dz
    data = {}
    if "radius" in frame.columns:
        data["radius"] = np.asarray(frame["radius"], float)
    for name in ("type", "id"):
        if name in frame.columns:
            # int64: ParaView 5.11's legacy reader refuses meshio's vtktypeint32 (it drops every
            # point array of the file), and reads vtktypeint64.
            data[name] = np.asarray(frame[name]).astype(np.int64)
    if all(c in frame.columns for c in ("vx", "vy", "vz")):
        data["velocity"] = np.stack([frame["vx"], frame["vy"], frame["vz"]], axis=1).astype(float)
    return meshio.Mesh(pos, [("vertex", np.arange(n).reshape(-1, 1))], point_data=data)


def square_facets(width: float, height: float, lid: bool) -> np.ndarray:
    """The floor (and the lid) of a periodic box: two triangles each, no side wall."""
    h = 0.5 * width
    planes = [0.0] + ([height] if lid else [])
    return np.array([[[-h, -h, z], [h, -h, z], [h, h, z]] for z in planes]
                    + [[[-h, -h, z], [h, h, z], [-h, h, z]] for z in planes], float)


def container_mesh(scene: Mapping, floor: float) -> meshio.Mesh:
    """The container's triangles with its floor at height ``floor``: the run's own facets
    (container.mesh_segments) for a mesh container, DISPLAY_SEGMENTS for exact walls."""
    c = scene["container"]
    if c.get("shape") == "periodic_box":
        tris = square_facets(c["width"], c["height"], c.get("lid", False))
    else:
        segments = c["mesh_segments"] if c.get("walls") == "mesh" else DISPLAY_SEGMENTS
        tris = cylinder_facets(c["diameter"], c["height"], segments, c.get("lid", False))
    points = tris.reshape(-1, 3) + np.array([0.0, 0.0, floor])
    return meshio.Mesh(points, [("triangle", np.arange(len(points)).reshape(-1, 3))])


def _write(mesh: meshio.Mesh, out: str | Path, fmt: str) -> None:
    with atomic_path(out) as tmp:
        meshio.write(str(tmp), mesh, file_format=fmt,
                     **({"binary": False} if fmt == "vtk" else {}))


def write_vtk(frame: Frame, out: str | Path) -> None:
    """One frame as a legacy VTK file (ASCII)."""
    _write(grains_mesh(frame), out, "vtk")


def dump_to_vtk(dump: str | Path, out: str | Path, frame: int = -1) -> None:
    write_vtk(DumpReader(dump)[frame], out)


def dump_to_pvd(dump: str | Path, scene: Mapping, out: str | Path) -> list[float]:
    """Every frame of a snapshot dump as a ParaView time series in the lab frame: ``out`` (.pvd)
    and, in the folder ``<out without .pvd>/``, ``grains_<step>.vtu`` and ``container_<step>.vtu``
    a frame (two parts of one time step). Times in periods since shaking began (ParaView's time
readout then counts periods, the study's unit). Returns them."""
    out = Path(out)
    folder = out.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    dt = scene["shake"]["timestep"]
    vib = scene["vibration"]
    entries, times = [], []
    for frame in DumpReader(dump):
        t = frame.step * dt
        floor = float(wall_height(vib, t))
        to_lab = floor - float(floor_in_run_frame(vib, t))
        for part, (name, mesh) in enumerate((
                ("grains", grains_mesh(frame, to_lab)),
                ("container", container_mesh(scene, floor)))):
            file = f"{name}_{frame.step:010d}.vtu"
            _write(mesh, folder / file, "vtu")
            entries.append(f'<DataSet timestep="{t / vib["period"]:.9g}" group="" part="{part}" '
                           f'name={quoteattr(name)} file={quoteattr(folder.name + "/" + file)}/>')
        times.append(t / vib["period"])
    index = "\n".join(['<?xml version="1.0"?>',
                       '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                       "<Collection>", *entries, "</Collection>", "</VTKFile>", ""])
    atomic_write_text(out, index)
    return times

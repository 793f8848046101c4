"""The container as an ASCII STL mesh: a faceted cylinder wall and a closed floor."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def cylinder_facets(diameter: float, height: float, segments: int,
                    lid: bool = False) -> np.ndarray:
    """Triangles (n, 3, 3) of a cylinder of the given inner diameter, floor at z = 0, and a lid
    at z = height when ``lid``.

    The wall's vertices lie on the circle (the facets' flat faces sit slightly inside it, by
    r (1 - cos(pi / segments))); every normal points into the container."""
    r = 0.5 * diameter
    theta = 2.0 * math.pi * np.arange(segments + 1) / segments
    ring = np.stack([r * np.cos(theta), r * np.sin(theta), np.zeros_like(theta)], axis=1)
    top = ring + np.array([0.0, 0.0, height])
    centre = np.zeros(3)
    tris = []
    for i in range(segments):
        p0, p1, q0, q1 = ring[i], ring[i + 1], top[i], top[i + 1]
        # Wall, wound so that the normal points to the axis.
        tris.append((p0, q1, p1))
        tris.append((p0, q0, q1))
        # Floor fan, normal +z.
        tris.append((centre, p0, p1))
        if lid:   # lid fan, normal -z
            tris.append((centre + np.array([0.0, 0.0, height]), q1, q0))
    return np.array(tris, dtype=float)


def _normal(tri: np.ndarray) -> np.ndarray:
    n = np.cross(tri[1] - tri[0], tri[2] - tri[0])
    return n / np.linalg.norm(n)


def write_stl(path: str | Path, facets: np.ndarray, name: str = "container") -> None:
    lines = [f"solid {name}"]
    for tri in facets:
        n = _normal(tri)
        lines.append(f"facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}")
        lines.append("  outer loop")
        for v in tri:
            lines.append(f"    vertex {v[0]:.9e} {v[1]:.9e} {v[2]:.9e}")
        lines.append("  endloop")
        lines.append("endfacet")
    lines.append(f"endsolid {name}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_stl(path: str | Path) -> np.ndarray:
    """Vertices of an ASCII STL file as (n, 3, 3) triangles."""
    verts = [list(map(float, ln.split()[1:4])) for ln in Path(path).read_text().splitlines()
             if ln.strip().startswith("vertex")]
    if not verts or len(verts) % 3:
        raise ValueError(f"{path}: not an ASCII STL file with whole triangles")
    return np.array(verts).reshape(-1, 3, 3)


def write_container(path: str | Path, diameter: float, height: float, segments: int,
                    lid: bool = False) -> None:
    write_stl(path, cylinder_facets(diameter, height, segments, lid))

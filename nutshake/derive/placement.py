"""Random sequential placement of a polydisperse cloud of grains, without overlap, in Python.

Used where the engine has no reliable insertion of its own (LAMMPS's fix pour places a
polydisperse cloud slowly, a few hundred grains per batch): the cloud is written as a LAMMPS data
file, deterministic in the seed, and falls from rest as LIGGGHTS's insert/pack cloud does.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import numpy as np


def random_cloud(diameters: np.ndarray, radius: float, zlo: float, zhi: float, seed: int,
                 max_tries: int = 2000, gap: float = 0.01, square: bool = False) -> np.ndarray:
    """Centres (n, 3) for spheres of ``diameters`` inside the cylinder r < radius - d/2
    (``square``: the square |x|, |y| < radius - d/2), zlo + d/2 < z < zhi - d/2, none
    overlapping; the largest are placed first."""
    rng = np.random.default_rng(seed)
    order = np.argsort(-diameters, kind="stable")
    d_max = float(diameters.max())
    cell = d_max + gap
    grid: dict[tuple[int, int, int], list[int]] = {}
    centres = np.zeros((len(diameters), 3))
    placed = np.zeros(len(diameters), dtype=bool)
    for i in order:
        d = float(diameters[i])
        r_in = radius - 0.5 * d
        for _ in range(max_tries):
            if square:
                x, y = rng.uniform(-r_in, r_in), rng.uniform(-r_in, r_in)
            else:
                rr = r_in * math.sqrt(rng.random())
                th = 2 * math.pi * rng.random()
                x, y = rr * math.cos(th), rr * math.sin(th)
            p = np.array([x, y, rng.uniform(zlo + 0.5 * d, zhi - 0.5 * d)])
            key = tuple((p // cell).astype(int))
            ok = True
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    for dz in (-1, 0, 1):
                        for j in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), ()):
                            reach = 0.5 * (d + diameters[j]) + gap
                            if np.sum((centres[j] - p) ** 2) < reach ** 2:
                                ok = False
                                break
                        if not ok:
                            break
                    if not ok:
                        break
                if not ok:
                    break
            if ok:
                centres[i] = p
                placed[i] = True
                grid.setdefault(key, []).append(i)
                break
        else:
            raise ValueError(f"no free place for grain {int(placed.sum()) + 1} of "
                             f"{len(diameters)} in the cloud: lower run.insertion_fraction")
    return centres


def bed_diameters(scene: Mapping) -> np.ndarray:
    """The bed's diameters in equal numbers per class (the remainder to the first classes),
    shuffled deterministically."""
    classes = scene["bed"]["classes"]
    n = scene["bed"]["grain_count"]
    counts = [n // len(classes) + (1 if k < n % len(classes) else 0) for k in range(len(classes))]
    d = np.concatenate([np.full(c, cl["diameter"]) for c, cl in zip(counts, classes)])
    np.random.default_rng(scene["seeds"]["distribution"]).shuffle(d)
    return d


def write_lammps_data(scene: Mapping, path: str | Path, grains=None) -> int:
    """A LAMMPS data file (atom_style sphere) with the tracer or the large family and the bed's
    cloud; returns the number of atoms. ``grains``: (type, diameter, x, y, z) rows to write
    instead, in atom-id order (a bed settled by another engine, :func:`settled_grains`)."""
    if grains is not None:
        density = {scene["types"]["large"]: (scene["tracer"]["density"]
                                             if scene["scene"] == "tracer"
                                             else scene["large"]["density"]),
                   scene["types"]["bed"]: scene["bed"]["density"]}
        atoms = [(int(ty), float(d), density[int(ty)], float(x), float(y), float(z))
                 for ty, d, x, y, z in grains]
        return _write_data(scene, path, atoms)
    atoms = []   # (type, diameter, density, x, y, z)
    if scene["scene"] == "tracer":
        t = scene["tracer"]
        atoms.append((scene["types"]["large"], t["diameter"], t["density"], t["x"], t["y"], t["z"]))
    else:
        for a in scene["pack"]["large_region"]["atoms"]:
            atoms.append((scene["types"]["large"], a["diameter"], scene["large"]["density"],
                          a["x"], a["y"], a["z"]))
    region = scene["pack"]["insertion_region"]
    d = bed_diameters(scene)
    square = region.get("shape") == "block"
    half = region["half_width"] if square else region["radius"]
    centres = random_cloud(d, half + 0.5 * float(d.max()), region["zlo"], region["zhi"],
                           scene["seeds"]["insertion"], square=square)
    for di, (x, y, z) in zip(d, centres):
        atoms.append((scene["types"]["bed"], float(di), scene["bed"]["density"], x, y, z))
    return _write_data(scene, path, atoms)


def settled_grains(frame, scene: Mapping) -> list[tuple]:
    """The (type, diameter, x, y, z) rows of a settled bed's dump frame (any engine's), in atom-id
    order, checked against the scene: its families' counts, and every grain inside the
    container."""
    ids = frame["id"] if "id" in frame.columns else np.arange(1, frame.n_atoms + 1)
    order = np.argsort(ids)
    types = frame["type"][order].astype(int)
    d = 2.0 * frame["radius"][order]
    x, y, z = (frame[c][order] for c in ("x", "y", "z"))
    n_large = 1 if scene["scene"] == "tracer" else scene["large"]["grain_count"]
    got = {"large": int((types == scene["types"]["large"]).sum()),
           "bed": int((types == scene["types"]["bed"]).sum())}
    want = {"large": n_large, "bed": int(scene["bed"]["grain_count"])}
    if got != want:
        raise ValueError(f"the settled bed holds {got['bed']} bed and {got['large']} large "
                         f"grains; the scene has {want['bed']} and {want['large']}")
    if scene["container"].get("shape", "cylinder") == "cylinder":
        outside = np.hypot(x, y) + 0.5 * d > scene["container"]["radius"] * (1 + 1e-3)
        if outside.any():
            raise ValueError(f"{int(outside.sum())} grains of the settled bed lie outside the "
                             f"scene's {scene['container']['diameter']:g} d container")
    if (z - 0.5 * d < -0.01 * d).any():
        raise ValueError("grains of the settled bed lie below the floor (z = 0): not a bed "
                         "settled in this scene's lab frame")
    return list(zip(types, d, x, y, z))


def _write_data(scene: Mapping, path: str | Path, atoms: list[tuple]) -> int:
    box = scene["box"]
    lines = [f"nutshake {scene['name']}: {len(atoms)} grains placed by "
             "nutshake.derive.placement", "",
             f"{len(atoms)} atoms", f"{scene['types']['count']} atom types", "",
             f"{box['xlo']:.10g} {box['xhi']:.10g} xlo xhi",
             f"{box['ylo']:.10g} {box['yhi']:.10g} ylo yhi",
             f"{box['zlo']:.10g} {box['zhi']:.10g} zlo zhi", "", "Atoms # sphere", ""]
    for i, (ty, di, rho, x, y, z) in enumerate(atoms, 1):
        lines.append(f"{i} {ty} {di:.10g} {rho:.10g} {x:.10g} {y:.10g} {z:.10g}")
    Path(path).write_text("\n".join(lines) + "\n")
    return len(atoms)

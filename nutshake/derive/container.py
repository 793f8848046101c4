"""The container section of the scene: its walls (a mesh or analytic), as the engine and the
frame allow them."""
from __future__ import annotations

from typing import Mapping

from nutshake.derive.config import ConfigError
from nutshake.derive.grains import cross_section
from nutshake.derive.vibration import Vibration


def derive_container(cfg: Mapping, vibration: Vibration) -> dict:
    """The container and its walls. LIGGGHTS moves an STL mesh in the lab frame; primitive
    walls cannot move, so the co-moving frame uses them (no mesh at all). LAMMPS's walls are
    always analytic, moved by ``fix wall/gran ... wiggle``. A periodic box has a floor (and a
    lid) and no side wall: analytic planes, in a box periodic in x and y."""
    cont, engine, frame = cfg["container"], cfg["engine"], vibration["frame"]
    if engine == "yade":
        # The study's own set-up: facets (geom.facetCylinder) moved by a HarmonicMotionEngine.
        if cont["shape"] != "cylinder":
            raise ConfigError("container.shape", cont["shape"],
                              "the YADE scripts build the study's facet cylinder only")
        if frame != "lab":
            raise ConfigError("vibration.frame", frame,
                              "the YADE scripts move the facets (HarmonicMotionEngine) in the "
                              "lab frame, as the study did")
        if cfg["run"]["mesh_dump_interval"] is not None:
            raise ConfigError("run.mesh_dump_interval", cfg["run"]["mesh_dump_interval"],
                              "the YADE scripts write no mesh dumps")
        if cfg["checks"]["escapes"] != "stop":
            raise ConfigError("checks.escapes", cfg["checks"]["escapes"],
                              "the YADE scripts stop at the first grain that leaves (no box "
                              "holds YADE's grains to remove them from)")
    if cont["shape"] == "periodic_box":
        if engine == "liggghts" and frame == "lab":
            raise ConfigError("vibration.frame", frame,
                              "a periodic box's floor is an analytic plane, which LIGGGHTS "
                              "cannot move (and a mesh floor cannot span a periodic box): use "
                              "vibration.frame 'comoving' (the floor stands still, gravity "
                              "carries the vibration) or engine lammps")
        if engine == "lammps" and frame == "lab" and cont["lid"]:
            raise ConfigError("container.lid", True,
                              "the LAMMPS decks do not support a moving lid; use "
                              "vibration.frame 'comoving' or an open box")
        if engine == "lammps" and frame == "lab" and (vibration["law"] != "cosine"
                                                      or vibration["phase"] != 0.0):
            raise ConfigError("vibration.law", vibration["law"],
                              "the LAMMPS decks move the floor with fix wall/gran wiggle: the "
                              "cosine law with phase 0 only")
        if cont.get("walls", "auto") != "auto":
            raise ConfigError("container.walls", cont["walls"],
                              "a periodic box has analytic planes only (no side wall, no mesh)")
        w = cont["width"]
        return {"shape": "periodic_box", "width": w, "half_width": 0.5 * w, "diameter": None,
                "radius": None, "area": w * w, "height": cont["height"],
                "mesh_segments": None, "headroom": cont["headroom"], "lid": cont["lid"],
                "walls": "analytic"}
    walls = "mesh" if (engine in ("liggghts", "yade") and frame == "lab") else "analytic"
    asked = cont.get("walls", "auto")
    if asked == "mesh" and engine == "lammps":
        raise ConfigError("container.walls", asked,
                          "the LAMMPS decks have no mesh walls (fix wall/gran's analytic "
                          "cylinder, moved by wiggle in the lab frame); use 'auto' or 'analytic'")
    if asked == "analytic" and walls == "mesh":
        raise ConfigError("container.walls", asked,
                          f"{engine} in the lab frame moves a mesh: its analytic walls cannot "
                          "move; use vibration.frame 'comoving' for the exact cylinder")
    if asked == "mesh" and engine == "liggghts":
        walls = "mesh"           # in the co-moving frame the mesh stands still
    if engine == "lammps" and frame == "lab":
        if cont["lid"]:
            # Seen here: with a wiggling lid (fix wall/gran zplane NULL h) LAMMPS lost 56 of 201
            # grains in one step of a shaken shallow bed; refused until that is understood.
            raise ConfigError("container.lid", True,
                              "the LAMMPS decks do not support a moving lid (a wiggling lid "
                              "lost grains in a test); use vibration.frame 'comoving' (the lid "
                              "stands still), engine liggghts, or an open container")
        # fix wall/gran ... wiggle moves a wall by a - a cos(omega t): the cosine law, phase 0.
        if vibration["law"] != "cosine":
            raise ConfigError("vibration.law", vibration["law"],
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which gives the cosine law only")
        if vibration["phase"] != 0.0:
            raise ConfigError("vibration.phase", vibration["phase"],
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which has no phase")
    return {"shape": "cylinder", "diameter": cont["diameter"], "radius": 0.5 * cont["diameter"],
            "half_width": 0.5 * cont["diameter"], "area": cross_section(cont),
            "height": cont["height"],
            "mesh_segments": cont["mesh_segments"] if walls == "mesh" else None,
            "headroom": cont["headroom"], "lid": cont["lid"], "walls": walls}


# --- time steps and the shake plan ---------------------------------------------------------

"""Every stage of one scene in a folder, without Snakemake: for tools and tests that run many
small scenes (the ``results/<run>`` layout)."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

from nutshake.derive.scene import stage_view
from nutshake.run.stages import needs_mesh, pack, post, relax, shake, write_mesh


def run_scene(scene: Mapping, root: str | Path, *, ranks: int | None = None) -> dict:
    """Every stage of one scene in ``root`` (``results/<run>`` layout), without Snakemake: for
    tools and tests that run many small scenes. Returns the settled bed and the rise row."""
    root = Path(root)
    for sub in ("pack", "relax", "shake", "post"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    mesh_file = root / "container.stl" if needs_mesh(scene) else None
    if mesh_file:
        write_mesh(scene, mesh_file)
    pack(stage_view(scene, "pack"), mesh_file, root / "pack" / "pack.restart", ranks=ranks)
    bed = relax(stage_view(scene, "relax"), mesh_file, root / "pack" / "pack.restart",
                root / "relax" / "relax.restart", root / "relax" / "bed.dump",
                root / "relax" / "bed.json", ranks=ranks)
    shaken = shake(stage_view(scene, "shake"), mesh_file,
                   root / "relax" / "relax.restart", root / "shake" / "series.dat",
                   root / "shake" / "final.dump", root / "shake" / "shake.restart", ranks=ranks,
                   bed_file=root / "relax" / "bed.json")
    rise = post(stage_view(scene, "post"), root / "shake" / "series.dat",
                root / "relax" / "bed.json", root / "post" / "trajectory.csv",
                root / "post" / "segregation.csv", root / "shake" / "final.dump",
                root / "shake" / "surface.dump.gz" if scene["scene"] == "tracer" else None)
    return {"bed": bed, "result": rise, "shake": shaken}

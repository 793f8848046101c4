"""Every stage of one scene in a folder, without Snakemake: for tools and tests that run many
small scenes (the ``results/<run>`` layout)."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Mapping

from nutshake.derive.experiments import bed_key
from nutshake.derive.scene import stage_view
from nutshake.io import layout
from nutshake.measure.post import post
from nutshake.run.stages import (needs_mesh, pack, relax, release_shake_kit, shake,
                                   write_mesh)


def settle_bed(scene: Mapping, bed_dir: str | Path, mesh_file: Path | None,
               ranks: int | None = None) -> dict:
    """Pack and relax a scene's bed in ``bed_dir`` (``pack/``, ``relax/``: the restart, the
    bed's dump and its summary); returns the summary."""
    bed_dir = Path(bed_dir)
    for sub in (layout.PACK, layout.RELAX):
        (bed_dir / sub).mkdir(parents=True, exist_ok=True)
    pack(stage_view(scene, "pack"), mesh_file, bed_dir / layout.PACK_RESTART, ranks=ranks)
    return relax(stage_view(scene, "relax"), mesh_file, bed_dir / layout.PACK_RESTART,
                 bed_dir / layout.RELAX_RESTART, bed_dir / layout.BED_DUMP,
                 bed_dir / layout.BED_SUMMARY, ranks=ranks)


def run_scene(scene: Mapping, root: str | Path, *, ranks: int | None = None,
              beds: str | Path | None = None) -> dict:
    """Every stage of one scene in ``root`` (``results/<run>`` layout), without Snakemake: for
    tools and tests that run many small scenes. Returns the settled bed and the rise row.
    ``beds``: a folder of settled beds shared between scenes, one per pack and relaxation
    (nutshake.derive.experiments.bed_key): a scene whose bed is there is shaken from it, with
    no pack or relaxation of its own."""
    root = Path(root)
    for sub in (layout.PACK, layout.RELAX, layout.SHAKE, layout.POST):
        (root / sub).mkdir(parents=True, exist_ok=True)
    mesh_file = root / layout.CONTAINER_MESH if needs_mesh(scene) else None
    if mesh_file:
        write_mesh(scene, mesh_file)
    bed_dir = root
    if beds is not None:
        bed_dir = Path(beds) / hashlib.sha1(bed_key(scene).encode()).hexdigest()[:16]
    if beds is not None and (bed_dir / layout.BED_SUMMARY).exists():
        bed = json.loads((bed_dir / layout.BED_SUMMARY).read_text())
    else:
        bed = settle_bed(scene, bed_dir, mesh_file, ranks=ranks)
    shaken = shake(stage_view(scene, "shake"), mesh_file,
                   bed_dir / layout.RELAX_RESTART, root / layout.SERIES,
                   root / layout.FINAL_DUMP, root / layout.SHAKE_RESTART, ranks=ranks,
                   bed_file=bed_dir / layout.BED_SUMMARY)
    rise = post(stage_view(scene, "post"), root / layout.SERIES,
                bed_dir / layout.BED_SUMMARY, root / layout.TRAJECTORY,
                root / layout.SEGREGATION, root / layout.FINAL_DUMP,
                root / layout.SURFACE if scene["scene"] == "tracer" else None)
    release_shake_kit(root / layout.SHAKE)
    return {"bed": bed, "result": rise, "shake": shaken}

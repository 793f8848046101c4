"""A results folder as its own record: what each stage was made from, and the finished results
a config edit would replace.

Each stage's input includes ``views/<stage>.<key>.json`` beside its outputs: the stage's view
of the scene (:func:`nutshake.derive.scene.stage_view`, what the stage runs from) with its deck
templates' digest, under a name keyed by their hash (:func:`view_key`). An unchanged view
names the record the earlier run made, older than the stage's outputs; a changed one names a
record that the workflow's start writes (:func:`ensure_view`), newer than them, so Snakemake
plans the stage again from the results folder alone, also in a fresh clone that has no
Snakemake record (whose newer template and script files say nothing). A run that starts
removes the stage's records of other keys (:func:`drop_other_views`).

A finished result made from another scene than the config derives now is found at the
workflow's start, named, and kept under ``<experiment>/earlier/`` before the new run replaces it.

A run's finished result is its ``post/segregation.csv``, whose rows carry the hash of the scene
they came from (:func:`nutshake.derive.scene.scene_hash`); the run's ``scene.json`` is that
scene in full, so the stages an edit reaches are read from the two scenes' views
(:func:`nutshake.derive.scene.stage_view`), as Snakemake's params trigger compares them. Where
``scene.json`` is not the scene of the row (written by an interrupted later run), the run is
shaken again on its bed as it stands.
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from nutshake.derive.scene import STAGES, scene_hash, stage_view
from nutshake.io import layout
from nutshake.io.files import atomic_write_json
from nutshake.io.layout import EARLIER, FIRST_OUTPUT, VIEWS

# The first output of each stage (FIRST_OUTPUT: under the bed's folder for pack and relax, the
# run's for shake and post): on disk, it is what a record of a changed view is made newer than.


def view_key(view: Mapping, templates: Mapping[str, str] | None = None) -> str:
    """12 hex digits of the SHA-256 of a stage's view and its templates' digest."""
    blob = json.dumps({"view": view, "templates": dict(templates or {})}, sort_keys=True,
                      default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]


def write_view(view: Mapping, templates: Mapping[str, str] | None, out: str | Path,
               scene: Mapping | None = None) -> None:
    """Write a stage's view record (the view and the templates' digest its key is made of).
    ``scene``: the whole derived scene, kept in the post's record (its view carries the scene's
    hash, so its key names the scene; post writes the run's scene.json from it)."""
    out = Path(out)
    stage, key = out.name.split(".")[:2]
    if view_key(view, templates) != key:
        raise ValueError(f"{out}: the view's key is {view_key(view, templates)}, not {key}")
    out.parent.mkdir(parents=True, exist_ok=True)
    # The time of writing makes every record's bytes its own: Snakemake, which passes over an
    # input newer than its outputs whose checksum it recorded before, sees a new one.
    record = {"stage": stage, "key": key, "written": time.time(), "view": view,
              "templates": dict(templates or {})}
    # On one line: Python's C encoder (an indented record is encoded in Python, about ten times
    # slower: a sweep's plan writes a record a stage a run).
    atomic_write_json(out, {**record, "scene": scene} if scene is not None else record,
                      indent=None)


def add_scene(record: str | Path, scene: Mapping) -> bool:
    """A post record written without the scene (before records kept it): the scene added, its
    time kept (the record says what it said). Returns whether it wrote."""
    record = Path(record)
    try:
        data = json.loads(record.read_text())
    except (OSError, ValueError):
        return False
    if "scene" in data:
        return False
    stat = record.stat()
    atomic_write_json(record, {**data, "scene": scene})
    os.utime(record, (stat.st_atime, stat.st_mtime))
    return True


def read_view(record: str | Path) -> dict:
    """The view a stage runs from: its record's, checked against the key the record is named
    by (a record edited or damaged since it was written is refused, naming it)."""
    record = Path(record)
    try:
        data = json.loads(record.read_text())
        view, templates = data["view"], data.get("templates")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{record}: not a view record ({exc}); remove it and run again, the "
                         f"workflow writes it anew") from None
    key = record.name.split(".")[1]
    if view_key(view, templates) != key:
        raise ValueError(f"{record}: its view's key is {view_key(view, templates)}, not {key} "
                         f"(edited since it was written); remove it and run again")
    return view


def read_scene(record: str | Path) -> dict:
    """The whole derived scene a post record keeps, checked against its view's scene hash."""
    view = read_view(record)
    scene = json.loads(Path(record).read_text()).get("scene")
    if not isinstance(scene, dict) or scene_hash(scene) != view.get("scene_hash"):
        raise ValueError(f"{record}: keeps no scene of its view's hash; remove it and run "
                         f"again, the workflow writes it anew")
    return scene


def ensure_view(record: str | Path, view: Mapping, templates: Mapping[str, str] | None,
                made: str | Path, renew: bool = False, scene: Mapping | None = None) -> bool:
    """At the workflow's start, where the stage's output ``made`` is on disk but the record of
    the view the config derives now is not: write it. Newer than the output where the stage
    has a record of another view (an edit, or a config edited back), so that Snakemake plans
    the stage again by modification time (a missing intermediate file alone does not make
    it); as old as the output where it has none (made before the records existed: trusted, as
    Snakemake trusts an output it has no record of). ``renew``: write it newer even if it is
    there (a finished result known to come from another scene). Returns whether it wrote."""
    record, made = Path(record), Path(made)
    if not made.exists() or (record.exists() and not renew):
        return False
    stage = record.name.split(".")[0]
    first = not renew and not any(record.parent.glob(f"{stage}.*.json"))
    write_view(view, templates, record, scene)
    if first:
        older = made.stat().st_mtime - 1.0
        os.utime(record, (older, older))
    return True


def drop_other_views(records: Iterable[str | Path]) -> list[Path]:
    """When a run starts: for each view record a planned stage reads, remove that stage's
    records of other keys in the same folder, so that a config edited back to one of them later
    writes it anew (and so re-plans the stage) instead of finding the old, older file."""
    gone = []
    for rec in map(Path, records):
        if rec.parent.name != VIEWS or rec.suffix != ".json":
            continue
        stage, key = rec.name.split(".")[:2]
        for other in rec.parent.glob(f"{stage}.*"):
            if other.name.split(".")[1] != key:
                other.unlink(missing_ok=True)
                gone.append(other)
    return gone


@dataclass(frozen=True)
class Replaced:
    experiment: str
    run: str
    made: str                   # the scene hash the finished result carries
    now: str                    # the hash the config derives
    first_stage: str            # the first stage whose view of the scene changed
    run_dir: Path
    bed_dir: Path

    @property
    def start_folder(self) -> Path:
        """The folder of the first changed stage: the bed's for pack and relax, else the run's."""
        return self.bed_dir if self.first_stage in ("pack", "relax") else self.run_dir

    @property
    def kept_in(self) -> Path:
        """Where the finished result goes before the new run starts."""
        return self.run_dir.parent.parent / EARLIER / layout.RUNS / f"{self.run}.{self.made}"

    def line(self) -> str:
        return (f"{self.experiment}/{self.run} (made from scene {self.made}, the config derives "
                f"{self.now}: from {self.first_stage} on; kept in {self.kept_in})")


def _row_hash(row_file: Path) -> str | None:
    try:
        with open(row_file, newline="") as fh:
            return next(csv.DictReader(fh), {}).get("scene_hash") or None
    except (OSError, csv.Error, UnicodeDecodeError):
        return None


def _first_stage(recorded: Path, made: str, scene: Mapping) -> str:
    try:
        before = json.loads(recorded.read_text())
        if scene_hash(before) != made:
            return "shake"
        changed = [s for s in STAGES if stage_view(before, s, with_hash=False)
                   != stage_view(scene, s, with_hash=False)]
    except (OSError, ValueError, KeyError, TypeError):
        return "shake"
    return changed[0] if changed else "post"


def find_replaced(experiments: Mapping, results: str | Path,
                  same: Mapping[tuple[str, str], tuple[str, str]]) -> list[Replaced]:
    """The finished results a run of this config would replace: runs whose result row carries
    the hash of another scene than the config derives (their physics or their analysis edited
    under the same name). A run that is the simulation of another (``same``) is that one's."""
    found = []
    for exp in experiments.values():
        for run in exp.runs:
            if (exp.name, run.name) in same:
                continue
            run_dir = layout.run_dir(exp.name, run.name, Path(results))
            made = _row_hash(run_dir / layout.SEGREGATION)
            if made is None:
                continue
            now = scene_hash(run.scene)
            if made == now:
                continue
            found.append(Replaced(exp.name, run.name, made, now,
                                  _first_stage(run_dir / layout.SCENE, made, run.scene),
                                  run_dir, layout.bed_dir(exp.name, run.bed, Path(results))))
    return found


def planned(replaced: Iterable[Replaced], outputs: Iterable[str]) -> list[Replaced]:
    """Those a run is about to make again: the first output of their first changed stage is
    among the outputs of the planned jobs (a target reaches them)."""
    outs = {Path(o).as_posix() for o in outputs}
    found = []
    for r in replaced:
        if (r.start_folder / FIRST_OUTPUT[r.first_stage]).as_posix() in outs:
            found.append(r)
    return found


def _free(path: Path) -> Path:
    n, out = 1, path
    while out.exists():
        n += 1
        out = path.with_name(f"{path.name}.{n}")
    return out


def _move(folder: Path, dest: Path, read: set[str], remade: set[str]) -> None:
    """Rename a folder to ``dest``; copy back the files in it that a planned job reads and none
    remakes (its view records, a run's scene.json when no edit reaches it)."""
    folder.rename(dest)
    for f in sorted(read - remade):
        f = Path(f)
        try:
            rel = f.relative_to(folder)
        except ValueError:
            continue
        if (dest / rel).is_file():
            f.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(dest / rel, f)


def keep(replaced: Iterable[Replaced], read: Iterable[str] = (),
         remade: Iterable[str] = ()) -> list[str]:
    """Move each finished result out of the way of its new run (a rename: no copy on the same
    disk), before any job removes an output: the whole run folder when the simulation changed
    (and its settled bed, once, when the bed's pack or relax changed), its post-processing and
    figures when only those did. ``read`` and ``remade``: the input and output files of the
    planned jobs (what they read and do not remake is copied back). One line per move."""
    read = {Path(f).as_posix() for f in read}
    remade = {Path(f).as_posix() for f in remade}
    lines, moved_beds = [], set()
    for r in replaced:
        if not r.run_dir.is_dir():
            continue
        dest = _free(r.kept_in)
        dest.parent.mkdir(parents=True, exist_ok=True)
        if r.first_stage == "post":
            dest.mkdir()
            for part in (layout.POST, layout.PLOTS):
                if (r.run_dir / part).exists():
                    (r.run_dir / part).rename(dest / part)
            if (r.run_dir / layout.SCENE).exists():
                shutil.copy2(r.run_dir / layout.SCENE, dest / layout.SCENE)
            if (r.run_dir / VIEWS).is_dir():
                shutil.copytree(r.run_dir / VIEWS, dest / VIEWS)
        else:
            _move(r.run_dir, dest, read, remade)
        lines.append(f"{r.experiment}/{r.run} -> {dest}")
        if r.first_stage in ("pack", "relax") and r.bed_dir not in moved_beds \
                and r.bed_dir.is_dir():
            bed_dest = _free(r.bed_dir.parent.parent / EARLIER / layout.BEDS
                             / f"{r.bed_dir.name}.{r.made}")
            bed_dest.parent.mkdir(parents=True, exist_ok=True)
            _move(r.bed_dir, bed_dest, read, remade)
            moved_beds.add(r.bed_dir)
            lines.append(f"{r.experiment}/beds/{r.bed_dir.name} -> {bed_dest}")
    return lines

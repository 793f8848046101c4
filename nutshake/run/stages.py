"""The pipeline's simulation and post-processing stages as plain functions.

The Snakemake scripts of pack, relax, shake, post and the run figure call these (the other scripts
call the package's table, plot, mesh, vtk and trade-off functions the same way). Every stage takes
the stage's view of the scene (``nutshake.derive.scene.stage_view``) and explicit paths, so pytest
can run it without Snakemake; it reads what the deck reports through
:mod:`nutshake.io.markers`. Outputs are written atomically: a failed or interrupted stage leaves
nothing that looks finished.
"""
from __future__ import annotations

import json
import logging
import os
from pathlib import Path
from typing import Mapping

from nutshake.derive import mesh
from nutshake.derive.placement import settled_grains, write_lammps_data
from nutshake.io import layout, markers, readers
from nutshake.io.files import FAILED, PART, atomic_path, atomic_write_json, atomic_write_text
from nutshake.measure import analysis, sampling
from nutshake.measure.early_stop import HAND_STOP, hand_stop
from nutshake.measure.health import PhysicsError, at_rest, check_series, escape_stop, shake_report
from nutshake.run import resume as resuming
from nutshake.run import settled
from nutshake.run.engine import EngineError, ranks_for_job, run_deck
from nutshake.run.render import render_deck

__all__ = ["EngineError", "PhysicsError", "needs_mesh", "write_mesh", "write_scene", "pack",
           "relax", "shake", "release_shake_kit"]

log = logging.getLogger("nutshake.run.stages")


def _rel(path: str | Path | None, start: Path) -> str | None:
    if path is None:
        return None
    return os.path.relpath(Path(path).resolve(), start.resolve())


def needs_mesh(scene: Mapping) -> bool:
    """Whether the scene's container is an STL mesh (LIGGGHTS in the lab frame)."""
    return scene["container"]["walls"] == "mesh"


def _ranks(scene: Mapping, ranks: int | None) -> int:
    """MPI ranks of a run: the configured ranks, capped by the job's threads when given (in a
    SLURM allocation: its tasks)."""
    return ranks_for_job(scene["numerics"]["mpi_ranks"], ranks)


def write_mesh(scene: Mapping, out: str | Path) -> None:
    c = scene["container"]
    if c["walls"] != "mesh":
        raise ValueError(f"the container of scene {scene.get('name')!r} has analytic walls "
                         f"({scene.get('engine')}, vibration frame): there is no mesh to write")
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        mesh.write_container(tmp, c["diameter"], c["height"], c["mesh_segments"], c["lid"])


def write_scene(scene: Mapping, out: str | Path) -> None:
    atomic_write_json(Path(out), scene)


def pack(scene: Mapping, mesh_file: str | Path | None, restart_out: str | Path,
         ranks: int | None = None, launcher: str | None = None) -> dict:
    """Place the tracer, pour the bed onto it, write a restart file."""
    workdir = Path(restart_out).parent
    workdir.mkdir(parents=True, exist_ok=True)
    name = Path(restart_out).name
    files = {}
    if scene["engine"] in ("lammps", "yade"):
        write_lammps_data(scene, workdir / "cloud.data")
        files["data_file"] = "cloud.data"
    deck = render_deck(scene["engine"], "pack", scene, mesh_file=_rel(mesh_file, workdir),
                       restart_out=name + ".part", **files)
    result = run_deck(deck, workdir, engine=scene["engine"], stage="pack", run=scene["name"],
                      outputs=[name], total_steps=scene["pack"]["steps"],
                      ranks=_ranks(scene, ranks), launcher=launcher)
    text = (workdir / f"{scene['engine']}.log").read_text()
    counts = {m["family"]: m for m in markers.PACK_GRAINS.find(text)}
    for family in ("bed", "large"):
        m = counts.get(family)
        if m is None or m["count"] != m["expected"]:
            Path(restart_out).unlink(missing_ok=True)
            got, want = (m["count"], m["expected"]) if m else ("?", "?")
            raise PhysicsError(f"pack inserted {got} {family} grains instead of {want}: the "
                               f"insertion region is too crowded (lower run.insertion_fraction "
                               f"or widen the container)")
    return result


def transfer_bed(scene: Mapping, mesh_file: str | Path | None, bed_dump: str | Path,
                 restart_out: str | Path, ranks: int | None = None,
                 launcher: str | None = None) -> dict:
    """The pack stage of a data-file engine (LAMMPS, YADE) started from another engine's settled
    bed instead of a cloud: the grains of ``bed_dump``'s last frame (ids, types, radii, positions;
    velocities dropped) placed as they lie, then a twentieth of the pack's steps (its report
    interval). The relaxation (:func:`relax`) then settles them in this engine: the engines shake
    one settled bed. Raises ValueError, before the engine starts, if the bed is not this
    scene's (its families' counts, the container)."""
    if scene["engine"] not in ("lammps", "yade"):
        raise ValueError(f"engine {scene['engine']!r}: a bed is transferred to LAMMPS or YADE "
                         f"(LIGGGHTS shakes its own restart files)")
    grains = settled_grains(readers.DumpReader(bed_dump)[-1], scene)
    workdir = Path(restart_out).parent
    workdir.mkdir(parents=True, exist_ok=True)
    write_lammps_data(scene, workdir / "bed.data", grains)
    steps = int(scene["pack"]["thermo_every"])      # a twentieth of a pack: a short settling
    moved = {**scene, "pack": {**scene["pack"], "steps": steps}}
    name = Path(restart_out).name
    deck = render_deck(scene["engine"], "pack", moved, mesh_file=_rel(mesh_file, workdir),
                       restart_out=name + ".part", data_file="bed.data",
                       settled_bed=Path(bed_dump).name)
    return run_deck(deck, workdir, engine=scene["engine"], stage="pack", run=scene["name"],
                    outputs=[name], total_steps=steps, ranks=_ranks(scene, ranks),
                    launcher=launcher)


def relax(scene: Mapping, mesh_file: str | Path | None, restart_in: str | Path,
          restart_out: str | Path, bed_dump: str | Path, summary_out: str | Path,
          ranks: int | None = None, launcher: str | None = None) -> dict:
    """Let the bed settle until its kinetic energy per grain falls below the threshold."""
    workdir = Path(restart_out).parent
    names = [Path(restart_out).name, Path(bed_dump).name]
    deck = render_deck(scene["engine"], "relax", scene, mesh_file=_rel(mesh_file, workdir),
                       restart_in=_rel(restart_in, workdir), restart_out=names[0] + ".part",
                       bed_dump=names[1] + ".part")
    result = run_deck(deck, workdir, engine=scene["engine"], stage="relax", run=scene["name"],
                      outputs=names, total_steps=scene["relax"]["max_steps"],
                      ranks=_ranks(scene, ranks), launcher=launcher)
    text = (workdir / f"{scene['engine']}.log").read_text()
    checks = markers.RELAX_CHECK.find(text)
    final = markers.RELAX_FINAL.last(text)
    threshold = scene["relax"]["ke_threshold"]
    try:
        at_rest(final, threshold, f"{len(checks)} checks")
    except PhysicsError:
        for p in (restart_out, bed_dump):
            Path(p).unlink(missing_ok=True)
        raise
    frame = readers.DumpReader(bed_dump)[-1]
    summary = analysis.bed_summary(frame, scene)
    summary.update(ke_per_mass=float(final["ke_per_mass"]), ke_threshold=threshold,
                   relax_checks=len(checks),
                   relax_time=len(checks) * scene["relax"]["check_steps"]
                   * scene["numerics"]["timestep"],
                   wall_time=result["wall_time"])
    n_large = 1 if scene["scene"] == "tracer" else scene["large"]["grain_count"]
    if summary["n_bed"] != scene["bed"]["grain_count"] or summary["n_large"] != n_large:
        raise PhysicsError(f"the settled bed holds {summary['n_bed']} small and "
                           f"{summary['n_large']} large grains, expected "
                           f"{scene['bed']['grain_count']} and {n_large}")
    atomic_write_json(Path(summary_out), summary)
    settled.record(Path(summary_out).parent)
    log.info("settled bed: height %.2f d, packing fraction %.3f (bulk %.3f), KE/mass %.2e",
             summary["bed_height"], summary["packing_fraction"],
             summary["packing_fraction_bulk"], summary["ke_per_mass"])
    return summary


SURFACE_RECORD = layout.SURFACE_RECORD
SNAPSHOT_RECORD = layout.SNAPSHOT_RECORD
EARLY_STOP_PLAN = layout.EARLY_STOP_PLAN


def early_stop_plan(scene: Mapping, resume: int | None) -> dict | None:
    """What the shake deck's early-stop loop prints: the step of the first check (one period
    after the start or the resume step), the number of checks, and the check's files."""
    if not scene["shake"]["early_stop"] and scene["checks"]["escapes"] != "remove":
        return None     # no check a period: neither an early stop nor escapes to count
    spp = scene["shake"]["steps_per_period"]
    first = (resume or 0) + spp
    return {"first_check": first,
            "n_checks": max(1, (scene["shake"]["steps"] - first) // spp + 1),
            "plan": EARLY_STOP_PLAN, "verdict": "early_stop.in"}


def surface_plan(scene: Mapping, bed: Mapping | None, record: str) -> dict | None:
    """The upper-layer record of a tracer shake: its file and where it starts, relative to the
    bed's centre of mass (from the settled bed; the render preview, which has none, prints 0)."""
    if scene["scene"] != "tracer":
        return None
    offset = (sampling.surface_window_offset(bed, scene["analysis"]["surface_window"])
              if bed else 0.0)
    return {"record": record, "window_offset": offset}


HANG_TIMEOUT = 3600.0
"""Seconds a shake may go without a new period before it is stopped as hung (the environment's
NUTSHAKE_HANG_TIMEOUT overrides it; 0 turns the watch off)."""


def hang_timeout() -> float | None:
    value = float(os.environ.get("NUTSHAKE_HANG_TIMEOUT", HANG_TIMEOUT))
    return value if value > 0 else None


def _engine_read_no_restart(workdir: Path, engine: str) -> bool:
    """Whether a failed resumed shake died before its engine had read the checkpoint (its log
    names no run yet: LIGGGHTS and LAMMPS print the thermo header once the restart is in)."""
    log_file = workdir / f"{engine}.log"
    text = log_file.read_text(errors="replace") if log_file.exists() else ""
    return engine != "yade" and "Step " not in text


def _write_early_stop_plan(scene: Mapping, workdir: Path, bed_summary: Mapping | None,
                           series_part: str, es: Mapping) -> None:
    """The early-stop check's inputs; its state (surfaces already computed) starts afresh,
    also on a resume (the record was cut back to the checkpoint)."""
    (workdir / layout.EARLY_STOP_STATE).unlink(missing_ok=True)
    (workdir / layout.EARLY_STOP_LOG).unlink(missing_ok=True)
    atomic_write_json(workdir / EARLY_STOP_PLAN, {
        "scene": dict(scene), "bed": bed_summary,
        "files": {"series": series_part, "record": SURFACE_RECORD + PART,
                  "state": layout.EARLY_STOP_STATE, "verdict": es["verdict"],
                  "log": layout.EARLY_STOP_LOG}})


def request_hand_stop(shake_dir: str | Path, reason: str) -> Path:
    """Ask a shake under way to stop at its next check (once a period), keeping everything it
    has computed. Raises ValueError, naming why, where no such stop can be made: no shake under
    way there, one already finished, or a deck without a check a period."""
    shake_dir = Path(shake_dir)
    if (shake_dir / layout.SHAKE).is_dir():
        shake_dir = shake_dir / layout.SHAKE
    if not (shake_dir / layout.PROGRESS).exists():
        raise ValueError(f"{shake_dir}: no shake here (no {layout.PROGRESS}); give a run's "
                         f"directory, results/<experiment>/runs/<run>, or its shake/ folder")
    if (shake_dir.parent / layout.SERIES).exists():
        raise ValueError(f"{shake_dir}: this shake has finished (its series is written)")
    if not (shake_dir / EARLY_STOP_PLAN).exists():
        raise ValueError(f"{shake_dir}: this shake's deck has no check a period "
                         f"(shake.early_stop is off and checks.escapes is not remove), so it "
                         f"cannot stop on request; stopping its engine leaves it to resume "
                         f"from its last checkpoint")
    if not reason.strip():
        raise ValueError("reason: say why the run is stopped (it goes into the result)")
    atomic_write_text(shake_dir / HAND_STOP, reason.strip() + "\n")
    return shake_dir / HAND_STOP


def _checked_shake(scene: Mapping, workdir: Path, names: list[str], result: dict) -> dict:
    """Check a finished shake's outputs (the deck's report, the series' length and health, the
    record) and note in ``result`` why it stopped early; returns the deck's report. A shake
    that fails a check keeps its series and record as ``.failed`` files, not as outputs."""
    tracer = scene["scene"] == "tracer"
    series_out = workdir / (names[0] + PART)
    try:
        series = readers.read_series(series_out)
        text = (workdir / f"{scene['engine']}.log").read_text(errors="replace")
        report = shake_report(text, scene)
        end = report["end_step"]
        expected = end // scene["shake"]["steps_per_output"]
        if len(series) != expected:
            raise PhysicsError(f"the tracer series has {len(series)} rows, expected {expected}")
        check_series(series, scene)
        result["settle_ke_per_mass"] = report["settle_ke_per_mass"]
        lost = escape_stop(series, scene)
        if report["stopped_early"]:
            result["stopped_early_at_period"] = end / scene["shake"]["steps_per_period"]
            hand = hand_stop(workdir)
            why = ("the run had stalled (run.stall_stop_periods)" if report["stalled"]
                   else f"{lost['grains']} grains had left the container, more than "
                        f"checks.max_escapes ({scene['checks']['max_escapes']})" if lost
                   else f"stopped by hand ({hand})" if hand is not None
                   else (f"followed {scene['shake']['early_stop']['after_periods']} periods "
                         "after the arrival (analysis.after_arrival_periods)")
                   if (scene["shake"]["early_stop"] or {}).get("after_periods")
                   else "the answer held")
            result["stop_reason"] = why
            log.info("early stop at %.3f periods of %d: %s",
                     end / scene["shake"]["steps_per_period"], scene["shake"]["periods"], why)
        if tracer and not (workdir / (SURFACE_RECORD + PART)).exists():
            raise PhysicsError(f"the engine wrote no upper-layer record ({SURFACE_RECORD})")
    except Exception:
        # Not outputs (snakemake must not take a failed run for a finished one), but kept for
        # a look at what went wrong: the series and the record as <name>.failed.
        for name in names + [SURFACE_RECORD]:
            part = workdir / (name + PART)
            if name in (names[0], SURFACE_RECORD) and part.exists():
                part.replace(workdir / (name + FAILED))
            part.unlink(missing_ok=True)
        raise
    return report


def shake(scene: Mapping, mesh_file: str | Path | None, restart_in: str | Path,
          series_out: str | Path, final_dump: str | Path, restart_out: str | Path,
          ranks: int | None = None, mesh_dump_dir: str | Path | None = None,
          launcher: str | None = None, bed_file: str | Path | None = None,
          surface_out: str | Path | None = None) -> dict:
    """Shake the container for the configured number of periods; write the tracer series, the
    upper-layer record of a tracer scene (``surface_out``, gzip) and a snapshot of the bed at
    the end. A restart file is written every
    ``run.checkpoint_interval`` periods; a shake that was killed resumes from the last one."""
    workdir = Path(series_out).parent
    workdir.mkdir(parents=True, exist_ok=True)
    bed_summary = json.loads(Path(bed_file).read_text()) if bed_file else None
    tracer = scene["scene"] == "tracer"
    if (tracer or scene["shake"]["early_stop"]) and bed_summary is None:
        raise ValueError("a tracer shake, or one that stops early, needs the settled bed "
                         "(bed_file)")
    if tracer and surface_out is None:
        surface_out = workdir / Path(layout.SURFACE).name
    record_part = workdir / (SURFACE_RECORD + PART)
    names = [Path(series_out).name, Path(final_dump).name, Path(restart_out).name]
    series_part = workdir / (names[0] + PART)
    resume = resuming.prepare(scene, workdir, restart_in, series_part,
                              [workdir / (SNAPSHOT_RECORD + PART), record_part])
    if resume is None:      # a stop asked of an earlier try is not this one's
        (workdir / HAND_STOP).unlink(missing_ok=True)
    if resume is None:
        start_file = _rel(restart_in, workdir)
    else:
        start_file = layout.checkpoint_name(resume)
        log.info("resuming the shake from its checkpoint at step %d (%.2f periods)", resume,
                 resume / scene["shake"]["steps_per_period"])
    files = dict(mesh_file=_rel(mesh_file, workdir), restart_in=start_file,
                 series_out=names[0] + PART, final_dump=names[1] + PART,
                 restart_out=names[2] + PART, checkpoint=resuming.CHECKPOINT, resume_step=resume,
                 snapshots=SNAPSHOT_RECORD + PART)
    if scene["shake"]["mesh_dump_every"]:
        mdir = Path(mesh_dump_dir or workdir / "mesh")
        mdir.mkdir(parents=True, exist_ok=True)
        files["mesh_dump"] = _rel(mdir, workdir) + "/container_*.stl"
    files["es"] = early_stop_plan(scene, resume)
    files["sr"] = surface_plan(scene, bed_summary, SURFACE_RECORD + PART)
    if files["es"]:
        _write_early_stop_plan(scene, workdir, bed_summary, names[0] + PART, files["es"])
    deck = render_deck(scene["engine"], "shake", scene, **files)
    try:
        result = run_deck(
            deck, workdir, engine=scene["engine"], stage="shake", run=scene["name"],
            outputs=names + ([SURFACE_RECORD] if tracer else []),
            total_steps=scene["shake"]["steps"],
            steps_per_period=scene["shake"]["steps_per_period"], ranks=_ranks(scene, ranks),
            launcher=launcher, keep_partial=[names[0], SNAPSHOT_RECORD, SURFACE_RECORD],
            optional=[SNAPSHOT_RECORD] if scene["shake"]["snapshot_every"] else [],
            on_poll=lambda step: resuming.record_checkpoints(workdir, max(
                step, resuming.series_step(series_part, scene["shake"]["timestep"]))),
            poll=0.5,
            hang_timeout=hang_timeout(), rename=False,
            may_stop_early=bool(scene["shake"]["early_stop"]))
    except EngineError:
        if resume is not None and _engine_read_no_restart(workdir, scene["engine"]):
            # The engine died on the checkpoint itself: the next try must not pick it again.
            resuming.mark_bad(workdir, resume, "the engine failed reading it")
        raise
    report = _checked_shake(scene, workdir, names, result)
    if report["failed_checks"]:
        failed_log = workdir / layout.EARLY_STOP_LOG
        log.warning("%d early-stop checks failed (the run went on): %s", report["failed_checks"],
                    failed_log.read_text()[-2000:] if failed_log.exists() else "no log")
    # LIGGGHTS 3.8 from Debian has no dump custom/gz: compressed here, from the partial files,
    # which stay with the checkpoints until post releases them (nutshake.run.resume.finish).
    compressed = {SNAPSHOT_RECORD: workdir / Path(layout.SNAPSHOTS).name}
    if tracer:
        compressed[SURFACE_RECORD] = Path(surface_out)
        result["surface_record_bytes"] = (workdir / (SURFACE_RECORD + PART)).stat().st_size
    resuming.finish(workdir, names, compressed)
    if tracer:
        result["surface_record_gz_bytes"] = Path(surface_out).stat().st_size
    result["resumed_from"] = resume
    return result


def release_shake_kit(shake_dir: str | Path) -> list[Path]:
    """The shake is recorded as finished (its post has run): its resume kit (checkpoints and
    their manifest) is no longer needed and is removed; returns the files removed."""
    gone = resuming.release(Path(shake_dir))
    if gone:
        log.info("released the shake's resume kit: %d files", len(gone))
    return gone

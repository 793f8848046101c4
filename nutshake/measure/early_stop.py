"""The early-stop check, run by the shake deck once a period (LIGGGHTS/LAMMPS ``shell``).

``python -m nutshake.measure.early_stop PLAN`` reads the series and the upper-layer record written
so far, takes the rest samples and the segregation test from :mod:`nutshake.measure.sampling` (the
very functions the analysis uses) and writes the verdict as an engine include file: ``variable stop
equal 1`` once the answer (tracer at the surface, or the families crossed) has held at
``stay_periods`` rest samples in a row (or, with ``after_periods``, that many periods after its
first rest sample at the answer: the window after the arrival), once a run that has not arrived has
stalled (:func:`nutshake.measure.sampling.stall`, with ``run.stall_stop_periods``), or once more
grains have left the container than ``checks.max_escapes`` (with ``checks.escapes: remove``), or
once the user has asked for a stop by hand (``nutshake stop RUN``: the file :data:`HAND_STOP` in the
shake's folder), else 0. The surfaces already computed are kept in a state file with the record's
byte offset, so each check reads only the new frames.

PLAN is a JSON file the shake stage writes beside the deck: the shake stage's scene, the settled
bed's figures and the file names (relative to the deck's folder). A check that fails writes
``stop = 0`` (the run goes on to its end; nothing is lost) and its error to ``early_stop.log``.
"""
from __future__ import annotations

import json
import sys
import traceback
from pathlib import Path

import numpy as np

from nutshake.io import layout
from nutshake.io import markers
from nutshake.io import readers
from nutshake.measure import after_arrival, sampling
from nutshake.io.files import atomic_write_text

HAND_STOP = layout.HAND_STOP
"""A file in a shake's folder that asks its next check to stop the run (``nutshake stop``): the
engine ends the shake as at an early stop (whole periods, the settle, every output written),
and the post stage's result says the run was stopped by hand, censored where it had no answer."""


def hand_stop(shake_dir: str | Path) -> str | None:
    """The reason given for a stop asked by hand in a shake's folder (``nutshake stop``), or
    None when none was asked."""
    path = Path(shake_dir) / HAND_STOP
    if not path.exists():
        return None
    return path.read_text().strip() or "no reason given"


def verdict(plan: dict, workdir: Path) -> dict:
    scene, bed, files = plan["scene"], plan["bed"], plan["files"]
    series = readers.read_series_arrays(workdir / files["series"])
    state_file = workdir / files["state"]
    state = {"offset": 0, "surfaces": {}}
    if state_file.exists():
        state = json.loads(state_file.read_text())
    surfaces = {int(k): v for k, v in state["surfaces"].items()}
    if scene["scene"] == "tracer":
        record = workdir / files["record"]
        if record.exists():
            frames = []
            offset = state["offset"]
            for start, frame in readers.DumpReader(record).frames_from(offset):
                frames.append(frame)
                offset = start
            # Keep the last frame's offset: it is read again next time, in case more outputs
            # of its step follow (they do not; but a frame is only ever skipped once whole).
            surfaces.update(sampling.record_surfaces(frames, series, scene, bed))
            state["offset"] = offset
        samples = sampling.tracer_samples(series, surfaces, scene, bed)
    else:
        samples = sampling.family_samples(series, scene, bed)
    # A tracer in flight above the resting bed is neither at the surface nor below it: the
    # streak and the stall test count the samples whose answer is known.
    samples = sampling.known_samples(samples)
    flags = sampling.answer_flags(samples, scene)
    early = scene["shake"]["early_stop"]
    seen = int(samples["periods_seen"][-1]) if len(samples["periods_seen"]) else 0
    if early and early.get("after_periods"):
        # Followed after the arrival: the run ends `after_periods` periods after its first
        # rest sample at the answer, whatever happens then (the post stage judges it).
        hits = np.flatnonzero(flags)
        arrival = float(samples["time_periods"][hits[0]]) if len(hits) else None
        done = (True if arrival is not None and seen >= after_arrival.arrival_stop_period(
            arrival, early["after_periods"]) else None)
    else:
        done = (sampling.first_streak(flags, early["stay_periods"])
                if early and early.get("stay_periods") else None)
    stall = sampling.stall_of_samples(samples, scene, bed, seen) if early else None
    stalled = bool(stall and stall["stalled"])
    escaped = sampling.escaped_grains(series, scene)
    too_many = bool(len(escaped) and escaped.max() > scene["checks"]["max_escapes"]
                    and scene["checks"]["escapes"] == "remove")
    state["surfaces"] = {str(k): v for k, v in surfaces.items()}
    atomic_write_text(state_file, json.dumps(state))
    run = 0
    for f in flags:
        run = run + 1 if f else 0
    return {"stop": done is not None or too_many or stalled, "samples": int(len(flags)),
            "streak": run, "stalled": stalled,
            "escaped": int(escaped.max()) if len(escaped) else 0, "periods": seen}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    plan_file = Path(argv[0]).resolve()
    workdir = plan_file.parent
    plan = json.loads(plan_file.read_text())
    out = workdir / plan["files"]["verdict"]
    try:
        v = verdict(plan, workdir)
        if (workdir / HAND_STOP).exists():
            v["stop"] = True
        text = (f"variable stop equal {int(v['stop'])}\n"
                + markers.EARLY_STOP_CHECK.print(
                    periods=v["periods"], samples=v["samples"], streak=v["streak"],
                    stalled=int(v["stalled"]), escaped=v["escaped"], stop=int(v["stop"])) + "\n")
    except Exception:       # the run goes on; the stage reports the failed check
        with open(workdir / plan["files"]["log"], "a") as fh:
            traceback.print_exc(file=fh)
        text = "variable stop equal 0\n" + markers.EARLY_STOP_FAILED.print() + "\n"
    atomic_write_text(out, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

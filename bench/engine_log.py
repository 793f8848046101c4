"""The engines' own loop timings, read from their logs: one reader for every bench script.

LIGGGHTS and LAMMPS print a summary after each `run` command, opened by the line
``Loop time of W on P procs for S steps with A atoms``; LIGGGHTS's summary also gives the pair
and neighbour times (``Pair  time (%) = ...``, ``Neigh time (%) = ...``) and the number of
neighbour-list builds. A nutshake shake without the early stop is one `run`; with it, one period per `run` once its
checks begin (the early stop is checked between periods). Either way the shaking ends with the
line ``NUTSHAKE shake done ...``, then the settling checks run."""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
PAIR = re.compile(r"Pair\s+time \(%\) = ([0-9.eE+-]+)")
NEIGH = re.compile(r"Neigh\s+time \(%\) = ([0-9.eE+-]+)")
BUILDS = re.compile(r"Neighbor list builds = (\d+)")
SHAKE_DONE = re.compile(r"^NUTSHAKE shake done", re.M)   # the marker's output line, not its echo


def _text(log: str | Path) -> str:
    return log.read_text(errors="replace") if isinstance(log, Path) else log


def loops(log: str | Path) -> list[dict]:
    """Every run command's summary, in order: wall seconds, procs, steps, atoms, and, where the
    summary prints them (LIGGGHTS), pair and neighbour seconds and list builds (else None).
    ``log`` is the log's text or its path."""
    text = _text(log)
    found = list(LOOP.finditer(text))
    out = []
    for i, m in enumerate(found):
        block = text[m.end():found[i + 1].start() if i + 1 < len(found) else len(text)]
        extra = {}
        for key, pattern, kind in (("pair", PAIR, float), ("neigh", NEIGH, float),
                                   ("builds", BUILDS, int)):
            hit = pattern.search(block)
            extra[key] = kind(hit.group(1)) if hit else None
        out.append({"wall": float(m.group(1)), "procs": int(m.group(2)),
                    "steps": int(m.group(3)), "atoms": int(m.group(4)), **extra})
    return out


def shake_loops(log: str | Path) -> list[dict]:
    """The shake's loops: those before the line ``NUTSHAKE shake done`` that ends the shaking
    (the settling checks after it are not the shake), of more than 0 steps. A shake without the
    early stop is one loop; with it, a loop per period after the first check. A log without the
    marker (not a nutshake shake, or cut short) is taken whole."""
    text = _text(log)
    done = SHAKE_DONE.search(text)
    chosen = [x for x in loops(text[:done.start()] if done else text) if x["steps"] > 0]
    if not chosen:
        raise ValueError(f"{log if isinstance(log, Path) else 'the log'}: no 'Loop time' line "
                         "of the shake")
    return chosen


def period_loops(log: str | Path) -> list[dict]:
    """The shake's periods, a loop each: the shake's loops of the step count that repeats most
    (a shake with the early stop runs one period per `run` command once its checks begin)."""
    shake = shake_loops(log)
    counts = Counter(x["steps"] for x in shake)
    steps, times = counts.most_common(1)[0]
    if times < 2:
        raise ValueError(f"{log if isinstance(log, Path) else 'the log'}: the shake has no "
                         "repeated period loop (run without the early stop?)")
    return [x for x in shake if x["steps"] == steps]


def particle_steps(log: str | Path, shake_only: bool = False) -> tuple[int, float]:
    """(particle-steps, loop seconds) summed over every loop of the log, or over the shake's
    periods only (``shake_only``: without the pack, the relaxation or the settling after it)."""
    chosen = shake_loops(log) if shake_only else loops(log)
    return sum(x["steps"] * x["atoms"] for x in chosen), sum(x["wall"] for x in chosen)

"""The engines' own loop timings, read from their logs: one reader for every bench script.

LIGGGHTS and LAMMPS print a summary after each `run` command, opened by the line
``Loop time of W on P procs for S steps with A atoms``; LIGGGHTS's summary also gives the pair
and neighbour times (``Pair  time (%) = ...``, ``Neigh time (%) = ...``) and the number of
neighbour-list builds. A nutshake shake runs one period per `run` command (the early stop is
checked between periods), so a shake's log has a summary per period, then the shorter ones of
the settling checks after it."""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
PAIR = re.compile(r"Pair\s+time \(%\) = ([0-9.eE+-]+)")
NEIGH = re.compile(r"Neigh\s+time \(%\) = ([0-9.eE+-]+)")
BUILDS = re.compile(r"Neighbor list builds = (\d+)")


def loops(log: str | Path) -> list[dict]:
    """Every run command's summary, in order: wall seconds, procs, steps, atoms, and, where the
    summary prints them (LIGGGHTS), pair and neighbour seconds and list builds (else None).
    ``log`` is the log's text or its path."""
    text = log.read_text(errors="replace") if isinstance(log, Path) else log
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
    """The shake's periods: the loops of the largest step count that repeats (the settling's
    checks are shorter); a log of a single long run gives that run alone."""
    every = loops(log)
    if not every:
        raise ValueError(f"{log if isinstance(log, Path) else 'the log'}: no 'Loop time' line")
    counts = Counter(x["steps"] for x in every if x["steps"] > 0)
    if not counts:
        raise ValueError("every 'Loop time' line is of 0 steps")
    steps = max((n for n, c in counts.items() if c > 1), default=max(counts))
    return [x for x in every if x["steps"] == steps]


def particle_steps(log: str | Path, shake_only: bool = False) -> tuple[int, float]:
    """(particle-steps, loop seconds) summed over every loop of the log, or over the shake's
    periods only (``shake_only``: without the pack, the relaxation or the settling after it)."""
    chosen = shake_loops(log) if shake_only else loops(log)
    return sum(x["steps"] * x["atoms"] for x in chosen), sum(x["wall"] for x in chosen)

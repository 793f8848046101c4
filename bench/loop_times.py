"""Where a shake's time goes, period by period, from LIGGGHTS's own loop timings.

    .venv/bin/python bench/loop_times.py RUN [RUN ...]

RUN is a shake's folder (with shake/liggghts.log, as bench/fullsize_validation.py writes
them). The shake runs one period per `run` command (the early stop is checked between
periods), so each period has LIGGGHTS's loop summary: its wall time, the pair and neighbour
times and the number of neighbour-list builds. Prints their means over the shake's periods:
run two settings side by side on the same bed (two runs on the two cores) and their ratio is
the cost of a period of one against the other."""
from __future__ import annotations

import re
import sys
from collections import Counter
from pathlib import Path

LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps.*?\n"
                  r"Pair  time \(%\) = ([0-9.eE+-]+).*?\nNeigh time \(%\) = ([0-9.eE+-]+)"
                  r".*?Neighbor list builds = (\d+)", re.S)


def periods(log: Path) -> dict:
    """The mean wall, pair and neighbour seconds and list builds of a shake's periods (the
    loops of the largest step count that repeats: the settling's checks are shorter)."""
    loops = [(float(w), int(n), float(p), float(nb), int(b))
             for w, n, p, nb, b in LOOP.findall(log.read_text(errors="replace"))]
    if not loops:
        raise ValueError(f"{log}: no loop timings")
    counts = Counter(n for _, n, *_ in loops if n > 0)
    steps = max((n for n, c in counts.items() if c > 1), default=max(counts))
    shake = [x for x in loops if x[1] == steps]
    k = len(shake)
    mean = [sum(x[i] for x in shake) / k for i in (0, 2, 3, 4)]
    return {"periods": k, "steps": steps, "wall": mean[0], "pair": mean[1], "neigh": mean[2],
            "builds": mean[3]}


def main(argv=None) -> int:
    runs = [Path(a) for a in (argv if argv is not None else sys.argv[1:])]
    print("| run | periods | steps a period | wall s a period | pair | neighbour | other | "
          "list builds a period |")
    print("|---|---|---|---|---|---|---|---|")
    for run in runs:
        p = periods(run / "shake" / "liggghts.log")
        print(f"| {run.name} | {p['periods']} | {p['steps']} | {p['wall']:.2f} | {p['pair']:.2f}"
              f" | {p['neigh']:.2f} | {p['wall'] - p['pair'] - p['neigh']:.2f} | "
              f"{p['builds']:.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Where a shake's time goes, period by period, from LIGGGHTS's own loop timings.

    .venv/bin/python bench/loop_times.py RUN [RUN ...]

RUN is a shake's folder (with shake/liggghts.log, as bench/fullsize_validation.py writes
them). The shake runs one period per `run` command (the early stop is checked between
periods), so each period has LIGGGHTS's loop summary: its wall time, the pair and neighbour
times and the number of neighbour-list builds. Prints their means over the shake's periods:
run two settings side by side on the same bed (two runs on the two cores) and their ratio is
the cost of a period of one against the other."""
from __future__ import annotations

import sys
from pathlib import Path

from engine_log import period_loops  # noqa: E402  (bench/engine_log.py)


def periods(log: Path) -> dict:
    """The mean wall, pair and neighbour seconds and list builds of a shake's periods (its
    loops of the step count that repeats, before the shake's end: not the settling checks)."""
    shake = period_loops(log)
    if any(x["pair"] is None or x["builds"] is None for x in shake):
        raise ValueError(f"{log}: the loops have no pair, neighbour or list-build lines "
                         "(a LIGGGHTS log is needed)")
    k = len(shake)
    mean = {key: sum(x[key] for x in shake) / k for key in ("wall", "pair", "neigh", "builds")}
    return {"periods": k, "steps": shake[0]["steps"], **mean}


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

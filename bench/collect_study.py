"""Copy a study's small outputs out of its results folder, in the same layout, for committing.

    .venv/bin/python bench/collect_study.py RESULTS OUT [--experiments NAME ...]

Every finished experiment under RESULTS (its ``segregation.csv`` written) is copied to
``OUT/<experiment>/``: its tables and figures, and for each of its runs and beds the small
files (the analysis tables, the series, the progress and benchmark records, the figures, the
scene, the settled bed's figures), never a dump, a restart, a mesh or the upper-layer record.
OUT then reads as a results folder: ``nutshake tables --results OUT [OUT2 ...]`` prints its
tables (over several batches or seeds at once) and ``nutshake plan CONFIG --results OUT`` sets
the finished runs' measured CPU beside the plan.
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

SMALL = ("segregation.csv", "summary.csv", "trajectory.csv", "series.dat", "progress.json",
         "benchmark.tsv", "scene.json", "bed.json", "result.json", "rule.log", "table.log")
FIGURES = (".png",)
LARGEST = 5 * 1024 * 1024


def small(path: Path) -> bool:
    return ((path.name in SMALL or path.suffix in FIGURES)
            and path.stat().st_size <= LARGEST)


def _copy_tree(results: Path, top: Path, out: Path) -> None:
    for path in sorted(p for p in top.rglob("*") if p.is_file() and small(p)):
        dest = out / path.relative_to(results)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(path, dest)


def collect(results: Path, out: Path, experiments=None) -> list[str]:
    """The finished experiments' small files; also those of the runs another experiment's
    runs are simulated as (``simulated_as``: the Gamma sweep's Gamma 3 run for the wall
    sweep's 0.5-0.9), with the beds settled in that experiment's folder."""
    import pandas as pd
    done = []
    for table in sorted(results.glob("*/segregation.csv")):
        exp = table.parent
        if experiments and exp.name not in experiments:
            continue
        _copy_tree(results, exp, out)
        for other in pd.read_csv(table).get("simulated_as", pd.Series(dtype=str)).dropna():
            if not isinstance(other, str) or "/" not in other:
                continue
            name, run = other.split("/", 1)
            run_dir = results / name / "runs" / run
            _copy_tree(results, run_dir, out)
            if (results / name / "beds").exists():     # the beds settled there (small files)
                _copy_tree(results, results / name / "beds", out)
        done.append(exp.name)
    return done


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--experiments", nargs="*", default=None)
    args = ap.parse_args(argv)
    done = collect(args.results, args.out, args.experiments)
    if not done:
        print(f"no finished experiment under {args.results}", file=sys.stderr)
        return 1
    print("collected: " + ", ".join(done))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

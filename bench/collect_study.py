"""Copy a study's small outputs out of its results folder, in the same layout, for committing.

    .venv/bin/python bench/collect_study.py RESULTS OUT [--experiments NAME ...] [--partial]
    .venv/bin/python bench/collect_study.py RESULTS OUT --scenes CONFIG
    .venv/bin/python bench/collect_study.py OUT --tables CONFIG [--partial]

Every finished experiment under RESULTS (its ``segregation.csv`` written) is copied to
``OUT/<experiment>/``: its tables and figures, and for each of its runs and beds the small
files (the analysis tables, the series, the progress and benchmark records, the figures, the
scene, the settled bed's figures), never a dump, a restart, a mesh or the upper-layer record.
OUT then reads as a results folder: ``nutshake tables --results OUT [OUT2 ...]`` prints its
tables (over several batches or seeds at once) and ``nutshake plan CONFIG --results OUT`` sets
the finished runs' measured CPU beside the plan.

A study run in batches of runs rather than of whole experiments (a fresh machine has lost the
earlier batches' results folder, and shaking them again would cost hours) has its experiments'
tables built with ``--tables CONFIG``: for every experiment of CONFIG whose runs are all in
OUT (a run that is the very simulation of another read from that one's folder, as the pipeline
does) and that has no table yet, ``segregation.csv`` and ``summary.csv`` are written by the
pipeline's own ``experiment_table`` (the rule ``experiment_table``'s function), with a
``table.log`` saying so. With ``--partial`` an experiment with only some of its runs in OUT
(a seed run in part) gets a table of those: its ``table.log`` starts ``partial table:`` and
names the runs missing, ``nutshake tables`` over several folders counts its runs in each
cell, and the next ``--tables`` rebuilds it (the whole table once every run is there).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path
from nutshake.io import layout
from nutshake.io.files import copy_study_file  # noqa: E402

SMALL = tuple(layout.name(f) for f in (
    layout.SEGREGATION, layout.EXPERIMENT_SUMMARY, layout.TRAJECTORY, layout.SERIES,
    layout.PROGRESS, layout.BENCHMARK, layout.SCENE, layout.BED_SUMMARY, "result.json",
    layout.RULE_LOG, "table.log", layout.EARLY_STOP_PLAN,
    layout.HAND_STOP))        # a stop asked by hand and its reason (nutshake stop)
FIGURES = (".png",)
LARGEST = 5 * 1024 * 1024


def small(path: Path) -> bool:
    return ((path.name in SMALL or path.suffix in FIGURES)
            and path.stat().st_size <= LARGEST)


def _copy_tree(results: Path, top: Path, out: Path) -> None:
    """Copy ``top``'s small files to OUT, and drop from OUT's copy of each of its folders the
    collectable files the source no longer has (a run shaken again: its old ``stop_by_hand``,
    removed by the fresh start, must not outlive it). Other files in OUT (notes, ``.failed``
    records copied by hand) stay."""
    for folder in [top, *sorted(p for p in top.rglob("*") if p.is_dir())]:
        copy = out / folder.relative_to(results)
        if copy.is_dir():
            for stale in copy.iterdir():
                source = folder / stale.name.removesuffix(".gz")
                if (stale.is_file() and (source.name in SMALL or stale.suffix in FIGURES)
                        and not source.exists()):
                    stale.unlink()
    for path in sorted(p for p in top.rglob("*") if p.is_file() and small(p)):
        dest = out / path.relative_to(results)
        dest.parent.mkdir(parents=True, exist_ok=True)
        copy_study_file(path, dest)


def collect(results: Path, out: Path, experiments=None) -> list[str]:
    """The finished experiments' small files; also those of the runs another experiment's
    runs are simulated as (``simulated_as``: the Gamma sweep's Gamma 3 run for the wall
    sweep's 0.5-0.9), with the beds settled in that experiment's folder."""
    import pandas as pd
    done = []
    for table in sorted(layout.experiment_tables(results)):
        exp = table.parent
        if experiments and exp.name not in experiments:
            continue
        _copy_tree(results, exp, out)
        for other in pd.read_csv(table).get("simulated_as", pd.Series(dtype=str)).dropna():
            if not isinstance(other, str) or "/" not in other:
                continue
            name, run = other.split("/", 1)
            run_dir = results / name / layout.RUNS / run
            _copy_tree(results, run_dir, out)
            if (results / name / "beds").exists():     # the beds settled there (small files)
                _copy_tree(results, results / name / "beds", out)
        done.append(exp.name)
    return done


def collect_partial(results: Path, out: Path, experiments=None) -> list[str]:
    """The finished runs (``post/segregation.csv`` written) of experiments that have not
    finished (no experiment ``segregation.csv`` yet), with their beds: a batch stopped part way,
    committed run by run. Returns them as ``experiment/run``."""
    done = []
    for exp in sorted(p for p in results.iterdir() if (p / "runs").is_dir()):
        if (exp / layout.EXPERIMENT_TABLE).exists() or (experiments and exp.name not in experiments):
            continue
        for run in sorted((exp / "runs").iterdir()):
            if (run / layout.SEGREGATION).exists():
                _copy_tree(results, run, out)
                done.append(f"{exp.name}/{run.name}")
        if done and (exp / "beds").exists():
            for bed in sorted((exp / "beds").iterdir()):
                if (bed / layout.BED_SUMMARY).exists():
                    _copy_tree(results, bed, out)
    return done


def write_scenes(out: Path, config: Path) -> list[str]:
    """``scene.json`` for every collected run that recorded no scene of its own (no
    ``shake/early_stop.plan.json``: collected before this file was copied), derived from
    ``config``, the config the runs were made with, so that ``nutshake plan --results OUT``
    recognises them as that config's runs."""
    import json
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand
    written = []
    for exp in expand(load_yaml(config)).values():
        for run in exp.runs:
            run_dir = out / exp.name / layout.RUNS / run.name
            if not (run_dir / layout.SHAKE / layout.PROGRESS).exists():
                continue
            if (run_dir / layout.SHAKE / layout.EARLY_STOP_PLAN).exists() or \
                    (run_dir / layout.SCENE).exists():
                continue
            (run_dir / layout.SCENE).write_text(json.dumps(run.scene, indent=1, default=str))
            written.append(f"{exp.name}/{run.name}")
    return written


def write_tables(out: Path, config: Path, partial: bool = False
                 ) -> tuple[list[str], dict[str, list[str]]]:
    """The tables of the experiments of ``config`` whose runs are all collected in ``out`` and
    that have none yet; returns those written and, per experiment left, its missing runs.
    With ``partial`` an experiment with some of its own runs collected (not only runs it
    shares with another experiment) gets a table of the runs collected (its
    table.log says so and names the runs missing; a partial table is rebuilt on every call,
    and gives way to the whole table once every run is there)."""
    from nutshake.derive.config import load_yaml
    from nutshake.derive.experiments import expand, run_files, same_runs, table_rows
    from nutshake.measure.tables import PARTIAL, experiment_table, partial_note
    experiments = expand(load_yaml(config))
    same = same_runs(experiments)
    written, missing = [], {}
    for name, exp in experiments.items():
        folder = out / name
        if (folder / layout.EXPERIMENT_TABLE).exists() and partial_note(folder) is None:
            continue
        files = run_files(out, exp, same, layout.SEGREGATION)
        runs = table_rows(exp, same)
        have = [Path(f).exists() for f in files]
        lacking = [run.name for run, h in zip(exp.runs, have) if not h]
        if lacking:
            missing[name] = lacking
            own = [h for r, h in zip(exp.runs, have) if (name, r.name) not in same]
            if not partial or not any(own):     # only other experiments' runs: no table
                continue
            files = [f for f, h in zip(files, have) if h]
            runs = [r for r, h in zip(runs, have) if h]
        experiment_table(files, runs, exp.swept, folder / layout.EXPERIMENT_TABLE,
                         folder / layout.EXPERIMENT_SUMMARY)
        built = (f"built by bench/collect_study.py --tables {config} from the collected runs' "
                 f"{layout.SEGREGATION} ({len(runs)} runs; "
                 f"nutshake.measure.tables.experiment_table)\n")
        head = (f"{PARTIAL} {len(runs)} of {len(exp.runs)} runs collected; missing: "
                f"{', '.join(lacking)}\n" if lacking else "")
        (folder / "table.log").write_text(head + built)
        written.append(name + (f" (partial, {len(runs)} of {len(exp.runs)} runs)"
                               if lacking else ""))
    return written, missing


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("out", type=Path, nargs="?")
    ap.add_argument("--experiments", nargs="*", default=None)
    ap.add_argument("--partial", action="store_true",
                    help="also the finished runs of experiments that have not finished; with "
                         "--tables, a table of the runs collected for such an experiment "
                         "(its table.log says it is partial and which runs are missing)")
    ap.add_argument("--scenes", type=Path, default=None, metavar="CONFIG",
                    help=f"also write {layout.SCENE}, derived from CONFIG, for collected runs "
                         "that recorded none (OUT's runs made with CONFIG)")
    ap.add_argument("--tables", type=Path, default=None, metavar="CONFIG",
                    help="build the tables of CONFIG's experiments whose runs are all in the "
                         "folder given (the only folder argument)")
    args = ap.parse_args(argv)
    if args.tables:
        if args.out is not None:
            ap.error("--tables takes one folder, the collected study")
        written, missing = write_tables(args.results, args.tables, args.partial)
        print("tables written: " + (", ".join(written) or "none"))
        for name, runs in missing.items():
            print(f"{name}: not all runs collected, {len(runs)} missing: {', '.join(runs)}")
        return 0
    if args.out is None:
        ap.error("OUT is required")
    if args.scenes:
        written = write_scenes(args.out, args.scenes)
        print(f"{layout.SCENE} written for {len(written)} runs: " + ", ".join(written))
        return 0
    done = collect(args.results, args.out, args.experiments)
    if args.partial:
        runs = collect_partial(args.results, args.out, args.experiments)
        print("collected runs of unfinished experiments: " + (", ".join(runs) or "none"))
        done += runs
    if not done:
        print(f"no finished experiment under {args.results}", file=sys.stderr)
        return 1
    print("collected: " + ", ".join(done))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

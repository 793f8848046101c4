"""The bed's state of every committed full-size run, re-read from its series (no re-run).

    .venv/bin/python bench/state_reread.py [--config config/thesis-fast.yaml]
        [--folders docs/study/thesis-fast-seed1 docs/study/thesis-fast-seed2 ...]
        [--out docs/study/bed-state]

Each folder is a results folder of CONFIG at one seed (its README says which; the seed is read
from the folder's name, ``...-seedN``). For every run of every experiment whose
``runs/<run>/shake/series.dat`` is there, the bed's state (nutshake.measure.state, with the
config's analysis keys) is computed from the series and the settled bed's bed.json, and:

* the run's per-period flights go to ``runs/<run>/post/flights.csv.gz``;
* its state columns are added to (or replaced in) ``runs/<run>/post/segregation.csv`` and to
  the experiment's ``segregation.csv``, whose ``summary.csv`` is made again by
  ``nutshake.measure.tables.summarise`` (the seeds split by state, where they split);
* OUT/states.csv gets one row per run: seed, experiment, run, its answers and its state.

Only columns are added: every answer column of the committed tables is left as it was.
"""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import pandas as pd

from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import expand, same_runs
from nutshake.io import layout
from nutshake.io.readers import read_series
from nutshake.measure import state, tables

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = [ROOT / "docs" / "study" / f"thesis-fast-seed{s}" for s in (1, 2, 3)]
ANSWERS = ["rise_time_surface_periods", "arrived_surface", "stays",
           "rise_time_study_rule_periods", "reached_study_rule", "crossing_time_periods",
           "crossed", "final_separation_rel", "periods_run", "escaped_grains"]


def seed_of(folder: Path) -> int:
    found = re.search(r"seed(\d+)", folder.name)
    if not found:
        raise ValueError(f"{folder}: the folder's name does not say its seed (...-seedN)")
    return int(found.group(1))


def _with_state(csv: Path, states: dict[str, dict], key: str = "run") -> pd.DataFrame | None:
    """A table with the state columns of its runs (replaced where it had them)."""
    if not csv.exists():
        return None
    table = pd.read_csv(csv)
    table = table.drop(columns=[c for c in state.STATE_COLUMNS if c in table])
    for column in state.STATE_COLUMNS:
        table[column] = [states.get(n, {}).get(column) for n in table[key]]
    return table


def reread_folder(folder: Path, config: dict) -> list[dict]:
    """Every run of a seed folder: its flights written, its state added to its tables."""
    seed = seed_of(folder)
    experiments = expand({**config, "seed": seed})
    same = same_runs(experiments)
    states: dict[tuple[str, str], dict] = {}
    rows = []
    for name, exp in experiments.items():
        for run in exp.runs:
            run_dir = folder / name / layout.RUNS / run.name
            bed_file = folder / name / layout.BEDS / run.bed / layout.BED_SUMMARY
            if not layout.stored(run_dir / layout.SERIES).exists() or not bed_file.exists():
                continue
            flights, run_state = state.of_run(read_series(run_dir / layout.SERIES),
                                              run.scene, json.loads(bed_file.read_text()))
            flights.to_csv(run_dir / (layout.FLIGHTS + ".gz"), index=False,
                           float_format="%.5g")
            states[(name, run.name)] = run_state
            row = {}
            result = _with_state(run_dir / layout.SEGREGATION, {run.name: run_state})
            if result is not None:
                result.to_csv(run_dir / layout.SEGREGATION, index=False,
                              float_format="%.6g")
                row = result.iloc[0].to_dict()
            rows.append({"seed": seed, "experiment": name, "run": run.name, **run.values,
                         **{k: row.get(k) for k in ANSWERS if k in row}, **run_state})
    for name, exp in experiments.items():
        # A run that is the very simulation of another has that one's state.
        of_exp = {run.name: states.get((name, run.name)) or states.get(same.get((name, run.name)))
                  for run in exp.runs}
        table = _with_state(layout.experiment_table(name, folder),
                            {k: v for k, v in of_exp.items() if v})
        if table is not None:
            table.to_csv(layout.experiment_table(name, folder), index=False, float_format="%.6g")
            tables.summarise(table, exp.swept).to_csv(layout.experiment_summary(name, folder),
                                                       index=False, float_format="%.6g")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    ap.add_argument("--folders", type=Path, nargs="+", default=FOLDERS)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "bed-state")
    args = ap.parse_args()
    config = load_yaml(args.config)
    rows = [row for folder in args.folders for row in reread_folder(folder, config)]
    args.out.mkdir(parents=True, exist_ok=True)
    out = pd.DataFrame(rows)
    out.to_csv(args.out / "states.csv", index=False, float_format="%.5g")
    print(out.groupby(["experiment", "state"]).size().to_string())


if __name__ == "__main__":
    main()

"""Re-analyse committed full-size runs with the rest test and the rules as they now stand, and
put each answer beside the one committed with the run (the rule of its day).

    .venv/bin/python bench/reanalyse_rest.py RUNS [RUNS ...] [--out docs/study/rest-samples]

RUNS are folders of collected runs (``bench/fullsize_runs.py``: ``<run>/series.dat``,
``<run>/trajectory.csv``, ``<run>/segregation.csv`` and ``beds/<bed>/bed.json``), for example
docs/study/fullsize-thesis-fast/facets64. The scene of each run is config/thesis-fast.yaml's
(``--frame comoving`` for the co-moving folder). The free surface is read from the committed
trajectory (it holds the surface at the rest samples of the day): the rest test now is
stricter than then, on the same candidate output of each period, so its rest samples are a
subset of those and their surfaces are all there. A series written before ``bed_vz`` existed
is not tested for the bed's velocity (nutshake.measure.sampling.bed_relative_vz): the table says so.

Writes ``OUT/reanalysis.csv`` and ``OUT/reanalysis.md`` and prints the table.
"""
from __future__ import annotations

import argparse
import collections
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

from nutshake.io import layout
from nutshake.measure import analysis
from nutshake.io import readers
from nutshake.measure import sampling  # noqa: E402
from nutshake.derive.config import load_yaml  # noqa: E402
from nutshake.derive.experiments import expand  # noqa: E402


def scenes(config: Path, frame: str | None) -> dict:
    cfg = load_yaml(config)
    if frame:
        cfg.setdefault("vibration", {})["frame"] = frame
    return {r.name: (r.scene, r.bed) for e in expand(cfg).values() for r in e.runs}


def surfaces_of(trajectory: pd.DataFrame, series: pd.DataFrame, scene) -> dict[int, float]:
    """The committed surfaces by output step: the trajectory has a row per output of the
    series, in order (its times are rounded to 6 digits; the series' are exact)."""
    if len(trajectory) != len(series):
        raise ValueError(f"trajectory has {len(trajectory)} rows, series {len(series)}")
    rest = trajectory["rest_sample"].astype(bool).to_numpy()
    steps = np.rint(series["time"].to_numpy()[rest] / scene["shake"]["timestep"]).astype(int)
    return dict(zip(steps.tolist(), trajectory["surface_height"].to_numpy()[rest].tolist()))


def collected_runs(folders, known: dict, config):
    """(folder, run folder, scene, bed name) of every collected run (a folder with a series)
    that the config knows; the others are named on stderr and left out."""
    for folder in folders:
        for run_dir in sorted(p for p in folder.iterdir() if layout.stored(p / layout.name(layout.SERIES)).exists()):
            if run_dir.name not in known:
                print(f"{run_dir.name}: no such run in {config}", file=sys.stderr)
                continue
            yield (folder, run_dir, *known[run_dir.name])


def _t(value) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value:.1f}"


def reanalyse(run_dir: Path, scene, bed_name: str) -> dict:
    series = readers.read_series(run_dir / layout.name(layout.SERIES))
    bed = json.loads((run_dir.parent / layout.BEDS / bed_name / layout.name(layout.BED_SUMMARY)).read_text())
    before = pd.read_csv(run_dir / layout.name(layout.SEGREGATION)).iloc[0].to_dict()
    r_max = scene["bed"]["max_diameter"] / 2.0
    if scene["scene"] == "tracer":
        traj = readers.read_table(run_dir / layout.name(layout.TRAJECTORY))
        table = analysis.tracer_table(series, scene, bed, surfaces_of(traj, series, scene))
        after = analysis.rise_time(table, scene)
    else:
        r_max = max(r_max, max(c["diameter"] for c in scene["large"]["classes"]) / 2.0)
        table = analysis.family_table(series, scene, bed)
        after = analysis.crossing(table, scene, bed)
    rest = sampling._rest(series, scene, "bed_zcm", bed["bed_zcm"], r_max)
    why = collections.Counter(rest["reason"])
    row = {"run": run_dir.name, "periods": len(rest["periods"]),
           "bed_vz_measured": "bed_vz" in series,
           "rest_before": int(before["rest_samples"]), "rest_after": int(why["rest"]),
           "rejected_moving": int(why["moving relative to the floor"]),
           "rejected_off_floor": int(why["no grain on the floor"]),
           "rejected_dilated": int(why["dilated"]),
           "in_flight": int(after.get("rest_samples_in_flight", 0))}
    if scene["scene"] == "tracer":
        row.update(
            surface_before=before["rise_time_surface_periods"],
            surface_after=after["rise_time_surface_periods"],
            fixed_height_any_output_from_floor_before=before["rise_time_fixed_height_periods"],
            fixed_height_at_rest_after=after["rise_time_fixed_height_periods"],
            study_rule_after=after["rise_time_study_rule_periods"],
            stay_before=before["fraction_at_surface_after"],
            stay_after=after["fraction_at_surface_after"],
            stays_before=bool(before["stays"]), stays_after=bool(after["stays"]))
    else:
        row.update(surface_before=before["crossing_time_periods"],
                   surface_after=after["crossing_time_periods"])
    return row


def markdown(table: pd.DataFrame) -> str:
    head = ("| run | periods | bed_vz | rest samples before → after (rejected: moving / off "
            "the floor / dilated) | tracer in flight | surface rule (T) before → after | "
            "fixed height: any output from the floor (before) → at rest (after) | the study's "
            "rule, lab frame every T/8 (after) | stay fraction before → after |")
    lines = [head, "|" + "---|" * 9]
    for r in table.to_dict("records"):
        stay = (f"{r['stay_before']:.2f} → {r['stay_after']:.2f}"
                if "stay_before" in r and np.isfinite(r.get("stay_before", np.nan))
                and np.isfinite(r.get("stay_after", np.nan)) else
                (f"{r.get('stay_before', np.nan):.2f} → -" if np.isfinite(
                    r.get("stay_before", np.nan)) else "-"))
        fixed = (f"{_t(r.get('fixed_height_any_output_from_floor_before'))} → "
                 f"{_t(r.get('fixed_height_at_rest_after'))}")
        lines.append(
            f"| {r['run']} | {r['periods']} | {'measured' if r['bed_vz_measured'] else 'not in series'} | "
            f"{r['rest_before']} → {r['rest_after']} ({r['rejected_moving']} / "
            f"{r['rejected_off_floor']} / {r['rejected_dilated']}) | {r['in_flight']} | "
            f"{_t(r['surface_before'])} → {_t(r['surface_after'])} | "
            f"{fixed if 'fixed_height_at_rest_after' in r else '-'} | "
            f"{_t(r.get('study_rule_after'))} | {stay} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "rest-samples")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    ap.add_argument("--frame", choices=["lab", "comoving"], default="lab",
                    help="the runs' frame (the committed facets64 runs: lab, the 64 facets "
                         "moving; thesis-fast's own is now comoving)")
    args = ap.parse_args(argv)
    known = scenes(args.config, args.frame)
    rows = [{"folder": folder.name, **reanalyse(run_dir, scene, bed_name)}
            for folder, run_dir, scene, bed_name in collected_runs(args.runs, known, args.config)]
    if not rows:
        print("no collected runs found", file=sys.stderr)
        return 1
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    name = "reanalysis" + (f"_{args.frame}" if args.frame else "")
    table.to_csv(args.out / f"{name}.csv", index=False, float_format="%.4g")
    text = markdown(table)
    (args.out / f"{name}.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

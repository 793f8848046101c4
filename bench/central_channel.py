"""Where across the container a tracer rises: the study's "narrow central channel" (row 10 of
docs/findings.md), measured on a results folder's tracer runs.

    .venv/bin/python bench/central_channel.py RESULTS [RESULTS ...] [--experiments NAME ...]
                                              [--config CONFIG]

A run's scene is its scene.json, or, where the folder has none, the run of that name derived
from ``--config`` (the config the results were run with).

For each tracer run that reached the surface (the surface rule), the tracer's distance from the
container's axis, r = sqrt(x^2 + y^2), over the outputs from the start to its arrival: the median
and the 90th percentile, in d and as a fraction of the radius its centre can reach (the
container's radius less the tracer's), and the share of the rise spent within the central
third of that radius, against the share of the cross-section the central third is (1/9): a
tracer that wanders over the section spends about 1/9 of its rise there, one that rises up
the axis nearly all of it. Prints a markdown table.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.io import layout  # noqa: E402
from nutshake.io.readers import read_table  # noqa: E402


def channel(trajectory: pd.DataFrame, rise_periods: float, reach: float) -> dict:
    """The radial statistics of one run's rise (outputs with time_periods <= the rise time)."""
    rising = trajectory[trajectory["time_periods"] <= rise_periods]
    if rising.empty:
        raise ValueError("no output before the arrival")
    r = np.hypot(rising["x"].to_numpy(), rising["y"].to_numpy())
    return {"outputs": len(r), "median_r": float(np.median(r)),
            "p90_r": float(np.percentile(r, 90)),
            "median_fraction": float(np.median(r) / reach),
            "central_third": float(np.mean(r <= reach / 3.0))}


def config_scenes(config: Path | None) -> dict:
    """(experiment, run) -> the derived scene, of every run of ``config``'s experiments."""
    if config is None:
        return {}
    import yaml
    from nutshake.run.workflow import load_experiments
    root = Path(__file__).resolve().parent.parent
    ex = load_experiments(yaml.safe_load(config.read_text()), [str(config)],
                          root / "config" / "tradeoff.yaml")
    return {(name, r.name): r.scene for name, e in ex.main.items() for r in e.runs}


def runs(results: Path, experiments=None, scenes=None):
    """(experiment, run, segregation row, trajectory, scene) of every arrived tracer run."""
    for table in sorted(results.glob(f"*/{layout.RUNS}/*/{layout.SEGREGATION}")):
        run_dir = table.parent.parent
        exp = run_dir.parent.parent.name
        if experiments and exp not in experiments:
            continue
        row = pd.read_csv(table).iloc[0]
        if "rise_time_surface_periods" not in row or not bool(row.get("arrived_surface")):
            continue
        scene_file = run_dir / layout.SCENE
        traj = run_dir / layout.TRAJECTORY
        scene = (json.loads(scene_file.read_text()) if scene_file.exists()
                 else (scenes or {}).get((exp, run_dir.name)))
        if scene is None or not layout.stored(traj).exists():
            yield exp, run_dir.name, row, None, None        # counted, left out
            continue
        yield exp, run_dir.name, row, read_table(traj), scene


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+", type=Path)
    ap.add_argument("--experiments", nargs="*")
    ap.add_argument("--config", type=Path, help="the config the results were run with")
    args = ap.parse_args(argv)
    scenes = config_scenes(args.config)
    print("| experiment | run | rise (T) | outputs | median r (d) | 90th percentile r (d) | "
          "median r / reach | share of the rise within the central third (1/9 of the section) |")
    print("|---|---|---|---|---|---|---|---|")
    missing = []
    for results in args.results:
        for exp, name, row, traj, scene in runs(results, args.experiments, scenes):
            if scene is None:
                missing.append(f"{exp}/{name}")
                continue
            reach = scene["container"]["radius"] - scene["tracer"]["radius"]
            c = channel(traj, float(row["rise_time_surface_periods"]), reach)
            print(f"| {exp} | {name} | {row['rise_time_surface_periods']:.1f} | {c['outputs']} | "
                  f"{c['median_r']:.2f} | {c['p90_r']:.2f} | {c['median_fraction']:.2f} | "
                  f"{c['central_third']:.2f} |")
    if missing:
        print(f"\n(left out, without a scene ({layout.SCENE} or --config) or {layout.TRAJECTORY}: "
              f"{', '.join(missing)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

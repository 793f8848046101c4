"""The stall test of the early stop, replayed on finished bidisperse runs: does it stop a run
that went on to cross, and where does it stop the ones that did not?

    .venv/bin/python bench/stall_replay.py FOLDER [FOLDER ...] [--config config/thesis-fast.yaml]

FOLDER is a results folder (or a committed copy of one: docs/study/thesis-fast-seed1). Every
bidisperse run's rest samples (``post/trajectory.csv``) are read period by period from the
stall window on, as the early stop reads them (``stop_streak.stall_period``: the early stop's
``sampling.stall_of_samples`` with the run's scene from CONFIG, found by experiment and run name), and the first period at which the test
would stop the run is printed beside the run's first crossing."""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from nutshake.derive.config import load_yaml  # noqa: E402
from nutshake.derive.experiments import expand  # noqa: E402
from nutshake.io import layout  # noqa: E402
from nutshake.io.readers import read_table  # noqa: E402
from stop_streak import stall_period  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    args = ap.parse_args(argv)
    scenes = {(e.name, r.name): r.scene for e in expand(load_yaml(args.config)).values()
              for r in e.runs if r.scene["scene"] == "bidisperse"}
    print("| folder | experiment | run | first crossing (T) | the stall test stops it at (T) |")
    print("|---|---|---|---|---|")
    for folder in args.folders:
        for table in layout.stored_glob(folder, f"*/{layout.RUNS}/*/{layout.TRAJECTORY}"):
            exp, run = table.parts[-5], table.parts[-3]
            if (exp, run) not in scenes:
                continue
            t = read_table(table)
            rest = t[t["rest_sample"].astype(bool)]
            crossed = rest["time_periods"][rest["large_zcm"] > rest["small_zcm"]]
            scene = scenes[(exp, run)]
            stop = stall_period(rest, scene, {}, scene["shake"]["early_stop"]["stall_periods"],
                                float(rest["time_periods"].max()))
            first = f"{crossed.min():.1f}" if len(crossed) else "none"
            stops = f"{stop:.0f}" if np.isfinite(stop) else "never"
            print(f"| {folder} | {exp} | {run} | {first} | {stops} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

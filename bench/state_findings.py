"""The committed full-size answers split by the bed's state: markdown tables from the re-read.

    .venv/bin/python bench/state_findings.py [--states docs/study/bed-state/states.csv]
        [--out docs/study/bed-state/by_state.md]

For each setting of experiment 1 (tracer x Gamma), of the tracer wall-friction sweep and of
the bidisperse size-ratio sweep: every seed's state and answer, and per state the count of
seeds, how many arrived and the mean ± sd of their times (periods T). Then, within each state,
the rank correlation of the rise time with the bed's mean peak flight.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.measure.tables import STATE_TAGS

ROOT = Path(__file__).resolve().parent.parent
SETTINGS = {
    "tracer_gamma": ("tracer.diameter", "vibration.gamma", "rise_time_surface_periods",
                     "arrived_surface"),
    "tracer_wall_friction": ("tracer.diameter", "contact.friction_grain_wall",
                             "rise_time_surface_periods", "arrived_surface"),
    "bidisperse_gamma": ("large.grain_diameter", "vibration.gamma", "crossing_time_periods",
                         "crossed"),
}


def _answer(row, measure: str, done: str) -> str:
    tag = STATE_TAGS.get(row["state"], row["state"])
    if bool(row.get(done)) and np.isfinite(row[measure]):
        return f"{row[measure]:.1f} {tag}"
    return f"none in {row['periods_run']:.0f} {tag}"


def _per_state(group: pd.DataFrame, measure: str, done: str) -> str:
    parts = []
    for state, sub in group.groupby("state", sort=False):
        arrived = sub[sub[done].astype(bool) & np.isfinite(sub[measure])][measure]
        mean = (f" {arrived.mean():.1f} ± {arrived.std(ddof=1):.1f}" if len(arrived) > 1 else
                f" {arrived.iloc[0]:.1f}" if len(arrived) else "")
        parts.append(f"{STATE_TAGS.get(state, state)}: {len(arrived)}/{len(sub)}{mean}")
    return "; ".join(parts)


def table(states: pd.DataFrame, experiment: str) -> str:
    group_key, x_key, measure, done = SETTINGS[experiment]
    sub = states[states["experiment"] == experiment].copy()
    sub[done] = sub[done].astype(str).str.lower().isin(("true", "1", "1.0"))
    lines = [f"| {group_key.split('.')[-1]} | {x_key.split('.')[-1]} | seeds 1 / 2 / 3 "
             f"(T, state) | by state: arrived/seeds, mean ± sd (T) |", "|---|---|---|---|"]
    for (g, x), runs in sub.groupby([group_key, x_key]):
        runs = runs.sort_values("seed")
        seeds = " / ".join(_answer(r, measure, done) for _, r in runs.iterrows())
        lines.append(f"| {g:g} | {x:g} | {seeds} | {_per_state(runs, measure, done)} |")
    return "\n".join(lines)


def flight_and_time(states: pd.DataFrame) -> str:
    """Within a state and setting, does the rise time fall as the bed flies higher?"""
    sub = states[states["experiment"] == "tracer_gamma"]
    sub = sub[sub["arrived_surface"].astype(str).str.lower().isin(("true", "1", "1.0"))]
    lines = ["| Gamma | state | runs (3 sizes x seeds) | rank correlation, rise time against "
             "mean peak flight, within each size (pooled) |", "|---|---|---|---|"]
    for (gamma, state), runs in sub.groupby(["vibration.gamma", "state"]):
        ranks = []
        for _, size in runs.groupby("tracer.diameter"):
            if len(size) > 1:
                ranks.append(size[["rise_time_surface_periods", "peak_height_mean"]].rank())
        if not ranks:
            continue
        pooled = pd.concat(ranks)
        rho = pooled.corr().iloc[0, 1] if len(pooled) > 2 else np.nan
        lines.append(f"| {gamma:g} | {state} | {len(runs)} | {rho:+.2f} (n = {len(pooled)}) |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--states", type=Path,
                    default=ROOT / "docs" / "study" / "bed-state" / "states.csv")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "bed-state" /
                    "by_state.md")
    args = ap.parse_args()
    states = pd.read_csv(args.states)
    text = ["# The committed full-size answers by the bed's state",
            "", "Made by `bench/state_findings.py` from `states.csv` "
            "(`bench/state_reread.py`). Tags: " + ", ".join(
                f"{v} {k}" for k, v in STATE_TAGS.items() if k != "unknown") + "."]
    for experiment in SETTINGS:
        text += ["", f"## {experiment}", "", table(states, experiment)]
    text += ["", "## Rise time against the bed's flight, within a state", "",
             flight_and_time(states)]
    args.out.write_text("\n".join(text) + "\n")
    print("\n".join(text))


if __name__ == "__main__":
    main()

"""Which answers the committed full-size seeds already decide, and what deciding the rest costs.

    python bench/seed_targets.py [--out docs/study/seeds] [--max 10]

Reads the three committed seeds of config/thesis-fast.yaml (docs/study/thesis-fast-seed1..3:
experiment 1, the bidisperse Gamma sweep and the wall-friction sweep, which all three hold).
For every setting (a run name, its three seeds one per folder): the answer's 95 % interval over
the seeds (nutshake.measure.intervals: Student's, or the Kaplan-Meier band where seeds are
censored), whether it meets a 5 T target and a 10 % target, the seeds each target needs at the
spread measured (at most --max), and the CPU hours of the seeds to add (a seed's CPU: the
setting's mean shake CPU plus its share of its bed's pack and relax, from the runs' progress
files). Writes seeds.csv and README.md's table to --out.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.io import layout
from nutshake.measure.intervals import answer_interval, seeds_needed, t975, target_met
from nutshake.measure.rules import CROSSING_RULE, RISE_RULES

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = [ROOT / "docs" / "study" / f"thesis-fast-seed{k}" for k in (1, 2, 3)]
EXPERIMENTS = ("tracer_gamma", "bidisperse_gamma", "tracer_wall_friction")
TARGETS = (("5 T", 5.0, "periods"), ("10 %", 0.10, "relative"))


def _cpu_s(path: Path) -> float:
    try:
        return float(json.loads(path.read_text())["cpu_time"])
    except (OSError, ValueError, KeyError, TypeError):
        return math.nan


def run_cpu_h(folder: Path, exp: str, row: pd.Series, runs_on_bed: int) -> float:
    """A run's CPU hours: its shake's, and its share of its bed's pack and relax."""
    shake = _cpu_s(Path(layout.run_dir(exp, row["run"], folder)) / layout.SHAKE / layout.PROGRESS)
    bed = Path(layout.bed_dir(exp, row["bed"], folder))
    settle = sum(_cpu_s(layout.stage_progress(bed, s)) for s in (layout.PACK, layout.RELAX))
    return (shake + (settle / runs_on_bed if np.isfinite(settle) else 0.0)) / 3600.0


def settings(exp: str) -> pd.DataFrame:
    parts = []
    for k, folder in enumerate(FOLDERS, 1):
        path = Path(layout.experiment_table(exp, folder))
        if not path.exists():
            continue
        t = pd.read_csv(path)
        own = t[t["simulated_as"].fillna("").astype(str) == ""] if "simulated_as" in t else t
        on_bed = own.groupby("bed")["run"].count().to_dict()
        t["cpu_h"] = [run_cpu_h(folder, exp, r, on_bed.get(r["bed"], 1))
                      for _, r in t.iterrows()]
        parts.append(t.assign(folder_seed=k))
    return pd.concat(parts, ignore_index=True)


def rows_of(exp: str, n_max: int) -> list[dict]:
    table = settings(exp)
    tracer = RISE_RULES[0].measure in table
    rule = RISE_RULES[0] if tracer else CROSSING_RULE
    out = []
    for run, g in table.groupby("run", sort=False):
        done = g[rule.answered].astype(bool)
        times = g[rule.measure].where(done, g["periods_run"]).astype(float)
        iv = answer_interval(times.to_numpy(), done.to_numpy())
        sd = float(times[done].std(ddof=1)) if iv["method"] == "t" else math.nan
        row = {"experiment": exp, "setting": run, "seeds": iv["n"], "answered": iv["answered"],
               "estimate": iv["estimate"], "low": iv["low"], "high": iv["high"],
               "half_width": iv["half_width"], "method": iv["method"],
               "states": ", ".join(sorted(g["state"].dropna().astype(str).unique()))
               if "state" in g else "", "cpu_h_a_seed": float(g["cpu_h"].mean())}
        for name, target, unit in TARGETS:
            met = target_met(iv, target, unit)
            need = iv["n"] if met else (
                seeds_needed(sd, target * (iv["estimate"] if unit == "relative" else 1.0),
                             iv["n"] + 1, n_max) if np.isfinite(sd) else n_max)
            decidable = met or (np.isfinite(sd) and need < n_max) or (
                np.isfinite(sd) and need == n_max and _meets_at(sd, iv, target, unit, n_max))
            row[f"decided {name}"] = met
            row[f"seeds for {name}"] = need if decidable else f">{n_max}"
            row[f"added CPU h for {name}"] = (0.0 if met else
                                              (need - iv["n"]) * row["cpu_h_a_seed"]
                                              if decidable else math.nan)
            row[f"decidable {name}"] = bool(decidable)
        out.append(row)
    return out


def _meets_at(sd, iv, target, unit, n) -> bool:
    half = t975(n - 1) * sd / math.sqrt(n)
    return half <= target * (iv["estimate"] if unit == "relative" else 1.0)


def summary(df: pd.DataFrame, n_max: int) -> list[str]:
    spent = float((df["cpu_h_a_seed"] * df["seeds"]).sum())
    lines = [f"Committed: {len(df)} settings on three seeds, {spent:.1f} CPU h (the runs' own "
             f"shake CPU and their beds' shares)."]
    for name, _, _ in TARGETS:
        decided = int(df[f"decided {name}"].sum())
        decidable = df[df[f"decidable {name}"] & ~df[f"decided {name}"]]
        added = float(decidable[f"added CPU h for {name}"].sum())
        after = decided + len(decidable)
        lines.append(
            f"At {name}: {decided} of {len(df)} decided by the committed seeds "
            f"({spent / decided:.1f} CPU h a decided finding); {len(decidable)} more within "
            f"{n_max} seeds for {added:.1f} CPU h more "
            f"({(spent + added) / after:.1f} CPU h a decided finding over {after}); "
            f"{len(df) - after} stay undecided at {n_max} seeds (a spread too wide, or "
            f"half the seeds or more censored)." if decided else
            f"At {name}: none decided.")
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "seeds")
    ap.add_argument("--max", type=int, default=10, help="most seeds a setting may get")
    args = ap.parse_args(argv)
    df = pd.DataFrame([r for exp in EXPERIMENTS for r in rows_of(exp, args.max)])
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "seeds.csv", index=False, float_format="%.4g")
    cols = ["experiment", "setting", "seeds", "answered", "estimate", "low", "high",
            "half_width", "method", "states", "seeds for 5 T", "seeds for 10 %",
            "added CPU h for 5 T", "added CPU h for 10 %"]
    table = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            cells.append(f"{v:.1f}" if isinstance(v, float) else str(v))
        table.append("| " + " | ".join(cells) + " |")
    text = "\n".join(summary(df, args.max)) + "\n\n" + "\n".join(table) + "\n"
    (args.out / "table.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

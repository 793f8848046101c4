"""How many rest samples the early stop should wait for: every committed full-size run
re-read with a stop after k = 1..5 rest samples in a row at the answer.

    .venv/bin/python bench/stop_streak.py RUNS [RUNS ...] [--out docs/study/levers]

RUNS are folders of collected runs (as for bench/reanalyse_rest.py: ``<run>/series.dat``,
``<run>/trajectory.csv``, ``beds/<bed>/bed.json``), analysed with the rest test and the rules
as they now stand. The answer time (the first rest sample at the answer) does not depend on k:
the streak only decides when the run stops. What a shorter streak can change is the verdict
read after the arrival: whether the tracer *stays* at the surface (``analysis.stay_fraction``
of the rest samples from the arrival on), over the samples up to the stop. For every run and k
the table gives the period the run would have stopped at, the periods saved against k = 5, the
stay fraction at that stop, and whether the verdict differs from the one at the run's own end
(the stop of k = 5, or the last period where the run went on).

Writes ``OUT/stop_streak.csv`` and ``OUT/stop_streak.md`` and prints the table.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

import reanalyse_rest  # noqa: E402
from nutshake.io import layout
from nutshake.io import readers  # noqa: E402
from nutshake.measure import analysis, sampling  # noqa: E402

STREAKS = (1, 2, 3, 4, 5)
WINDOWS = (16, 24, 32, 64)


def stall_period(rest: pd.DataFrame, scene, bed, window: int, last: float) -> float:
    """The first whole period at which the stall test with ``window`` fires on these rest
    samples (checked once a period, as the deck does), or NaN."""
    early = {**scene["shake"]["early_stop"], "stall_periods": window}
    scene = {**scene, "shake": {**scene["shake"], "early_stop": early}}
    times = rest["time_periods"].to_numpy()
    for p in range(window, int(np.floor(last + 1e-9)) + 1):
        upto = rest[times <= p + 1e-9]
        verdict = sampling.stall_of_samples(upto, scene, bed, float(p))
        if verdict and verdict["stalled"]:
            return float(p)
    return float("nan")


def streak_rows(run_dir: Path, scene, bed_name: str) -> list[dict]:
    """One row per streak length for one run."""
    series = readers.read_series(run_dir / layout.name(layout.SERIES))
    bed = json.loads((run_dir.parent / layout.BEDS / bed_name / layout.name(layout.BED_SUMMARY)).read_text())
    if scene["scene"] == "tracer":
        traj = readers.read_table(run_dir / layout.name(layout.TRAJECTORY))
        table = analysis.tracer_table(series, scene, bed,
                                      reanalyse_rest.surfaces_of(traj, series, scene))
        rest = table[table["rest_sample"] & ~table["tracer_in_flight"]]
        flags = rest["at_surface"].to_numpy().astype(bool)
    else:
        table = analysis.family_table(series, scene, bed)
        rest = table[table["rest_sample"]]
        flags = (rest["large_zcm"] > rest["small_zcm"]).to_numpy()
    times = rest["time_periods"].to_numpy()
    last = float(table["time_periods"].iloc[-1])
    stay = scene["analysis"]["stay_fraction"]
    hits = np.flatnonzero(flags)
    arrival = float(times[hits[0]]) if len(hits) else float("nan")

    def verdict(upto: float) -> tuple[float, bool | None]:
        if not len(hits):
            return float("nan"), None
        after = flags[(times >= arrival) & (times <= upto + 1e-9)]
        frac = float(after.mean())
        return frac, bool(frac >= stay)

    own_frac, own_stays = verdict(last)
    stalls = {f"stall_at_{w}": stall_period(rest, scene, bed, w, last) for w in WINDOWS}
    i5 = sampling.first_streak(flags, 5)
    stop5 = float(times[i5]) if i5 is not None else last
    rows = []
    for k in STREAKS:
        i = sampling.first_streak(flags, k)
        stop = float(times[i]) if i is not None else last
        frac, stays = verdict(stop)
        rows.append({"run": run_dir.name, "streak": k, "answer_periods": arrival,
                     "stop_periods": stop, "stop_of_5": stop5, "run_end": last,
                     "saved_periods": stop5 - stop, "rest_samples": int(len(flags)),
                     "stay_fraction": frac, "stays": stays,
                     "stay_fraction_at_end": own_frac, "stays_at_end": own_stays,
                     "verdict_changed": (stays is not None and stays != own_stays),
                     **stalls})
    return rows


def markdown(df: pd.DataFrame) -> str:
    lines = ["| run | answer (T) | rest samples | run's end (T) | stop at k = 1 / 2 / 3 / 4 / 5 "
             "(T) | stays? at k = 1 / 2 / 3 / 4 / 5, and at the run's end |", "|---" * 6 + "|"]
    for run, g in df.groupby("run", sort=False):
        g = g.sort_values("streak")
        ans = g["answer_periods"].iloc[0]
        stays = " / ".join("-" if s is None or (isinstance(s, float) and np.isnan(s))
                           else ("yes" if s else "**no**") for s in g["stays"])
        end = g["stays_at_end"].iloc[0]
        lines.append(
            f"| {run} | {'-' if np.isnan(ans) else f'{ans:.1f}'} | {g['rest_samples'].iloc[0]} | "
            f"{g['run_end'].iloc[0]:.1f} | "
            + " / ".join(f"{s:.1f}" for s in g["stop_periods"]) + " | " + stays
            + f"; {'-' if end is None else ('yes' if end else 'no')} |")
    arrived = df[np.isfinite(df["answer_periods"])]
    lines.append("")
    lines.append("| streak k | runs that arrived | periods saved against k = 5 (sum, mean) | "
                 "stay verdicts that differ from the run's end |")
    lines.append("|---|---|---|---|")
    for k, g in arrived.groupby("streak"):
        lines.append(f"| {k} | {len(g)} | {g['saved_periods'].sum():.1f}, "
                     f"{g['saved_periods'].mean():.1f} | {int(g['verdict_changed'].sum())} "
                     f"({', '.join(g.loc[g['verdict_changed'], 'run']) or 'none'}) |")
    lines.append("")
    lines.append("| run | answer (T) | the stall test fires at window " + " / ".join(
        str(w) for w in WINDOWS) + " (T) | a false stall (before the answer) |")
    lines.append("|---|---|---|---|")
    for run, g in df[df["streak"] == 5].groupby("run", sort=False):
        ans = g["answer_periods"].iloc[0]
        fires = [g[f"stall_at_{w}"].iloc[0] for w in WINDOWS]
        false = [str(w) for w, f in zip(WINDOWS, fires)
                 if np.isfinite(f) and (np.isnan(ans) is False and f < ans)]
        lines.append(f"| {run} | {'-' if np.isnan(ans) else f'{ans:.1f}'} | "
                     + " / ".join("-" if np.isnan(f) else f"{f:.0f}" for f in fires)
                     + f" | {', '.join(false) or 'none'} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "levers")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    args = ap.parse_args(argv)
    # The committed runs it re-reads shook the study's 64 facets in the lab frame (thesis-fast's
    # former setting).
    known = reanalyse_rest.scenes(args.config, "lab")
    rows = [{"folder": folder.name, **r}
            for folder, run_dir, scene, bed_name in reanalyse_rest.collected_runs(
                args.runs, known, args.config)
            for r in streak_rows(run_dir, scene, bed_name)]
    if not rows:
        print("no collected runs found", file=sys.stderr)
        return 1
    df = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "stop_streak.csv", index=False, float_format="%.4g")
    text = markdown(df)
    (args.out / "stop_streak.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

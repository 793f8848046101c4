"""The window after the arrival chosen by measurement: full-size runs shaken well past their
arrival (config/after-arrival.yaml), their verdict and its cost read at every window length.

    .venv/bin/python bench/after_arrival.py RESULTS [RESULTS ...] [--out docs/study/after-arrival]
        [--config config/after-arrival.yaml] [--windows 3 4 6 8 12 16 24 32 48 56 60 64]

For every finished run of CONFIG's experiments under RESULTS (``runs/<run>/post/trajectory.csv``
and ``segregation.csv`` written), from its rest samples (those whose answer is known):

* a tracer: the arrival (the first rest sample at the surface), then for each window W the
  verdict after it (nutshake.measure.after_arrival.tracer_after: stays, sinks and rises again,
  leaves), its excursions, deepest point and fraction at the surface;
* a bidisperse bed: the crossing, then for each W the separation's plateau
  (nutshake.measure.after_arrival.plateau) found in the samples up to crossing + W;
* the CPU of each window: the run's measured CPU seconds a period (the engine's CPU time in
  progress.json over its periods) times the periods the early stop would run, ``arrival_stop_period``,
  against the streak rule it replaces (run.early_stop_periods rest samples at the answer in
  a row, the committed thesis-fast setting of 3).

The long runs' verdict is the one at the longest window each run covers. OUT gets
``windows.csv`` (one row per run and window), ``runs.csv`` (per run: arrival, the long
verdict, its figures, the shortest window from which every longer one agrees), ``samples/``
(each run's rest samples after the start, gzip), ``after_arrival.png`` and, printed and in
``choice.md``, the shortest window that gives every run's long verdict, with its CPU against
the streak's as a ratio.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.derive.config import load_yaml, resolve_config
from nutshake.derive.experiments import expand
from nutshake.io import layout
from nutshake.io.readers import read_table  # noqa: E402
from nutshake.measure import after_arrival as aa
from nutshake.measure.sampling import first_streak

ROOT = Path(__file__).resolve().parent.parent
WINDOWS = (3, 4, 6, 8, 12, 16, 24, 32, 48, 56, 60, 64)
STREAK = 3
LONG = 60
"""Periods past the arrival a run must be followed to choose the window."""


def rest_samples(trajectory: pd.DataFrame) -> pd.DataFrame:
    """The rest samples whose answer is known (a tracer in flight above the bed left out)."""
    rest = trajectory["rest_sample"].astype(bool)
    if "tracer_in_flight" in trajectory:
        rest &= ~trajectory["tracer_in_flight"].astype(bool)
    return trajectory[rest].reset_index(drop=True)


def seconds_per_period(run: Path, periods_run: float) -> float:
    """CPU seconds a period of the run's shake: the engine's own CPU time (progress.json, its
    rusage; beside other runs a wall time overstates it), else its benchmark's wall seconds on
    one rank; NaN without a record."""
    progress = run / layout.SHAKE / layout.PROGRESS
    if progress.exists():
        cpu = json.loads(progress.read_text()).get("cpu_time")
        if cpu:
            return float(cpu) / max(periods_run, 1.0)
    if not (run / layout.SHAKE / layout.BENCHMARK).exists():
        return float("nan")
    bench = pd.read_csv(run / layout.SHAKE / layout.BENCHMARK, sep="\t")
    return float(bench["s"].iloc[-1]) / max(periods_run, 1.0)


def streak_stop(t, flags) -> float:
    i = first_streak(np.asarray(flags, bool), STREAK)
    return float("nan") if i is None else float(math.ceil(t[i] - 1e-9))


def tracer_rows(name: str, samples: pd.DataFrame, analysis: dict, last: float,
                windows) -> tuple[list[dict], float, float]:
    t = samples["time_periods"].to_numpy(float)
    depth = (samples["surface_height"] - samples["tracer_top"]).to_numpy(float)
    at = samples["at_surface"].to_numpy(bool)
    hits = np.flatnonzero(at)
    arrival = float(t[hits[0]]) if len(hits) else float("nan")
    rows = []
    for w in windows:
        v = aa.tracer_after(t, depth, at, arrival=arrival, window=w,
                            sink_depth=analysis["sink_depth"], last_period=last)
        frac = v["after_fraction_at_surface"]
        rows.append({"run": name, "window": w, **v,
                     "stays_by_fraction": bool(np.isfinite(frac)
                                               and frac >= analysis["stay_fraction"])})
    return rows, arrival, streak_stop(t, at)


def family_rows(name: str, samples: pd.DataFrame, analysis: dict, last: float,
                windows) -> tuple[list[dict], float, float]:
    t = samples["time_periods"].to_numpy(float)
    sep = samples["separation"].to_numpy(float)
    above = np.flatnonzero(sep > 0)
    crossing = float(t[above[0]]) if len(above) else float("nan")
    rows = []
    for w in windows:
        keep = t <= crossing + w + 1e-9 if np.isfinite(crossing) else np.ones(len(t), bool)
        p = aa.plateau(t[keep], sep[keep], crossing=crossing,
                       plateau_periods=analysis["plateau_periods"],
                       tolerance=analysis["plateau_tolerance"])
        covered = bool(np.isfinite(crossing) and last >= crossing + w - 1)
        rows.append({"run": name, "window": w, "after_window_covered": covered,
                     "separation_at_window_end": float(sep[keep][-1]) if keep.any()
                     else float("nan"), **p})
    return rows, crossing, streak_stop(t, sep > 0)


def verdict_key(row: dict) -> str:
    """What must not change with the window: a tracer's verdict and the stay fraction's call
    (at least analysis.stay_fraction of the window's samples at the surface), a bidisperse
    bed's plateau (its time)."""
    if "after_verdict" in row:
        return (f"{row['after_verdict']}"
                f"{'' if row['stays_by_fraction'] else ' (under the stay fraction)'}")
    return (f"plateau at {row['plateau_time_periods']:.0f} T" if row["plateau_reached"]
            else "no plateau")


def read_runs(results: list[Path], configs: list[Path], windows) -> tuple[pd.DataFrame,
                                                                        pd.DataFrame, dict]:
    parts = [_read_config(results, c, windows) for c in configs]
    return (pd.concat([p[0] for p in parts], ignore_index=True),
            pd.concat([p[1] for p in parts], ignore_index=True),
            {k: v for p in parts for k, v in p[2].items()})


def _read_config(results: list[Path], config: Path, windows):
    raw = load_yaml(config)
    analysis = dict(resolve_config({k: v for k, v in raw.items() if k != "experiments"})[
        "analysis"])
    window_rows, run_rows, samples_of = [], [], {}
    for exp, experiment in expand(raw).items():
        for run in experiment.runs:
            name = run.name
            folder = next((r / exp / layout.RUNS / name for r in results
                           if (r / exp / layout.RUNS / name / layout.SEGREGATION).exists()),
                          None)
            if folder is None:
                continue
            row = pd.read_csv(folder / layout.SEGREGATION).iloc[0].to_dict()
            traj = read_table(folder / layout.TRAJECTORY)
            samples = rest_samples(traj)
            last = float(row["periods_run"])
            key = f"{exp}/{name}"
            make = tracer_rows if "tracer_top" in traj else family_rows
            rows, arrival, streak = make(key, samples, analysis, last, windows)
            spp = seconds_per_period(folder, last)
            for r in rows:
                stop = (aa.arrival_stop_period(arrival, r["window"])
                        if np.isfinite(arrival) else float("nan"))
                r.update(stop_period=stop, cpu_s=stop * spp, streak_stop_period=streak,
                         streak_cpu_s=streak * spp)
            covered = [r for r in rows if r["after_window_covered"]]
            long = covered[-1] if covered else rows[-1]
            agree_from = None
            for r in reversed(covered):
                if verdict_key(r) != verdict_key(long):
                    break
                agree_from = r["window"]
            run_rows.append({"run": key, "experiment": exp, "seed": run.values.get("seed"),
                             "kind": "tracer" if make is tracer_rows else "bidisperse",
                             "arrival_periods": arrival, "periods_run": last,
                             "seconds_per_period": spp, "streak_stop_period": streak,
                             "long_window": long["window"], "long_verdict": verdict_key(long),
                             "agrees_from_window": agree_from,
                             **{k: v for k, v in long.items()
                                if k not in ("run", "window", "stop_period", "cpu_s",
                                             "streak_stop_period", "streak_cpu_s")}})
            window_rows.extend(rows)
            cols = ([c for c in ("time_periods", "surface_height", "tracer_top", "at_surface")
                     if c in samples] if make is tracer_rows
                    else ["time_periods", "small_zcm", "large_zcm", "separation"])
            samples_of[key] = samples[cols]
    return pd.DataFrame(window_rows), pd.DataFrame(run_rows), samples_of


def choose(windows_table: pd.DataFrame, runs: pd.DataFrame) -> dict:
    """Per kind of scene (tracer, bidisperse), over the runs followed :data:`LONG` periods or
    more past their arrival, the shortest window from which every run's verdict is its long
    verdict, and what it costs against the streak rule (the CPU of those
    runs, as a ratio)."""
    out = {}
    runs = runs[np.isfinite(runs["arrival_periods"].astype(float))]
    # Only the long runs choose: followed LONG periods or more past their arrival.
    runs = runs[runs["periods_run"] - runs["arrival_periods"] >= LONG]
    for kind, group in runs.groupby("kind"):
        need = group["agrees_from_window"].astype(float)
        if need.isna().any():
            out[kind] = {"window": None, "undecided": list(group.loc[need.isna(), "run"])}
            continue
        chosen = float(need.max())
        at = windows_table[(windows_table["window"] == chosen)
                           & windows_table["run"].isin(group["run"])]
        cpu, streak = float(at["cpu_s"].sum()), float(at["streak_cpu_s"].sum())
        out[kind] = {"window": int(chosen), "cpu_h": cpu / 3600, "streak_cpu_h": streak / 3600,
                     "ratio": cpu / streak if streak else float("nan"), "runs": len(group)}
    return out


def figure(samples_of: dict, runs: pd.DataFrame, analysis: dict, out: Path) -> None:
    from nutshake.figures.style import plt
    def case_of(key: str) -> str:
        exp, run = key.split("/", 1)
        return exp.split("_", 1)[1] + "/" + (run.rsplit("_seed", 1)[0] if "_seed" in run
                                             else "large4")
    cases = sorted({case_of(r) for r in samples_of})
    fig, axes = plt.subplots(len(cases), 1, figsize=(7.5, 1.9 * len(cases)), sharex=True,
                             squeeze=False)
    for ax, case in zip(axes[:, 0], cases):
        for key, s in sorted(samples_of.items()):
            if case_of(key) != case:
                continue
            info = runs.set_index("run").loc[key]
            t0 = info["arrival_periods"]
            if not np.isfinite(t0):
                continue
            x = s["time_periods"] - t0
            if "tracer_top" in s:
                y = s["surface_height"] - s["tracer_top"]
            else:
                y = s["separation"]
            ax.plot(x, y, lw=0.9, label=f"seed {info['seed']} ({info['periods_run'] - t0:.0f} T "
                                        f"after): {info['long_verdict']}")
        if any("tracer_top" in s for k, s in samples_of.items() if case_of(k) == case):
            ax.axhline(analysis["sink_depth"], color="0.4", ls="--", lw=0.8)
            ax.axhline(0.0, color="0.7", lw=0.6)
            ax.invert_yaxis()
            ax.set_ylabel("depth (d)")
        else:
            ax.axhline(0.0, color="0.7", lw=0.6)
            ax.set_ylabel("separation (d)")
        ax.set_title(case.replace("/", ": "), fontsize=9, loc="left")
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("periods after the arrival (tracer) or the crossing (bidisperse)")
    fig.tight_layout()
    fig.savefig(out / "after_arrival.png", dpi=110)
    plt.close(fig)


def case_of(row: dict) -> str:
    """A run's case over its seeds: the experiment's setting without the run set that ran it
    (``arrival_`` long runs, ``window_`` runs) and the run without its seed."""
    import re
    exp = re.sub(r"^(arrival|window)_", "", row["experiment"])
    return f"{exp}/{re.sub(r'_seed[0-9]+$', '', row['run'].split('/')[-1])}"


def over_seeds(runs: pd.DataFrame) -> str:
    """Each case over its seeds (markdown): the tracers' verdicts after the arrival and the
    windows they were read over; the bidisperse beds' plateaus, and between the size ratios the
    exact one-sided permutation test of "the larger ratio separates further" on the plateau's
    height (``nutshake.measure.survival.permutation_p``)."""
    from nutshake.measure.survival import permutation_p
    rows = runs.to_dict("records")
    cases: dict[str, list[dict]] = {}
    for r in rows:
        cases.setdefault(case_of(r), []).append(r)
    out = ["| case | seeds | verdict, seed by seed (periods followed; at the surface) |",
           "|---|---|---|"]
    plateaus = {}
    for case, rs in sorted(cases.items()):
        rs = sorted(rs, key=lambda r: int(r["seed"]))
        if rs[0]["kind"] == "tracer":
            cells = [f"{int(r['seed'])}: {r['long_verdict']} ({r['long_window']}; "
                     f"{r['after_fraction_at_surface']:.2f})" for r in rs]
        else:
            cells = [f"{int(r['seed'])}: " + (f"plateau {r['plateau_separation']:.1f} d at "
                     f"{r['plateau_time_periods']:.0f} T" if r["plateau_reached"] is True or
                     r["plateau_reached"] == "True" else "no plateau") for r in rs]
            heights = [float(r["plateau_separation"]) for r in rs
                       if str(r["plateau_reached"]) == "True"]
            if heights:
                plateaus[case] = heights
                cells.append(f"mean {np.mean(heights):.2f} ± "
                             f"{np.std(heights, ddof=1) if len(heights) > 1 else float('nan'):.2f} d")
        out.append(f"| {case} | {len(rs)} | " + "; ".join(cells) + " |")
    pairs = [(a, b) for a in plateaus for b in plateaus if a != b and a.split("/")[0] ==
             b.split("/")[0] and a.split("/")[1] > b.split("/")[1]
             and a.split("/")[1].startswith("large")]
    if pairs:
        out += ["", "| larger ratio | smaller ratio | plateau difference (d) | p (one-sided, "
                "exact permutation) | splits |", "|---|---|---|---|---|"]
        for a, b in sorted(pairs, reverse=True):
            t = permutation_p(plateaus[a], plateaus[b])
            out.append(f"| {a} ({len(plateaus[a])}) | {b} ({len(plateaus[b])}) | "
                       f"{t['difference']:+.2f} | {t['p']:.3f} | {t['splits']} |")
    return "\n".join(out + friction_rows(cases)) + "\n"


# The size-ratio-4 bed at Gamma 3 of the ratio sweep is the friction sweep's 0.5 (the config's
# grain-grain friction): the same scene, followed 80 periods.
FRICTION_BASE = ("bidisperse_gamma3/large4", 0.5)
FRICTION_CASE = "bidisperse_grain_friction/mu_gg"


def friction_rows(cases: dict[str, list[dict]]) -> list[str]:
    """Grain-grain friction against the crossing and the plateau (row 16: "higher friction
    inverts faster and further"): per friction, each seed's crossing and plateau; between
    neighbouring frictions, the exact one-sided permutation tests of "crosses sooner" and of
    "separates further" at the higher one."""
    from nutshake.measure.survival import permutation_p
    by_mu = {float(c[len(FRICTION_CASE):]): rs for c, rs in cases.items()
             if c.startswith(FRICTION_CASE)}
    if not by_mu:
        return []
    if FRICTION_BASE[0] in cases:
        by_mu[FRICTION_BASE[1]] = cases[FRICTION_BASE[0]]
    out = ["", "| grain-grain friction | seeds | crossing (T), seed by seed | plateau (d) at "
           "(T), seed by seed |", "|---|---|---|---|"]
    cross, plat = {}, {}
    for mu in sorted(by_mu):
        rs = sorted(by_mu[mu], key=lambda r: int(r["seed"]))
        cross[mu] = [float(r["arrival_periods"]) for r in rs
                     if np.isfinite(float(r["arrival_periods"]))]
        plat[mu] = [float(r["plateau_separation"]) for r in rs
                    if str(r["plateau_reached"]) == "True"]
        out.append(f"| {mu:g} | {len(rs)} | "
                   + ", ".join(f"{x:.1f}" for x in cross[mu])
                   + f" (mean {np.mean(cross[mu]):.1f}) | "
                   + ", ".join(f"{float(r['plateau_separation']):.1f} at "
                               f"{float(r['plateau_time_periods']):.0f}"
                               if str(r["plateau_reached"]) == "True" else "none"
                               for r in rs)
                   + (f" (mean {np.mean(plat[mu]):.2f})" if plat[mu] else "") + " |")
    out += ["", "| lower | higher | crossing later at the lower by (T) | p | plateau higher at "
            "the higher by (d) | p |", "|---|---|---|---|---|---|"]
    mus = sorted(by_mu)
    for lo, hi in zip(mus, mus[1:]):
        c = permutation_p(cross[lo], cross[hi]) if cross[lo] and cross[hi] else None
        h = permutation_p(plat[hi], plat[lo]) if plat[lo] and plat[hi] else None
        out.append(f"| {lo:g} | {hi:g} | "
                   + (f"{c['difference']:+.2f} | {c['p']:.3f}" if c else "– | –") + " | "
                   + (f"{h['difference']:+.2f} | {h['p']:.3f}" if h else "– | –") + " |")
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results", nargs="+", type=Path)
    p.add_argument("--config", type=Path, nargs="+",
                   default=[ROOT / "config" / "after-arrival.yaml",
                            ROOT / "config" / "after-arrival-window.yaml"])
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "after-arrival")
    p.add_argument("--windows", type=int, nargs="+", default=list(WINDOWS))
    args = p.parse_args(argv)
    windows_table, runs, samples_of = read_runs(args.results, args.config, args.windows)
    if runs.empty:
        raise SystemExit(f"no finished run of {args.config} under {args.results}")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "samples").mkdir(exist_ok=True)
    windows_table.to_csv(args.out / "windows.csv", index=False, float_format="%.4g")
    runs.to_csv(args.out / "runs.csv", index=False, float_format="%.4g")
    for key, s in samples_of.items():
        # gzip without its header's time: a sample read again is the same file for git.
        s.to_csv(args.out / "samples" / (key.replace("/", "__") + ".csv.gz"), index=False,
                 float_format="%.4g", compression={"method": "gzip", "mtime": 0})
    raw = load_yaml(args.config[0])
    analysis = dict(resolve_config({k: v for k, v in raw.items() if k != "experiments"})[
        "analysis"])
    figure(samples_of, runs, analysis, args.out)
    c = choose(windows_table, runs)
    lines = ["| run | arrival (T) | long verdict (window) | agrees from window | excursions | "
             "deepest (d) | at the surface |", "|---|---|---|---|---|---|---|"]
    for r in runs.to_dict("records"):
        lines.append(f"| {r['run']} | {r['arrival_periods']:.1f} | {r['long_verdict']} "
                     f"({r['long_window']}) | {r['agrees_from_window']} | "
                     f"{r.get('after_excursions', '')} | {r.get('after_max_depth', float('nan')):.2f} | "
                     f"{r.get('after_fraction_at_surface', float('nan')):.2f} |")
    for kind, k in c.items():
        if k["window"] is None:
            lines.append(f"\n{kind}: no window gives the long verdict on: "
                         f"{', '.join(k['undecided'])}")
        else:
            lines.append(f"\n{kind} ({k['runs']} runs): the shortest window giving every run's "
                         f"long verdict is {k['window']} periods; these runs' CPU to it "
                         f"{k['cpu_h']:.2f} h against {k['streak_cpu_h']:.2f} h under the "
                         f"streak of {STREAK} ({k['ratio']:.2f} times)")
    lines += ["", "The verdict at each window (tracer: the verdict, its fraction of the window at the "
              "surface, * where it is under the stay fraction; bidisperse: the plateau's time "
              "and height, or none yet), and the CPU to it over the streak's:", ""]
    ws = sorted(windows_table["window"].unique())
    lines.append("| run | " + " | ".join(f"W = {w}" for w in ws) + " |")
    lines.append("|---|" + "---|" * len(ws))
    for run, g in windows_table.groupby("run", sort=False):
        cells = []
        for w in ws:
            r = g[g["window"] == w].iloc[0]
            if not r["after_window_covered"]:
                cells.append("–")
            elif "after_verdict" in r and isinstance(r.get("after_verdict"), str):
                cells.append(f"{r['after_verdict']} {r['after_fraction_at_surface']:.2f}"
                             f"{'' if r['stays_by_fraction'] else '*'}")
            else:
                cells.append(f"{r['plateau_time_periods']:.0f} T, {r['plateau_separation']:.1f} d"
                             if r["plateau_reached"] else "none")
        lines.append(f"| {run} | " + " | ".join(cells) + " |")
    cost = ["| CPU / streak's |"]
    for w in ws:
        at = windows_table[(windows_table["window"] == w) & windows_table["after_window_covered"]]
        cost.append(f" {at['cpu_s'].sum() / at['streak_cpu_s'].sum():.2f} |"
                    if len(at) and at["streak_cpu_s"].sum() else " – |")
    lines.append("".join(cost))
    text = "\n".join(lines) + "\n"
    (args.out / "choice.md").write_text(text)
    seeds = over_seeds(runs)
    (args.out / "seeds.md").write_text(seeds)
    print(text)
    print(seeds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

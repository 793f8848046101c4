"""The speed-accuracy trade: cost and error of each setting against the reference setting.

A trade-off experiment (``config/tradeoff.yaml``) runs the same scene under several ``variants``,
one knob changed at a time, each with several seeds. Per run we read the CPU time of its three
simulations (pack and relax of its bed, its shake: the engine's CPU seconds from its
``progress.json``, the wall time from Snakemake's ``benchmark:`` files), the settled bed (packing
fraction) and the segregation result (rise or crossing time). Per variant we report the mean cost
and its ratio to the reference, the mean result, its error against the reference's mean, and the
reference's seed-to-seed spread (standard deviation) that the error is set beside. A variant is
*inside the spread* when every seed gave an answer and the error in the segregation time is no
larger than the reference's spread; the error in the settled packing fraction (bulk estimate for
tracer beds, whole bed otherwise) is reported with its own flag beside it (with three seeds its
spread is as noisy as the errors: settings that cannot change the physics, such as the neighbour
skin, show errors of that size). The recommended fast setting is the cheapest variant inside the
spread.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from nutshake.figures.tradeoff import pareto_figure
from nutshake.io.files import atomic_path, atomic_write_text
from nutshake.io.readers import read_series
from nutshake.measure.rules import CROSSING_RULE, RISE_RULES, is_tracer

STAGES = ("pack", "relax", "shake")


def read_benchmark(path: str | Path) -> dict:
    """CPU and wall seconds of one Snakemake benchmark file (the last repeat)."""
    df = pd.read_csv(path, sep="\t")
    row = df.iloc[-1]
    return {"cpu_time": float(row["cpu_time"]), "wall_time": float(row["s"])}


def run_rows(runs: Sequence[Mapping]) -> pd.DataFrame:
    """One row per run. Each of ``runs`` names: run, variant, seed, result (segregation.csv),
    bed (bed.json), benchmarks {stage: benchmark.tsv}, settings {name: value}."""
    rows = []
    for r in runs:
        result = pd.read_csv(r["result"]).iloc[0].to_dict()
        bed = json.loads(Path(r["bed"]).read_text())
        row = {"run": r["run"], "variant": r["variant"], "seed": r["seed"]}
        for stage in STAGES:
            b = read_benchmark(r["benchmarks"][stage])
            row[f"{stage}_wall_time"] = b["wall_time"]
            # The engine's own CPU seconds (getrusage of the engine process, in its progress
            # file); Snakemake's benchmark samples its jobs every few seconds and misses much
            # of a short one's CPU time, so it is the fallback only.
            progress = r.get("progress", {}).get(stage)
            cpu = None
            if progress and Path(progress).exists():
                cpu = json.loads(Path(progress).read_text()).get("cpu_time")
            row[f"{stage}_cpu_time"] = float(cpu) if cpu is not None else b["cpu_time"]
        row["cpu_time"] = sum(row[f"{s}_cpu_time"] for s in STAGES)
        row["packing_fraction"] = bed["packing_fraction"]
        row["packing_fraction_bulk"] = bed["packing_fraction_bulk"]
        row["bed_height"] = bed["bed_height"]
        rule = RISE_RULES[0] if is_tracer(result) else CROSSING_RULE
        row["answered"] = bool(result[rule.answered])
        row["time_periods"] = float(result[rule.measure]) if row["answered"] else math.nan
        row["periods_run"] = int(result["periods_run"])
        if r.get("series"):
            series = read_series(r["series"])
            cols = [c for c in ("pair_overlap", "wall_overlap") if c in series]
            row["max_overlap"] = float(series[cols].max().max()) if cols else math.nan
        row.update(r.get("settings", {}))
        rows.append(row)
    return pd.DataFrame(rows)


def _std(x: pd.Series) -> float:
    x = x.dropna()
    return float(x.std(ddof=1)) if len(x) > 1 else math.nan


def variant_table(rows: pd.DataFrame, reference: str) -> pd.DataFrame:
    """Per variant (in the order of the rows): cost, result, error against the reference."""
    if reference not in set(rows["variant"]):
        raise ValueError(f"the reference variant {reference!r} has no runs")
    ref = rows[rows["variant"] == reference]
    ref_cost = float(ref["cpu_time"].mean())
    ref_time, ref_spread = float(ref["time_periods"].mean()), _std(ref["time_periods"])
    # The bulk estimate (tracer beds) where every run has one, else the whole bed's.
    phi_col = ("packing_fraction_bulk" if rows["packing_fraction_bulk"].notna().all()
               else "packing_fraction")
    ref_phi, ref_phi_spread = float(ref[phi_col].mean()), _std(ref[phi_col])
    out = []
    for variant, g in rows.groupby("variant", sort=False):
        answered = int(g["answered"].sum())
        t_mean = float(g["time_periods"].mean()) if answered else math.nan
        phi = float(g[phi_col].mean())
        err = t_mean - ref_time
        phi_err = phi - ref_phi
        inside = answered == len(g) and abs(err) <= ref_spread
        out.append({
            "variant": variant, "runs": len(g), "answered": answered,
            "cpu_time_mean": float(g["cpu_time"].mean()),
            "shake_cpu_time_mean": float(g["shake_cpu_time"].mean()),
            "cost_ratio": float(g["cpu_time"].mean()) / ref_cost,
            "speedup": ref_cost / float(g["cpu_time"].mean()),
            "time_mean": t_mean, "time_std": _std(g["time_periods"]),
            "time_error": err, "reference_spread": ref_spread,
            "error_over_spread": abs(err) / ref_spread if ref_spread else math.nan,
            "packing_measure": phi_col,
            "packing_mean": phi, "packing_error": phi_err,
            "packing_reference_spread": ref_phi_spread,
            "max_overlap": float(g["max_overlap"].max()) if "max_overlap" in g else math.nan,
            "bed_height_mean": float(g["bed_height"].mean()),
            "inside_spread": bool(inside),
            "packing_inside_spread": bool(abs(phi_err) <= ref_phi_spread),
            **{k: g[k].iloc[0] for k in g.columns if k.startswith("setting_")},
        })
    table = pd.DataFrame(out)
    table["pareto"] = pareto_front(table["cost_ratio"].to_numpy(),
                                   np.abs(table["time_error"].to_numpy()))
    return table


def pareto_front(cost: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Whether each point is on the front: no other point is both cheaper (or as cheap) and
    more accurate (or as accurate), one strictly. Points with no error (NaN) are off it."""
    error = np.where(np.isfinite(error), error, np.inf)
    on = np.ones(len(cost), dtype=bool)
    for i in range(len(cost)):
        if not np.isfinite(error[i]):
            on[i] = False
            continue
        better = (cost <= cost[i]) & (error <= error[i]) & ((cost < cost[i]) | (error < error[i]))
        on[i] = not better.any()
    return on


def recommended(table: pd.DataFrame, reference: str) -> dict | None:
    """The cheapest variant inside the reference's spread (the reference itself if none is)."""
    inside = table[table["inside_spread"] & (table["variant"] != reference)]
    if inside.empty:
        return None
    return inside.sort_values("cpu_time_mean").iloc[0].to_dict()


def tradeoff_report(runs: Sequence[Mapping], reference: str, runs_out: str | Path,
                    table_out: str | Path, figure_out: str | Path,
                    summary_out: str | Path) -> pd.DataFrame:
    """Write the per-run table, the per-variant table, the Pareto figure and a short text
    summary (the recommended setting). Returns the per-variant table."""
    rows = run_rows(runs)
    table = variant_table(rows, reference)
    measure = "rise time" if runs[0].get("scene", "tracer") == "tracer" else "crossing time"
    for df, out in ((rows, runs_out), (table, table_out)):
        with atomic_path(out) as tmp:
            df.to_csv(tmp, index=False, float_format="%.6g")
    with atomic_path(figure_out, keep_suffix=True) as tmp:
        pareto_figure(table, reference, tmp, measure)
    best = recommended(table, reference)
    ref = table[table["variant"] == reference].iloc[0]
    lines = [f"reference {reference}: {measure} {ref['time_mean']:.2f} +- "
             f"{ref['reference_spread']:.2f} periods over {int(ref['runs'])} seeds, "
             f"{ref['packing_measure']} {ref['packing_mean']:.4f} +- "
             f"{ref['packing_reference_spread']:.4f}, CPU {ref['cpu_time_mean']:.1f} s per run"]
    if best is None:
        lines.append("no variant stays inside the reference's seed-to-seed spread")
    else:
        lines.append(f"recommended fast setting: {best['variant']} ({best['speedup']:.2f}x "
                     f"faster; {measure} error {best['time_error']:+.2f} periods, packing error "
                     f"{best['packing_error']:+.4f})")
    atomic_write_text(summary_out, "\n".join(lines) + "\n")
    return table

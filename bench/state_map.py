"""The bed's state against Gamma: the map of config/state-map.yaml, with the committed runs and
the inelastic ball's bifurcation diagram beside it.

    .venv/bin/python bench/state_map.py RESULTS [--config config/state-map.yaml]
        [--out docs/study/state-map]

RESULTS is the folder the map ran in (its ``results/<experiment>/runs/<run>/shake/series.dat``
and beds). For every run: its state (nutshake.measure.state) and flights, to OUT/states.csv and
OUT/flights/<experiment>_<run>.csv.gz. The figure OUT/state_map.png puts, against Gamma, each
period's peak flight of the bed's centre of mass over A after the transient (a dot per period,
coloured by its class), the runs of the committed full-size study (docs/study/bed-state,
experiment 1 at wall friction 0.5) and the completely inelastic ball's peak heights over A (its
bifurcation diagram, nutshake.derive.vibration.inelastic_ball), with the ball's doubling at
Gamma = (pi^2 + 4)^1/2; a second panel the time airborne, a third the splash.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import expand
from nutshake.derive.vibration import derive_vibration, inelastic_ball
from nutshake.figures.trajectory import STATE_COLOURS
from nutshake.figures.style import plt
from nutshake.io import layout
from nutshake.io.readers import read_series
from nutshake.measure import state

ROOT = Path(__file__).resolve().parent.parent
GAMMA_DOUBLING = math.sqrt(math.pi ** 2 + 4)
MARKERS = {0.7: "v", 2.0: "o", 6.0: "^"}


def read_map(results: Path, config: dict) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    rows, flights = [], {}
    for name, exp in expand(config).items():
        for run in exp.runs:
            series_file = results / "results" / name / layout.RUNS / run.name / layout.SERIES
            bed_file = results / "results" / name / layout.BEDS / run.bed / layout.BED_SUMMARY
            if not series_file.exists():
                continue
            table, run_state = state.of_run(read_series(series_file), run.scene,
                                            json.loads(bed_file.read_text()))
            v = run.scene["vibration"]
            flights[f"{name}_{run.name}"] = table
            progress = json.loads((series_file.parent / layout.PROGRESS).read_text())
            rows.append({"experiment": name, "run": run.name, "gamma": v["gamma"],
                         "amplitude": v["amplitude"], "phase": v["phase"],
                         "seed": run.scene["seeds"]["run"],
                         "periods": int(table["period"].max()) if len(table) else 0,
                         "cpu_s": progress.get("cpu_time"), **run_state})
    return pd.DataFrame(rows), flights


def ball_diagram(gammas, periods: int = 80, transient: int = 40) -> list[tuple[float, float]]:
    """(Gamma, peak height over A) of each period after the transient: the inelastic ball."""
    out = []
    for g in gammas:
        v = derive_vibration({"gamma": float(g), "amplitude": 1.0, "frequency": None,
                              "phase": 0.0, "law": "cosine", "frame": "comoving"})
        ball = inelastic_ball(v, periods)
        t = np.linspace(0, periods * v["period"], periods * 200, endpoint=False)
        h = ball["height"](t)
        k = np.floor(t / v["period"]).astype(int)
        for p in range(transient, periods):
            out.append((float(g), float(h[k == p].max())))
    return out


def figure(states: pd.DataFrame, flights: dict[str, pd.DataFrame], committed: pd.DataFrame,
           out: Path, transient: int) -> None:
    fig, (ax, air_ax, splash_ax) = plt.subplots(3, 1, figsize=(7.5, 8.4), sharex=True,
                                                constrained_layout=True,
                                                gridspec_kw={"height_ratios": [3, 1.2, 1.2]})
    ball = np.array(ball_diagram(np.linspace(1.05, 10.5, 190)))
    ax.plot(ball[:, 0], ball[:, 1], ".", ms=1.2, color="0.6", zorder=0)
    ax.plot([], [], ".", color="0.6", label="inelastic ball: each period's peak")
    for x, text in ((2.5, "f/2 patterns of thin layers, Γ ≈ 2.5 (Umbanhowar et al. 1998)"),
                    (math.sqrt(1 + math.pi ** 2), "ball: flight = T"),
                    (GAMMA_DOUBLING, "ball: period doubling, (π²+4)^½"),
                    (math.sqrt(1 + 4 * math.pi ** 2), "ball: flight = 2T")):
        for a in (ax, air_ax, splash_ax):
            a.axvline(x, color="0.5", ls=":", lw=0.8)
        ax.annotate(text, (x, 0.02), xycoords=("data", "axes fraction"), rotation=90,
                    va="bottom", ha="right", fontsize=6.5, color="0.35")
    for _, row in states.iterrows():
        table = flights[f"{row['experiment']}_{row['run']}"]
        after = table[table["period"] > transient]
        jitter = 0.04 * (np.arange(len(after)) % 5 - 2)
        colours = [STATE_COLOURS.get(c, "0.3") for c in after["state"]]
        ax.scatter(row["gamma"] + jitter, after["peak_height"] / row["amplitude"], s=7,
                   c=colours, marker=MARKERS.get(row["amplitude"], "s"), lw=0, alpha=0.8)
        air_ax.scatter([row["gamma"]], [row["airborne_fraction_mean"]], s=22,
                       c=STATE_COLOURS.get(row["state"], "0.3"),
                       marker=MARKERS.get(row["amplitude"], "s"), lw=0.4, edgecolor="k")
        splash_ax.scatter([row["gamma"]], [row["splash_mean"]], s=22,
                          c=STATE_COLOURS.get(row["state"], "0.3"),
                          marker=MARKERS.get(row["amplitude"], "s"), lw=0.4, edgecolor="k")
    if len(committed):
        ax.scatter(committed["vibration.gamma"] + 0.15, committed["peak_height_mean"] / 2.0,
                   s=26, facecolors="none",
                   edgecolors=[STATE_COLOURS.get(c, "0.3") for c in committed["state"]],
                   marker="D", lw=0.9, label="committed runs (experiment 1, mean a run)")
    for c, colour in STATE_COLOURS.items():
        ax.scatter([], [], s=14, c=colour, label=c)
    for a, m in MARKERS.items():
        ax.scatter([], [], s=14, c="0.3", marker=m, label=f"A = {a:g} d")
    ax.set_ylabel("peak flight of the centre of mass / A\n(a dot per period, after the transient)")
    ax.set_ylim(bottom=-0.2)
    ax.legend(fontsize=6.5, ncol=2, loc="upper left", framealpha=0.9)
    air_ax.set_ylabel("time airborne / T\n(run mean)", fontsize=8)
    splash_ax.set_ylabel("splash (d)\n(run mean)", fontsize=8)
    splash_ax.set_xlabel("Γ (peak floor acceleration / g)")
    ax.set_title("The bed's state against Γ: full-size bed (20 d × 60 d, 6400 grains, 3 d "
                 "tracer), 32 periods a run", fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "state-map.yaml")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "state-map")
    ap.add_argument("--committed", type=Path,
                    default=ROOT / "docs" / "study" / "bed-state" / "states.csv")
    args = ap.parse_args()
    config = load_yaml(args.config)
    states, flights = read_map(args.results, config)
    (args.out / "flights").mkdir(parents=True, exist_ok=True)
    states.to_csv(args.out / "states.csv", index=False, float_format="%.5g")
    for name, table in flights.items():
        table.to_csv(args.out / "flights" / f"{name}.csv.gz", index=False, float_format="%.5g")
    committed = pd.read_csv(args.committed)
    committed = committed[committed["experiment"] == "tracer_gamma"]
    transient = int(config.get("analysis", {}).get("state_transient", 8))
    mapped = states[~states["experiment"].str.startswith("state_replica")]
    figure(mapped, flights, committed, args.out / "state_map.png", transient)
    cols = ["experiment", "run", "gamma", "amplitude", "phase", "state", "state_switches",
            "fraction_period1", "fraction_period2", "fraction_period3", "peak_height_mean",
            "airborne_fraction_mean", "splash_mean", "cpu_s"]
    print(states[cols].to_string(index=False))


if __name__ == "__main__":
    main()

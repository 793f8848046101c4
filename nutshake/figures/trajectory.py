"""The figure of one run, in the study's units (periods, d): the tracer's height with the free
surface and the three rules, or the two families' centres of mass."""
from __future__ import annotations


from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from nutshake.figures.style import plt, scene_metadata
from nutshake.io.files import atomic_path
from nutshake.io.readers import read_table
from nutshake.measure.rules import CROSSING_RULE, RISE_RULES


STATE_COLOURS = {"no flight": "0.85", "period-1": "tab:green", "period-2": "tab:blue",
                 "period-3": "tab:purple", "longer": "tab:orange", "irregular": "tab:red"}
"""The colour of each bed state (nutshake.measure.state.CLASSES) in the state strip."""


def _axes(flights: pd.DataFrame | None):
    """The figure and its axes: the trajectory, and beneath it the state strip when the run's
    per-period flights are given."""
    if flights is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
        return fig, ax, None
    fig, (ax, strip) = plt.subplots(2, 1, figsize=(7.0, 4.9), sharex=True,
                                    constrained_layout=True,
                                    gridspec_kw={"height_ratios": [5.0, 1.0]})
    return fig, ax, strip


def state_strip(ax, flights: pd.DataFrame, transient: int) -> None:
    """The bed's state, period by period: a coloured cell per period at the height of the bed's
    peak flight (d above rest), the transient shaded."""
    periods = flights["period"].to_numpy()
    colours = [STATE_COLOURS.get(c, "0.5") for c in flights["state"]]
    ax.bar(periods - 0.5, flights["peak_height"], width=1.0, color=colours, align="center",
           lw=0)
    ax.axvspan(0, transient, color="0.92", lw=0, zorder=-1)
    seen = [c for c in STATE_COLOURS if c in set(flights["state"])]
    handles = [plt.Rectangle((0, 0), 1, 1, color=STATE_COLOURS[c]) for c in seen]
    ax.legend(handles, seen, fontsize=6, ncol=len(seen) or 1, loc="upper left",
              framealpha=0.9, handlelength=1.0, columnspacing=0.8)
    ax.set_ylabel("peak (d)", fontsize=7)
    top = float(np.nanmax(flights["peak_height"])) if len(flights) else 1.0
    ax.set_ylim(0, 1.6 * top if np.isfinite(top) and top > 0 else 1.0)
    ax.set_xlabel("time (periods); strip: the bed's peak flight a period, coloured by state "
                  f"(shaded: the first {transient} periods, not counted)", fontsize=7)


def _frame(ax, scene: Mapping, what: str, answer: str, ylabel: str, t: pd.Series) -> None:
    """A run figure's title (what shook, Gamma, A: the answer), labels, and its time axis to
    the end of the run (an early stop ends it before run.periods)."""
    v = scene["vibration"]
    ax.set_title(f"{what}, Γ {v['gamma']:.3g}, A {v['amplitude']:.3g} d: {answer}",
                 fontsize=8.5)
    ax.set_xlabel("time (periods)")
    ax.set_ylabel(ylabel)
    ax.set_xlim(0, max(float(t.max()) if len(t) else 0.0, 1.0) * 1.02)


def _rise_words(rise: Mapping) -> str:
    """One line: each rule's time, or that it did not answer within the run."""
    parts = []
    for rule in RISE_RULES:
        value, name = rise.get(rule.measure, np.nan), rule.label
        ok = value is not None and np.isfinite(value)
        parts.append(f"{name} {value:.1f} T" if ok else f"{name} –")
    stays = rise.get("stays")
    return ", ".join(parts) + ("" if stays is None or not np.isfinite(
        rise.get(RISE_RULES[0].measure, np.nan)) else
        " (stays)" if bool(stays) else " (does not stay)")


def tracer_height(table: pd.DataFrame, rise: Mapping, scene: Mapping, out: str | Path,
                  flights: pd.DataFrame | None = None) -> None:
    """z(t) of the tracer's centre and top, with the free surface the rise test uses (at the
    rest samples, with its tolerance band) and the fixed height of the study's definition;
    beneath, the bed's state period by period (``flights``)."""
    fig, ax, strip = _axes(flights)
    t = table["time_periods"]
    # The rules' times are told by their labels on the plot; the rest in the legend.
    ax.plot(t, table["z"], lw=0.5, color="tab:orange", alpha=0.35,
            label="tracer centre, every output (in flight too)")
    s = table[table["rest_sample"].astype(bool)]
    tol = scene["analysis"]["surface_tolerance"]
    ax.fill_between(s["time_periods"], s["surface_height"] - tol, s["surface_height"],
                    color="tab:blue", alpha=0.2, lw=0, step="mid")
    ax.plot(s["time_periods"], s["surface_height"], lw=1.0, color="tab:blue",
            drawstyle="steps-mid", label=f"free surface (band: {tol:g} d below it)")
    ax.plot(s["time_periods"], s["z"], "o-", ms=2.5, lw=0.8, color="tab:red",
            label="tracer centre (dots: rest samples)")
    ax.plot(s["time_periods"], s["tracer_top"], "-", lw=0.8, color="tab:red", alpha=0.5,
            label="tracer top at the rest samples")
    h = scene["analysis"].get("rise_height")
    if h is not None:
        # Drawn over the surface it often lies on: thick, dashed, its own colour.
        ax.axhline(h, color="tab:purple", ls=(0, (5, 3)), lw=1.6, zorder=5,
                   label=f"fixed height {h:g} d (the fixed-height rules)")
    for rule in RISE_RULES:
        value, style, name = rise.get(rule.measure, np.nan), rule.style, rule.short
        if value is not None and np.isfinite(value):
            ax.axvline(value, color="k", ls=style, lw=0.8)
            ax.annotate(f"{name}\n{value:.1f} T", (value, 0.84), xycoords=("data", "axes fraction"),
                        xytext=(2, -2), textcoords="offset points", va="top", ha="left",
                        fontsize=6.5, rotation=90)
    _frame(ax, scene, f"Tracer {scene['tracer']['diameter']:g} d", _rise_words(rise),
           "height above the floor (d)", t)
    top = np.nanmax([np.nanmax(s["surface_height"]) if len(s) else np.nan,
                     float(table["tracer_top"].max()), h or 0.0])
    ax.set_ylim(0, 1.45 * top if np.isfinite(top) else None)
    ax.legend(fontsize=6.5, loc="upper left", ncol=2, framealpha=0.9)
    if strip is not None:
        ax.set_xlabel("")
        state_strip(strip, flights, int(scene["analysis"]["state_transient"]))
    fig.savefig(out, dpi=130, metadata=scene_metadata(rise.get("scene_hash")))
    plt.close(fig)


def family_heights(table: pd.DataFrame, result: Mapping, scene: Mapping,
                   out: str | Path, flights: pd.DataFrame | None = None) -> None:
    """z_cm(t) of the small and the large family, from the floor; beneath, the bed's state."""
    fig, ax, strip = _axes(flights)
    t = table["time_periods"]
    s = table[table["rest_sample"].astype(bool)]
    ax.plot(t, table["small_zcm"], lw=0.6, color="tab:blue", alpha=0.4)
    ax.plot(t, table["large_zcm"], lw=0.6, color="tab:red", alpha=0.4)
    ax.plot(s["time_periods"], s["small_zcm"], "-", lw=1.4, color="tab:blue",
            label=f"small family (d = {scene['bed']['mean_diameter']:g}), rest samples")
    ax.plot(s["time_periods"], s["large_zcm"], "-", lw=1.4, color="tab:red",
            label=f"large family (d = {scene['large']['mean_diameter']:g})")
    crossing = result.get(CROSSING_RULE.measure, np.nan)
    if bool(result.get(CROSSING_RULE.answered)) and np.isfinite(crossing):
        ax.axvline(crossing, color="k", ls=CROSSING_RULE.style, lw=0.8,
                   label=f"{CROSSING_RULE.label} {crossing:.1f} T")
    _frame(ax, scene, f"Size ratio {scene['large']['size_ratio']:.3g}", result["result"],
           "centre of mass above the floor (d)", t)
    ax.legend(fontsize=7, loc="best")
    if strip is not None:
        ax.set_xlabel("")
        state_strip(strip, flights, int(scene["analysis"]["state_transient"]))
    fig.savefig(out, dpi=130, metadata=scene_metadata(result.get("scene_hash")))
    plt.close(fig)


def figure(scene: Mapping, table_file: str | Path, result_file: str | Path,
           out: str | Path, flights_file: str | Path | None = None) -> None:
    """z(t) of the tracer with the surface, or of both families' centres of mass, over the
    strip of the bed's state (``flights_file``: the run's post/flights.csv)."""
    table = read_table(table_file)
    result = pd.read_csv(result_file).iloc[0].to_dict()
    flights = pd.read_csv(flights_file) if flights_file is not None else None
    with atomic_path(out, keep_suffix=True) as tmp:
        if scene["scene"] == "tracer":
            tracer_height(table, result, scene, tmp, flights)
        else:
            family_heights(table, result, scene, tmp, flights)

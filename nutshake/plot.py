"""Figures, in the study's units (periods, d)."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402


def tracer_height(table: pd.DataFrame, rise: Mapping, scene: Mapping, out: str | Path) -> None:
    """z(t) of the tracer's centre and top with the bed surface height, from the floor."""
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    t = table["time_periods"]
    ax.plot(t, table["z"], lw=0.8, color="tab:orange", label="tracer centre")
    ax.plot(t, table["tracer_top"], lw=0.6, color="tab:orange", alpha=0.45, label="tracer top")
    ax.plot(t, table["surface_height"], lw=0.8, color="tab:blue", label="bed surface")
    s = table[table["phase_sample"]]
    ax.plot(s["time_periods"], s["z"], "o", ms=2.5, color="tab:red",
            label="once a period (fixed phase)")
    if bool(rise.get("arrived")) and np.isfinite(rise.get("rise_time_periods", np.nan)):
        ax.axvline(rise["rise_time_periods"], color="k", ls="--", lw=0.8,
                   label=f"rise time {rise['rise_time_periods']:.0f} T")
    v = scene["vibration"]
    ax.set_title(f"{scene['name']}: tracer {scene['tracer']['diameter']:g} d, "
                 f"Gamma {v['gamma']:.3g}, A {v['amplitude']:.3g} d — {rise['result']}",
                 fontsize=9)
    ax.set_xlabel("time (periods)")
    ax.set_ylabel("height above the floor (d)")
    ax.set_xlim(0, scene["shake"]["periods"])
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7, loc="lower right")
    fig.savefig(out, dpi=130)
    plt.close(fig)

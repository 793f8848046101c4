"""The speed-accuracy trade's figure: CPU cost against the error in the segregation time."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.figures.style import plt


def pareto_figure(table: pd.DataFrame, reference: str, out: str | Path, measure: str) -> None:
    """Cost against error of each variant of a trade-off experiment (filled: the Pareto front;
    green: inside the reference's seed-to-seed spread)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    spread = float(table["reference_spread"].iloc[0])
    err = np.abs(table["time_error"].to_numpy())
    ok = np.isfinite(err)
    for i, row in table.iterrows():
        if not ok[i]:
            continue
        colour = ("k" if row["variant"] == reference else
                  "tab:green" if row["inside_spread"] else "tab:red")
        ax.plot(row["cost_ratio"], err[i], "o", color=colour,
                mfc=colour if row["pareto"] else "none")
        ax.annotate(row["variant"], (row["cost_ratio"], err[i]), fontsize=7,
                    xytext=(3, 3), textcoords="offset points")
    front = table[table["pareto"]].sort_values("cost_ratio")
    ax.plot(front["cost_ratio"], np.abs(front["time_error"]), "-", color="0.6", lw=0.8,
            zorder=0)
    if np.isfinite(spread):
        ax.axhline(spread, color="tab:blue", ls="--", lw=0.8,
                   label=f"seed-to-seed spread at the reference ({spread:.2f} T)")
        ax.legend(fontsize=7, loc="upper right")
    ax.set_xscale("log")
    ax.set_xlabel("CPU time relative to the reference (pack + relax + shake)")
    ax.set_ylabel(f"|error in mean {measure}| (periods)")
    ax.set_title("Speed-accuracy trade (filled: Pareto front; green: inside the spread)",
                 fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)

"""The rise times against derived quantities: the collapse on A omega and Gamma (two log-log
panels with the fitted power laws), and the rise time against the aspect ratio or the density
ratio."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.figures.style import plt
from nutshake.io.files import atomic_path
from nutshake.measure.rules import RISE_RULES

# The collapse puts the surface rule's rise times against the vibration.
RISE, ARRIVED = RISE_RULES[0].measure, RISE_RULES[0].answered


def collapse_figure(table: pd.DataFrame, fits: pd.DataFrame, out: str | Path) -> None:
    """Two panels (three with the time units): the rise times against A omega and against
    Gamma, log-log, each experiment in its colour, the fitted power law and its scatter;
    censored runs as open triangles at the length of their run. Where the experiments shake
    tracers of several sizes (a ``tracer`` column in the fits), each size has its colour and
    its own fitted law, and the experiments their markers."""
    time_units = "rise_time" in table and "units" in fits
    fig, axes = plt.subplots(1, 3 if time_units else 2, figsize=(13.0 if time_units else 9.0, 3.9),
                             constrained_layout=True)
    experiments = list(dict.fromkeys(table["experiment"]))
    sizes = [g for g in dict.fromkeys(fits.get("tracer", pd.Series(["all"]))) if g != "all"]
    by_size = bool(sizes)
    panels = [("A omega", "A ω", "velocity", "vibration velocity A ω (√(g d))", "periods"),
              ("Gamma", "Γ", "gamma", "Γ = A ω² / g", "periods")]
    if time_units:
        panels.append(("A omega", "A ω", "velocity", "vibration velocity A ω (√(g d))", "time"))
    markers = "osD^v<>"
    for ax, (variable, symbol, column, label, units) in zip(axes, panels):
        rise, censored = (("rise_time_periods", table["periods_run"]) if units == "periods"
                          else ("rise_time", table["periods_run"] * table["period"]))
        if by_size:
            groups = [(g, table["tracer_diameter"] == float(g.split()[1])) for g in sizes]
        else:
            groups = [("all", pd.Series(True, index=table.index))]
        for j, exp in enumerate(experiments):
            for i, (group, pick) in enumerate(groups):
                sub = table[pick & (table["experiment"] == exp)]
                done, cens = sub[sub["arrived"]], sub[~sub["arrived"]]
                colour = plt.cm.tab10(i if by_size else j)
                mark = markers[j % len(markers)] if by_size else "o"
                name = (f"{group}, {exp}" if by_size else exp)
                ax.plot(done[column], done[rise], mark, color=colour, label=name)
                ax.plot(cens[column], censored[cens.index], "^", mfc="none", color=colour)
        for i, (group, pick) in enumerate(groups):
            chosen = fits["variable"] == variable
            if "units" in fits:
                chosen &= fits["units"] == units
            if "tracer" in fits:
                chosen &= fits["tracer"] == group
            if not chosen.any():
                continue
            fit = fits[chosen].iloc[0]
            if np.isfinite(fit["exponent"]):
                xs = np.geomspace(table.loc[pick, column].min(), table.loc[pick, column].max(), 50)
                ax.plot(xs, fit["prefactor"] * xs ** fit["exponent"],
                        color=plt.cm.tab10(i) if by_size else "0.3", lw=1.0,
                        label=(f"{group + ': ' if by_size else ''}T = {fit['prefactor']:.3g} "
                               f"x^{fit['exponent']:.2f}, scatter x{fit['scatter_factor']:.2f}"))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_title(f"rise time against {symbol}"
                     + (", in time units" if units == "time" else ", in periods"), fontsize=9)
        ax.set_ylabel("rise time, surface rule (" + ("periods" if units == "periods"
                                                     else "time units √(d/g)") + ")")
        ax.legend(fontsize=6 if by_size else 7)
    fig.suptitle("tracer rise times of the Γ and amplitude sweeps (open triangles: not "
                 "arrived within the run)", fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)


def _means(rows: pd.DataFrame, x: str, y: str, by: str) -> pd.DataFrame:
    """Mean and spread of ``y`` over the seeds of each setting (``by``, the swept key), drawn at
    the mean ``x`` of its runs (an aspect ratio differs a little from seed to seed)."""
    g = rows.groupby(by)
    return pd.DataFrame({x: g[x].mean().values, "mean": g[y].mean().values,
                         "std": g[y].std(ddof=1).fillna(0.0).values,
                         "runs": g.size().values}).sort_values(x)


def derived_figure(kind: str, rows: pd.DataFrame, title: str, out: str | Path) -> None:
    """'aspect_ratio': the rise time against the aspect ratio. 'density_ratio': the rise time
    of the tracers that start on the floor, and the final depth of those dropped onto the
    surface, against the density ratio. ``rows``: the experiment's rows with the derived
    quantities (nutshake.studies.collapse.derived_rows)."""
    by = {"aspect_ratio": "container.diameter", "density_ratio": "tracer.density"}[kind]
    by = by if by in rows else kind
    floor = rows[rows["start"] == "floor"]
    top = rows[rows["start"] == "top"]
    panels = 2 if (kind == "density_ratio" and len(top)) else 1
    fig, axes = plt.subplots(1, panels, figsize=(4.6 * panels + 0.4, 3.8),
                             constrained_layout=True, squeeze=False)
    ax = axes[0][0]
    x = kind
    done = floor[floor[ARRIVED].astype(bool)]
    cens = floor[~floor[ARRIVED].astype(bool)]
    ax.plot(done[x], done[RISE], "o", color="tab:blue", alpha=0.45, label="runs")
    if len(done):
        m = _means(done, x, RISE, by)
        ax.errorbar(m[x], m["mean"], yerr=m["std"], marker="s", color="tab:blue", capsize=3,
                    label="mean over seeds")
    ax.plot(cens[x], cens["periods_run"], "^", mfc="none", color="tab:red",
            label="not arrived within the run")
    ax.set_ylabel("rise time, surface rule (periods)")
    ax.set_ylim(bottom=0)
    if kind == "density_ratio":
        ax.set_xscale("log", base=2)
        ax.set_xlabel("tracer density / bed density")
        ax.set_title("tracer starting on the floor", fontsize=9)
    else:
        ax.set_xlabel("aspect ratio: settled bed height / container size across")
    ax.legend(fontsize=7)
    if panels == 2:
        ax2 = axes[0][1]
        ax2.plot(top[x], top["final_depth"], "o", color="tab:green", alpha=0.45, label="runs")
        m = _means(top, x, "final_depth", by)
        ax2.errorbar(m[x], m["mean"], yerr=m["std"], marker="s", color="tab:green", capsize=3,
                     label="mean over seeds")
        ax2.axhline(0, color="0.5", lw=0.8)
        ax2.set_xscale("log", base=2)
        ax2.set_xlabel("tracer density / bed density")
        ax2.set_ylabel("tracer's top below the surface (d)")
        ax2.set_title(f"tracer dropped onto the surface, after "
                      f"{int(top['periods_run'].max())} periods", fontsize=9)
        ax2.legend(fontsize=7)
    fig.suptitle("\n".join(textwrap.wrap(title, 95 if panels == 2 else 70)), fontsize=8)
    with atomic_path(out, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=130)
    plt.close(fig)

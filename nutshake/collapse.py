"""Rise times against derived quantities: the vibration-velocity collapse, the aspect ratio and
the density ratio.

**Collapse.** Hejmady et al. (2012) found the rise times of a large intruder from different
Gamma and amplitude settings to fall on one curve against the vibration velocity A omega.
:func:`collapse` puts the tracer rise times of the configured experiments (config key
``collapse``) against A omega and against Gamma, fits a power law T = c x^k to each by least
squares in log-log, and measures the scatter about it as the root-mean-square of the log
residuals (as a factor: exp(rms), 1 = a perfect collapse). The variable with the smaller
scatter collapses the rise times better. Runs whose tracer did not arrive within the run are
censored: counted, drawn, not fitted.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from .files import atomic_path
from .plot import plt

RISE = "rise_time_surface_periods"
ARRIVED = "arrived_surface"


def power_law_fit(x: Sequence[float], y: Sequence[float]) -> dict:
    """Least squares of log y = log c + k log x: the prefactor c, the exponent k, the scatter
    (rms of the log residuals, and exp of it as a factor) and the number of points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    x, y = x[ok], y[ok]
    if len(x) < 3 or np.ptp(np.log(x)) == 0:
        return {"points": int(len(x)), "prefactor": math.nan, "exponent": math.nan,
                "rms_log_residual": math.nan, "scatter_factor": math.nan}
    lx, ly = np.log(x), np.log(y)
    k, logc = np.polyfit(lx, ly, 1)
    resid = ly - (logc + k * lx)
    # Degrees of freedom: two fitted parameters.
    rms = float(np.sqrt(np.sum(resid ** 2) / (len(x) - 2))) if len(x) > 2 else math.nan
    return {"points": int(len(x)), "prefactor": float(math.exp(logc)), "exponent": float(k),
            "rms_log_residual": rms, "scatter_factor": float(math.exp(rms))}


def collapse_table(results: Mapping[str, pd.DataFrame],
                   vibrations: Mapping[str, Mapping[str, Mapping]]) -> pd.DataFrame:
    """One row per run of the named experiments: its Gamma, A, omega, A omega and rise time.
    ``results`` maps an experiment to its segregation table (one row per run);
    ``vibrations`` maps experiment -> run -> the run's derived vibration."""
    rows = []
    for exp, table in results.items():
        for _, r in table.iterrows():
            v = vibrations[exp][r["run"]]
            rows.append({"experiment": exp, "run": r["run"], "gamma": v["gamma"],
                         "amplitude": v["amplitude"], "omega": v["omega"],
                         "velocity": v["amplitude"] * v["omega"],
                         "arrived": bool(r[ARRIVED]),
                         "rise_time_periods": float(r[RISE]) if bool(r[ARRIVED]) else math.nan,
                         "periods_run": float(r["periods_run"]),
                         "seed": r.get("seed", math.nan)})
    table = pd.DataFrame(rows)
    # The setting both sweeps share (Gamma 3 at A = 2 d, say) is one run per seed, not two: the
    # same setting and seed render the same decks, so the copies are dropped.
    key = ["gamma", "amplitude", "seed", "rise_time_periods", "periods_run"]
    return table[~table.round(9).duplicated(subset=key)].reset_index(drop=True)


def collapse(table: pd.DataFrame) -> pd.DataFrame:
    """The power-law fit of the arrived rise times against A omega and against Gamma."""
    done = table[table["arrived"]]
    out = []
    for variable, column in (("A omega", "velocity"), ("Gamma", "gamma")):
        fit = power_law_fit(done[column], done["rise_time_periods"])
        out.append({"variable": variable, **fit, "censored": int((~table["arrived"]).sum())})
    return pd.DataFrame(out)


def collapse_figure(table: pd.DataFrame, fits: pd.DataFrame, out: str | Path) -> None:
    """Two panels: the rise times against A omega and against Gamma, log-log, each experiment
    in its colour, the fitted power law and its scatter; censored runs as open triangles at the
    length of their run."""
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.9), constrained_layout=True, sharey=True)
    experiments = list(dict.fromkeys(table["experiment"]))
    for ax, (variable, column, label) in zip(axes, (
            ("A omega", "velocity", "vibration velocity A omega (sqrt(g d))"),
            ("Gamma", "gamma", "Gamma = A omega^2 / g"))):
        for i, exp in enumerate(experiments):
            sub = table[table["experiment"] == exp]
            done, cens = sub[sub["arrived"]], sub[~sub["arrived"]]
            colour = plt.cm.tab10(i)
            ax.plot(done[column], done["rise_time_periods"], "o", color=colour, label=exp)
            ax.plot(cens[column], cens["periods_run"], "^", mfc="none", color=colour)
        fit = fits[fits["variable"] == variable].iloc[0]
        if np.isfinite(fit["exponent"]):
            xs = np.geomspace(table[column].min(), table[column].max(), 50)
            ax.plot(xs, fit["prefactor"] * xs ** fit["exponent"], color="0.3", lw=1.0,
                    label=(f"T = {fit['prefactor']:.3g} x^{fit['exponent']:.2f}, scatter "
                           f"x{fit['scatter_factor']:.2f}"))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_title(f"rise time against {variable}", fontsize=9)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("rise time, surface rule (periods)")
    fig.suptitle("tracer rise times of the Gamma and amplitude sweeps (open triangles: not "
                 "arrived within the run)", fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)


def write_collapse(result_files: Mapping[str, str], vibrations: Mapping, table_out,
                   fits_out, figure_out) -> pd.DataFrame:
    """The collapse's table, fits and figure, written atomically. Returns the fits."""
    results = {exp: pd.read_csv(path) for exp, path in result_files.items()}
    table = collapse_table(results, vibrations)
    fits = collapse(table)
    for df, out in ((table, table_out), (fits, fits_out)):
        with atomic_path(out) as tmp:
            df.to_csv(tmp, index=False, float_format="%.6g")
    with atomic_path(figure_out, keep_suffix=True) as tmp:
        collapse_figure(table, fits, tmp)
    return fits


# --- rise time against the aspect ratio and the density ratio --------------------------------

def derived_rows(table: pd.DataFrame, runs: Mapping[str, Mapping]) -> pd.DataFrame:
    """The experiment's rows with the derived quantities of each run: the aspect ratio (the
    settled bed's height over the container's size across), the density ratio (tracer over
    bed), and the final depth of the tracer's top below the free surface (negative: it sticks
    out)."""
    t = table.copy()
    t["aspect_ratio"] = [r["bed_height_before"] / runs[r["run"]]["size_across"]
                         for _, r in t.iterrows()]
    t["density_ratio"] = [runs[r["run"]]["density_ratio"] for _, r in t.iterrows()]
    t["final_depth"] = [r["final_surface"] - (r["final_height"] + runs[r["run"]]["tracer_radius"])
                        for _, r in t.iterrows()]
    t["start"] = [runs[r["run"]]["start"] for _, r in t.iterrows()]
    return t


def _means(rows: pd.DataFrame, x: str, y: str, by: str) -> pd.DataFrame:
    """Mean and spread of ``y`` over the seeds of each setting (``by``, the swept key), drawn at
    the mean ``x`` of its runs (an aspect ratio differs a little from seed to seed)."""
    g = rows.groupby(by)
    return pd.DataFrame({x: g[x].mean().values, "mean": g[y].mean().values,
                         "std": g[y].std(ddof=1).fillna(0.0).values,
                         "runs": g.size().values}).sort_values(x)


def derived_figure(kind: str, table: pd.DataFrame, runs: Mapping[str, Mapping], title: str,
                   out: str | Path) -> pd.DataFrame:
    """'aspect_ratio': the rise time against the aspect ratio. 'density_ratio': the rise time
    of the tracers that start on the floor, and the final depth of those dropped onto the
    surface, against the density ratio. Returns the rows drawn."""
    rows = derived_rows(table, runs)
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
    import textwrap
    fig.suptitle("\n".join(textwrap.wrap(title, 95 if panels == 2 else 70)), fontsize=8)
    with atomic_path(out, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=130)
    plt.close(fig)
    return rows

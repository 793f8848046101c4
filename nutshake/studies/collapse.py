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

from nutshake.figures import collapse as figures
from nutshake.figures.collapse import ARRIVED, RISE
from nutshake.io.files import atomic_path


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
    ``vibrations`` maps experiment -> run -> the run's derived vibration, with the tracer's
    ``tracer_diameter`` (d) where known."""
    rows = []
    for exp, table in results.items():
        for _, r in table.iterrows():
            v = vibrations[exp][r["run"]]
            rows.append({"experiment": exp, "run": r["run"], "gamma": v["gamma"],
                         "amplitude": v["amplitude"], "omega": v["omega"],
                         "velocity": v["amplitude"] * v["omega"],
                         "arrived": bool(r[ARRIVED]),
                         "rise_time_periods": float(r[RISE]) if bool(r[ARRIVED]) else math.nan,
                         # In time units (sqrt(d / g)): periods times the period 2 pi / omega.
                         "rise_time": (float(r[RISE]) * 2.0 * math.pi / v["omega"]
                                       if bool(r[ARRIVED]) else math.nan),
                         "period": 2.0 * math.pi / v["omega"],
                         "periods_run": float(r["periods_run"]),
                         "tracer_diameter": float(v.get("tracer_diameter", math.nan)),
                         "seed": r.get("seed", math.nan)})
    table = pd.DataFrame(rows)
    # The setting both sweeps share (Gamma 3 at A = 2 d, say) is one run per seed, not two: the
    # same setting and seed render the same decks, so the copies are dropped.
    key = ["gamma", "amplitude", "tracer_diameter", "seed", "rise_time_periods", "periods_run"]
    return table[~table.round(9).duplicated(subset=key)].reset_index(drop=True)


def tracer_groups(table: pd.DataFrame) -> list[tuple[str, pd.Series]]:
    """The groups a collapse is fitted on: every run ("all"), and where the experiments shake
    tracers of several sizes, each size alone ("tracer 4 d"): a larger tracer rises faster at
    the same vibration, so sizes fitted together scatter by their size as well."""
    groups = [("all", pd.Series(True, index=table.index))]
    sizes = sorted(d for d in table.get("tracer_diameter", pd.Series(dtype=float)).unique()
                   if np.isfinite(d))
    if len(sizes) > 1:
        groups += [(f"tracer {d:g} d", table["tracer_diameter"] == d) for d in sizes]
    return groups


def collapse(table: pd.DataFrame) -> pd.DataFrame:
    """The power-law fit of the arrived rise times against A omega and against Gamma, in
    periods and in time units (sqrt(d / g)): over every run, and for each tracer size alone
    where there are several (column ``tracer``)."""
    out = []
    for group, pick in tracer_groups(table):
        sub = table[pick]
        done = sub[sub["arrived"]]
        for units, rise in (("periods", "rise_time_periods"), ("time", "rise_time")):
            if rise not in done:
                continue
            for variable, column in (("A omega", "velocity"), ("Gamma", "gamma")):
                fit = power_law_fit(done[column], done[rise])
                out.append({"tracer": group, "variable": variable, "units": units, **fit,
                            "censored": int((~sub["arrived"]).sum())})
    return pd.DataFrame(out)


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
        figures.collapse_figure(table, fits, tmp)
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


def derived_figure(kind: str, table: pd.DataFrame, runs: Mapping[str, Mapping], title: str,
                   out: str | Path) -> pd.DataFrame:
    """The figure of an aspect-ratio or density-ratio experiment
    (nutshake.figures.collapse.derived_figure) from its table and its runs' derived values.
    Returns the rows drawn."""
    rows = derived_rows(table, runs)
    figures.derived_figure(kind, rows, title, out)
    return rows

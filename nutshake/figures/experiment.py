"""The study's figures of one experiment: every run's trajectory, the paths, and the
segregation time against the swept value."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from nutshake.figures.style import plt, scene_metadata
from nutshake.io.readers import read_table
from nutshake.measure.intervals import answer_interval
from nutshake.measure.rules import CROSSING_RULE, RISE_RULES, is_tracer
from nutshake.measure.tables import table_keys, tables_over_folders


def _runs_frame(table_file, trajectory_files, experiment):
    table = pd.read_csv(table_file)
    trajectories = {name: read_table(p) for name, p in zip(experiment["runs"],
                                                          trajectory_files)}
    return table, trajectories


NAMES = {"vibration.gamma": "Γ", "vibration.amplitude": "A", "vibration.frequency": "f",
         "tracer.diameter": "tracer", "large.grain_diameter": "large d",
         "contact.friction_grain_wall": "μ wall", "contact.friction_grain_grain": "μ grains"}


def _scenes(table: pd.DataFrame) -> dict:
    """The figure's record of the scene of each run it draws (PNG text chunk "Scene")."""
    if "scene_hash" not in table or "run" not in table:
        return scene_metadata(None)
    return scene_metadata(zip(table["run"], table["scene_hash"]))


def _name(key: str | None) -> str:
    """A swept key in the field's words (Gamma, A, mu wall, ...)."""
    return "" if key is None else NAMES.get(key, key.split(".")[-1])


def _label(key: str | None, value) -> str:
    if key is None:
        return ""
    if isinstance(value, str):
        return value
    unit = " d" if key in ("vibration.amplitude", "tracer.diameter",
                           "large.grain_diameter") else ""
    return f"{_name(key)} {value:g}{unit}"


def _group_line(ax, sub, xkey, measure, done_col, colour, offset, top, group, rule) -> dict:
    """One group's line of the segregation-time figure: the answer over each value's seeds
    with its 95 % interval (an arrow where it is open above), every run's point and every
    censored run's triangle beside it (``offset``)."""
    xs, means, stds, points, censored = [], [], [], [], []
    lows, highs, seeds_n = [], [], []
    for x, grp in sub.groupby(xkey):
        arrived = grp[done_col].astype(bool)
        done = grp[arrived]
        iv = answer_interval(grp[measure].where(arrived, grp["periods_run"])
                             .astype(float).to_numpy(), arrived.to_numpy())
        if len(done) and np.isfinite(iv["estimate"]):
            xs.append(x)
            means.append(iv["estimate"])
            stds.append(done[measure].std(ddof=1) if len(done) > 1 else 0.0)
            lows.append(iv["low"] if np.isfinite(iv["low"]) else iv["estimate"])
            highs.append(iv["high"])
            seeds_n.append(iv["n"])
        beside = x + offset
        if len(grp) > 1:     # seeds: every run as a small point beside the answer
            ax.plot([beside] * len(done), done[measure], marker="o", ms=3, mfc="none",
                    mew=0.8, color=colour, alpha=0.8, ls="none")
        points += [(x, float(v)) for v in done[measure]]
        # Censored: not within the run; each seed at the period its own run ended.
        last = grp.loc[~arrived, "periods_run"]
        if len(last):
            ax.plot([beside] * len(last), last, marker="^", mfc="none", color=colour,
                    ls="none")
        censored += [(x, float(v)) for v in last]
    below = [m - lo for m, lo in zip(means, lows)]
    above = [(h if np.isfinite(h) else top) - m for m, h in zip(means, highs)]
    ax.errorbar(xs, means, yerr=[below, above], marker="o", capsize=3, color=colour,
                label=group)
    for x, m, h in zip(xs, means, highs):
        if not np.isfinite(h):      # the band open above: undecided by these seeds
            ax.annotate("", (x, top), (x, m),
                        arrowprops={"arrowstyle": "->", "color": colour, "lw": 0.8})
    return {"label": ", ".join(x for x in (group, rule) if x), "panel": rule, "x": xs,
            "mean": means, "sd": stds, "low": lows, "high": highs, "seeds": seeds_n,
            "points": points, "censored": censored}


def _segregation_time_figure(table, experiment: Mapping, groups, out) -> list[dict]:
    """The rise (or crossing) time against the swept value: for a tracer experiment one panel
    per rule (surface, fixed height at rest, the study's), sharing their axis of time. In each,
    a line per group through the answer over the seeds with its 95 % interval (error bars:
    Student's about the mean where every seed answered, the Kaplan-Meier median's band where
    some did not, nutshake.measure.intervals), every seed's run a small point; each run that
    did not arrive within its run as an open triangle at its own last period. Returns each line
    drawn: its label, panel, x values, estimates ("mean"), the seeds' sds, the intervals' ends,
    the seeds a value, every run's point and every censored run's (x, last period)."""
    gkey, xkey = experiment["group"], experiment["x"]
    lines = []
    tracer = experiment["kind"] == "tracer"
    measures = ([(r.measure, r.answered, r.short) for r in RISE_RULES]
                if tracer else [(CROSSING_RULE.measure, CROSSING_RULE.answered, None)])
    fig, axes = plt.subplots(1, len(measures), figsize=(max(6.0, 3.3 * len(measures) + 0.8), 4.4),
                             sharey=True, constrained_layout=True, squeeze=False)
    values = sorted(float(v) for v in table[xkey].unique()) if xkey in table else [0.0]
    # Every run's point and every censored triangle a little to the right of the mean, each
    # group at its own offset, so that neither hides behind the mean's marker or another group.
    step = 0.012 * ((values[-1] - values[0]) or 1.0)
    for ax, (measure, done_col, rule) in zip(axes[0], measures):
        for gi, g in enumerate(groups):
            sub = table if g is None else table[table[gkey] == g]
            if done_col not in sub:
                continue
            lines.append(_group_line(ax, sub, xkey, measure, done_col, plt.cm.tab10(gi),
                                     step * (1.5 + gi), float(table["periods_run"].max()),
                                     _label(gkey, g) if g is not None else None, rule))
        longest = float(table["periods_run"].max())
        ax.axhline(longest, color="0.6", ls=":", lw=0.8)
        ax.annotate(f"longest run: {longest:g} T", (1.0, longest), xycoords=("axes fraction",
                    "data"), xytext=(-2, 2), textcoords="offset points", ha="right",
                    va="bottom", fontsize=6.5, color="0.45")
        ax.set_xlabel(_name(xkey))
        if rule:
            ax.set_title(rule, fontsize=9)
    axes[0][0].set_ylabel(("rise time" if tracer else "crossing time") + " (periods)")
    axes[0][0].set_ylim(bottom=0)
    if gkey:
        axes[0][0].legend(fontsize=7)
    seeds = int(table.groupby([c for c in (gkey, xkey) if c]).size().max()) if xkey else 1
    marked = experiment.get("stale") or []
    seeded = (f"the answer over up to {seeds} seeds and its 95 % interval\n(the mean; the "
              "median where seeds are censored; an arrow: open above)\nsmall circles: each "
              "run; " if seeds > 1 else "")
    fig.suptitle(("STALE: " + "; ".join(marked)[:160] + "\n" if marked else "")
                 + f"{experiment['name']}\n" + seeded + "open triangles: a run that did not "
                 "arrive (at the period it ended)", fontsize=8)
    fig.savefig(out, dpi=130, metadata={**_scenes(table),
                                        **({"Stale": "; ".join(marked)} if marked else {})})
    plt.close(fig)
    return lines


def _container_outline(ax, experiment: Mapping, top: float) -> None:
    """The container's wall and floor around a tracer's path (a periodic box: its sides
    dashed)."""
    R = float(experiment["radius"])
    if experiment.get("periodic"):
        ax.plot([-R, R], [0, 0], color="0.3", lw=1.2)
        for side in (-R, R):
            ax.plot([side, side], [0, top], color="0.5", lw=0.8, ls="--")
    else:
        ax.plot([-R, -R, R, R], [top, 0, 0, top], color="0.3", lw=1.2)
    ax.set_xlim(-R - 0.5, R + 0.5)
    ax.set_ylim(-0.5, top)
    ax.set_aspect("equal")


def _run_line(ax, kind: str, tracer: bool, t, colour, label) -> None:
    """One run in a panel: its height (tracer) or separation at the rest samples, or its path."""
    s = t[t["rest_sample"].astype(bool)]
    if kind == "trajectories" and tracer:
        ax.plot(s["time_periods"], s["z"], color=colour, lw=1.0, label=label)
        ax.set_ylabel("tracer height above the floor (d)")
        ax.set_xlabel("time (periods)")
    elif kind == "trajectories":
        ax.plot(s["time_periods"], s["separation"], color=colour, lw=1.0, label=label)
        ax.axhline(0, color="0.5", lw=0.6)
        ax.set_ylabel("z_cm large - z_cm small (d)")
        ax.set_xlabel("time (periods)")
    else:   # paths: the tracer's x-z path, all outputs
        ax.plot(t["x"], t["z"], color=colour, lw=0.5, alpha=0.8, label=label)
        ax.set_xlabel("x (d)")
        ax.set_ylabel("tracer height above the floor (d)")


def experiment_figure(kind: str, experiment: Mapping, table_file, trajectory_files,
                      out: str | Path) -> list[dict] | None:
    """The study's figures for one experiment: 'trajectories', 'segregation_time', 'paths'.
    For 'trajectories' and 'paths', returns each panel's limits and legend labels."""
    table, traj = _runs_frame(table_file, trajectory_files, experiment)
    gkey, xkey = experiment["group"], experiment["x"]
    groups = sorted(table[gkey].unique()) if gkey else [None]
    tracer = experiment["kind"] == "tracer"
    if kind == "segregation_time":
        _segregation_time_figure(table, experiment, groups, out)
        return None

    size = (3.4 * len(groups) + 0.6, 3.8)
    if kind == "paths" and experiment.get("radius"):
        # A panel as wide as the container is for its height (equal axes): no blank canvas.
        top = max(float(t["z"].max()) for t in traj.values()) + 1.0
        aspect = (2 * float(experiment["radius"]) + 1.0) / (top + 0.5)
        size = (max(2.4, 4.2 * aspect + 1.0) * len(groups) + 0.3, 4.8)
    fig, axes = plt.subplots(1, len(groups), figsize=size, constrained_layout=True,
                             squeeze=False)
    if xkey is None and "variant" in table:
        xkey = "variant"      # variants only (a cylinder against a periodic box): one colour each
    xvals = sorted(table[xkey].unique()) if xkey else [None]
    for ax, g in zip(axes[0], groups):
        sub = table if g is None else table[table[gkey] == g]
        for _, row in sub.iterrows():
            xi = xvals.index(row[xkey]) if xkey else 0
            label = _label(xkey, row[xkey]) if xkey else row["run"]
            first = row["run"] == sub[sub[xkey] == row[xkey]]["run"].iloc[0] if xkey else True
            _run_line(ax, kind, tracer, traj[row["run"]],
                      plt.cm.viridis(xi / max(1, len(xvals) - 1)), label if first else None)
        if kind == "paths" and experiment.get("radius"):
            _container_outline(ax, experiment,
                               max(float(traj[r]["z"].max()) for r in sub["run"]) + 1.0)
        if g is not None:    # one panel: the figure's title alone (no doubled title)
            ax.set_title(_label(gkey, g), fontsize=9)
        if xkey:     # the runs named by their swept values (one run: nothing to tell apart)
            ax.legend(fontsize=8)
    fig.suptitle(f"{experiment['name']}: " + {"trajectories": "trajectories at the rest samples",
                                              "paths": "tracer paths (central channel)"}[kind],
                 fontsize=9)
    fig.savefig(out, dpi=130, metadata=_scenes(table))
    panels = [{"xlim": ax.get_xlim(), "ylim": ax.get_ylim(),
               "labels": [t.get_text() for t in (ax.get_legend().get_texts()
                                                 if ax.get_legend() else [])]}
              for ax in axes[0]]
    plt.close(fig)
    return panels


def segregation_time_over_folders(folders, out_dir: str | Path,
                                  stale=None) -> dict[Path, list[dict]]:
    """The segregation-time figure of every experiment whose table (``segregation.csv``) is
    in one or more of ``folders`` (batches of a study, other seeds), their runs read as one
    table: the mean and sd over the seeds and every seed's run. ``stale(table, name)``: lines
    naming the runs made from another scene than a config's (``measure.tables.stale_notes``),
    printed in the figure's title and its PNG text chunk "Stale". Returns the figures
    written, ``out_dir/<experiment>_segregation_time.png``, each with its lines."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = {}
    for name, (table, n_folders) in tables_over_folders(folders).items():
        group, x = table_keys(table)
        if x is None:
            continue
        experiment = {"name": f"{name} ({n_folders} folder{'s' if n_folders != 1 else ''})",
                      "group": group, "x": x,
                      "kind": "tracer" if is_tracer(table) else "bidisperse",
                      "stale": stale(table, name) if stale else []}
        groups = sorted(table[group].unique()) if group else [None]
        out = out_dir / f"{name}_segregation_time.png"
        written[out] = _segregation_time_figure(table, experiment, groups, out)
    return written

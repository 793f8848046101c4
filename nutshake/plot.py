"""Figures, in the study's units (periods, d)."""
from __future__ import annotations

import textwrap

from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from .vibration import floor_in_run_frame  # noqa: E402


def tracer_height(table: pd.DataFrame, rise: Mapping, scene: Mapping, out: str | Path) -> None:
    """z(t) of the tracer's centre and top, with the free surface the rise test uses (at the
    rest samples, with its tolerance band) and the fixed height of the study's definition."""
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    t = table["time_periods"]
    ax.plot(t, table["z"], lw=0.5, color="tab:orange", alpha=0.35,
            label="tracer centre, every output")
    s = table[table["rest_sample"].astype(bool)]
    tol = scene["analysis"]["surface_tolerance"]
    ax.fill_between(s["time_periods"], s["surface_height"] - tol, s["surface_height"],
                    color="tab:blue", alpha=0.2, lw=0, step="mid",
                    label=f"free surface - {tol:g} d (top within: at the surface)")
    ax.plot(s["time_periods"], s["surface_height"], lw=1.0, color="tab:blue",
            drawstyle="steps-mid", label="free surface at the rest samples")
    ax.plot(s["time_periods"], s["z"], "o-", ms=2.5, lw=0.8, color="tab:red",
            label="tracer centre at the rest samples")
    ax.plot(s["time_periods"], s["tracer_top"], "-", lw=0.8, color="tab:red", alpha=0.5,
            label="tracer top at the rest samples")
    h = scene["analysis"].get("rise_height")
    if h is not None:
        ax.axhline(h, color="0.3", ls=":", lw=1.0, label=f"fixed height {h:g} d")
    for key, style, name in (("rise_time_surface_periods", "--", "surface rule"),
                             ("rise_time_fixed_height_periods", ":", "fixed height at rest"),
                             ("rise_time_study_rule_periods", "-.",
                              "study's rule (lab frame, any phase)")):
        value = rise.get(key, np.nan)
        if value is not None and np.isfinite(value):
            ax.axvline(value, color="k", ls=style, lw=0.8, label=f"{name}: {value:.1f} T")
    v = scene["vibration"]
    ax.set_title(f"{scene['name']}: tracer {scene['tracer']['diameter']:g} d, "
                 f"Gamma {v['gamma']:.3g}, A {v['amplitude']:.3g} d\n"
                 + "\n".join(textwrap.wrap(str(rise['result']), 110)), fontsize=8)
    ax.set_xlabel("time (periods)")
    ax.set_ylabel("height above the floor (d)")
    # To the end of the run (an early stop ends it before run.periods).
    ax.set_xlim(0, max(float(t.max()) if len(t) else 0.0, 1.0) * 1.02)
    top = np.nanmax([np.nanmax(s["surface_height"]) if len(s) else np.nan,
                     float(table["tracer_top"].max()), h or 0.0])
    ax.set_ylim(0, 1.45 * top if np.isfinite(top) else None)
    ax.legend(fontsize=6.5, loc="upper left", ncol=2, framealpha=0.9)
    fig.savefig(out, dpi=130)
    plt.close(fig)


def family_heights(table: pd.DataFrame, result: Mapping, scene: Mapping,
                   out: str | Path) -> None:
    """z_cm(t) of the small and the large family, from the floor."""
    fig, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
    t = table["time_periods"]
    s = table[table["rest_sample"].astype(bool)]
    ax.plot(t, table["small_zcm"], lw=0.6, color="tab:blue", alpha=0.4)
    ax.plot(t, table["large_zcm"], lw=0.6, color="tab:red", alpha=0.4)
    ax.plot(s["time_periods"], s["small_zcm"], "-", lw=1.4, color="tab:blue",
            label=f"small family (d = {scene['bed']['mean_diameter']:g}), rest samples")
    ax.plot(s["time_periods"], s["large_zcm"], "-", lw=1.4, color="tab:red",
            label=f"large family (d = {scene['large']['mean_diameter']:g})")
    if bool(result.get("crossed")) and np.isfinite(result.get("crossing_time_periods", np.nan)):
        ax.axvline(result["crossing_time_periods"], color="k", ls="--", lw=0.8,
                   label=f"crossing {result['crossing_time_periods']:.1f} T")
    v = scene["vibration"]
    ax.set_title("\n".join(textwrap.wrap(
        f"{scene['name']}: size ratio {scene['large']['size_ratio']:.3g}, Gamma "
        f"{v['gamma']:.3g}, A {v['amplitude']:.3g} d — {result['result']}", 100)), fontsize=9)
    ax.set_xlabel("time (periods)")
    ax.set_ylabel("centre of mass above the floor (d)")
    # To the end of the run (an early stop ends it before run.periods).
    ax.set_xlim(0, max(float(t.max()) if len(t) else 0.0, 1.0) * 1.02)
    ax.legend(fontsize=7, loc="best")
    fig.savefig(out, dpi=130)
    plt.close(fig)


def _slice_plane(scene: Mapping, frame) -> float:
    """The y of the vertical slice: through the tracer's centre (tracer scene), the axis
    otherwise."""
    if scene["scene"] == "tracer":
        tracer = frame["type"] == 2
        if tracer.any():
            return float(frame["y"][tracer][0])
    return 0.0


def bed_slices(scene: Mapping, before: str | Path, after: str | Path,
               out: str | Path) -> list[dict]:
    """Vertical slices (planes of constant y) before and after shaking, each through the
    tracer's centre in its frame (through the axis for a bidisperse bed): every grain the plane
    cuts, drawn as its cut circle to scale, the bed coloured by radius (with its colorbar), the
    tracer or the large family in red. Returns, per panel, the plane and the grains it cuts."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    from .readers import DumpReader
    frames = [("before shaking", DumpReader(before)[-1], 0.0),
              ("after shaking", DumpReader(after)[-1],
               float(floor_in_run_frame(scene["vibration"],
                                 scene["shake"]["steps"] * scene["shake"]["timestep"])))]
    periodic = scene["container"].get("shape") == "periodic_box"
    R = scene["container"]["half_width"] if periodic else scene["container"]["radius"]
    H = scene["container"]["height"]
    top = max(float((f["z"] + f["radius"]).max() - fl) for _, f, fl in frames)
    fig, axes = plt.subplots(1, 2, figsize=(7.6, 1.1 + 3.2 * max(1.0, top / (2 * R))),
                             constrained_layout=True, sharey=True)
    radii = np.concatenate([f["radius"][f["type"] == 1] for _, f, _ in frames])
    norm = matplotlib.colors.Normalize(radii.min() - 1e-9, radii.max() + 1e-9)
    panels = []
    for ax, (title, f, floor) in zip(axes, frames):
        y0 = _slice_plane(scene, f)
        cut = np.abs(f["y"] - y0) < f["radius"]
        panels.append({"plane_y": y0, "grains_cut": int(cut.sum()),
                       "types_cut": sorted(set(int(t) for t in f["type"][cut]))})
        patches, colours = [], []
        for x, y, z, r, t in zip(f["x"][cut], f["y"][cut], f["z"][cut], f["radius"][cut],
                                 f["type"][cut]):
            patches.append(Circle((x, z - floor), np.sqrt(max(r * r - (y - y0) ** 2, 0.0))))
            colours.append("tab:red" if t == 2 else plt.cm.viridis(norm(r)))
        ax.add_collection(PatchCollection(patches, facecolors=colours, edgecolors="k",
                                          linewidths=0.2))
        if periodic:   # the floor, and the periodic sides (no wall) dashed
            ax.plot([-R, R], [0, 0], color="0.3", lw=1.0)
            for side in (-R, R):
                ax.plot([side, side], [0, H], color="0.5", lw=0.8, ls="--")
        else:
            half = float(np.sqrt(max(R * R - y0 * y0, 0.0)))   # the wall where the plane cuts it
            ax.plot([-half, -half, half, half], [H, 0, 0, H], color="0.3", lw=1.0)
        ax.set_xlim(-R - 0.5, R + 0.5)
        ax.set_ylim(-0.5, top + 1.0)
        ax.set_aspect("equal")
        ax.set_title(f"{title}, plane y = {y0:.2f} d", fontsize=9)
        ax.set_xlabel("x (d)")
    axes[0].set_ylabel("height above the floor (d)")
    bar = fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes,
                       shrink=0.6, pad=0.02)
    bar.set_label("bed grain radius (d)")
    what = ("through the tracer (red); bed by radius" if scene["scene"] == "tracer"
            else "through the axis; large family in red, small by radius")
    fig.suptitle(f"{scene['name']}: vertical slices {what}", fontsize=9)
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return panels


def _runs_frame(table_file, trajectory_files, experiment):
    table = pd.read_csv(table_file)
    trajectories = {name: pd.read_csv(p) for name, p in zip(experiment["runs"],
                                                          trajectory_files)}
    return table, trajectories


NAMES = {"vibration.gamma": "Gamma", "vibration.amplitude": "A", "vibration.frequency": "f",
         "tracer.diameter": "tracer", "large.grain_diameter": "large d",
         "contact.friction_grain_wall": "mu wall", "contact.friction_grain_grain": "mu grains"}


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


def experiment_figure(kind: str, experiment: Mapping, table_file, trajectory_files,
                      out: str | Path) -> list[dict] | None:
    """The study's figures for one experiment: 'trajectories', 'segregation_time', 'paths'.
    For 'trajectories' and 'paths', returns each panel's limits and legend labels."""
    table, traj = _runs_frame(table_file, trajectory_files, experiment)
    gkey, xkey = experiment["group"], experiment["x"]
    groups = sorted(table[gkey].unique()) if gkey else [None]
    tracer = experiment["kind"] == "tracer"
    if kind == "segregation_time":
        measures = ([("rise_time_surface_periods", "arrived_surface", "-", "surface rule"),
                     ("rise_time_fixed_height_periods", "reached_fixed_height", "--",
                      "fixed height at rest"),
                     ("rise_time_study_rule_periods", "reached_study_rule", ":",
                      "study's rule")] if tracer else
                    [("crossing_time_periods", "crossed", "-", None)])
        fig, ax = plt.subplots(figsize=(6.0, 4.0), constrained_layout=True)
        for (gi, g), (measure, done_col, style, rule) in (
                ((gi, g), m) for gi, g in enumerate(groups) for m in measures):
            sub = table if g is None else table[table[gkey] == g]
            colour = plt.cm.tab10(gi)
            xs, means, stds = [], [], []
            for x, grp in (sub.groupby(xkey) if done_col in sub else []):
                done = grp[grp[done_col].astype(bool)]
                if len(done):
                    xs.append(x)
                    means.append(done[measure].mean())
                    stds.append(done[measure].std(ddof=1) if len(done) > 1 else 0.0)
                if len(done) < len(grp):   # censored: not within the run
                    ax.plot([x], [grp["periods_run"].max()], marker="^", mfc="none",
                            color=colour, ls="none")
            if done_col not in sub:
                continue
            name = ", ".join(x for x in (_label(gkey, g) if g is not None else None, rule) if x)
            ax.errorbar(xs, means, yerr=stds, marker="o", capsize=3, color=colour, ls=style,
                        label=name or None)
        ax.axhline(table["periods_run"].max(), color="0.6", ls=":", lw=0.8)
        ax.text(ax.get_xlim()[0], table["periods_run"].max(), " open triangles: not within the run",
                fontsize=7, va="bottom", color="0.4")
        ax.set_xlabel(_name(xkey))
        ax.set_ylabel(("rise time" if tracer else "crossing time") + " (periods)")
        ax.set_ylim(bottom=0)
        if gkey or tracer:
            ax.legend(fontsize=7)
        ax.set_title(f"{experiment['name']}", fontsize=9)
        fig.savefig(out, dpi=130)
        plt.close(fig)
        return

    fig, axes = plt.subplots(1, len(groups), figsize=(3.4 * len(groups) + 0.6, 3.8),
                             constrained_layout=True, squeeze=False)
    if xkey is None and "variant" in table:
        xkey = "variant"      # variants only (a cylinder against a periodic box): one colour each
    xvals = sorted(table[xkey].unique()) if xkey else [None]
    cmap = plt.cm.viridis
    for ax, g in zip(axes[0], groups):
        sub = table if g is None else table[table[gkey] == g]
        for _, row in sub.iterrows():
            t = traj[row["run"]]
            s = t[t["rest_sample"].astype(bool)]
            xi = xvals.index(row[xkey]) if xkey else 0
            colour = cmap(xi / max(1, len(xvals) - 1))
            label = _label(xkey, row[xkey]) if xkey else row["run"]
            first = row["run"] == sub[sub[xkey] == row[xkey]]["run"].iloc[0] if xkey else True
            if kind == "trajectories" and tracer:
                ax.plot(s["time_periods"], s["z"], color=colour, lw=1.0,
                        label=label if first else None)
                ax.set_ylabel("tracer height above the floor (d)")
                ax.set_xlabel("time (periods)")
            elif kind == "trajectories":
                ax.plot(s["time_periods"], s["separation"], color=colour, lw=1.0,
                        label=label if first else None)
                ax.axhline(0, color="0.5", lw=0.6)
                ax.set_ylabel("z_cm large - z_cm small (d)")
                ax.set_xlabel("time (periods)")
            else:   # paths: the tracer's x-z path, all outputs
                ax.plot(t["x"], t["z"], color=colour, lw=0.5, alpha=0.8,
                        label=label if first else None)
                ax.set_xlabel("x (d)")
                ax.set_ylabel("tracer height above the floor (d)")
        if kind == "paths" and experiment.get("radius"):
            # The container's wall and floor, the tracer's path inside them.
            R = float(experiment["radius"])
            top = max(float(traj[r]["z"].max()) for r in sub["run"]) + 1.0
            if experiment.get("periodic"):   # no side wall: the periodic sides dashed
                ax.plot([-R, R], [0, 0], color="0.3", lw=1.2)
                for side in (-R, R):
                    ax.plot([side, side], [0, top], color="0.5", lw=0.8, ls="--")
            else:
                ax.plot([-R, -R, R, R], [top, 0, 0, top], color="0.3", lw=1.2)
            ax.set_xlim(-R - 0.5, R + 0.5)
            ax.set_ylim(-0.5, top)
            ax.set_aspect("equal")
        ax.set_title(_label(gkey, g) if g is not None else experiment["name"], fontsize=9)
        if xkey:     # the runs named by their swept values (one run: nothing to tell apart)
            ax.legend(fontsize=8)
    fig.suptitle(f"{experiment['name']}: " + {"trajectories": "trajectories at the rest samples",
                                              "paths": "tracer paths (central channel)"}[kind],
                 fontsize=9)
    fig.savefig(out, dpi=130)
    panels = [{"xlim": ax.get_xlim(), "ylim": ax.get_ylim(),
               "labels": [t.get_text() for t in (ax.get_legend().get_texts()
                                                 if ax.get_legend() else [])]}
              for ax in axes[0]]
    plt.close(fig)
    return panels

"""The settled bed before and after shaking, cut through the container's axis."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import matplotlib
import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle

from nutshake.derive.vibration import floor_in_run_frame
from nutshake.figures.style import plt, scene_metadata
from nutshake.io.readers import DumpReader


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
    fig.savefig(out, dpi=150, metadata=scene_metadata(scene.get("scene_hash")))
    plt.close(fig)
    return panels

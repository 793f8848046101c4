"""The bed's flight and the grains it loses, per run of a results folder: the low-wall-friction
diagnosis (docs/study/low-wall-friction).

    .venv/bin/python bench/flight.py RESULTS_DIR [--config docs/study/low-wall-friction/config.yaml]
        [--out docs/study/low-wall-friction]

For every finished shake under RESULTS_DIR/results/<experiment>/runs/<run>/shake (the series,
and the snapshots where the run wrote them; a failed shake's ``series.dat.failed`` too):

* the bed's flight: the largest height of its centre of mass above its settled one, and the
  median over periods of each period's largest (d); the peak kinetic energy per unit mass;
  the highest grain centre above the floor (z_highest, where the series has it);
* grains lost: the engine's atom count against the bed's (``checks.escapes: remove``), and for
  each grain that is in one snapshot and missing from the next, its radius r (from the axis)
  and height above the floor at that last snapshot: above the rim (z > the container's height)
  or below it, and inside or outside the wall's radius;
* the energy thrown into the bed: the largest upward speed of the bed's centre of mass
  relative to the floor.

Writes OUT/flight.csv and OUT/flight.md (and prints the table), and OUT/flight.png: the
flight against grain-wall friction, a curve per engine and setting.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

from nutshake.derive.config import load_yaml  # noqa: E402
from nutshake.derive.experiments import expand  # noqa: E402
from nutshake.derive.vibration import floor_velocity, inelastic_flight, wall_height  # noqa: E402
from nutshake.io import layout
from nutshake.io.readers import DumpReader, read_series  # noqa: E402


def lost_grains(snapshots: Path, scene) -> list[dict]:
    """Each grain present in a snapshot and missing from the next: where it was then."""
    out = []
    previous = None
    height = scene["container"]["height"]
    radius = scene["container"].get("radius", np.inf)
    comoving = scene["vibration"]["frame"] == "comoving"
    dt = scene["shake"]["timestep"]
    for frame in DumpReader(snapshots):
        ids = frame["id"].astype(int)
        if previous is not None:
            gone = np.setdiff1d(previous["id"].astype(int), ids)
            if len(gone):
                floor = 0.0 if comoving else float(wall_height(scene["vibration"],
                                                                previous.step * dt))
                sel = np.isin(previous["id"].astype(int), gone)
                r = np.hypot(previous["x"][sel], previous["y"][sel])
                z = previous["z"][sel] - floor
                for rr, zz, vz in zip(r, z, previous["vz"][sel]):
                    out.append({"step": int(previous.step), "r": float(rr), "z": float(zz),
                                "vz": float(vz), "above_rim": bool(zz > height),
                                "outside_wall": bool(rr > radius)})
        previous = frame
    return out


def flight_row(run_dir: Path, scene, bed: dict) -> dict | None:
    shake = run_dir / "shake"
    # A failed shake's series, or the partial series of one stopped while its bed settled
    # after the shaking (YADE's settling is slow): the flight is in it all the same.
    series_file = next((p for p in (shake / layout.name(layout.SERIES),
                                    shake / (layout.name(layout.SERIES) + ".failed"),
                                    shake / (layout.name(layout.SERIES) + ".part")) if p.exists()), None)
    if series_file is None:
        return None
    s = read_series(series_file)
    v = scene["vibration"]
    cm = s["bed_zcm"] - s["wall_z"]
    rise = cm - bed["bed_zcm"]
    periods = np.ceil(s["time"] / v["period"] - 1e-6).astype(int)
    per_period = rise.groupby(periods).max()
    row = {"run": run_dir.name, "engine": scene["engine"],
           "frame": v["frame"], "timestep_fraction": scene["numerics"][
               "timestep_over_min_collision_time"],
           "limit_force": scene["contact"]["limit_force"],
           "friction_grain_wall": scene["contact"]["friction_grain_wall"],
           "periods": float(s["time"].iloc[-1] / v["period"]),
           "series": series_file.name,
           "flight_max": float(rise.max()), "flight_median": float(per_period.median()),
           "ke_peak": float(s["ke_per_mass"].max()),
           "inelastic_flight": inelastic_flight(v)}
    if "bed_vz" in s:
        rel = s["bed_vz"] - floor_velocity(v, s["time"].to_numpy())
        row["bed_vz_up_max"] = float(rel.max() / (v["amplitude"] * v["omega"]))
    if "z_highest" in s:
        row["highest_above_floor"] = float((s["z_highest"] - s["wall_z"]).max())
    if "n_atoms" in s:
        row["lost"] = int(scene["checks"]["atoms"] - s["n_atoms"].min())
    if "n_outside" in s:
        row["outside_max"] = int(s["n_outside"].max())
    snaps = shake / layout.name(layout.SNAPSHOTS)
    if not snaps.exists():
        snaps = shake / (layout.SNAPSHOT_RECORD + ".part")
    if snaps.exists():
        lost = lost_grains(snaps, scene)
        row.update(lost_seen=len(lost), lost_above_rim=sum(g["above_rim"] for g in lost),
                   lost_outside_wall=sum(g["outside_wall"] for g in lost),
                   lost_z_median=float(np.median([g["z"] for g in lost])) if lost else np.nan,
                   lost_r_median=float(np.median([g["r"] for g in lost])) if lost else np.nan)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--config", type=Path,
                    default=ROOT / "docs" / "study" / "low-wall-friction" / "config.yaml")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "low-wall-friction")
    args = ap.parse_args(argv)
    rows = []
    for exp in expand(load_yaml(args.config)).values():
        for run in exp.runs:
            run_dir = args.results / "results" / exp.name / layout.RUNS / run.name
            bed_file = args.results / "results" / exp.name / layout.BEDS / run.bed / layout.BED_SUMMARY
            if not bed_file.exists():
                continue
            row = flight_row(run_dir, run.scene, json.loads(bed_file.read_text()))
            if row:
                rows.append(row)
    if not rows:
        print("no shaken runs found", file=sys.stderr)
        return 1
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out / "flight.csv", index=False, float_format="%.4g")
    cols = [c for c in ("run", "periods", "flight_max", "flight_median", "ke_peak",
                        "bed_vz_up_max", "highest_above_floor", "lost", "lost_seen",
                        "lost_above_rim", "lost_outside_wall", "lost_z_median",
                        "lost_r_median") if c in table]
    text = table[cols].to_markdown(index=False, floatfmt=".3g") if hasattr(
        table, "to_markdown") else table[cols].to_string(index=False)
    (args.out / "flight.md").write_text(text + "\n")
    print(text)
    figure(table, args.out / "flight.png")
    return 0


def figure(table: pd.DataFrame, out: Path) -> None:
    """The flight against grain-wall friction, a curve per engine and setting: the largest
    flight of the run, and the median of each period's largest."""
    from nutshake.figures.style import plt
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8), constrained_layout=True, sharey=True)
    setting = table["run"].str.replace(r"_mu_gw[0-9.]+$", "", regex=True)
    for ax, column, title in ((axes[0], "flight_max", "largest over the run"),
                              (axes[1], "flight_median", "median of each period's largest")):
        for name, g in table.groupby(setting):
            g = g.sort_values("friction_grain_wall")
            label = name + (" (6 periods)" if name == "yade" else "")
            ax.plot(g["friction_grain_wall"], g[column], "o-", label=label)
        ax.axhline(table["inelastic_flight"].iloc[0], color="0.4", ls=":", lw=1,
                   label="perfectly inelastic bed")
        ax.set_xlabel("grain-wall friction")
        ax.set_title(title, fontsize=9)
    axes[0].set_ylabel("bed's centre of mass above rest (d)")
    axes[1].legend(fontsize=7, loc="upper right")
    fig.suptitle("Flight of the full-size bed at Γ = 3, A = 2 d (one seed, 10 periods)",
                 fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())

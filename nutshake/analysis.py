"""Analysis of a settled bed and of a tracer series.

Heights are measured from the container's floor, whatever the engine's frame: the floor moves
with the wall, so every height in a tracer table is ``z - wall_z``.

Bed surface
    Settled bed (a snapshot): the cross-section is cut into square cells of two mean diameters;
    the surface height is the mean over the cells of the highest grain top in the cell.
    Shaken bed (the series): the engine writes the bed's centre of mass z_cm at every output;
    the surface is taken as h(t) = h_rest + 2 (z_cm(t) - z_cm,rest), the settled surface moved by
    the dilation of a uniform column.

Rise time
    The series is sampled once a period, at a fixed phase of the cycle, so that the flight phase
    cannot fake an arrival: of the output phases of a period, the one at which the bed is most
    compact (the lowest median surface height over the run, i.e. the bed resting on the floor)
    is chosen; the table marks those rows ``phase_sample`` and the rise table gives the phase. The tracer is at the surface when its top is within ``surface_tolerance`` of the
    surface. The rise time is the first sampled time at which it is; the tracer stays when it is
    at the surface in at least ``stay_fraction`` of the remaining samples. A tracer that never
    arrives is reported as "not within N periods", never as a number.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import pandas as pd

from .readers import Frame


def solid_fraction(centres: np.ndarray, radii: np.ndarray, core_radius: float, zlo: float,
                   zhi: float, spacing: float = 0.1, exclude=None) -> float:
    """Fraction of a cylinder r < core_radius, zlo < z < zhi inside the spheres, on a grid of
    points ``spacing`` apart (NaN when the core is empty). ``exclude`` = (centre, radius) of a
    sphere whose volume is left out of the core (the tracer: not part of the bed's packing)."""
    if core_radius <= 0 or zhi <= zlo:
        return float("nan")
    axis = np.arange(-core_radius, core_radius + 1e-12, spacing)
    gx, gy = np.meshgrid(axis, axis)
    inside = np.hypot(gx, gy) < core_radius
    gx, gy = gx[inside], gy[inside]
    hits = total = 0
    for zc in np.arange(zlo + 0.5 * spacing, zhi, spacing):
        keep = np.ones(gx.size, dtype=bool)
        if exclude is not None:
            (ex, ey, ez), er = exclude
            if abs(zc - ez) < er:
                keep = (gx - ex) ** 2 + (gy - ey) ** 2 >= er ** 2 - (zc - ez) ** 2
        near = np.abs(centres[:, 2] - zc) < radii
        if not near.any():
            total += int(keep.sum())
            continue
        c, rr = centres[near], radii[near]
        # Radius of each sphere's cut by the plane z = zc.
        cut2 = rr ** 2 - (c[:, 2] - zc) ** 2
        covered = np.zeros(gx.size, dtype=bool)
        for start in range(0, len(c), 512):
            sl = slice(start, start + 512)
            d2 = (gx[:, None] - c[sl, 0]) ** 2 + (gy[:, None] - c[sl, 1]) ** 2
            covered |= (d2 < cut2[sl]).any(axis=1)
        hits += int((covered & keep).sum())
        total += int(keep.sum())
    return hits / total if total else float("nan")


def bed_summary(frame: Frame, scene: Mapping) -> dict:
    """Settled-bed figures from a snapshot: counts, heights, packing fractions, size stats."""
    bed_type, tracer_type = scene["types"]["bed"], scene["types"]["tracer"]
    radius_c = scene["container"]["radius"]
    types, r = frame["type"], frame["radius"]
    x, y, z = frame["x"], frame["y"], frame["z"]
    bed = types == bed_type
    rr = np.hypot(x, y)
    volume = 4.0 / 3.0 * math.pi * r ** 3

    # Surface: mean of the highest grain top over 2 d x 2 d cells of the cross-section.
    grains = bed if scene["scene"] == "tracer" else np.ones_like(bed)
    cell = 2.0 * scene["bed"]["mean_diameter"]
    ix = np.floor((x[grains] + radius_c) / cell).astype(int)
    iy = np.floor((y[grains] + radius_c) / cell).astype(int)
    tops = z[grains] + r[grains]
    cells: dict[tuple[int, int], float] = {}
    for a, b, t in zip(ix, iy, tops):
        cells[(a, b)] = max(cells.get((a, b), -np.inf), t)
    # Only cells whose centre is well inside the cylinder (full columns of grains).
    inner = [v for (a, b), v in cells.items()
             if math.hypot((a + 0.5) * cell - radius_c, (b + 0.5) * cell - radius_c)
             < radius_c - cell]
    height = float(np.mean(inner if inner else list(cells.values())))

    area = math.pi * radius_c ** 2
    solid = float(volume.sum())
    phi_global = solid / (area * height)
    # Bulk: the solid fraction of a core away from the wall, the floor and the surface, by
    # testing a regular grid of points against every sphere.
    # (NaN when the core is thinner than two of the largest grains: too few grains to tell.)
    # The lone tracer does not set the margin; the large family of a bidisperse bed does.
    r_family = float((r[bed] if scene["scene"] == "tracer" else r).max())
    margin = max(1.5 * scene["bed"]["mean_diameter"], 2.0 * r_family)
    tracer_sel = types == tracer_type
    if scene["scene"] == "tracer" and tracer_sel.any():
        i = int(np.flatnonzero(tracer_sel)[0])
        solid_sel, exclude = ~tracer_sel, ((x[i], y[i], z[i]), r[i])
    else:
        solid_sel, exclude = np.ones_like(tracer_sel), None
    phi_bulk = (solid_fraction(np.stack([x, y, z], axis=1)[solid_sel], r[solid_sel],
                               radius_c - margin, margin, height - margin, exclude=exclude)
                if min(radius_c - margin, 0.5 * (height - 2 * margin)) >= 2.0 * r_family
                else float("nan"))
    tracer = types == tracer_type
    out = {
        "step": frame.step,
        "n_atoms": int(len(types)),
        "n_bed": int(bed.sum()),
        "n_large": int(tracer.sum()),
        "bed_height": height,
        "packing_fraction": phi_global,
        "packing_fraction_bulk": phi_bulk,
        "bed_zcm": float(np.average(z[bed], weights=volume[bed])),
        "radius_mean": float(r[bed].mean()),
        "radius_std": float(r[bed].std()),
        "radius_min": float(r[bed].min()),
        "radius_max": float(r[bed].max()),
        "max_radial_extent": float((rr + r).max()),
        "min_bottom": float((z - r).min()),
        "max_top": float((z + r).max()),
        "speed_max": float(np.sqrt(frame["vx"] ** 2 + frame["vy"] ** 2 + frame["vz"] ** 2).max())
        if "vx" in frame.columns else float("nan"),
    }
    if scene["scene"] == "tracer" and tracer.any():
        i = np.flatnonzero(tracer)[0]
        out.update(tracer_x=float(x[i]), tracer_y=float(y[i]), tracer_z=float(z[i]))
    elif tracer.any():
        out.update(large_zcm=float(np.average(z[tracer], weights=volume[tracer])))
    return out


def tracer_table(series: pd.DataFrame, scene: Mapping, bed: Mapping) -> pd.DataFrame:
    """The tracer series in the study's units, heights from the floor, with the surface."""
    period = scene["vibration"]["period"]
    d = scene["bed"]["mean_diameter"]
    g = scene["units"]["g"]
    r_t = scene["tracer"]["radius"]
    tol = scene["analysis"]["surface_tolerance"]
    t = series["time"].to_numpy()
    floor = series["wall_z"].to_numpy()
    zcm = series["bed_zcm"].to_numpy() - floor
    surface = bed["bed_height"] + 2.0 * (zcm - bed["bed_zcm"])
    z = series["z"].to_numpy() - floor
    cycles = t / period
    phase_sample, sample_phase = _compact_phase_samples(surface, cycles,
                                                        scene["shake"]["outputs_per_period"])
    table = pd.DataFrame({
        "time": t,
        "time_periods": cycles,
        "time_reduced": t * math.sqrt(g / d),
        "x": series["x"], "y": series["y"], "z": z,
        "vx": series["vx"], "vy": series["vy"], "vz": series["vz"],
        "wall_z": floor,
        "bed_zcm": zcm,
        "surface_height": surface,
        "tracer_top": z + r_t,
        "at_surface": (z + r_t) >= surface - tol,
        "phase_sample": phase_sample,
        "sample_phase": sample_phase,
    })
    return table


def _periods_run(table: pd.DataFrame, scene: Mapping):
    """Periods shaken: all of them, or fewer when the run stopped early."""
    if len(table) == 0:
        return scene["shake"]["periods"]
    done = float(table["time_periods"].iloc[-1])
    whole = round(done)
    return whole if abs(done - whole) < 1e-6 else round(done, 3)


def _run_row(table: pd.DataFrame, scene: Mapping, size: dict) -> tuple[dict, pd.DataFrame]:
    """The fields every segregation row starts with, and the compact-phase samples."""
    samples = table[table["phase_sample"]].reset_index(drop=True)
    v = scene["vibration"]
    row = {"run": scene["name"], **size, "gamma": v["gamma"], "amplitude": v["amplitude"],
           "frequency": v["frequency"], "periods_run": _periods_run(table, scene),
           "samples": int(len(samples)),
           "sample_phase": float(table["sample_phase"].iloc[0]) if len(table) else float("nan")}
    return row, samples


def rise_time(table: pd.DataFrame, scene: Mapping) -> dict:
    """First arrival of the tracer at the surface, from the once-a-period samples."""
    period = scene["vibration"]["period"]
    stay_fraction = scene["analysis"]["stay_fraction"]
    row, samples = _run_row(table, scene, {"tracer_diameter": scene["tracer"]["diameter"]})
    periods_run = row["periods_run"]
    row.update({
        "start_height": float(samples["z"].iloc[0]) if len(samples) else float("nan"),
        "final_height": float(samples["z"].iloc[-1]) if len(samples) else float("nan"),
        "final_surface": float(samples["surface_height"].iloc[-1]) if len(samples)
        else float("nan"),
    })
    hits = np.flatnonzero(samples["at_surface"].to_numpy())
    if len(hits) == 0:
        row.update(arrived=False, rise_time_periods=float("nan"), rise_time=float("nan"),
                   stays=False, fraction_at_surface_after=float("nan"),
                   result=f"not within {periods_run} periods")
        return row
    first = hits[0]
    after = samples["at_surface"].to_numpy()[first:]
    frac = float(after.mean())
    tp = float(samples["time_periods"].iloc[first])
    row.update(arrived=True, rise_time_periods=tp, rise_time=tp * period,
               stays=bool(frac >= stay_fraction), fraction_at_surface_after=frac,
               result=f"rose in {tp:.0f} periods" + ("" if frac >= stay_fraction
                                                      else " (does not stay)"))
    return row


def _compact_phase_samples(surface: np.ndarray, cycles: np.ndarray, per: int):
    slot = np.round(cycles * per).astype(int) % per
    medians = [np.median(surface[slot == k]) if np.any(slot == k) else np.inf for k in range(per)]
    compact = int(np.argmin(medians))
    return slot == compact, compact / per


def family_table(series: pd.DataFrame, scene: Mapping, bed: Mapping) -> pd.DataFrame:
    """Centres of mass of the two families of a bidisperse bed, heights from the floor."""
    period = scene["vibration"]["period"]
    d = scene["bed"]["mean_diameter"]
    g = scene["units"]["g"]
    t = series["time"].to_numpy()
    floor = series["wall_z"].to_numpy()
    small = series["bed_zcm"].to_numpy() - floor
    large = series["large_zcm"].to_numpy() - floor
    cycles = t / period
    # The bed's dilation, seen in the mean height of all the grains, picks the compact phase.
    total = small + large
    sample, phase = _compact_phase_samples(total, cycles, scene["shake"]["outputs_per_period"])
    return pd.DataFrame({
        "time": t, "time_periods": cycles, "time_reduced": t * math.sqrt(g / d),
        "wall_z": floor, "small_zcm": small, "large_zcm": large,
        "separation": large - small, "separation_rel": (large - small) / bed["bed_height"],
        "phase_sample": sample, "sample_phase": phase,
    })


def crossing(table: pd.DataFrame, scene: Mapping, bed: Mapping) -> dict:
    """When the large family's centre of mass first rises above the small one's (at the
    compact phase), and the separation at the end (mean over the last tenth of the run, as a
    fraction of the settled bed height; > 0 means inverted)."""
    row, samples = _run_row(table, scene, {"large_diameter": scene["large"]["mean_diameter"],
                                           "size_ratio": scene["large"]["size_ratio"]})
    periods_run = row["periods_run"]
    tail = samples.iloc[-max(1, len(samples) // 10):]
    row.update({
        "initial_separation": float(samples["separation"].iloc[0]) if len(samples)
        else float("nan"),
        "final_separation": float(tail["separation"].mean()) if len(samples) else float("nan"),
        "final_separation_rel": float(tail["separation_rel"].mean()) if len(samples)
        else float("nan"),
    })
    above = np.flatnonzero(samples["separation"].to_numpy() > 0)
    row["inverted"] = bool(row["final_separation"] > 0)
    if len(above) == 0:
        row.update(crossed=False, crossing_time_periods=float("nan"),
                   crossing_time=float("nan"), result=f"not within {periods_run} periods")
    else:
        tp = float(samples["time_periods"].iloc[above[0]])
        row.update(crossed=True, crossing_time_periods=tp,
                   crossing_time=tp * scene["vibration"]["period"],
                   result=f"crossed in {tp:.0f} periods" + ("" if row["inverted"]
                                                            else " (not inverted at the end)"))
    return row

"""Analysis of a settled bed and of a shaken run's series.

Heights are measured from the container's floor, whatever the engine's frame: the floor moves
with the wall, so every height in a tracer table is ``z - wall_z``.

Settled bed (a snapshot)
    ``bed_height``: the mean over square cells of two mean diameters of the highest grain top
    in the cell (the packing fractions are taken under it). ``surface_height``: the free
    surface by the rule used during shaking (nutshake.measure.sampling: where the horizontally
    averaged solid fraction falls to half its bulk value), with that bulk value
    (``solid_fraction_reference``). The half-fraction surface lies about half a grain under
    the highest tops.

Shaken run
    Rest samples, free surface and both rise-time definitions come from
    :mod:`nutshake.measure.sampling`, the functions the early stop calls too:

    * ``rise_time_surface``: the first rest sample at which the tracer's top is within
      ``analysis.surface_tolerance`` of the free surface measured from the grains;
    * ``rise_time_fixed_height``: the first rest sample at which the tracer's centre is at
      least ``analysis.rise_height`` above the floor (the physical fixed-height rule);
    * ``rise_time_study_rule``: the reference study's own rule as it ran it, "centre at 20 d in
      the lab frame, any phase": the tracer's centre in the study's lab frame (heights from the
      floor's starting position, which moves with the container: YADE's ``pos[2]``), read every
      T/8 from the start of shaking whatever the phase, against ``rise_height``. A tracer
      thrown up with a bed in flight counts, so this is not the time at which the tracer rests
      at the surface.

    At a rest sample a tracer in flight above the resting bed is *unknown*
    (:func:`nutshake.measure.sampling.tracer_known`): it counts for neither the surface nor the
    fixed-height rule, nor for the stay fraction.

    The first has a size bias: the top of a tracer of diameter D is D/2 above its centre, so
    a larger tracer's centre has less to climb (D/2 - d/2 less than a grain of the bed's). The
    second has the opposite one at the surface: a large tracer floating at the surface has its
    centre lower, relative to the surface, than a small one. A tracer that never arrives is
    reported as "not within N periods", never as a number.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np
import pandas as pd

from nutshake.io import readers
from nutshake.measure import after_arrival, sampling
from nutshake.derive.grains import cross_section
from nutshake.io.readers import Frame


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


def _cell_top_height(x, y, tops, cell: float, radius_c: float, periodic: bool) -> float:
    """The bed's height: the mean of the highest grain top over ``cell`` x ``cell`` cells of
    the cross-section, of the cells whose centre is well inside the cylinder (full columns of
    grains; every cell of a periodic box)."""
    ix = np.floor((x + radius_c) / cell).astype(int)
    iy = np.floor((y + radius_c) / cell).astype(int)
    cells: dict[tuple[int, int], float] = {}
    for a, b, t in zip(ix, iy, tops):
        cells[(a, b)] = max(cells.get((a, b), -np.inf), t)
    inner = [v for (a, b), v in cells.items()
             if periodic or math.hypot((a + 0.5) * cell - radius_c, (b + 0.5) * cell - radius_c)
             < radius_c - cell]
    return float(np.mean(inner if inner else list(cells.values())))


def bed_summary(frame: Frame, scene: Mapping) -> dict:
    """Settled-bed figures from a snapshot: counts, heights, packing fractions, size stats."""
    bed_type, tracer_type = scene["types"]["bed"], scene["types"]["large"]
    periodic = scene["container"].get("shape") == "periodic_box"
    # The cylinder's radius; in a periodic box, half its side (the inscribed circle bounds
    # the bulk's core; every cell of the cross-section is a full column of grains).
    radius_c = scene["container"]["half_width" if periodic else "radius"]
    types, r = frame["type"], frame["radius"]
    x, y, z = frame["x"], frame["y"], frame["z"]
    bed = types == bed_type
    rr = np.hypot(x, y)
    volume = 4.0 / 3.0 * math.pi * r ** 3

    grains = bed if scene["scene"] == "tracer" else np.ones_like(bed)
    height = _cell_top_height(x[grains], y[grains], z[grains] + r[grains],
                              2.0 * scene["bed"]["mean_diameter"], radius_c, periodic)

    area = cross_section(scene["container"])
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
    # The free surface by the rule used during shaking, and its bulk solid fraction.
    grain_sel = bed if scene["scene"] == "tracer" else np.ones_like(bed)
    ex = None
    if scene["scene"] == "tracer" and tracer.any():
        i = int(np.flatnonzero(tracer)[0])
        ex = (float(z[i]), float(r[i]))
    ref = sampling.settled_reference(z[grain_sel], r[grain_sel], area, height, exclude=ex)
    out = {
        "step": frame.step,
        "n_atoms": int(len(types)),
        "n_bed": int(bed.sum()),
        "n_large": int(tracer.sum()),
        "bed_height": height,
        "surface_height": ref["surface_height"],
        "solid_fraction_reference": ref["solid_fraction_reference"],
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


def _sample_columns(n: int, samples: Mapping, columns: Mapping[str, object]) -> dict:
    """Per-output columns that hold a value at the rest samples only (NaN or False elsewhere)."""
    out = {"rest_sample": np.zeros(n, bool)}
    out["rest_sample"][samples["index"]] = True
    for name, fill in columns.items():
        col = np.full(n, fill, dtype=type(fill) if isinstance(fill, bool) else float)
        col[samples["index"]] = samples[name]
        out[name] = col
    return out


def tracer_table(series: pd.DataFrame, scene: Mapping, bed: Mapping,
                 surfaces: Mapping[int, float]) -> pd.DataFrame:
    """The tracer series in the study's units, heights from the floor, with the rest samples
    and the free surface measured there (``surfaces``: output step -> surface height, from
    :func:`nutshake.measure.sampling.record_surfaces`)."""
    period = scene["vibration"]["period"]
    d = scene["bed"]["mean_diameter"]
    g = scene["units"]["g"]
    samples = sampling.tracer_samples(series, surfaces, scene, bed)
    t = series["time"].to_numpy()
    floor = series["wall_z"].to_numpy()
    z = series["z"].to_numpy() - floor
    rel, _ = sampling.bed_relative_vz(series, scene)
    table = pd.DataFrame({
        "time": t,
        "time_periods": t / period,
        "time_reduced": t * math.sqrt(g / d),
        "x": series["x"], "y": series["y"], "z": z, "z_lab": series["z"],
        "vx": series["vx"], "vy": series["vy"], "vz": series["vz"],
        "wall_z": floor,
        "bed_zcm": series["bed_zcm"] - floor,
        "bed_vz_relative": rel if rel is not None else np.nan,
        "z_lowest": series["z_lowest"] - floor if "z_lowest" in series else np.nan,
        "z_highest": series["z_highest"] - floor if "z_highest" in series else np.nan,
        "tracer_top": z + scene["tracer"]["radius"],
        **_sample_columns(len(t), samples, {"surface_height": np.nan, "known": False,
                                            "at_surface": False, "above_rise_height": False}),
    })
    # A rest sample at which the tracer flies above the resting bed: its place is unknown.
    table["tracer_in_flight"] = table["rest_sample"] & ~table.pop("known").astype(bool)
    return table


def rest_surfaces(record_file, series: pd.DataFrame, scene: Mapping, bed: Mapping) -> dict:
    """The free surface at the rest samples of a run, from its upper-layer record."""
    steps = set(int(s) for s in sampling.tracer_samples(series, {}, scene, bed)["step"])
    frames = (f for _, f in readers.DumpReader(record_file).frames_from(0))
    return sampling.record_surfaces(frames, series, scene, bed, only_steps=steps)


def _periods_run(table: pd.DataFrame, scene: Mapping):
    """Periods shaken: all of them, or fewer when the run stopped early."""
    if len(table) == 0:
        return scene["shake"]["periods"]
    done = float(table["time_periods"].iloc[-1])
    whole = round(done)
    return whole if abs(done - whole) < 1e-6 else round(done, 3)


def _run_row(table: pd.DataFrame, scene: Mapping, size: dict) -> tuple[dict, pd.DataFrame]:
    """The fields every segregation row starts with, and the rest samples at which the answer
    is known (a tracer in flight above the resting bed left out)."""
    rest = table["rest_sample"].astype(bool)
    flying = (table["tracer_in_flight"].astype(bool) if "tracer_in_flight" in table
              else pd.Series(False, index=table.index))
    samples = table[rest & ~flying].reset_index(drop=True)
    v = scene["vibration"]
    periods_run = _periods_run(table, scene)
    row = {"run": scene["name"], **size, "gamma": v["gamma"], "amplitude": v["amplitude"],
           "frequency": v["frequency"], "periods_run": periods_run,
           "rest_samples": int(rest.sum()),
           "rest_fraction": float(rest.sum() / max(1, math.ceil(periods_run - 1e-6))),
           "rest_samples_in_flight": int((rest & flying).sum())}
    return row, samples


def _stalled(samples: pd.DataFrame, scene: Mapping, periods_run: float) -> str | None:
    """Why a run that stopped before its last period without arriving was stopped: the stall
    test of the early stop (nutshake.measure.sampling.stall), recomputed on the same rest samples.
    """
    if periods_run >= scene["shake"]["periods"] - 1e-6 or not len(samples):
        return None
    verdict = sampling.stall_of_samples(samples, scene, {"surface_height": float("nan")},
                                        math.ceil(periods_run - 1e-6))
    if not verdict or not verdict["stalled"]:
        return None
    what = "d" if scene["scene"] == "tracer" else "d of separation"
    return (f"stalled: {verdict['rate']:+.3f} {what} a period over the last "
            f"{verdict['window']}, {verdict['left']:.1f} d to go in "
            f"{scene['shake']['periods'] - periods_run:g} periods")


def _first(samples: pd.DataFrame, flag: str) -> float:
    hits = np.flatnonzero(samples[flag].to_numpy().astype(bool))
    return float(samples["time_periods"].iloc[hits[0]]) if len(hits) else float("nan")


def rise_time(table: pd.DataFrame, scene: Mapping) -> dict:
    """First arrival of the tracer, by both definitions, from the rest samples."""
    period = scene["vibration"]["period"]
    stay_fraction = scene["analysis"]["stay_fraction"]
    rise_height = scene["analysis"].get("rise_height")
    row, samples = _run_row(table, scene, {"tracer_diameter": scene["tracer"]["diameter"]})
    periods_run = row["periods_run"]
    last = samples.iloc[-1] if len(samples) else None
    row.update({
        "start_height": float(samples["z"].iloc[0]) if len(samples) else float("nan"),
        "final_height": float(last["z"]) if last is not None else float("nan"),
        "final_surface": float(last["surface_height"]) if last is not None else float("nan"),
        "rise_height": float(rise_height) if rise_height is not None else float("nan"),
    })
    # Definition 1: the tracer's top within the tolerance of the measured free surface.
    tp = _first(samples, "at_surface")
    stalled = _stalled(samples, scene, periods_run) if np.isnan(tp) else None
    row["stalled"] = stalled is not None
    if np.isnan(tp):
        row.update(arrived_surface=False, rise_time_surface_periods=float("nan"),
                   rise_time_surface=float("nan"), stays=False,
                   fraction_at_surface_after=float("nan"),
                   result_surface=f"not within {periods_run} periods"
                   + (f" ({stalled})" if stalled else ""))
    else:
        after = samples["at_surface"].to_numpy().astype(bool)[
            samples["time_periods"].to_numpy() >= tp]
        frac = float(after.mean())
        row.update(arrived_surface=True, rise_time_surface_periods=tp,
                   rise_time_surface=tp * period, stays=bool(frac >= stay_fraction),
                   fraction_at_surface_after=frac,
                   result_surface=f"at the surface at {tp:.1f} periods"
                   + ("" if frac >= stay_fraction else " (does not stay)"))
    # The rest-sample fixed-height rule: the tracer's centre (known) at the fixed height.
    th = _first(samples, "above_rise_height") if rise_height is not None else float("nan")
    row.update(reached_fixed_height=bool(not np.isnan(th)),
               rise_time_fixed_height_periods=th, rise_time_fixed_height=th * period,
               result_fixed_height=(f"centre at {rise_height:g} d at rest at {th:.1f} periods"
                                    if not np.isnan(th) else
                                    ("no fixed height" if rise_height is None else
                                     f"centre not at {rise_height:g} d at rest within "
                                     f"{periods_run} periods")))
    # The study's rule as it ran it: the centre in the lab frame, every T/8, any phase.
    ts = study_rule_time(table, rise_height) if rise_height is not None else float("nan")
    row.update(reached_study_rule=bool(not np.isnan(ts)),
               rise_time_study_rule_periods=ts, rise_time_study_rule=ts * period,
               result_study_rule=(f"centre at {rise_height:g} d in the lab frame, any phase "
                                  f"(the study's rule) at {ts:.2f} periods"
                                  if not np.isnan(ts) else
                                  ("no fixed height" if rise_height is None else
                                   f"centre not at {rise_height:g} d in the lab frame within "
                                   f"{periods_run} periods (the study's rule)")))
    row["result"] = (f"{row['result_surface']}; {row['result_fixed_height']}; "
                     f"{row['result_study_rule']}")
    ana = scene["analysis"]
    row.update(after_arrival.tracer_after(
        samples["time_periods"].to_numpy(float),
        (samples["surface_height"] - samples["tracer_top"]).to_numpy(float),
        samples["at_surface"].to_numpy(bool), arrival=tp,
        window=ana.get("after_arrival_periods"), sink_depth=ana["sink_depth"],
        last_period=float(periods_run)))
    return row


STUDY_READS_PER_PERIOD = 8
"""The reference study saved the tracer's position every T/8 from the start of shaking."""


def study_rule_time(table: pd.DataFrame, rise_height: float) -> float:
    """The reference study's rule as it ran it: the first output at a multiple of T/8 from the
    start of shaking (whatever the phase) at which the tracer's centre, in the lab frame
    (``z_lab``: heights from the floor's starting position), is at least ``rise_height``; in
    periods, NaN if never. Outputs between the study's reads are skipped; a cadence coarser
    than T/8 reads what there is."""
    cycles = table["time_periods"].to_numpy(float)
    eighths = cycles * STUDY_READS_PER_PERIOD
    on_read = np.abs(eighths - np.rint(eighths)) < 1e-6
    z_lab = table["z_lab"].to_numpy(float) if "z_lab" in table else (
        table["z"].to_numpy(float) + table["wall_z"].to_numpy(float))
    hits = np.flatnonzero(on_read & (z_lab >= rise_height))
    return float(cycles[hits[0]]) if len(hits) else float("nan")


def family_table(series: pd.DataFrame, scene: Mapping, bed: Mapping) -> pd.DataFrame:
    """Centres of mass of the two families of a bidisperse bed, heights from the floor, with
    the rest samples (nutshake.measure.sampling)."""
    period = scene["vibration"]["period"]
    d = scene["bed"]["mean_diameter"]
    g = scene["units"]["g"]
    samples = sampling.family_samples(series, scene, bed)
    t = series["time"].to_numpy()
    floor = series["wall_z"].to_numpy()
    small = series["bed_zcm"].to_numpy() - floor
    large = series["large_zcm"].to_numpy() - floor
    return pd.DataFrame({
        "time": t, "time_periods": t / period, "time_reduced": t * math.sqrt(g / d),
        "wall_z": floor, "small_zcm": small, "large_zcm": large,
        "separation": large - small, "separation_rel": (large - small) / bed["bed_height"],
        **_sample_columns(len(t), samples, {}),
    })


def crossing(table: pd.DataFrame, scene: Mapping, bed: Mapping) -> dict:
    """When the large family's centre of mass first rises above the small one's (at the rest
    samples), and the separation at the end (mean over the last tenth of the run, as a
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
    stalled = _stalled(samples, scene, periods_run) if len(above) == 0 else None
    row["stalled"] = stalled is not None
    if len(above) == 0:
        row.update(crossed=False, crossing_time_periods=float("nan"),
                   crossing_time=float("nan"), result=f"not within {periods_run} periods"
                   + (f" ({stalled})" if stalled else ""))
    else:
        tp = float(samples["time_periods"].iloc[above[0]])
        row.update(crossed=True, crossing_time_periods=tp,
                   crossing_time=tp * scene["vibration"]["period"],
                   result=f"crossed in {tp:.0f} periods" + ("" if row["inverted"]
                                                            else " (not inverted at the end)"))
    ana = scene["analysis"]
    row.update(after_arrival.plateau(
        samples["time_periods"].to_numpy(float), samples["separation"].to_numpy(float),
        crossing=row["crossing_time_periods"], plateau_periods=ana["plateau_periods"],
        tolerance=ana["plateau_tolerance"]))
    return row

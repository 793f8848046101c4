"""The post stage: a finished shake's series read into the trajectory table (heights from the
floor, rest samples), its one-row segregation result (the tracer's three rise times, or the
families' crossing), the bed's state and its flight period by period. It reads what the
engine wrote and writes tables; it runs nothing."""
from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Mapping

import pandas as pd

from nutshake.io import layout, readers
from nutshake.io.files import atomic_path
from nutshake.measure import analysis, sampling, state
from nutshake.measure.early_stop import hand_stop
from nutshake.measure.health import escape_stop, flight_report, flight_words

log = logging.getLogger(__name__)


def post(scene: Mapping, series_file: str | Path, bed_file: str | Path,
         table_out: str | Path, result_out: str | Path,
         final_dump: str | Path | None = None, surface_file: str | Path | None = None,
         flights_out: str | Path | None = None) -> dict:
    """The trajectory table (heights from the floor) and the one-row segregation result: the
    tracer's rise times (both definitions, from the rest samples and the free surface of the
    upper-layer record ``surface_file``), or the families' crossing time and final separation,
    with the bed's state (:mod:`nutshake.measure.state`; its per-period flights in
    ``flights_out``)."""
    series = readers.read_series(series_file)
    bed = json.loads(Path(bed_file).read_text())
    if scene["scene"] == "tracer":
        if surface_file is None:
            surface_file = Path(series_file).with_name(Path(layout.SURFACE).name)
        surfaces = analysis.rest_surfaces(surface_file, series, scene, bed)
        table = analysis.tracer_table(series, scene, bed, surfaces)
        result = analysis.rise_time(table, scene)
    else:
        table = analysis.family_table(series, scene, bed)
        result = analysis.crossing(table, scene, bed)
    if "n_outside" in series:
        result["escaped_grains"] = int(sampling.escaped_grains(series, scene).max()) \
            if len(series) else 0
    flights, bed_state = state.of_run(series, scene, bed)
    result.update(bed_state)
    flight = flight_report(series, scene, bed)
    result.update(flight)
    if flight_words(flight, scene):
        result["result"] += "; " + flight_words(flight, scene)
    hand = hand_stop(Path(series_file).parent)
    result["stopped_by_hand"] = bool(
        hand is not None and result["periods_run"] < scene["shake"]["periods"] - 1e-6)
    if result["stopped_by_hand"]:
        result["result"] += f"; stopped by hand at {result['periods_run']:g} periods ({hand})"
    lost = escape_stop(series, scene)
    result["escape_stop"] = lost is not None
    if lost:
        result["result"] += (f"; stopped: {lost['grains']} grains left the container, more "
                             f"than checks.max_escapes ({scene['checks']['max_escapes']}), "
                             f"from {lost['period']:.1f} periods on")
    result["scene_hash"] = scene.get("scene_hash")
    result.update(bed_height_before=bed["bed_height"],
                  packing_fraction_before=bed["packing_fraction"],
                  packing_fraction_bulk_before=bed["packing_fraction_bulk"])
    if final_dump is not None:
        after = analysis.bed_summary(readers.DumpReader(final_dump)[-1], scene)
        result.update(bed_height_after=after["bed_height"],
                      packing_fraction_after=after["packing_fraction"],
                      packing_fraction_bulk_after=after["packing_fraction_bulk"])
    # Every table knows the scene it came from: the hash in a column of each.
    table = table.assign(scene_hash=result["scene_hash"])
    outputs = [(table, table_out), (pd.DataFrame([result]), result_out)]
    if flights_out is not None:
        outputs.append((flights.assign(scene_hash=result["scene_hash"]), flights_out))
    for df, out in outputs:
        with atomic_path(out) as tmp:
            df.to_csv(tmp, index=False, float_format="%.6g")
    log.info("segregation: %s", result["result"])
    return result

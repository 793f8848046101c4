"""Rest samples of full-size runs that wrote the bed's velocity: at the run's own cadence and at
half of it (every other output of the same run: the cadence does not change the dynamics), with
the rules' answers, for docs/study/rest-samples.

    .venv/bin/python bench/rest_cadence.py RUN_DIR [RUN_DIR ...] [--out docs/study/rest-samples]

RUN_DIR is a run's folder of a pipeline results tree (``.../runs/<run>``, with ``shake/``,
``scene.json`` and ``post/``; the settled bed's figures are those its early stop was given,
``shake/early_stop.plan.json``). Prints and writes ``OUT/cadence.md`` and
``OUT/cadence.csv``; copies each run's series and trajectory (not its record) to
``OUT/<run>/``.
"""
from __future__ import annotations

import argparse
import collections
import json
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

from nutshake.io import layout
from nutshake.io.files import copy_study_file  # noqa: E402
from nutshake.io.readers import read_series  # noqa: E402
from nutshake.measure import analysis, sampling  # noqa: E402


def analyse(series: pd.DataFrame, scene, bed, record: Path) -> dict:
    surfaces = analysis.rest_surfaces(record, series, scene, bed)
    table = analysis.tracer_table(series, scene, bed, surfaces)
    row = analysis.rise_time(table, scene)
    rest = sampling._rest(series, scene, "bed_zcm", bed["bed_zcm"],
                          scene["bed"]["max_diameter"] / 2.0)
    why = collections.Counter(rest["reason"])
    v = scene["vibration"]
    rel = table.loc[table["rest_sample"], "bed_vz_relative"].to_numpy() / (
        v["amplitude"] * v["omega"])
    return {"periods": len(rest["periods"]), "rest": why["rest"],
            "moving": why["moving relative to the floor"],
            "off_floor": why["no grain on the floor"], "dilated": why["dilated"],
            "in_flight": row["rest_samples_in_flight"], "rest_fraction": row["rest_fraction"],
            "bed_vz_at_rest_p90": float(np.percentile(np.abs(rel), 90)) if len(rel) else np.nan,
            "surface": row["rise_time_surface_periods"],
            "fixed_height_at_rest": row["rise_time_fixed_height_periods"],
            "study_rule": row["rise_time_study_rule_periods"],
            "stay": row["fraction_at_surface_after"], "result": row["result"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "rest-samples")
    ap.add_argument("--config", type=Path,
                    default=ROOT / "docs" / "study" / "rest-samples" / "config16.yaml",
                    help=f"the runs' config, for runs without {layout.SCENE}")
    args = ap.parse_args(argv)
    rows = []
    for run in args.runs:
        plan = json.loads((run / layout.SHAKE / layout.EARLY_STOP_PLAN).read_text())
        if (run / layout.SCENE).exists():
            scene = json.loads((run / layout.SCENE).read_text())
        else:       # a run made for its result alone: its scene from the config
            from nutshake.derive.config import load_yaml
            from nutshake.derive.experiments import expand
            scene = next(r.scene for e in expand(load_yaml(args.config)).values()
                         for r in e.runs if e.name == run.parent.parent.name
                         and r.name == run.name)
        bed = plan["bed"]
        series = read_series(run / layout.SERIES)
        record = run / layout.SURFACE
        own = scene["shake"]["outputs_per_period"]
        for outputs, part in ((own, series), (own // 2, series.iloc[1::2].reset_index(drop=True))):
            rows.append({"run": f"{run.parent.parent.name}/{run.name}",
                         "gamma": scene["vibration"]["gamma"], "outputs_per_period": outputs,
                         "periods_run": float(series["time"].iloc[-1] / scene["vibration"]["period"]),
                         **analyse(part, scene, bed, record)})
        dest = args.out / f"{run.parent.parent.name}-{run.name}"
        dest.mkdir(parents=True, exist_ok=True)
        for rel in (layout.SERIES, layout.TRAJECTORY, layout.SEGREGATION):
            if (run / rel).exists():
                copy_study_file(run / rel, dest / Path(rel).name)
    table = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out / "cadence.csv", index=False, float_format="%.4g")
    lines = ["| run | Gamma | outputs a period | periods | rest samples (rejected: moving / off "
             "the floor / dilated) | tracer in flight | |bed vz| at rest, 90th pct (A omega) | "
             "surface rule | fixed height at rest | study's rule | stay fraction |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    f = lambda x: "-" if not np.isfinite(x) else f"{x:.2f}"  # noqa: E731
    for r in table.to_dict("records"):
        lines.append(f"| {r['run']} | {r['gamma']:.3g} | {r['outputs_per_period']} | "
                     f"{r['periods_run']:.0f} | {r['rest']} of {r['periods']} ({r['moving']} / "
                     f"{r['off_floor']} / {r['dilated']}) | {r['in_flight']} | "
                     f"{f(r['bed_vz_at_rest_p90'])} | {f(r['surface'])} | "
                     f"{f(r['fixed_height_at_rest'])} | {f(r['study_rule'])} | {f(r['stay'])} |")
    text = "\n".join(lines) + "\n"
    (args.out / "cadence.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

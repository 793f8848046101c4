"""Collect full-size pipeline runs of config/thesis-fast.yaml into a committed folder, with the
table of their answers, their cost and what the plan expected of them.

    .venv/bin/python bench/fullsize_runs.py RESULTS [RESULTS ...] \
        [--out docs/study/fullsize-thesis-fast/facets64] [--config config/thesis-fast.yaml]

RESULTS are results folders of snakemake runs of the config (``-d DIR`` puts them in
``DIR/results``). For every finished shake found there (``post/segregation.csv`` written), the
small outputs are copied to ``OUT/<run>/`` (``segregation.csv``, ``trajectory.csv``,
``series.dat``, ``shake_progress.json``, ``trajectory.png``, drawn here when the run did not) and its bed's
``bed.json`` to ``OUT/beds/<bed>/``; dumps, restarts and the upper-layer record are not. The
table (``OUT/table.md``, ``OUT/runs.csv``) gives, per run, the periods shaken, the rise or
crossing time by both rules, the engine's CPU seconds, and the plan's expectation
(:mod:`nutshake.studies.plan`: the periods from its answer time model, the CPU seconds for those, and
the CPU seconds for the periods the run did shake, which checks the throughput alone).
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

from nutshake.io import layout
from nutshake.io.files import copy_study_file  # noqa: E402
from nutshake.studies import plan as planning
from nutshake.figures import trajectory as run_figure  # noqa: E402
from nutshake.derive.config import load_yaml  # noqa: E402
from nutshake.derive.experiments import expand  # noqa: E402
from nutshake.derive.scene import stage_view  # noqa: E402

SMALL = (layout.SEGREGATION, layout.TRAJECTORY, layout.SERIES, layout.TRAJECTORY_FIGURE)


def collect(results: list[Path], out: Path, config: Path) -> pd.DataFrame:
    experiments = expand(load_yaml(config))
    rows = []
    for folder in results:
        for exp in experiments.values():
            for run in exp.runs:
                run_dir = folder / exp.name / layout.RUNS / run.name
                seg = run_dir / layout.SEGREGATION
                m = planning.measured(run_dir / "shake", run.scene)
                if not seg.exists() or m is None:
                    continue
                dest = out / run.name
                dest.mkdir(parents=True, exist_ok=True)
                for rel in SMALL:
                    if (run_dir / rel).exists():
                        copy_study_file(run_dir / rel, dest / Path(rel).name)
                shutil.copy2(run_dir / layout.SHAKE / layout.PROGRESS,
                             dest / f"{layout.SHAKE}_{layout.PROGRESS}")
                if not (dest / layout.name(layout.TRAJECTORY_FIGURE)).exists():
                    # Runs made for their result alone: the pipeline's figure, drawn here.
                    run_figure.figure(stage_view(run.scene, "post"), dest / layout.name(layout.TRAJECTORY),
                                      dest / layout.name(layout.SEGREGATION),
                                      dest / layout.name(layout.TRAJECTORY_FIGURE))
                bed = folder / exp.name / layout.BEDS / run.bed / layout.BED_SUMMARY
                if bed.exists():
                    (out / layout.BEDS / run.bed).mkdir(parents=True, exist_ok=True)
                    shutil.copy2(bed, out / layout.BEDS / run.bed / layout.name(layout.BED_SUMMARY))
                row = pd.read_csv(seg).iloc[0].to_dict()
                periods, basis = planning.planned_periods(run.scene)
                rows.append({
                    "experiment": exp.name, "run": run.name, "scene": run.scene["scene"],
                    "size": (run.scene["tracer"]["diameter"] if run.scene["scene"] == "tracer"
                             else run.scene["large"]["mean_diameter"]),
                    "gamma": run.scene["vibration"]["gamma"],
                    "amplitude": run.scene["vibration"]["amplitude"],
                    "friction_grain_wall": run.scene["contact"]["friction_grain_wall"],
                    "friction_grain_grain": run.scene["contact"]["friction_grain_grain"],
                    "periods_run": m["periods"], "result": row.get("result"),
                    "answer_periods": row.get("rise_time_surface_periods",
                                              row.get("crossing_time_periods")),
                    "fixed_height_periods": row.get("rise_time_fixed_height_periods"),
                    "stays": row.get("stays"), "escaped": row.get("escaped_grains"),
                    "stopped_at_answer": bool(
                        (row.get("arrived_surface") is True or row.get("crossed") is True)
                        and m["periods"] < run.scene["shake"]["periods"]
                        and not row.get("stalled", False)
                        and not row.get("escape_stop", False)),
                    "cpu_s": m["cpu_s"], "planned_periods": periods, "planned_basis": basis,
                    "planned_cpu_s": planning.stage_seconds(run.scene, "shake"),
                    "planned_cpu_s_for_periods_run": planning.stage_seconds(
                        run.scene, "shake", periods=m["periods"]),
                    "results": str(folder)})
    table = pd.DataFrame(rows)
    if len(table):
        table = table.sort_values(["experiment", "scene", "size", "gamma", "amplitude",
                                   "friction_grain_wall"])
    return table


def fit_tracer_law(table: pd.DataFrame, stay: int) -> dict:
    """The tracer's answer time law of nutshake.studies.plan.ANSWER_MODEL fitted on the tracer runs
    that the early stop ended at their answer, at the reference frictions. What the plan needs
    is when the answer starts to hold: the periods run less the periods the last ``stay`` rest
    samples took (nutshake.studies.plan.rest_fraction). log tau = log tau_d - b log((G - Gc) /
    (3 - Gc)) - b log(A / 2), G = min(Gamma, saturation), one tau_d per tracer size, one
    exponent b (least squares in log)."""
    import numpy as np
    ref, law = planning.ANSWER_MODEL["reference"], planning.ANSWER_MODEL["tracer"]
    t = table[(table.scene == "tracer") & table.answer_periods.notna()
              & table.stopped_at_answer
              & (table.friction_grain_wall == ref["friction_grain_wall"])]
    sizes = sorted(t["size"].unique())
    if len(t) < len(sizes) + 1:
        return {}
    gc = law.get("critical_gamma", 0.0)
    x = np.zeros((len(t), len(sizes) + 1))
    y = np.zeros(len(t))
    for i, r in enumerate(t.itertuples()):
        g = min(r.gamma, law.get("gamma_saturation", np.inf))
        x[i, sizes.index(r.size)] = 1.0
        x[i, -1] = -(np.log((g - gc) / (ref["gamma"] - gc))
                     + np.log(r.amplitude / ref["amplitude"]))
        y[i] = np.log(r.periods_run - stay / planning.rest_fraction(r.gamma))
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    fitted = np.exp(x @ coef)
    return {"times": {s: float(np.exp(c)) for s, c in zip(sizes, coef[:-1])},
            "exponent": float(coef[-1]),
            "residuals": {r.run: float(f / np.exp(yy) - 1)
                          for r, f, yy in zip(t.itertuples(), fitted, y)}}


def markdown(table: pd.DataFrame) -> str:
    lines = ["| run | periods run | result | CPU s | plan: periods | plan: CPU s | "
             "plan: CPU s for the periods run |", "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(
            f"| {r.run} | {r.periods_run:g} | {r.result} | {r.cpu_s:.0f} | "
            f"{r.planned_periods:.0f} ({r.planned_basis}; {r.planned_periods / r.periods_run - 1:+.0%}) | "
            f"{r.planned_cpu_s:.0f} ({r.planned_cpu_s / r.cpu_s - 1:+.0%}) | "
            f"{r.planned_cpu_s_for_periods_run:.0f} "
            f"({r.planned_cpu_s_for_periods_run / r.cpu_s - 1:+.0%}) |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", nargs="+", type=Path)
    ap.add_argument("--out", type=Path,
                    default=ROOT / "docs" / "study" / "fullsize-thesis-fast" / "facets64")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    args = ap.parse_args(argv)
    table = collect(args.results, args.out, args.config)
    if not len(table):
        print("no finished full-size runs found", file=sys.stderr)
        return 1
    args.out.mkdir(parents=True, exist_ok=True)
    table.drop(columns=["results"]).to_csv(args.out / "runs.csv", index=False)
    text = markdown(table)
    stay = int(load_yaml(args.config)["run"]["early_stop_periods"])
    fit = fit_tracer_law(table, stay)
    if fit:
        text += ("\nThe answer time law fitted on the tracers the early stop ended at their "
                 f"answer (periods run less {stay} rest samples; tau_d ((min(Gamma, 5) - 1)/2)^-b (A/2)^-b): " + ", ".join(f"{s:g} d {t:.1f} T" for s, t in fit["times"].items())
                 + f", b = {fit['exponent']:.2f}; the fit against each run: "
                 + ", ".join(f"{k} {v:+.0%}" for k, v in fit["residuals"].items()) + "\n")
    (args.out / "table.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

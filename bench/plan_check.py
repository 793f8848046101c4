"""The plan's answer time model fitted on one set of full-size runs and checked on others.

    .venv/bin/python bench/plan_check.py [--out docs/study/levers] [--extra RUNS.csv ...]

Gathers every committed full-size answer (the rise time by the surface rule at a rest sample,
the crossing time of a bidisperse bed) into ``OUT/answers.csv``, each with its source and a role:

* fitted on ("fit"): experiment 1's runs at Gamma 3, 5 and 9, the 4 d tracer at A = 0.7 d, the
  2 d tracer at Gamma 3, the bidisperse beds at size ratios 2 and 3, and seed 1 of the
  validation's size-ratio-4 bed;
* checked on ("check"), runs the fit never sees: the Gamma 2 runs, the study's Gamma 4.70, seeds
  2 and 3 of the size-ratio-4 validation, and the runs of ``--extra`` tables (bench/
  fullsize_runs.py's runs.csv of later batches: every run there at the reference frictions).

Then fits the model (nutshake.studies.answers.fit, the function ``nutshake plan
--calibrate-answers`` calls), prints each check run's error and the error on their total, and
writes ``OUT/plan_check.md``. The rise times are those of the rest test as it now stands
(docs/study/rest-samples re-analysed the committed runs).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

from nutshake.studies import answers  # noqa: E402
from nutshake.studies import plan as planning  # noqa: E402

FACETS = ROOT / "docs" / "study" / "fullsize-thesis-fast" / "facets64"
REST = ROOT / "docs" / "study" / "rest-samples"
VALID = ROOT / "docs" / "study" / "fullsize-validation"


def committed_answers() -> pd.DataFrame:
    rows = []
    runs = pd.read_csv(FACETS / "runs.csv").set_index("run")
    re = pd.read_csv(REST / "reanalysis.csv").set_index("run")
    for run, r in runs.iterrows():
        answer = re.loc[run, "surface_after"] if run in re.index else np.nan
        # A run below the reference friction that ended without an answer (by its lost grains)
        # counts for the plan with the period it ended at.
        ended = (float(r["periods_run"]) if not np.isfinite(answer)
                 and r["friction_grain_wall"] < 0.5 else np.nan)
        if not (np.isfinite(answer) or np.isfinite(ended)):
            continue
        role = "check" if np.isclose(r["gamma"], 2.0) else "fit"
        rows.append({"run": run, "source": "fullsize-thesis-fast/facets64 (seed 1)",
                     "scene": r["scene"], "size": r["size"], "gamma": r["gamma"],
                     "amplitude": r["amplitude"], "friction_grain_wall": r["friction_grain_wall"],
                     "friction_grain_grain": 0.5, "answer_periods": answer,
                     "ended_periods": ended, "role": role})
    cad = pd.read_csv(REST / "cadence.csv")
    g47 = cad[(cad["run"] == "tracer4/out8_gamma4.7008") & (cad["outputs_per_period"] == 8)]
    if len(g47):
        rows.append({"run": "tracer4_gamma4.7008", "source": "rest-samples (seed 1, 8 outputs)",
                     "scene": "tracer", "size": 4.0, "gamma": 4.7008, "amplitude": 2.0,
                     "friction_grain_wall": 0.5, "friction_grain_grain": 0.5,
                     "answer_periods": float(g47["surface"].iloc[0]), "role": "check"})
    val = pd.read_csv(VALID / "runs_bidisperse4.csv")
    for r in val[val["setting"] == "fast"].itertuples():
        rows.append({"run": f"bidisperse4_seed{r.seed}", "source": "fullsize-validation (fast)",
                     "scene": "bidisperse", "size": 4.0, "gamma": 3.0, "amplitude": 2.0,
                     "friction_grain_wall": 0.5, "friction_grain_grain": 0.5,
                     "answer_periods": float(r.rise_time_surface_periods),
                     "role": "fit" if r.seed == 1 else "check"})
    return pd.DataFrame(rows)


def extra_answers(path: Path) -> pd.DataFrame:
    """Runs of a later batch (bench/fullsize_runs.py's runs.csv): those at the reference
    frictions (or above) for checking; those below it, the only measurements there, give the
    friction factors ("fit"; a run that ended without an answer with the period it ended)."""
    df = pd.read_csv(path)
    mu_gg = df.get("friction_grain_grain", pd.Series(0.5, index=df.index)).astype(float)
    below = (df["friction_grain_wall"].astype(float) < 0.5 - 1e-9) | (mu_gg < 0.5 - 1e-9)
    out = pd.DataFrame({
        "run": df["run"], "source": str(path.parent.relative_to(ROOT / "docs" / "study"))
        if (ROOT / "docs" / "study") in path.parents else str(path.parent),
        "scene": df["scene"], "size": df["size"], "gamma": df["gamma"],
        "amplitude": df["amplitude"], "friction_grain_wall": df["friction_grain_wall"],
        "friction_grain_grain": mu_gg,
        "answer_periods": df["answer_periods"],
        "ended_periods": np.where(below & ~np.isfinite(df["answer_periods"].astype(float)),
                                  df["periods_run"].astype(float), np.nan),
        "role": np.where(below, "fit", "check")})
    return out[np.isfinite(out["answer_periods"].astype(float))
               | np.isfinite(out["ended_periods"].astype(float))]


def markdown(checked: pd.DataFrame, model: dict, fitted: pd.DataFrame) -> str:
    t, b = model["tracer"], model["bidisperse"]
    lines = ["The model fitted on " + ", ".join(fitted["run"]) + ":",
             "", "tracer: " + ", ".join(f"tau_{k:g} = {v:.1f} T" for k, v in t["times"].items())
             + f", b = {t['gamma_exponent']:.2f}; bidisperse: "
             + ", ".join(f"size ratio {k:g} {v:.1f} T" for k, v in b["times"].items())
             + f" (b_A {b['amplitude_exponent']:.2f}, Gamma {b['gamma_exponent']:.2f}, kept)", "",
             "| run | source | Gamma | A (d) | answer measured (T) | predicted (T) | error |",
             "|---|---|---|---|---|---|---|"]
    for r in checked.itertuples():
        lines.append(f"| {r.run} | {r.source} | {r.gamma:.3g} | {r.amplitude:g} | "
                     f"{r.answer_periods:.1f} | {r.predicted_periods:.1f} | {r.error:+.0%} |")
    lines.append("")
    lines.append(f"On the total of the {len(checked)} runs checked: "
                 f"{checked['predicted_periods'].sum():.0f} T predicted against "
                 f"{checked['answer_periods'].sum():.0f} T measured, "
                 f"{answers.total_error(checked):+.0%} (the issue's bar: within 25 %).")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "levers")
    ap.add_argument("--extra", type=Path, nargs="*", default=[])
    ap.add_argument("--write", action="store_true",
                    help="store the fitted model as the project's (nutshake/studies/data/"
                         "answer_model.yaml), which the plan then uses")
    args = ap.parse_args(argv)
    table = pd.concat([committed_answers(), *(extra_answers(p) for p in args.extra)],
                      ignore_index=True)
    args.out.mkdir(parents=True, exist_ok=True)
    table.to_csv(args.out / "answers.csv", index=False, float_format="%.4g")
    model = answers.fit(table, planning.ANSWER_MODEL)
    fitted = answers.check(model, table, role="fit")
    checked = answers.check(model, table)
    text = markdown(checked, model, fitted)
    (args.out / "plan_check.md").write_text(text)
    print(text)
    if args.write:
        import yaml
        stored = answers.to_calibration(model)
        head = ("# The plan's answer time model (nutshake.studies.plan.ANSWER_MODEL), written by\n"
                "# `bench/plan_check.py --write` from the committed full-size answers "
                "(docs/study/levers/answers.csv):\n# fitted on the runs named in fitted_on, "
                "checked on the others (docs/study/levers/plan_check.md).\n")
        planning.ANSWER_MODEL_FILE.write_text(
            head + yaml.safe_dump({"answer_model": stored}, sort_keys=False))
        print(f"written to {planning.ANSWER_MODEL_FILE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

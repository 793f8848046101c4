"""The plan's shake cost refitted on the committed full-size shakes, and checked on a whole seed.

    python bench/plan_refit.py [--out docs/study/plan-refit]

Every finished shake of docs/study/thesis-fast-seed1..3 (its own scene, as its early stop
recorded it; its CPU seconds and the periods it ran, nutshake.studies.plan.measured) against
the plan's cost of those very periods (plan.stage_seconds: the loop at the calibrated rate and
the settling after it). Fitted on seeds 1 and 2: measured = scale x plan + fixed (least
squares); checked on seed 3, a whole seed the fit never sees: each shake's error and the error
on the seed's total, before and after the refit. Writes shakes.csv and refit.md.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.io import layout
from nutshake.studies import plan as planning

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = {k: ROOT / "docs" / "study" / f"thesis-fast-seed{k}" for k in (1, 2, 3)}


def shakes() -> pd.DataFrame:
    rows = []
    for seed, folder in FOLDERS.items():
        for shake in sorted(folder.glob(f"*/{layout.RUNS}/*/{layout.SHAKE}")):
            scene = planning.recorded_scene(shake)
            m = planning.measured(shake)
            if scene is None or m is None or "periods" not in m:
                continue
            ranks = int(scene["numerics"]["mpi_ranks"])
            model = planning.stage_seconds(scene, "shake", periods=m["periods"]) * ranks
            rows.append({"seed": seed, "experiment": shake.parent.parent.parent.name,
                         "run": shake.parent.name, "grains": planning.n_atoms(scene),
                         "gamma": scene["vibration"]["gamma"], "periods": m["periods"],
                         "cpu_s": m["cpu_s"], "plan_s": model})
    return pd.DataFrame(rows)


def fit(df: pd.DataFrame) -> tuple[float, float]:
    """measured = scale x plan + fixed, least squares."""
    a = np.vstack([df["plan_s"].to_numpy(), np.ones(len(df))]).T
    (scale, fixed), *_ = np.linalg.lstsq(a, df["cpu_s"].to_numpy(), rcond=None)
    return float(scale), float(fixed)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "plan-refit")
    args = ap.parse_args(argv)
    df = shakes()
    train, check = df[df["seed"] < 3], df[df["seed"] == 3]
    scale, fixed = fit(train)
    df["refit_s"] = scale * df["plan_s"] + fixed
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "shakes.csv", index=False, float_format="%.4g")
    check = df[df["seed"] == 3]
    lines = [f"{len(df)} finished shakes ({len(train)} of seeds 1-2 fitted, {len(check)} of seed "
             f"3 checked). Fit on seeds 1-2: measured CPU = {scale:.3f} x the plan's + "
             f"{fixed:.0f} s a shake.", "",
             "| | shakes | measured CPU h | plan's CPU h | plan / measured | refit's CPU h | "
             "refit / measured | median shake error, plan | median shake error, refit |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, part in (("seeds 1-2 (fitted)", df[df["seed"] < 3]), ("seed 3 (checked)", check),
                       ("all", df)):
        meas, pl, rf = part["cpu_s"].sum(), part["plan_s"].sum(), part["refit_s"].sum()
        e_plan = np.median(np.abs(part["plan_s"] / part["cpu_s"] - 1))
        e_refit = np.median(np.abs(part["refit_s"] / part["cpu_s"] - 1))
        lines.append(f"| {name} | {len(part)} | {meas / 3600:.2f} | {pl / 3600:.2f} | "
                     f"{pl / meas:.3f} | {rf / 3600:.2f} | {rf / meas:.3f} | {100 * e_plan:.0f} % | "
                     f"{100 * e_refit:.0f} % |")
    text = "\n".join(lines) + "\n"
    (args.out / "refit.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

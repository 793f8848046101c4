"""YADE (the study's engine) beside LIGGGHTS on one settled full-size bed (issue #26, item 4).

    .venv/bin/python bench/fullsize_validation.py --work /work/fs --case tracer4 --settings yade \\
        --seeds 1 --periods 24 --stage shake --jobs 1
    .venv/bin/python bench/yade_crosscheck.py --work /work/fs [--out docs/study/yade-crosscheck]

The first command places seed 1's LIGGGHTS-settled bed (the study's settings) in YADE
(`stages.transfer_bed`), settles it there and shakes it with thesis-fast's time step in the lab
frame, the 64 facets moving, Gamma 3, A = 2 d, 24 periods. This script post-processes the YADE
shake (from its finished files, or, if its settling after the shake was stopped, from the
series and surface record it had written: the answer needs nothing after the last period),
copies the small outputs to OUT and draws the tracer's height at rest samples against the
LIGGGHTS shakes of the same case in WORK (`fast_seed<N>`: the same bed for seed 1).
"""
from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent

import fullsize_validation as fv  # noqa: E402
from nutshake.derive.config import resolve_config  # noqa: E402
from nutshake.derive.scene import derive_scene, stage_view  # noqa: E402
from nutshake.io import layout  # noqa: E402
from nutshake.measure.post import post  # noqa: E402


def yade_post(work: Path, seed: int, out: Path) -> pd.DataFrame:
    run = work / f"yade_seed{seed}"
    if (run / layout.TRAJECTORY).exists():
        shutil.copy(run / layout.TRAJECTORY, out / "yade_trajectory.csv")
        shutil.copy(run / layout.SEGREGATION, out / "yade_segregation.csv")
    else:
        shake = run / layout.SHAKE
        series = next(p for p in (run / layout.SERIES, shake / (layout.name(layout.SERIES) + ".part"))
                      if p.exists())
        surface = next(p for p in (run / layout.SURFACE, shake / (layout.SURFACE_RECORD + ".part"))
                       if p.exists())
        scene = derive_scene(resolve_config(fv.setting_config(seed, "yade", 24)), resolved=True)
        shutil.copy(series, out / "yade_series.dat")
        post(stage_view(scene, "post"), out / "yade_series.dat",
                    work / f"bed_seed{seed}_yade" / layout.BED_SUMMARY,
                    out / "yade_trajectory.csv", out / "yade_segregation.csv", None, surface)
    shutil.copy(work / f"bed_seed{seed}_yade" / layout.BED_SUMMARY, out / f"yade_bed_seed{seed}.json")
    shutil.copy(work / f"bed_seed{seed}" / layout.BED_SUMMARY, out / f"liggghts_bed_seed{seed}.json")
    return pd.read_csv(out / "yade_trajectory.csv")


def rise(table: pd.DataFrame) -> float:
    rest = table[table["rest_sample"]]
    return float(rest["z"].iloc[-5:].mean() - rest["z"].iloc[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "yade-crosscheck")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    yade = yade_post(args.work, args.seed, args.out)
    lig = {}
    for seed in range(1, 6):
        p = args.work / f"fast_seed{seed}" / layout.TRAJECTORY
        if p.exists():
            lig[seed] = pd.read_csv(p)
    if args.seed in lig:
        shutil.copy(args.work / f"fast_seed{args.seed}" / layout.TRAJECTORY,
                    args.out / f"liggghts_fast_seed{args.seed}_trajectory.csv")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for seed, t in lig.items():
        r = t[t["rest_sample"]]
        ax.plot(r["time_periods"], r["z"], color="tab:blue", lw=1.8 if seed == args.seed else 0.8,
                alpha=1.0 if seed == args.seed else 0.5,
                label=(f"LIGGGHTS, seed {seed} (the same bed)" if seed == args.seed else
                       ("LIGGGHTS, seeds 2-5" if seed == 2 else None)))
    r = yade[yade["rest_sample"]]
    ax.plot(r["time_periods"], r["z"], color="tab:red", lw=1.8, label=f"YADE, seed {args.seed}")
    ax.set_xlabel("time (periods T)")
    ax.set_ylabel("tracer height above the floor at rest (d)")
    ax.set_title("4 d tracer, 6400 grains, Gamma 3, A = 2 d, t_c/10, 64 facets moving")
    ax.legend(frameon=False, fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out / "rise.png", dpi=110)
    rises = {s: rise(t) for s, t in lig.items()}
    lines = ["| engine | seed | rest samples | rise in 24 T (d) |", "|---|---|---|---|",
             f"| YADE | {args.seed} | {int(yade['rest_sample'].sum())} | {rise(yade):.2f} |"]
    lines += [f"| LIGGGHTS | {s} | {int(lig[s]['rest_sample'].sum())} | {v:.2f} |"
              for s, v in rises.items()]
    if len(rises) > 1:
        v = np.array(list(rises.values()))
        lines.append(f"\nLIGGGHTS over {len(v)} seeds: {v.mean():.2f} ± {v.std(ddof=1):.2f} d; "
                     f"YADE − LIGGGHTS's mean: {rise(yade) - v.mean():+.2f} d "
                     f"({(rise(yade) - v.mean()) / v.std(ddof=1):+.1f} seed sd)")
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

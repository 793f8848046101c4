"""Full-size validation of config/thesis-fast.yaml against the study's own settings.

    .venv/bin/python bench/fullsize_validation.py --work /tmp/fullsize --periods 20 [--seeds 1 2 3]
        [--stage beds|shake|table] [--jobs 2]

On the reference scene (a 20 d x 60 d open cylinder, 6400 grains, a 4 d tracer), each seed's bed
is packed and settled once, with the study's settings (dt = 1e-4, 64-facet mesh). The same
settled bed is then shaken at Gamma 3, A = 2 d for the same number of periods with

* ``study``: dt = 1e-4, lab frame, 64-facet moving mesh (the seed's YADE settings);
* ``fast``: the settings of config/thesis-fast.yaml (dt = t_c/10, the study's moving 64-facet
  mesh);
* ``comoving`` (optional): dt = t_c/10 in the co-moving frame, with the exact cylinder at rest:
  it tells the time step and the walls apart.

For every run it records the engine's CPU seconds of the shake, the tracer's height at the rest
samples, the rise in that time, and the rise time (surface rule) when the tracer arrives; the
table compares the two settings seed by seed, and their difference with the seed-to-seed spread.
Results (small: tables and series) go to ``--out`` (default docs/study/fullsize-validation).
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from nutshake import stages  # noqa: E402
from nutshake.config import resolve_config  # noqa: E402
from nutshake.scene import derive_scene, stage_view  # noqa: E402


def base_config(seed: int) -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "thesis.yaml").read_text())
    cfg.pop("experiments", None)
    cfg.update(seed=seed, name=f"seed{seed}")
    cfg["numerics"]["mpi_ranks"] = 1
    cfg["vibration"].update(gamma=3.0, amplitude=2.0)
    return cfg


def setting_config(seed: int, setting: str, periods: int) -> dict:
    cfg = base_config(seed)
    if setting in ("fast", "comoving"):
        fast = yaml.safe_load((ROOT / "config" / "thesis-fast.yaml").read_text())
        cfg["numerics"] = {**fast["numerics"], "mpi_ranks": 1}
        cfg["vibration"]["frame"] = fast["vibration"]["frame"]
        cfg["run"]["output_interval"] = fast["run"]["output_interval"]
    if setting == "comoving":       # the fast time step in the co-moving frame: exact cylinder
        cfg["vibration"]["frame"] = "comoving"
    cfg["run"].update(periods=periods, checkpoint_interval=periods, early_stop_periods=None)
    cfg["name"] = f"{setting}_seed{seed}"
    return cfg


def make_bed(work: Path, seed: int) -> None:
    scene = derive_scene(resolve_config(base_config(seed)), resolved=True)
    root = work / f"bed_seed{seed}"
    if (root / "relax" / "bed.json").exists():
        return
    for sub in ("pack", "relax"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    stages.write_mesh(scene, root / "container.stl")
    stages.pack(stage_view(scene, "pack"), root / "container.stl", root / "pack" / "pack.restart")
    stages.relax(stage_view(scene, "relax"), root / "container.stl",
                 root / "pack" / "pack.restart", root / "relax" / "relax.restart",
                 root / "relax" / "bed.dump", root / "relax" / "bed.json")


def shake(work: Path, seed: int, setting: str, periods: int) -> dict:
    scene = derive_scene(resolve_config(setting_config(seed, setting, periods)), resolved=True)
    bed = work / f"bed_seed{seed}"
    out = work / f"{setting}_seed{seed}"
    done = out / "post" / "segregation.csv"
    if not done.exists():
        (out / "shake").mkdir(parents=True, exist_ok=True)
        (out / "post").mkdir(parents=True, exist_ok=True)
        mesh = None
        if stages.needs_mesh(scene):
            mesh = out / "container.stl"
            stages.write_mesh(scene, mesh)
        res = stages.shake(stage_view(scene, "shake"), mesh, bed / "relax" / "relax.restart",
                           out / "shake" / "series.dat", out / "shake" / "final.dump",
                           out / "shake" / "shake.restart", bed_file=bed / "relax" / "bed.json")
        (out / "shake" / "result.json").write_text(json.dumps(res, default=str))
        stages.post(stage_view(scene, "post"), out / "shake" / "series.dat",
                    bed / "relax" / "bed.json", out / "post" / "trajectory.csv", done,
                    out / "shake" / "final.dump", out / "shake" / "surface.dump.gz")
    import pandas as pd
    row = pd.read_csv(done).iloc[0].to_dict()
    progress = json.loads((out / "shake" / "progress.json").read_text())
    table = pd.read_csv(out / "post" / "trajectory.csv")
    rest = table[table["rest_sample"]]
    return {"seed": seed, "setting": setting, "periods": periods,
            "dt": scene["shake"]["timestep"], "frame": scene["vibration"]["frame"],
            "walls": scene["container"]["walls"], "shake_steps": scene["shake"]["steps"],
            "cpu_s": progress["cpu_time"], "wall_s": progress.get("elapsed"),
            "rest_samples": int(len(rest)),
            "start_height": float(rest["z"].iloc[0]),
            "final_height": float(rest["z"].iloc[-5:].mean()),
            "rise": float(rest["z"].iloc[-5:].mean() - rest["z"].iloc[0]),
            "final_surface": float(rest["surface_height"].iloc[-5:].mean()),
            "rise_time_surface_periods": row["rise_time_surface_periods"],
            "bed_height": row["bed_height_before"]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", type=Path, default=Path("/tmp/nutshake-fullsize"))
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "fullsize-validation")
    ap.add_argument("--periods", type=int, default=20)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--settings", nargs="+", default=["fast", "study"],
                    help="fast, study, comoving")
    ap.add_argument("--stage", choices=["beds", "shake", "table"], default="table")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    # Separate processes: the engine's CPU seconds are read with getrusage(RUSAGE_CHILDREN),
    # which in one process with threads would add up the children of every thread.
    with ProcessPoolExecutor(args.jobs) as pool:
        list(pool.map(make_bed, [args.work] * len(args.seeds), args.seeds))
        if args.stage == "beds":
            return
        jobs = [(s, st) for st in args.settings for s in args.seeds]
        rows = list(pool.map(shake, [args.work] * len(jobs), [j[0] for j in jobs],
                             [j[1] for j in jobs], [args.periods] * len(jobs)))
    if args.stage == "shake":
        return
    import pandas as pd
    df = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    df.to_csv(args.out / "runs.csv", index=False, float_format="%.6g")
    lines = ["| setting | seed | dt | frame, walls | shake steps | CPU s | rest samples | "
             "rise in the run (d) | rise time, surface rule (T) |", "|---" * 9 + "|"]
    for _, r in df.iterrows():
        rt = r["rise_time_surface_periods"]
        lines.append(f"| {r['setting']} | {r['seed']} | {r['dt']:.3g} | {r['frame']}, "
                     f"{r['walls']} | {r['shake_steps']} | {r['cpu_s']:.0f} | "
                     f"{r['rest_samples']} | {r['rise']:.2f} | "
                     f"{'%.1f' % rt if np.isfinite(rt) else 'not within %d T' % r['periods']} |")
    summary = df.groupby("setting").agg(cpu_s=("cpu_s", "mean"), rise=("rise", "mean"),
                                        rise_sd=("rise", "std"))
    lines.append("")
    lines.append("| setting | CPU s per run, mean | rise (d), mean ± sd over seeds |")
    lines.append("|---|---|---|")
    for st, r in summary.iterrows():
        lines.append(f"| {st} | {r['cpu_s']:.0f} | {r['rise']:.2f} ± {r['rise_sd']:.2f} |")
    if {"fast", "study"} <= set(summary.index):
        diff = summary.loc["fast", "rise"] - summary.loc["study", "rise"]
        spread = float(np.hypot(summary.loc["fast", "rise_sd"], summary.loc["study", "rise_sd"]))
        lines.append("")
        lines.append(f"fast - study: {diff:+.2f} d against a combined seed spread of "
                     f"{spread:.2f} d; CPU ratio study / fast "
                     f"{summary.loc['study', 'cpu_s'] / summary.loc['fast', 'cpu_s']:.2f}")
    (args.out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

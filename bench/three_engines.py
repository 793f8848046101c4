"""LIGGGHTS, LAMMPS and YADE on one small scene, side by side (#13's three-engine table).

    .venv/bin/python bench/three_engines.py [--seeds 1 2 3] [--periods 12] [--jobs 2]
        [--work /tmp/three-engines] [--out docs/study/three-engines]

The scene (``config``): thesis-mini's tracer scene in the lab frame, a 4 d tracer under 600
polydisperse grains, Gamma 3 at A = 2 d, the study's contact with 1/25 of the collision time,
no early stop; the same config for the three engines but `engine`. Each engine packs its own
bed from the run seed (LAMMPS and YADE from the same Python-placed cloud, LIGGGHTS from its
insertion), settles it and shakes it for `--periods` periods. The runs of all engines and seeds
are dealt to `--jobs` workers in an interleaved order, so that the engines share the machine
alike; speeds are from each engine's own CPU seconds (getrusage). The table gives, per engine,
the mean and seed spread of the settled height and packing fraction, the tracer's rise in the
periods run (and its rise time where it arrives), and steps/s and particle-steps/s of the shake.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parent.parent

from nutshake.derive.scene import derive_scene  # noqa: E402
from nutshake.io import layout
from nutshake.run.local import run_scene  # noqa: E402

ENGINES = ("liggghts", "lammps", "yade")


def config(engine: str, seed: int, periods: int) -> dict:
    """thesis-mini's tracer scene in the lab frame (the frame all three engines have), open: a 4 d
    tracer under 600 grains in a 10 d x 50 d cylinder of 32 facets, Gamma 3 at A = 2 d (a rise of
    18-27 periods in config/beyond.yaml's runs, with a lid), 1/25 of the collision time."""
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments")
    cfg.update(name=f"{engine}_seed{seed}", engine=engine, seed=seed)
    # Open (LAMMPS's lab frame has no lid), with room above the rim for the grains the
    # tracer launches once it rides the surface (at A = 2.7 d one left a 20 d headroom).
    cfg["container"] = {"diameter": 10.0, "height": 50.0, "mesh_segments": 32, "lid": False,
                        "headroom": 50.0}
    cfg["tracer"]["diameter"] = 4.0
    cfg["vibration"] = {"gamma": 3.0, "amplitude": 2.0, "phase": 0.0, "law": "cosine",
                        "frame": "lab"}
    # No early stop: every run shakes the same number of steps, so that the engines' speeds
    # compare like with like (the shake's CPU seconds include the settling after it).
    cfg["run"].update(periods=periods, checkpoint_interval=periods, early_stop_periods=None)
    return cfg


def one(args) -> dict:
    engine, seed, periods, work = args
    root = Path(work) / f"{engine}_seed{seed}"
    if root.exists():
        shutil.rmtree(root)
    scene = derive_scene(config(engine, seed, periods))
    start = time.time()
    try:
        out = run_scene(scene, root)
    except Exception as exc:      # one failed run is a row that says so, not a lost table
        return {"engine": engine, "seed": seed, "failed": f"{type(exc).__name__}: {exc}"[:300]}
    progress = {s: json.loads((root / s / layout.PROGRESS).read_text())
                for s in ("pack", "relax", "shake")}
    r, bed = out["result"], out["bed"]
    steps = scene["shake"]["steps"]
    cpu = progress["shake"]["cpu_time"]
    atoms = scene["checks"]["atoms"]
    return {"engine": engine, "seed": seed, "grains": atoms, "periods": periods,
            "bed_height": bed["bed_height"], "packing_fraction": bed["packing_fraction"],
            "packing_fraction_bulk": bed["packing_fraction_bulk"],
            "rise_d": float(r["final_height"]) - float(r["start_height"]),
            "arrived": bool(r["arrived_surface"]),
            "rise_time_periods": (float(r["rise_time_surface_periods"])
                                  if bool(r["arrived_surface"]) else float("nan")),
            "shake_steps": steps, "shake_cpu_s": cpu,
            "steps_per_s": steps / cpu, "particle_steps_per_s": steps * atoms / cpu,
            "pack_cpu_s": progress["pack"]["cpu_time"],
            "relax_cpu_s": progress["relax"]["cpu_time"], "wall_s": time.time() - start}


def table(runs: pd.DataFrame) -> str:
    def ms(col, fmt):
        return lambda g: (f"{g[col].mean():{fmt}} ± {g[col].std(ddof=1):{fmt}}"
                          if len(g) > 1 else f"{g[col].mean():{fmt}}")
    lines = ["| engine | seeds | settled height (d) | packing fraction | rise time (T) | "
             "height gained (d) | shake steps/s | particle-steps/s |",
             "|---|---|---|---|---|---|---|---|"]
    failed = runs[runs["failed"].notna()] if "failed" in runs else runs.iloc[:0]
    runs = runs.drop(failed.index)
    for engine in ENGINES:
        g = runs[runs["engine"] == engine]
        if not len(g):
            continue
        arrived = g[g["arrived"]]
        when = (", ".join(f"{v:.1f}" for v in arrived["rise_time_periods"])
                + (f" ({ms('rise_time_periods', '.1f')(arrived)})" if len(arrived) > 1 else "")
                + (f"; {len(g) - len(arrived)} not within {int(g['periods'].max())} T"
                   if len(arrived) < len(g) else ""))
        lines.append(f"| {engine} | {len(g)} | {ms('bed_height', '.2f')(g)} | "
                     f"{ms('packing_fraction', '.3f')(g)} | {when} | {ms('rise_d', '.2f')(g)} | "
                     f"{g['steps_per_s'].mean():.0f} | {g['particle_steps_per_s'].mean():.3g} |")
    lines += [f"\n{r['engine']} seed {r['seed']} failed: {r['failed']}" for _, r in failed.iterrows()]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--periods", type=int, default=30)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default="/tmp/three-engines")
    ap.add_argument("--out", default=str(ROOT / "docs" / "study" / "three-engines"))
    args = ap.parse_args(argv)
    jobs = [(e, s, args.periods, args.work) for s in args.seeds for e in ENGINES]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(one, jobs))
    runs = pd.DataFrame(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs.to_csv(out / "runs.csv", index=False, float_format="%.6g")
    text = table(runs)
    (out / "table.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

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
  it tells the time step and the walls apart;
* ``comoving_mesh`` (optional): dt = t_c/10 in the co-moving frame with the study's 64 facets
  standing still: beside ``fast`` it measures the frame alone, beside ``comoving`` the facets.

For every run it records the engine's CPU seconds of the shake, the tracer's height at the rest
samples, the rise in that time, and the rise time (surface rule) when the tracer arrives; the
table compares the two settings seed by seed, and their difference with the seed-to-seed spread.
Results (small: tables and series) go to ``--out`` (default docs/study/fullsize-validation).
"""
from __future__ import annotations

import argparse
import json
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent.parent

from nutshake.io import layout  # noqa: E402
from nutshake.io import readers  # noqa: E402
from nutshake.measure import sampling  # noqa: E402
from nutshake.measure.post import post  # noqa: E402
from nutshake.run import stages  # noqa: E402
from nutshake.derive.config import resolve_config  # noqa: E402
from nutshake.derive.scene import derive_scene, stage_view  # noqa: E402


# The validated cases: the scene of config/thesis.yaml with these changes. Runs of the 4 d case
# keep their first names (bed_seed1, fast_seed1, ...); the others carry the case's name.
CASES = {
    "tracer4": {},
    "tracer3": {"tracer": {"diameter": 3.0}},
    "bidisperse4": {"scene": "bidisperse", "bed": {"grain_count": 3200},
                    "large": {"grain_diameter": 4.0}},
}


# Settings with a longer time step than thesis-fast's t_c/10 (its stability limit, raised to
# it): the setting's name, N in dt = t_c/N, and the frame (lab: the 64 facets moving, as
# `fast`; comoving: the exact cylinder, as `comoving`).
DT_SETTINGS = {"fast_dt6": (6, "lab"), "comoving_dt6": (6, "comoving")}


def _tag(case: str, seed: int) -> str:
    return f"seed{seed}" if case == "tracer4" else f"{case}_seed{seed}"


def base_config(seed: int, case: str = "tracer4") -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "thesis.yaml").read_text())
    cfg.pop("experiments", None)
    for key, value in CASES[case].items():
        cfg[key] = {**cfg.get(key, {}), **value} if isinstance(value, dict) else value
    cfg.update(seed=seed, name=_tag(case, seed))
    cfg["numerics"]["mpi_ranks"] = 1
    cfg["vibration"].update(gamma=3.0, amplitude=2.0)
    return cfg


def _shake_tag(case: str, seed: int, gamma: float) -> str:
    """A shake's name: the bed's, and its Gamma when not the reference's 3."""
    return _tag(case, seed) + ("" if gamma == 3.0 else f"_gamma{gamma:g}")


def setting_config(seed: int, setting: str, periods: int, case: str = "tracer4",
                   early_stop: int | None = None, gamma: float = 3.0) -> dict:
    cfg = base_config(seed, case)
    cfg["vibration"]["gamma"] = gamma      # the bed does not depend on it (same amplitude)
    if setting in ("fast", "comoving", "comoving_mesh", "lammps", "yade", *DT_SETTINGS):
        fast = yaml.safe_load((ROOT / "config" / "thesis-fast.yaml").read_text())
        # `fast`: thesis-fast's former time step, t_c/10, and its cadence in the study's lab
        # frame, its 64 facets moving (thesis-fast itself before the exact cylinder at t_c/6,
        # and still at Gamma 9 and A = 6 d; docs/study/levers). The
        # time step is pinned so that every setting here means what its committed runs were.
        cfg["numerics"] = {**fast["numerics"], "mpi_ranks": 1, "timestep_fraction": 0.1,
                           "max_timestep_fraction": 0.1}
        cfg["vibration"]["frame"] = "lab"
        cfg["run"]["output_interval"] = fast["run"]["output_interval"]
    if setting in DT_SETTINGS:      # a longer time step, t_c/N, the stability limit raised to it
        steps, frame = DT_SETTINGS[setting]
        cfg["numerics"].update(timestep_fraction=1.0 / steps, max_timestep_fraction=1.0 / steps)
        cfg["vibration"]["frame"] = frame
    if setting == "comoving":       # the fast time step in the co-moving frame: exact cylinder
        cfg["vibration"]["frame"] = "comoving"
    if setting == "comoving_mesh":  # the co-moving frame alone: the 64 facets, standing still
        cfg["vibration"]["frame"] = "comoving"
        cfg["container"]["walls"] = "mesh"
    if setting == "lammps":         # LAMMPS (Debian's), lab frame, its exact cylinder moved by
        cfg["engine"] = "lammps"    # fix wall/gran wiggle, on a bed it settled itself
    if setting == "yade":           # YADE (the study's engine), lab frame, its 64 facets moving,
        cfg["engine"] = "yade"      # on the seed's LIGGGHTS-settled bed, settled again in YADE
    # Every setting handles grains thrown over the open rim as config/thesis-fast.yaml does
    # (counted and removed, at most 10): at full size a bidisperse bed's large grains at the
    # surface launch small ones over it (in the first attempt one seed of each setting lost a
    # grain out of the box),
    # and bounds the overlaps as it does (a 4 d grain reaches 0.10 d with either time step).
    fast_checks = yaml.safe_load((ROOT / "config" / "thesis-fast.yaml").read_text())["checks"]
    # The limit of lost grains the committed runs had (thesis-fast's is now 128: two of five
    # Gamma 9 runs reached 64 before their 48th period).
    cfg["checks"] = {**cfg.get("checks", {}), **fast_checks, "max_escapes": 64}
    if setting == "yade":           # the YADE scripts stop at a lost grain (they cannot remove one)
        cfg["checks"].update(escapes="stop")
        cfg["checks"].pop("max_escapes", None)
    cfg["run"].update(periods=periods, checkpoint_interval=periods,
                      early_stop_periods=early_stop)
    cfg["name"] = f"{setting}_{_shake_tag(case, seed, gamma)}"
    return cfg


def _bed_dir(work: Path, seed: int, case: str, setting: str | None = None) -> Path:
    """A seed's settled bed; LAMMPS shakes a bed of its own (its restart files are its own)."""
    return work / (f"bed_{_tag(case, seed)}" + (f"_{setting}" if setting in OWN_BED else ""))


# Settings whose engine shakes a bed of its own: LAMMPS packs and settles it itself (its restart
# files are its own); YADE settles the seed's LIGGGHTS bed again (stages.transfer_bed).
OWN_BED = ("lammps", "yade")


def make_bed(work: Path, seed: int, case: str = "tracer4", setting: str | None = None) -> None:
    """Pack and settle a seed's bed with the study's settings (LAMMPS: thesis-fast's, in its
    own exact cylinder: it has no mesh)."""
    cfg = base_config(seed, case)
    if setting in OWN_BED:
        cfg = setting_config(seed, setting, 1, case)
    scene = derive_scene(resolve_config(cfg), resolved=True)
    root = _bed_dir(work, seed, case, setting)
    if (root / layout.BED_SUMMARY).exists():
        return
    for sub in ("pack", "relax"):
        (root / sub).mkdir(parents=True, exist_ok=True)
    mesh = None
    if stages.needs_mesh(scene):
        mesh = root / layout.CONTAINER_MESH
        stages.write_mesh(scene, mesh)
    if setting == "yade":      # the seed's LIGGGHTS bed, placed as it lay and settled in YADE
        make_bed(work, seed, case)
        stages.transfer_bed(stage_view(scene, "pack"), mesh,
                            _bed_dir(work, seed, case) / layout.BED_DUMP,
                            root / layout.PACK_RESTART)
    else:
        stages.pack(stage_view(scene, "pack"), mesh, root / layout.PACK_RESTART)
    stages.relax(stage_view(scene, "relax"), mesh, root / layout.PACK_RESTART,
                 root / layout.RELAX_RESTART, root / layout.BED_DUMP,
                 root / layout.BED_SUMMARY)


def shake(work: Path, seed: int, setting: str, periods: int, case: str = "tracer4",
          early_stop: int | None = None, gamma: float = 3.0) -> dict:
    scene = derive_scene(resolve_config(setting_config(seed, setting, periods, case, early_stop,
                                                       gamma)), resolved=True)
    bed = _bed_dir(work, seed, case, setting)
    if setting in OWN_BED:
        make_bed(work, seed, case, setting)
    out = work / f"{setting}_{_shake_tag(case, seed, gamma)}"
    done = out / layout.SEGREGATION
    if not done.exists():
        (out / "shake").mkdir(parents=True, exist_ok=True)
        (out / "post").mkdir(parents=True, exist_ok=True)
        mesh = None
        if stages.needs_mesh(scene):
            mesh = out / layout.CONTAINER_MESH
            stages.write_mesh(scene, mesh)
        res = stages.shake(stage_view(scene, "shake"), mesh, bed / layout.RELAX_RESTART,
                           out / layout.SERIES, out / layout.FINAL_DUMP,
                           out / layout.SHAKE_RESTART, bed_file=bed / layout.BED_SUMMARY)
        (out / "shake" / "result.json").write_text(json.dumps(res, default=str))
        post(stage_view(scene, "post"), out / layout.SERIES,
                    bed / layout.BED_SUMMARY, out / layout.TRAJECTORY, done,
                    out / layout.FINAL_DUMP, out / layout.SURFACE)
    import pandas as pd
    row = pd.read_csv(done).iloc[0].to_dict()
    progress = json.loads((out / layout.SHAKE / layout.PROGRESS).read_text())
    table = pd.read_csv(out / layout.TRAJECTORY)
    rest = table[table["rest_sample"]]
    # The plan's estimate for the periods this run shook (nutshake.studies.plan, the same model as
    # `nutshake plan`), to set beside the measured CPU seconds.
    from nutshake.studies import plan as planning
    ran = setting_config(seed, setting, max(1, int(math.ceil(row["periods_run"] - 1e-6))),
                         case, early_stop, gamma)
    planned = planning.stage_seconds(derive_scene(resolve_config(ran), resolved=True), "shake",
                                     bound=True)
    common = {"case": case, "seed": seed, "setting": setting, "periods": periods,
              "plan_cpu_s": planned,
              "periods_run": row["periods_run"],
              "dt": scene["shake"]["timestep"], "frame": scene["vibration"]["frame"],
              "walls": scene["container"]["walls"],
              "shake_steps": int(round(row["periods_run"] * scene["shake"]["steps_per_period"])),
              "cpu_s": progress["cpu_time"], "wall_s": progress.get("elapsed"),
              "rest_samples": int(len(rest)), "bed_height": row["bed_height_before"],
              "escaped_grains": row.get("escaped_grains", 0),
              **{f"lost_{k}": v for k, v in sampling.escape_routes(
                  readers.read_series(out / layout.SERIES)).items() if k != "lost"},
              "rise_time_study_rule_periods": row.get("rise_time_study_rule_periods",
                                                      float("nan"))}
    if scene["scene"] == "bidisperse":     # the answer: the separation gained, the crossing
        return {**common, "start_height": float(rest["separation"].iloc[0]),
                "final_height": float(rest["separation"].iloc[-5:].mean()),
                "rise": float(rest["separation"].iloc[-5:].mean()
                              - rest["separation"].iloc[0]),
                "final_surface": float("nan"),
                "rise_time_surface_periods": row["crossing_time_periods"]}
    if len(rest) < 2:          # Gamma 9: the bed may rest once in 40 periods
        return {**common, "start_height": float("nan"), "final_height": float("nan"),
                "rise": float("nan"), "final_surface": float("nan"),
                "rise_time_surface_periods": row["rise_time_surface_periods"]}
    return {**common,
            "start_height": float(rest["z"].iloc[0]),
            "final_height": float(rest["z"].iloc[-5:].mean()),
            "rise": float(rest["z"].iloc[-5:].mean() - rest["z"].iloc[0]),
            "final_surface": float(rest["surface_height"].iloc[-5:].mean()),
            "rise_time_surface_periods": row["rise_time_surface_periods"]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", type=Path, default=Path("/tmp/nutshake-fullsize"))
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "fullsize-validation")
    ap.add_argument("--periods", type=int, default=20)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--settings", nargs="+", default=["fast", "study"],
                    help="fast, study, comoving, comoving_mesh, lammps, yade, " + ", ".join(DT_SETTINGS))
    ap.add_argument("--case", choices=sorted(CASES), default="tracer4")
    ap.add_argument("--early-stop", type=int, default=None,
                    help="stop a run once its answer has held this many rest samples")
    ap.add_argument("--stage", choices=["beds", "shake", "table"], default="table")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--gamma", type=float, default=3.0,
                    help="the shakes' Gamma (the beds do not depend on it)")
    args = ap.parse_args()
    args.work.mkdir(parents=True, exist_ok=True)
    n = len(args.seeds)
    # Separate processes: the engine's CPU seconds are read with wait4 of its own process.
    with ProcessPoolExecutor(args.jobs) as pool:
        list(pool.map(make_bed, [args.work] * n, args.seeds, [args.case] * n))
        if args.stage == "beds":
            return
        jobs = [(s, st) for st in args.settings for s in args.seeds]
        m = len(jobs)
        rows = list(pool.map(shake, [args.work] * m, [j[0] for j in jobs],
                             [j[1] for j in jobs], [args.periods] * m, [args.case] * m,
                             [args.early_stop] * m, [args.gamma] * m))
    if args.stage == "shake":
        return
    import pandas as pd
    df = pd.DataFrame(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = ("" if args.case == "tracer4" else f"_{args.case}") + (
        "" if args.gamma == 3.0 else f"_gamma{args.gamma:g}")
    df.to_csv(args.out / f"runs{suffix}.csv", index=False, float_format="%.6g")
    bidisperse = CASES[args.case].get("scene") == "bidisperse"
    answer = "separation gained (d)" if bidisperse else "rise in the run (d)"
    timing = "crossing time (T)" if bidisperse else "rise time, surface rule (T)"
    lines = [f"| setting | seed | dt | frame, walls | periods run | shake steps | CPU s | "
             f"plan's CPU s | rest samples | {answer} | {timing} |", "|---" * 11 + "|"]
    for _, r in df.iterrows():
        rt = r["rise_time_surface_periods"]
        lines.append(f"| {r['setting']} | {r['seed']} | {r['dt']:.3g} | {r['frame']}, "
                     f"{r['walls']} | {r['periods_run']:g} | {r['shake_steps']} | "
                     f"{r['cpu_s']:.0f} | {r['plan_cpu_s']:.0f} ({r['plan_cpu_s'] / r['cpu_s'] - 1:+.0%}) | "
                     f"{r['rest_samples']} | {r['rise']:.2f} | "
                     f"{'%.1f' % rt if np.isfinite(rt) else 'not within %g T' % r['periods_run']} |")
    summary = df.groupby("setting").agg(cpu_s=("cpu_s", "mean"), rise=("rise", "mean"),
                                        rise_sd=("rise", "std"),
                                        time=("rise_time_surface_periods", "mean"),
                                        time_sd=("rise_time_surface_periods", "std"))
    lines.append("")
    lines.append(f"| setting | CPU s per run, mean | {answer}, mean ± sd over seeds | "
                 f"{timing}, mean ± sd |")
    lines.append("|---|---|---|---|")
    for st, r in summary.iterrows():
        time = (f"{r['time']:.1f} ± {r['time_sd']:.1f}" if np.isfinite(r["time"])
                else "none within the run")
        lines.append(f"| {st} | {r['cpu_s']:.0f} | {r['rise']:.2f} ± {r['rise_sd']:.2f} | "
                     f"{time} |")
    if {"fast", "study"} <= set(summary.index):
        f, st = summary.loc["fast"], summary.loc["study"]
        lines.append("")
        lines.append(f"fast - study: {f['rise'] - st['rise']:+.2f} d against a combined seed "
                     f"spread of {float(np.hypot(f['rise_sd'], st['rise_sd'])):.2f} d; "
                     + (f"{timing} {f['time'] - st['time']:+.1f} T against "
                        f"{float(np.hypot(f['time_sd'], st['time_sd'])):.1f} T; "
                        if np.isfinite(f["time"]) and np.isfinite(st["time"]) else "")
                     + f"CPU ratio study / fast {st['cpu_s'] / f['cpu_s']:.2f}")
    (args.out / f"table{suffix}.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

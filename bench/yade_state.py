"""The bed's state in YADE (the study's engine) beside LIGGGHTS, on one settled full-size bed.

    .venv/bin/python bench/yade_state.py --work /work/ys [--cases gamma5 wall0.3] [--periods 32]
        [--engines liggghts yade]

Each case is a run of config/thesis-fast.yaml (seed 1): ``gamma5`` the 3 d tracer at Gamma 5,
A = 2 d; ``wall0.3`` the 4 d tracer at Gamma 3 with grain-wall friction 0.3. Its settled bed
is packed and settled by LIGGGHTS exactly as the pipeline does (the experiment's bed scene, so
that bed.json can be set beside the committed one of docs/study/thesis-fast-seed1). Then:

* ``liggghts``: thesis-fast's own shake of that bed (the co-moving frame's exact cylinder at
  t_c/6), PERIODS periods without early stop;
* ``yade``: the bed placed in YADE as it lay (``stages.transfer_bed``), settled again there,
  and shaken in the lab frame, the study's 64 facets moving, at t_c/10 (YADE's backend has no
  co-moving frame), PERIODS periods. The settling after the shake is cut to a few checks: the
  state needs nothing after the last period (a bed still moving after them fails the shake's
  check and leaves its whole series as series.dat.failed, which is read).

The state of each shake (nutshake.measure.state) goes to WORK/state.csv and its per-period
flights to WORK/<case>_<engine>_periods.csv; the small files are copied to --out.
"""
from __future__ import annotations

import argparse
import copy
import json
import shutil
from pathlib import Path

import pandas as pd

from nutshake.figures.trajectory import STATE_COLOURS
from nutshake.figures.style import plt

from nutshake.derive.config import load_yaml
from nutshake.derive.experiments import expand
from nutshake.derive.scene import stage_view
from nutshake.io import layout
from nutshake.io import readers
from nutshake.measure import state
from nutshake.run import stages

ROOT = Path(__file__).resolve().parent.parent
CASES = {
    "gamma5": ("tracer_gamma", "tracer3_gamma5"),
    "wall0.3": ("tracer_wall_friction", "tracer4_mu_gw0.3"),
}
SETTLE_CHECKS = 5


def case_run(case: str, periods: int, engine: str):
    """The run of thesis-fast (seed 1) for a case and an engine: its experiment and run."""
    cfg = load_yaml(ROOT / "config" / "thesis-fast.yaml")
    cfg["seed"] = 1
    cfg["run"].update(periods=periods, early_stop_periods=None, stall_stop_periods=None)
    exp_name, run_name = CASES[case]
    if engine == "yade":
        cfg["engine"] = "yade"
        cfg["vibration"]["frame"] = "lab"
        cfg["numerics"].update(timestep_fraction=0.1, max_timestep_fraction=0.1)
        cfg["checks"].update(escapes="stop")
        cfg["checks"].pop("max_escapes", None)
    cfg["experiments"] = {exp_name: cfg["experiments"][exp_name]}
    cfg.pop("collapse", None)
    exp = expand(cfg)[exp_name]
    run = next(r for r in exp.runs if r.name == run_name)
    return exp, run


def liggghts_bed(work: Path, case: str) -> Path:
    exp, run = case_run(case, 1, "liggghts")
    root = work / case / "bed_liggghts"
    if not (root / layout.BED_SUMMARY).exists():
        bed = exp.beds[run.bed]
        for sub in ("pack", "relax"):
            (root / sub).mkdir(parents=True, exist_ok=True)
        stages.pack(stage_view(bed, "pack"), None, root / layout.PACK_RESTART)
        stages.relax(stage_view(bed, "relax"), None, root / layout.PACK_RESTART,
                     root / layout.RELAX_RESTART, root / layout.BED_DUMP,
                     root / layout.BED_SUMMARY)
    return root


def yade_bed(work: Path, case: str, periods: int) -> tuple[Path, Path]:
    exp, run = case_run(case, periods, "yade")
    source = liggghts_bed(work, case)
    root = work / case / "bed_yade"
    mesh = root / layout.CONTAINER_MESH
    if not (root / layout.BED_SUMMARY).exists():
        bed = exp.beds[run.bed]
        for sub in ("pack", "relax"):
            (root / sub).mkdir(parents=True, exist_ok=True)
        stages.write_mesh(bed, mesh)
        stages.transfer_bed(stage_view(bed, "pack"), mesh, source / layout.BED_DUMP,
                            root / layout.PACK_RESTART)
        stages.relax(stage_view(bed, "relax"), mesh, root / layout.PACK_RESTART,
                     root / layout.RELAX_RESTART, root / layout.BED_DUMP,
                     root / layout.BED_SUMMARY)
    return root, mesh


def shake_folders(work: Path, case: str, engine: str, periods: int) -> tuple[dict, Path, Path]:
    """A shake's scene (YADE's settling after the shake cut to SETTLE_CHECKS), its settled
    bed's folder and its own folder, as :func:`shake` uses them; nothing runs."""
    scene = copy.deepcopy(case_run(case, periods, engine)[1].scene)
    if engine == "yade":
        scene["shake"]["settle_checks"] = SETTLE_CHECKS
    bed = work / case / ("bed_yade" if engine == "yade" else "bed_liggghts")
    return scene, bed, work / case / engine / "shake"


def shake(work: Path, case: str, engine: str, periods: int) -> None:
    """Shake a case's bed with an engine (once: a finished series is kept)."""
    scene, bed, out = shake_folders(work, case, engine, periods)
    if engine == "yade":
        yade_bed(work, case, periods)
        mesh = out / layout.CONTAINER_MESH
        out.mkdir(parents=True, exist_ok=True)
        stages.write_mesh(scene, mesh)
    else:
        liggghts_bed(work, case)
        mesh = None
    series = out / layout.name(layout.SERIES)
    if not series.exists():
        out.mkdir(parents=True, exist_ok=True)
        stages.shake(stage_view(scene, "shake"), mesh, bed / layout.RELAX_RESTART, series,
                     out / layout.name(layout.FINAL_DUMP), out / layout.name(layout.SHAKE_RESTART),
                     bed_file=bed / layout.BED_SUMMARY)


def summarise(work: Path, case: str, engine: str, periods: int) -> dict:
    """The state of a shake from its series (the partial one of a shake stopped in its
    settling after the last period: the state needs nothing after it), with its per-period
    flights written to WORK."""
    scene, bed, out = shake_folders(work, case, engine, periods)
    # The series as the shake left it: whole, still being written (.part), or kept as .failed
    # when the bed was still moving at the end of the cut settling (the shake's check after
    # its last period; every period of the series is whole).
    series = next(p for p in (out / layout.name(layout.SERIES), out / (layout.name(layout.SERIES) + ".part"),
                              out / (layout.name(layout.SERIES) + ".failed")) if p.exists())
    bed_json = json.loads((bed / layout.BED_SUMMARY).read_text())
    periods_table, run_state = state.of_run(readers.read_series(series), scene, bed_json)
    periods_table.to_csv(work / f"{case}_{engine}_periods.csv", index=False,
                         float_format="%.5g")
    progress = json.loads((out / layout.PROGRESS).read_text())
    exp, run = case_run(case, periods, engine)
    return {"case": case, "engine": engine, "experiment": exp.name, "run": run.name,
            "frame": scene["vibration"]["frame"], "timestep": scene["shake"]["timestep"],
            "cpu_s": progress.get("cpu_time"), "elapsed_s": progress.get("elapsed"),
            "bed_height": bed_json["bed_height"],
            "periods": int(periods_table["period"].max()) if len(periods_table) else 0,
            **run_state}


def figure(work: Path, cases, engines, out: Path) -> None:
    """Each case's bed peak flight period by period, one panel per case, an engine a row of
    bars coloured by the period's state."""
    fig, axes = plt.subplots(len(cases), 1, figsize=(7.5, 2.6 * len(cases)), squeeze=False,
                             constrained_layout=True)
    for ax, case in zip(axes[:, 0], cases):
        for k, engine in enumerate(engines):
            path = work / f"{case}_{engine}_periods.csv"
            if not path.exists():
                continue
            table = pd.read_csv(path)
            width = 0.8 / len(engines)
            ax.bar(table["period"] + (k - (len(engines) - 1) / 2) * width, table["peak_height"],
                   width=width, color=[STATE_COLOURS.get(c, "0.5") for c in table["state"]],
                   edgecolor="k" if engine == "yade" else "none", lw=0.3,
                   hatch="//" if engine == "yade" else None)
        ax.set_title(f"{case}: LIGGGHTS (plain bars) and YADE (hatched), the same settled bed",
                     fontsize=8)
        ax.set_ylabel("peak flight (d)", fontsize=8)
    axes[-1, 0].set_xlabel("period")
    seen = list(STATE_COLOURS)
    axes[0, 0].legend([plt.Rectangle((0, 0), 1, 1, color=STATE_COLOURS[c]) for c in seen],
                      seen, fontsize=6, ncol=3, loc="upper right")
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--engines", nargs="+", default=["liggghts", "yade"])
    ap.add_argument("--periods", type=int, default=32)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "yade-state")
    ap.add_argument("--stage", choices=["shake", "table"], default="table",
                    help="shake: run the shakes only; table: run what is missing, then the states")
    args = ap.parse_args()
    if args.stage == "shake":
        for case in args.cases:
            for engine in args.engines:
                shake(args.work, case, engine, args.periods)
        return
    rows = []
    for case in args.cases:
        for engine in args.engines:
            rows.append(summarise(args.work, case, engine, args.periods))
            pd.DataFrame(rows).to_csv(args.work / "state.csv", index=False,
                                      float_format="%.5g")
            print(pd.DataFrame(rows).to_string(index=False), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    figure(args.work, args.cases, args.engines, args.out / "state.png")
    for f in [args.work / "state.csv", *args.work.glob("*_periods.csv")]:
        shutil.copy(f, args.out / f.name)
    for case in args.cases:
        for kind in ("liggghts", "yade"):
            src = args.work / case / f"bed_{kind}" / layout.BED_SUMMARY
            if src.exists():
                shutil.copy(src, args.out / f"{case}_bed_{kind}.json")


if __name__ == "__main__":
    main()

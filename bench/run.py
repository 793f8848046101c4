"""nutshake benchmarks: prints ratios measured side by side in one run (not absolute targets).

    .venv/bin/python bench/run.py [--grains 6400] [--steps 10000] [--quick] [--dry]

``--quick``: 2000 grains (a bed about 6 d deep: the config's own bound refuses one shallower
than the 4 d tracer) and 5000 steps. ``--dry``: build and render every scene the sections
would run (the configs' own checks included), run nothing, and print what would run. An error
is one line (``bench/run.py: ...``), not a traceback.

1. Engine speed on the reference bed (20 d x 60 d, 64 facets, 6400 grains by default): particle
   steps per second of the pack, relax and shake stages on 1 MPI rank, and of the shake on 2
   ranks, with the 2-rank / 1-rank ratio.
2. Dump reading: MB/s of nutshake's DumpReader and of MDAnalysis's LAMMPSDUMP reader on the same
   dump (plain and, for nutshake, gzip), and their ratio.
3. Output volume: bytes per period of the series the shake stage writes, against the bytes per
   period of a full dump of the bed at the same cadence.
4. Pipeline overhead: the default pipeline (shortened) under Snakemake; the share of its wall
   time spent outside the simulator.
5. The free-surface record and the early-stop check (nutshake.measure.sampling): on one settled
   thesis-mini tracer bed (600 grains), the same shake without the upper-layer record, with
   it, and with it and the once-a-period check of the early stop (which never stops here):
   engine CPU seconds (the check's Python processes included) and bytes per period.
6. Config expansion: a sweep of 1000 runs expanded by nutshake (every run validated and derived)
   and dry-run by Snakemake (`snakemake -n`), in seconds.
7. Ranks against jobs (needs --fullsize-bed, a settled 6400-grain bed from
   bench/fullsize_validation.py): the thesis-fast shake of that bed for a few periods on one
   rank alone, on two ranks (processors * * 1), and two such one-rank runs at once, as
   snakemake -j2 runs a sweep: the study's throughput in runs per hour, each way.
8. Neighbour skin (needs --fullsize-bed): the same shake at skins 0.1-0.6 d, one at a time: CPU
   seconds and neighbour-list builds (the lists are exact at every skin: the answer does not
   move, only round-off).
9. Engines and frames at full size (``--only-engines``, or with everything else given
   ``--engines``): config/thesis-fast.yaml's scene (6400 grains, a 4 d tracer, Gamma 3, A = 2
   d, t_c/10), settled once per engine with thesis-fast's settings, then shaken for
   ``--engine-periods`` periods by every engine and frame it has: LIGGGHTS in the lab frame
   (the moving 64-facet mesh), in the co-moving frame with the 64 facets standing still and
   with the exact cylinder; LAMMPS in the lab frame (fix wall/gran wiggle) and the co-moving
   frame (both exact cylinders); YADE in the lab frame (the study's facets). One shake at a
   time: particle-steps per CPU second of the shake's loop, and the ratio to LIGGGHTS's lab
   frame.

Section 1 also shakes the same bed in the co-moving frame (analytic walls, gravity modulated).
"""
from __future__ import annotations

import argparse
import gzip
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from nutshake.io import layout
from nutshake.run import stages
from nutshake.run.local import settle_bed
from nutshake.derive.config import resolve_config
from nutshake.io.readers import DumpReader
from nutshake.derive.scene import derive_scene, stage_view

from engine_log import particle_steps  # noqa: E402  (bench/engine_log.py)

ROOT = Path(__file__).resolve().parent.parent
# The file names a shake deck rendered here (not through nutshake.run.stages) writes to.
DECK_PARTS = {"series_out": layout.name(layout.SERIES) + ".part",
              "final_dump": layout.name(layout.FINAL_DUMP) + ".part",
              "restart_out": layout.name(layout.SHAKE_RESTART) + ".part",
              "checkpoint": layout.CHECKPOINT_GLOB,
              "snapshots": layout.SNAPSHOT_RECORD + ".part"}


def reference_scene(grains: int, shake_steps: int, ranks: int, settle: bool = True,
                    frame: str = "lab") -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "thesis.yaml").read_text())
    cfg.pop("experiments", None)
    cfg["bed"]["grain_count"] = grains
    cfg["numerics"]["mpi_ranks"] = ranks
    cfg["vibration"]["frame"] = frame
    scene = derive_scene(resolve_config(cfg), resolved=True)
    periods = max(1, round(shake_steps / scene["shake"]["steps_per_period"]))
    cfg["run"]["periods"] = periods
    cfg["run"]["checkpoint_interval"] = periods + 1
    if not settle:     # shake only: one short settling check after the shaking
        cfg["run"]["relax_max_time"] = 4 * cfg["run"].get("relax_check_interval", 1.0)
    return derive_scene(resolve_config(cfg), resolved=True)


QUICK_GRAINS = 2000


def measured_shake(scene, mesh, root: Path, out: Path, ranks: int) -> None:
    """A shake for its speed alone: its settling is cut short on purpose (the shake's loop is
    what is timed), so the stage's check that the bed settled again is expected to fail; the
    engine's log, which the rate is read from, is there either way."""
    from nutshake.measure.health import PhysicsError
    try:
        stages.shake(stage_view(scene, "shake"), mesh, root / layout.RELAX_RESTART,
                     out / layout.name(layout.SERIES), out / layout.name(layout.FINAL_DUMP),
                     out / layout.name(layout.SHAKE_RESTART),
                     ranks=ranks, bed_file=root / layout.BED_SUMMARY)
    except PhysicsError as exc:
        if "not at rest after the shake" not in str(exc):
            raise


def dry_run(args) -> None:
    """Every scene the sections would shake, derived and rendered: the configs' checks run,
    the engines do not."""
    from nutshake.run.render import render_deck
    scenes = {"1. reference bed, 1 rank": reference_scene(args.grains, args.steps, 1),
              "1. reference bed, 2 ranks": reference_scene(args.grains, args.steps, 2, False),
              "1. reference bed, co-moving": reference_scene(args.grains, args.steps, 1, False,
                                                             "comoving")}
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments", None)
    cfg["run"].update(periods=args.record_periods, checkpoint_interval=args.record_periods + 1)
    scenes["5. thesis-mini bed"] = derive_scene(resolve_config(cfg), resolved=True)
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    cfg["run"]["periods"] = args.pipeline_periods
    scenes["4. default pipeline"] = derive_scene(resolve_config(cfg), resolved=True)
    for engine, frame, walls in ENGINE_SHAKES:
        scenes[f"9. {engine}, {frame}, {walls}"] = thesis_fast_scene(engine, frame, walls, 2,
                                                                    args.grains, settle=False)
    print("| section | scene | grains | shake steps | deck lines |\n|---|---|---|---|---|")
    for name, sc in scenes.items():
        deck = render_deck(sc["engine"], "shake", stage_view(sc, "shake"), mesh_file=None,
                           restart_in=layout.name(layout.RELAX_RESTART), **DECK_PARTS,
                           resume_step=None, es=None, sr=None)
        print(f"| {name} | {sc['name']} | {sc['bed']['grain_count']} | {sc['shake']['steps']} "
              f"| {len(deck.splitlines())} |")


def main() -> int:
    """The benchmark, with an error as one line."""
    from nutshake.derive.config import ConfigError
    from nutshake.run.engine import EngineError
    from nutshake.measure.health import PhysicsError
    try:
        benchmark()
    except (ConfigError, EngineError, PhysicsError, ValueError, OSError) as exc:
        print(f"bench/run.py: {type(exc).__name__}: {str(exc).splitlines()[0]}",
              file=__import__("sys").stderr)
        return 1
    return 0


def settle(scene, root: Path) -> None:
    """Pack and settle a scene's bed in ``root`` (its mesh too), unless it is there already."""
    if (root / layout.RELAX_RESTART).exists():
        return
    root.mkdir(parents=True, exist_ok=True)
    stages.write_mesh(scene, root / layout.CONTAINER_MESH)
    settle_bed(scene, root, root / layout.CONTAINER_MESH)


def parser() -> argparse.ArgumentParser:
    """The benchmark's options: the scene's size and which sections run."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--grains", type=int, default=6400)
    ap.add_argument("--steps", type=int, default=10000, help="shake steps per measurement")
    ap.add_argument("--quick", action="store_true", help="2000 grains, 5000 steps")
    ap.add_argument("--dry", action="store_true",
                    help="build and render every scene, run nothing")
    ap.add_argument("--work", type=Path, help="reuse the settled bed of an earlier run here")
    ap.add_argument("--pipeline-periods", type=int, default=10,
                    help="periods of the shortened default pipeline (section 4)")
    ap.add_argument("--no-pipeline", action="store_true", help="skip section 4")
    ap.add_argument("--record-periods", type=int, default=20,
                    help="periods of the shakes of section 5")
    ap.add_argument("--no-record", action="store_true", help="skip section 5")
    ap.add_argument("--only-record", action="store_true", help="run sections 5 and 6 only")
    ap.add_argument("--only-planning", action="store_true", help="run section 6 only")
    ap.add_argument("--planning-sizes", type=int, nargs="+", default=[100, 1000, 10000],
                    help="the sweeps' runs in section 6 (default: 100 1000 10000)")
    ap.add_argument("--fullsize-bed", type=Path,
                    help="bed folder of bench/fullsize_validation.py (section 7)")
    ap.add_argument("--only-ranks", action="store_true", help="run section 7 only")
    ap.add_argument("--only-skin", action="store_true", help="run section 8 only")
    ap.add_argument("--only-engines", action="store_true", help="run section 9 only")
    ap.add_argument("--only-snapshots", action="store_true", help="run section 10 only")
    ap.add_argument("--snapshot-periods", type=int, default=10,
                    help="periods of each shake of section 10")
    ap.add_argument("--engines", action="store_true", help="also run section 9 (full size)")
    ap.add_argument("--engine-periods", type=int, default=2,
                    help="periods of each shake of section 9")
    ap.add_argument("--engine-list", nargs="+", default=["liggghts", "lammps", "yade"],
                    help="the engines of section 9")
    ap.add_argument("--pypi-lammps", type=Path, default=None,
                    help="section 9 also shakes with this lmp (the PyPI lammps package's)")
    return ap


def engine_speed(args, work: Path) -> Path:
    """Section 1: LIGGGHTS's particle-steps per second, settling and shaking, on 1 and 2 ranks
    and in the co-moving frame; returns the settled bed's folder."""
    scene = reference_scene(args.grains, args.steps, 1)
    root = work / "bed"
    settle(scene, root)
    rates = {}
    for stage in ("pack", "relax"):
        ps, t = particle_steps(root / stage / "liggghts.log")
        rates[f"{stage}, 1 rank"] = ps / t
    for ranks in (1, 2):
        s = reference_scene(args.grains, args.steps, ranks, settle=False)
        out = work / f"shake{ranks}"
        shutil.rmtree(out, ignore_errors=True)
        measured_shake(s, root / layout.CONTAINER_MESH, root, out, ranks)
        ps, t = particle_steps(out / "liggghts.log", shake_only=True)
        rates[f"shake, {ranks} ranks"] = ps / t
    # The co-moving frame on the same settled bed: analytic walls at rest, gravity modulated.
    s = reference_scene(args.grains, args.steps, 1, settle=False, frame="comoving")
    out = work / "shake_comoving"
    shutil.rmtree(out, ignore_errors=True)
    measured_shake(s, None, root, out, 1)
    ps, t = particle_steps(out / "liggghts.log", shake_only=True)
    rates["shake, co-moving frame, 1 rank"] = ps / t
    print("\n## 1. Engine speed (LIGGGHTS, particle-steps per second)")
    print("| stage | particle-steps/s | ratio to the shake on 1 rank |\n|---|---|---|")
    ref = rates["shake, 1 ranks"]
    for k, v in rates.items():
        print(f"| {k.replace('1 ranks', '1 rank')} | {v:.3g} | {v / ref:.2f} |")

    return root


def dump_reading(work: Path, root: Path) -> str:
    """Section 2: MB/s of the project's dump reader (plain and gzip) against MDAnalysis's;
    returns the settled bed's frame."""
    # A dump of the settled bed repeated into 20 frames.
    frame_text = (root / layout.BED_DUMP).read_text()
    dump = work / "many.dump"
    dump.write_text(frame_text * 20)
    with open(dump, "rb") as src, gzip.open(str(dump) + ".gz", "wb") as dst:
        shutil.copyfileobj(src, dst)
    size_mb = dump.stat().st_size / 1e6
    speeds = {}
    t = time.perf_counter()
    n = sum(f.n_atoms for f in DumpReader(dump))
    speeds["nutshake DumpReader, plain"] = size_mb / (time.perf_counter() - t)
    t = time.perf_counter()
    sum(f.n_atoms for f in DumpReader(str(dump) + ".gz"))
    speeds["nutshake DumpReader, gzip"] = size_mb / (time.perf_counter() - t)
    try:
        import MDAnalysis as mda
        t = time.perf_counter()
        u = mda.Universe(str(dump), format="LAMMPSDUMP", additional_columns=["radius"])
        for ts in u.trajectory:
            ts.positions.sum()
        speeds["MDAnalysis LAMMPSDUMP, plain"] = size_mb / (time.perf_counter() - t)
    except Exception as exc:  # noqa: BLE001 - report, do not fail the benchmark
        print(f"(MDAnalysis not measured: {exc})")
    print(f"\n## 2. Dump reading ({size_mb:.1f} MB, 20 frames of {n // 20} grains)")
    print("| reader | MB/s | ratio to nutshake plain |\n|---|---|---|")
    base = speeds["nutshake DumpReader, plain"]
    for k, v in speeds.items():
        print(f"| {k} | {v:.1f} | {v / base:.2f} |")

    return frame_text


def output_volume(args, work: Path, frame_text: str) -> None:
    """Section 3: bytes a period of the series against a full dump at the same cadence."""
    s1 = reference_scene(args.grains, args.steps, 1, settle=False)
    series = work / "shake1" / layout.name(layout.SERIES)
    if not series.exists():         # kept as .failed: the shortened settling (measured_shake)
        series = work / "shake1" / (layout.name(layout.SERIES) + ".failed")
    periods = s1["shake"]["periods"]
    series_bytes = series.stat().st_size / periods
    frame_bytes = len(frame_text.encode())
    dump_bytes = frame_bytes * s1["shake"]["outputs_per_period"]
    print("\n## 3. Output per period at the output cadence")
    print("| what | bytes per period | ratio |\n|---|---|---|")
    print(f"| series (tracer, centre of mass, health) | {series_bytes:.0f} | 1 |")
    print(f"| full dump of the bed at the same cadence | {dump_bytes:.0f} | "
          f"{dump_bytes / series_bytes:.0f} |")



def benchmark() -> None:
    ap = parser()
    args = ap.parse_args()
    if args.quick:
        args.grains, args.steps = QUICK_GRAINS, 5000
    if args.dry:
        print(f"# nutshake benchmark, dry: {args.grains} grains, shake of about {args.steps} "
              f"steps; the scenes it would run")
        dry_run(args)
        return
    work = args.work or Path(tempfile.mkdtemp(prefix="nutshake-bench-"))
    print(f"# nutshake benchmark: {args.grains} grains, shake of about {args.steps} steps; "
          f"work in {work}")
    if args.only_planning:
        expansion_speed(work, args.planning_sizes)
        return
    if args.only_record:
        record_overhead(work, args.record_periods)
        expansion_speed(work, args.planning_sizes)
        return
    if args.only_ranks:
        ranks_against_jobs(work, args.fullsize_bed)
        return
    if args.only_skin:
        skin_sweep(work, args.fullsize_bed)
        return
    if args.only_snapshots:
        snapshot_cost(work, args.snapshot_periods)
        return
    if args.only_engines:
        engines_at_full_size(work, args.engine_periods, args.engine_list, args.grains,
                             args.pypi_lammps)
        return

    root = engine_speed(args, work)
    frame_text = dump_reading(work, root)
    output_volume(args, work, frame_text)

    # 4. Pipeline overhead: the default pipeline, shortened, run by Snakemake; the time spent
    # outside the simulator (Snakemake, Python start-up, rendering, post-processing, figures)
    # is the total wall time minus the engines' own wall time (from their progress files).
    if not args.no_pipeline:
        pipeline_overhead(work, args.pipeline_periods)
    if not args.no_record:
        record_overhead(work, args.record_periods)
    expansion_speed(work, args.planning_sizes)
    if args.fullsize_bed:
        ranks_against_jobs(work, args.fullsize_bed)
        skin_sweep(work, args.fullsize_bed)
    if args.engines:
        engines_at_full_size(work, args.engine_periods, args.engine_list, args.grains,
                             args.pypi_lammps)


FULLSIZE_SHAKE = """
import sys, json
import fullsize_validation as fv   # run in bench/ (its folder first on the path)
from nutshake.io import layout
from nutshake.run import stages
from nutshake.derive.config import resolve_config
from nutshake.derive.scene import derive_scene, stage_view
from pathlib import Path
ranks, out, numerics = int(sys.argv[1]), Path(sys.argv[2]), json.loads(sys.argv[3])
cfg = fv.setting_config(1, "fast", {periods})
cfg["numerics"].update(numerics, mpi_ranks=ranks)
s = derive_scene(resolve_config(cfg), resolved=True)
bed = Path({bed!r})
mesh = None
if stages.needs_mesh(s):
    mesh = out / layout.CONTAINER_MESH
    stages.write_mesh(s, mesh)
res = stages.shake(stage_view(s, "shake"), mesh, bed / layout.RELAX_RESTART,
                   out / layout.name(layout.SERIES), out / layout.name(layout.FINAL_DUMP),
                     out / layout.name(layout.SHAKE_RESTART), ranks=ranks,
                   bed_file=bed / layout.BED_SUMMARY)
import engine_log
# The shake's periods (a `run` each), from LIGGGHTS's loop summaries.
shake = engine_log.shake_loops(out / "liggghts.log")
print(json.dumps({{"wall": res["wall_time"], "cpu": res["cpu_time"],
                  "shake_loop_s": sum(x["wall"] for x in shake),
                  "shake_steps": sum(x["steps"] for x in shake),
                  "builds": sum(x["builds"] for x in shake),
                  "tracer_z": float(open(out / layout.name(layout.SERIES)).read().split("\\n")[-2].split()[3])}}))
"""


def fullsize_shake(work: Path, bed: Path, name: str, periods: int, ranks: int = 1,
                   numerics: dict | None = None):
    """Start the thesis-fast shake of seed 1's settled full-size bed in its own process (the
    engine's CPU seconds are its own); returns the process, whose last line is JSON."""
    import json
    import subprocess
    import sys
    out = work / "fullsize" / name
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    code = FULLSIZE_SHAKE.format(periods=periods, bed=str(Path(bed).resolve()))
    return subprocess.Popen([sys.executable, "-c", code, str(ranks), str(out.resolve()),
                             json.dumps(numerics or {})], stdout=subprocess.PIPE, text=True,
                            cwd=ROOT / "bench")


def finish(procs) -> list[dict]:
    import json
    return [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in procs]


def ranks_against_jobs(work: Path, bed: Path, periods: int = 4) -> None:
    """Section 7: one run on 1 or 2 ranks, against two 1-rank runs at once."""
    def start(ranks, name):
        return fullsize_shake(work, bed, name, periods, ranks)
    alone = finish([start(1, "alone")])[0]
    two_ranks = finish([start(2, "two_ranks")])[0]
    pair = finish([start(1, "pair_a"), start(1, "pair_b")])
    pair_wall = max(r["wall"] for r in pair)
    rows = [("one run, 1 rank, alone (snakemake -j1, mpi_ranks 1)", alone["wall"], 1),
            ("one run, 2 ranks (snakemake -j2, mpi_ranks 2: one run at a time)",
             two_ranks["wall"], 1),
            ("two 1-rank runs at once (snakemake -j2, mpi_ranks 1)", pair_wall, 2)]
    print(f"\n## 7. Ranks against jobs (thesis-fast shake of a 6400-grain bed, {periods} periods "
          f"and the settling; 2 cores)")
    print("| how | wall s | runs done | runs per hour | ratio to one run alone |\n|---|---|---|---|---|")
    base = 1 / alone["wall"]
    for name, wall, runs in rows:
        print(f"| {name} | {wall:.1f} | {runs} | {3600 * runs / wall:.1f} | "
              f"{runs / wall / base:.2f} |")
    print(f"(CPU s per run: alone {alone['cpu']:.1f}, in a pair {pair[0]['cpu']:.1f} and "
          f"{pair[1]['cpu']:.1f})")


def skin_sweep(work: Path, bed: Path, periods: int = 4,
               skins: tuple = (0.1, 0.2, 0.3, 0.4, 0.6)) -> None:
    """Section 8: the neighbour skin of the full-size shake. With `neigh_modify delay 0` (check
    every step) the lists are exact at any skin, so the skin moves the cost, not the answer: a
    larger one rebuilds less often and checks more pairs a step."""
    rows = {skin: finish([fullsize_shake(work, bed, f"skin{skin}", periods,
                                         numerics={"skin": skin})])[0] for skin in skins}
    base = rows.get(0.2) or next(iter(rows.values()))
    print(f"\n## 8. Neighbour skin (thesis-fast shake of a 6400-grain bed, {periods} periods and "
          f"the settling, 1 rank, one run at a time)")
    print("| skin (d) | shake loop s | steps per neighbour-list build | ratio to skin 0.2 | "
          "engine CPU s, with the settling | tracer z at the end (d) |\n|---|---|---|---|---|---|")
    for skin, r in rows.items():
        print(f"| {skin} | {r['shake_loop_s']:.1f} | {r['shake_steps'] / r['builds']:.1f} | "
              f"{r['shake_loop_s'] / base['shake_loop_s']:.3f} | {r['cpu']:.1f} | "
              f"{r['tracer_z']:.4f} |")


# Section 9's shakes: (engine, frame, walls), each on its engine's own settled bed.
ENGINE_SHAKES = (("liggghts", "lab", "auto"), ("liggghts", "comoving", "mesh"),
                 ("liggghts", "comoving", "auto"), ("lammps", "lab", "auto"),
                 ("lammps", "comoving", "auto"), ("yade", "lab", "auto"))


def thesis_fast_scene(engine: str, frame: str, walls: str, periods: int,
                      grains: int = 6400, settle: bool = True) -> dict:
    """config/thesis-fast.yaml's reference run (4 d tracer, Gamma 3, A = 2 d, seed 1) for one
    engine, frame and wall model, without the early stop. ``settle=False``: the settling
    after the shake is cut to a few checks (only the shake's loop is timed)."""
    cfg = yaml.safe_load((ROOT / "config" / "thesis-fast.yaml").read_text())
    cfg.pop("experiments", None)
    cfg.update(engine=engine, name=f"{engine}_{frame}_{walls}")
    cfg["bed"]["grain_count"] = grains
    cfg["vibration"].update(gamma=3.0, frame=frame)
    cfg["container"]["walls"] = walls
    cfg["run"].update(periods=periods, checkpoint_interval=periods + 1,
                      early_stop_periods=None, stall_stop_periods=None)
    if engine == "yade":          # YADE stops at the first grain that leaves
        cfg["checks"]["escapes"] = "stop"
    if not settle:
        cfg["run"]["relax_max_time"] = 4 * cfg["run"].get("relax_check_interval", 1.0)
    return derive_scene(resolve_config(cfg), resolved=True)


def engines_at_full_size(work: Path, periods: int, engines, grains: int = 6400,
                         pypi_lammps: Path | None = None) -> None:
    """Section 9: particle-steps per CPU second of the full-size shake, per engine and frame,
    one at a time on this machine (with ``pypi_lammps``, LAMMPS's rows again with that
    binary, on a bed it settled itself)."""
    import json
    import os
    rows = []
    shakes = [(e, f, w, None) for e, f, w in ENGINE_SHAKES]
    if pypi_lammps:
        shakes += [(e, f, w, str(pypi_lammps)) for e, f, w in ENGINE_SHAKES if e == "lammps"]
    for engine, frame, walls, binary in shakes:
        if engine not in engines:
            continue
        if binary:
            os.environ["NUTSHAKE_LAMMPS"] = binary
        else:
            os.environ.pop("NUTSHAKE_LAMMPS", None)
        tag = engine + ("_pypi" if binary else "")
        bed_scene = thesis_fast_scene(engine, "lab", "auto", periods, grains)
        root = work / "engines" / f"bed_{tag}"
        mesh = root / layout.CONTAINER_MESH if stages.needs_mesh(bed_scene) else None
        if not (root / layout.BED_SUMMARY).exists():
            for sub in ("pack", "relax"):
                (root / sub).mkdir(parents=True, exist_ok=True)
            if mesh:
                stages.write_mesh(bed_scene, mesh)
            stages.pack(stage_view(bed_scene, "pack"), mesh, root / layout.PACK_RESTART)
            stages.relax(stage_view(bed_scene, "relax"), mesh, root / layout.PACK_RESTART,
                         root / layout.RELAX_RESTART, root / layout.BED_DUMP,
                         root / layout.BED_SUMMARY)
        scene = thesis_fast_scene(engine, frame, walls, periods, grains, settle=False)
        out = work / "engines" / f"{tag}_{frame}_{walls}"
        shutil.rmtree(out, ignore_errors=True)
        out.mkdir(parents=True)
        shake_mesh = None
        if stages.needs_mesh(scene):
            shake_mesh = out / layout.CONTAINER_MESH
            stages.write_mesh(scene, shake_mesh)
        measured_shake(scene, shake_mesh, root, out, 1)
        log = out / f"{engine}.log"
        if engine == "yade":        # no Loop time line: the shake's own steps and CPU seconds
            progress = json.loads((out / layout.PROGRESS).read_text())
            ps, t = scene["shake"]["steps"] * scene["checks"]["atoms"], progress["cpu_time"]
        else:
            ps, t = particle_steps(log, shake_only=True)
        rows.append({"engine": engine + (" (PyPI 2025)" if binary else ""), "frame": frame,
                     "walls": scene["container"]["walls"], "rate": ps / t, "loop_s": t,  # wall s of the loop
                     "steps": scene["shake"]["steps"]})
    if not rows:
        return
    ref = rows[0]["rate"]
    print(f"\n## 9. Engines and frames at full size (thesis-fast, {grains} grains and a 4 d "
          f"tracer, Gamma 3, {periods} periods, 1 rank, one shake at a time)")
    print("| engine | frame | walls | shake steps | loop s | particle-steps/s | ratio to "
          "the first row |\n|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['engine']} | {r['frame']} | {r['walls']} | {r['steps']} | "
              f"{r['loop_s']:.1f} | {r['rate']:.3g} | {r['rate'] / ref:.2f} |")
    print("(YADE's row: the shake stage's CPU seconds, start-up and the cut settling included.)")


def expansion_speed(work: Path, sizes=(100, 1000, 10000)) -> None:
    """Section 6: planning a sweep of 100, 1000 and 10 000 runs, side by side: nutshake's
    expansion alone, and Snakemake's dry run of `all` (the whole planning a user waits for)."""
    import subprocess
    import sys

    import os
    import shutil as sh

    from nutshake.derive.experiments import expand
    print("\n## 6. Planning a sweep (the default scene, Gamma x 10 seeds)")
    work.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if sh.which("scontrol"):
        # Snakemake's SLURM executor plugin asks `scontrol show config` when it loads, at
        # every start: where SLURM's client has no controller to ask that waits for the
        # client's timeout. Measured here, then kept out of the planning's figures (a conf
        # that answers at once: the plugin's question is the site's, not the planning's).
        t = time.perf_counter()
        subprocess.run(["scontrol", "show", "config"], capture_output=True, timeout=60)
        print(f"(`scontrol show config` on this machine: {time.perf_counter() - t:.1f} s, "
              f"paid by every Snakemake start; left out below)")
        conf = work / "slurm-none.conf"
        conf.write_text("ClusterName=none\nSlurmctldHost=localhost\nMessageTimeout=1\n")
        env["SLURM_CONF"] = str(conf)
    print("| runs | nutshake.derive.experiments.expand (s) | snakemake -n all (s) | again, the "
          "view records written (s) | jobs planned | exit |\n|---|---|---|---|---|---|")
    for runs in sizes:
        cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
        cfg["experiments"] = {"big": {"sweep": {
            "vibration.gamma": [2.0 + 0.001 * i for i in range(runs // 10)],
            "seed": list(range(1, 11))}}}
        cfg.setdefault("limits", {})["max_runs"] = max(runs, 1000)
        t = time.perf_counter()
        n = len(expand(cfg)["big"].runs)
        t_expand = time.perf_counter() - t
        path = work / f"sweep{runs}.yaml"
        path.write_text(yaml.safe_dump(cfg))
        # A fresh folder, then again with the stages' view records there; three times over
        # (once for 10 000 runs), the median and the range printed: a dry run of a few
        # seconds moves by a second or two between two starts on a shared machine.
        times, codes = ([], []), set()
        for _ in range(3 if runs <= 1000 else 1):
            shutil.rmtree(work / f"sweep{runs}", ignore_errors=True)
            for first_or_again in times:
                t = time.perf_counter()
                proc = subprocess.run([sys.executable, "-m", "snakemake", "-s",
                                       str(ROOT / "Snakefile"), "-d", str(work / f"sweep{runs}"),
                                       "-n", "all", "--configfile", str(path)],
                                      capture_output=True, text=True, env=env)
                first_or_again.append(time.perf_counter() - t)
                codes.add(proc.returncode)
        total = [line.split()[-1] for line in proc.stdout.splitlines()
                 if line.startswith("total")]
        cells = [f"{np.median(t):.1f}" + (f" ({min(t):.1f}-{max(t):.1f})" if len(t) > 1 else "")
                 for t in times]
        print(f"| {n} | {t_expand:.1f} | {cells[0]} | {cells[1]} | "
              f"{total[-1] if total else '?'} | {', '.join(map(str, sorted(codes)))} |",
              flush=True)


def record_overhead(work: Path, periods: int) -> None:
    """Section 5: what the free-surface record and the early-stop check cost."""
    import json

    from nutshake.run.engine import run_deck
    from nutshake.run.render import render_deck
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments", None)
    cfg["name"] = "record_bench"
    cfg["run"].update(periods=periods, checkpoint_interval=periods + 1, early_stop_periods=None)
    scene = derive_scene(resolve_config(cfg), resolved=True)
    root = work / "mini_bed"
    if not (root / layout.RELAX_RESTART).exists():
        for sub in ("pack", "relax"):
            (root / sub).mkdir(parents=True, exist_ok=True)
        stages.pack(stage_view(scene, "pack"), None, root / layout.PACK_RESTART)
        stages.relax(stage_view(scene, "relax"), None, root / layout.PACK_RESTART,
                     root / layout.RELAX_RESTART, root / layout.BED_DUMP,
                     root / layout.BED_SUMMARY)
    bed = json.loads((root / layout.BED_SUMMARY).read_text())
    rows = {}
    # (a) the shake deck without the record: rendered with no record, run as it is.
    out = work / "record_none"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    view = stage_view(scene, "shake")
    deck = render_deck("liggghts", "shake", view, mesh_file=None,
                       restart_in=str((root / layout.RELAX_RESTART).resolve()),
                       **DECK_PARTS, resume_step=None, es=None, sr=None)
    res = run_deck(deck, out, engine="liggghts", stage="shake", run="record_none",
                   outputs=[layout.name(layout.SERIES), layout.name(layout.FINAL_DUMP), layout.name(layout.SHAKE_RESTART)],
                   total_steps=scene["shake"]["steps"])
    rows["no record"] = (res["cpu_time"], 0, 0)
    # (b) with the record; (c) with the record and the early-stop check every period.
    for name, stay in (("record", None), ("record + early-stop check", periods + 1)):
        cfg["run"]["early_stop_periods"] = stay
        s = derive_scene(resolve_config(cfg), resolved=True)
        out = work / ("record_" + ("check" if stay else "only"))
        shutil.rmtree(out, ignore_errors=True)
        res = stages.shake(stage_view(s, "shake"), None, root / layout.RELAX_RESTART,
                           out / layout.name(layout.SERIES), out / layout.name(layout.FINAL_DUMP),
                     out / layout.name(layout.SHAKE_RESTART),
                           bed_file=root / layout.BED_SUMMARY)
        rows[name] = (res["cpu_time"], res["surface_record_bytes"] / periods,
                      res["surface_record_gz_bytes"] / periods)
    base = rows["no record"][0]
    print(f"\n## 5. Free-surface record and early-stop check ({scene['bed']['grain_count']} "
          f"grains, {periods} periods, {scene['shake']['outputs_per_period']} outputs a period; "
          f"settled surface {bed['surface_height']:.2f} d)")
    print("| shake | engine CPU s (incl. settling) | ratio | record bytes/period | "
          "gzipped |\n|---|---|---|---|---|")
    for k, (cpu, raw, gz) in rows.items():
        print(f"| {k} | {cpu:.1f} | {cpu / base:.3f} | {raw:.0f} | {gz:.0f} |")


def snapshot_cost(work: Path, periods: int) -> None:
    """Section 10: what the default config's snapshots (run.snapshot_interval) cost: the
    default scene shaken from one settled bed with the config's snapshot cadence and without
    snapshots, side by side (the order alternated over two rounds)."""
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    every = cfg["run"].get("snapshot_interval")
    cfg["name"] = "snapshot_bench"
    cfg["run"].update(periods=periods, checkpoint_interval=periods + 1,
                      early_stop_periods=None)
    root = work / "default_bed"
    base = derive_scene(resolve_config({**cfg, "run": {**cfg["run"],
                                                       "snapshot_interval": None}}),
                        resolved=True)
    settle(base, root)
    cpu: dict[str, list[float]] = {"no snapshots": [], f"a snapshot every {every} periods": []}
    size = 0
    for round_ in range(2):
        names = list(cpu) if round_ == 0 else list(cpu)[::-1]
        for name in names:
            interval = None if name == "no snapshots" else every
            s = derive_scene(resolve_config({**cfg, "run": {**cfg["run"],
                                                            "snapshot_interval": interval}}),
                             resolved=True)
            out = work / f"snapshots_{'on' if interval else 'off'}"
            shutil.rmtree(out, ignore_errors=True)
            res = stages.shake(stage_view(s, "shake"), root / layout.CONTAINER_MESH,
                               root / layout.RELAX_RESTART, out / layout.name(layout.SERIES),
                               out / layout.name(layout.FINAL_DUMP), out / layout.name(layout.SHAKE_RESTART),
                               bed_file=root / layout.BED_SUMMARY)
            cpu[name].append(res["cpu_time"])
            snap = out / layout.name(layout.SNAPSHOTS)
            if interval and snap.exists():
                size = snap.stat().st_size
    ref = np.mean(cpu["no snapshots"])
    print(f"\n## 10. Snapshots of the default config ({base['bed']['grain_count']} grains, "
          f"{periods} periods, two rounds)")
    print("| shake | engine CPU s, each round | ratio | snapshot bytes per period (gzipped) |"
          "\n|---|---|---|---|")
    for name, values in cpu.items():
        per = size / periods if name != "no snapshots" else 0
        print(f"| {name} | {', '.join(f'{v:.1f}' for v in values)} | "
              f"{np.mean(values) / ref:.3f} | {per:.0f} |")


def pipeline_overhead(work: Path, periods: int) -> None:
    import json
    import subprocess
    import sys
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    cfg["run"]["periods"] = periods
    cfg["run"]["early_stop_periods"] = None
    pdir = work / "pipeline"
    shutil.rmtree(pdir, ignore_errors=True)
    pdir.mkdir(parents=True)
    (pdir / "params.yaml").write_text(yaml.safe_dump(cfg))
    t = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                           "-d", str(pdir), "-j1", "all", "--configfile",
                           str(pdir / "params.yaml")], capture_output=True, text=True)
    total = time.perf_counter() - t
    if proc.returncode != 0:
        print(f"\n(pipeline not measured: snakemake failed)\n{proc.stderr[-2000:]}")
        return
    engine = {}
    for p in (pdir / layout.RESULTS).rglob(layout.PROGRESS):
        stage = p.parent.name
        engine[stage] = engine.get(stage, 0.0) + json.loads(p.read_text())["elapsed"]
    inside = sum(engine.values())
    print(f"\n## 4. Pipeline wall time (default scene, {periods} periods, snakemake -j1 all)")
    print("| part | seconds | share |\n|---|---|---|")
    for stage, sec in engine.items():
        print(f"| simulator: {stage} | {sec:.1f} | {sec / total:.1%} |")
    print(f"| outside the simulator (Snakemake, rendering, post-processing, figures) | "
          f"{total - inside:.1f} | {(total - inside) / total:.1%} |")
    print(f"| total | {total:.1f} | 100% |")


if __name__ == "__main__":
    raise SystemExit(main())

"""The results tree, every file named once.

Every other module (the rules, the local runner, the plan, the CLI, the collectors, the
benchmarks) builds the paths of a results folder from here; ``tests/test_architecture.py``
fails on a results file's name spelled anywhere else. The tree (docs/outputs.md says what each
file holds)::

    results/<experiment>/
        segregation.csv, summary.csv         a row per run; the summary over seeds
        figures/<figure>.png                 the experiment's figures
        beds/<bed>/                          a settled bed, shared by the runs that shake it
            container.stl                    the wall as a mesh (mesh walls only)
            pack/pack.restart                the poured bed
            relax/relax.restart, bed.dump, bed.json    the settled bed, its snapshot, summary
            views/<stage>.<key>.json         the view of the scene each stage ran from
        runs/<run>/
            scene.json                       every derived value of the run's scene
            shake/series.dat, final.dump, shake.restart, surface.dump.gz
            post/trajectory.csv, segregation.csv, flights.csv
            plots/trajectory.png, slice.png
            views/<stage>.<key>.json
        earlier/runs/<run>.<hash>/, earlier/beds/<bed>.<hash>/   results an edit replaced
    results/collapse/collapse.csv, collapse_fits.csv, collapse.png

Each stage folder (``pack/``, ``relax/``, ``shake/``, ``post/``) holds its ``rule.log`` and,
for the simulations, ``benchmark.tsv``, ``progress.json`` and its engine's deck and log.

The paths are strings when the folder is a string (a Snakemake pattern with wildcards such as
``results/{exp}/runs/{run}``) and :class:`~pathlib.Path` objects when it is a path.
"""
from __future__ import annotations

from pathlib import Path
from typing import Union

Folder = Union[str, Path]

RESULTS = "results"
EARLIER = "earlier"
VIEWS = "views"
BEDS = "beds"
RUNS = "runs"
FIGURES = "figures"
COLLAPSE = "collapse"

# Stage folders.
PACK, RELAX, SHAKE, POST, PLOTS = "pack", "relax", "shake", "post", "plots"

# The files of a bed folder.
CONTAINER_MESH = "container.stl"
PACK_RESTART = f"{PACK}/pack.restart"
RELAX_RESTART = f"{RELAX}/relax.restart"
BED_DUMP = f"{RELAX}/bed.dump"
BED_SUMMARY = f"{RELAX}/bed.json"
# The settled bed's files' checksums, as its relax wrote them.
SETTLED_RECORD = f"{RELAX}/settled.json"
# The settled bed a shake reads, by name inside relax/.
SETTLED_FILES = tuple(Path(p).name for p in (RELAX_RESTART, BED_DUMP, BED_SUMMARY))

# The files of a run folder.
SCENE = "scene.json"
SERIES = f"{SHAKE}/series.dat"
FINAL_DUMP = f"{SHAKE}/final.dump"
SHAKE_RESTART = f"{SHAKE}/shake.restart"
SURFACE = f"{SHAKE}/surface.dump.gz"
SNAPSHOTS = f"{SHAKE}/snapshots.dump.gz"
SNAPSHOT_SERIES = f"{SHAKE}/snapshots.pvd"
SNAPSHOT_FRAMES = f"{SHAKE}/snapshots"
TRAJECTORY = f"{POST}/trajectory.csv"
SEGREGATION = f"{POST}/segregation.csv"
FLIGHTS = f"{POST}/flights.csv"
TRAJECTORY_FIGURE = f"{PLOTS}/trajectory.png"
SLICE_FIGURE = f"{PLOTS}/slice.png"
STOPPED = "STOPPED.md"

# Inside a stage folder.
RULE_LOG = "rule.log"
BENCHMARK = "benchmark.tsv"
PROGRESS = "progress.json"
# The shake's checkpoints and their manifest, its engine's raw records (compressed to SURFACE
# and SNAPSHOTS), the early stop's plan and the file that asks a shake to stop by hand.
CHECKPOINT_GLOB = "checkpoint.*.restart"
CHECKPOINT_PATTERN = r"checkpoint\.(\d+)\.restart"
CHECKPOINT_MANIFEST = "checkpoint.json"
SURFACE_RECORD = Path(SURFACE).name[: -len(".gz")]
SNAPSHOT_RECORD = Path(SNAPSHOTS).name[: -len(".gz")]
EARLY_STOP_PLAN = "early_stop.plan.json"
EARLY_STOP_STATE = "early_stop.state.json"
EARLY_STOP_LOG = "early_stop.log"
HAND_STOP = "stop_by_hand"
# The machine's measured throughput, which the plan reads.
CALIBRATION = f"{RESULTS}/calibration.json"

# The files of an experiment folder.
EXPERIMENT_TABLE = "segregation.csv"
EXPERIMENT_SUMMARY = "summary.csv"
# The seeds each setting has been given (config seeds; nutshake.studies.seeds).
SEED_RECORD = "seeds.json"
TRADEOFF_FILES = {"runs": "tradeoff_runs.csv", "table": "tradeoff.csv", "figure": "pareto.png",
                  "summary": "recommended.txt"}
COLLAPSE_FILES = {"table": "collapse.csv", "fits": "collapse_fits.csv",
                  "figure": "collapse.png"}


def join(folder: Folder, name: str) -> Folder:
    """``name`` under ``folder``: a string for a string (a pattern), a path for a path."""
    return Path(folder) / name if isinstance(folder, Path) else f"{folder}/{name}"


def checkpoint_name(step: int) -> str:
    """A shake checkpoint's file name, at the step it was written."""
    return CHECKPOINT_GLOB.replace("*", str(int(step)))


def vtk_of(dump: Folder) -> Folder:
    """The legacy VTK file a snapshot (``*.dump``) is converted to."""
    return (Path(dump).with_suffix(".vtk") if isinstance(dump, Path)
            else str(dump)[: -len(".dump")] + ".vtk")


def stage_log(folder: Folder, stage: str) -> Folder:
    return join(folder, f"{stage}/{RULE_LOG}")


def stage_benchmark(folder: Folder, stage: str) -> Folder:
    return join(folder, f"{stage}/{BENCHMARK}")


def stage_progress(folder: Folder, stage: str) -> Folder:
    return join(folder, f"{stage}/{PROGRESS}")


def experiment_dir(experiment: str, results: Folder = RESULTS) -> Folder:
    return join(results, experiment)


def bed_dir(experiment: str, bed: str, results: Folder = RESULTS) -> Folder:
    return join(results, f"{experiment}/{BEDS}/{bed}")


def run_dir(experiment: str, run: str, results: Folder = RESULTS) -> Folder:
    return join(results, f"{experiment}/{RUNS}/{run}")


def experiment_table(experiment: str, results: Folder = RESULTS) -> Folder:
    return join(experiment_dir(experiment, results), EXPERIMENT_TABLE)


def experiment_summary(experiment: str, results: Folder = RESULTS) -> Folder:
    return join(experiment_dir(experiment, results), EXPERIMENT_SUMMARY)


def experiment_figure(experiment: str, figure: str, results: Folder = RESULTS) -> Folder:
    """An experiment's figure by name (trajectories, segregation_time, paths, ...)."""
    return join(experiment_dir(experiment, results), f"{FIGURES}/{figure}.png")


def experiment_file(experiment: str, name: str, results: Folder = RESULTS) -> Folder:
    """Another file of an experiment's folder (a log, a derived figure's table)."""
    return join(experiment_dir(experiment, results), name)


def collapse_file(key: str, results: Folder = RESULTS) -> Folder:
    return join(results, f"{COLLAPSE}/{COLLAPSE_FILES[key]}")


def tradeoff_file(experiment: str, key: str, results: Folder = RESULTS) -> Folder:
    return join(experiment_dir(experiment, results), TRADEOFF_FILES[key])


def experiment_tables(results: Folder) -> list[Path]:
    """Every experiment's table in a results folder."""
    return sorted(Path(results).glob(f"*/{EXPERIMENT_TABLE}"))


def view_file(folder: Folder, stage: str, key: str) -> str:
    """The record of a stage's view of the scene, under its key."""
    return f"{folder}/{VIEWS}/{stage}.{key}.json"




# The first output of each stage: present once the stage has run.
FIRST_OUTPUT = {"pack": PACK_RESTART, "relax": RELAX_RESTART, "shake": SERIES,
                "post": SEGREGATION}


def name(path: str) -> str:
    """A file's name without its stage folder: inside the stage's work folder, or in a study's
    collected folder (``docs/study/<study>/<run>/``), where a run's small files lie flat."""
    return Path(path).name


# The files a committed study keeps gzipped (docs/study): a run's series and trajectory, the
# bulk of its size; read through stored() and nutshake.io.readers.
PACKED = (name(SERIES), name(TRAJECTORY))


def stored(path: Folder) -> Path:
    """A file as a committed study keeps it: ``path``, or ``path.gz`` where the study stores it
    compressed (docs/study keeps a run's series and trajectory gzipped); ``path`` when neither
    is there (the reader then names it)."""
    path = Path(path)
    if path.exists() or path.suffix == ".gz":
        return path
    packed = path.with_name(path.name + ".gz")
    return packed if packed.exists() else path


def stored_glob(folder: Folder, pattern: str) -> list[Path]:
    """The files matching ``pattern`` under ``folder``, plain or gzipped, named as plain."""
    folder = Path(folder)
    found = set(folder.glob(pattern))
    found |= {p.with_name(p.name[: -len(".gz")]) for p in folder.glob(pattern + ".gz")}
    return sorted(found)

# Shared helpers: config validation, the experiments' runs and beds, input/param functions.
import functools
import gc
import sys
from pathlib import Path

# Planning makes a few hundred thousand objects that live until the end (the runs' scenes,
# Snakemake's jobs and files), and CPython's cyclic collector walks them all again and again
# as they grow: a fifth of a 1000-run sweep's plan (docs/benchmarks.md, section 6). It is off
# while the workflow is parsed and the DAG built, on again where the jobs start (`onstart`
# below; a dry run ends before).
gc.disable()

sys.path.insert(0, workflow.basedir)

from snakemake.exceptions import WorkflowError

from nutshake.studies.resources import mem_mb, mpi_resource, runtime_minutes
from nutshake.derive.config import ConfigError, defaults_unlike, load_yaml
from nutshake.io import layout
from nutshake.io.files import file_sha256
from nutshake.run.render import template_files
from nutshake.run.settled import DamagedBed, check_results as check_settled_beds
from nutshake.derive.scene import stage_view
from nutshake.derive.experiments import run_files, same_runs, table_rows
from nutshake.derive.vibration import run_vibration
from nutshake.run import replaced
from nutshake.run.workflow import load_experiments, tradeoff_runs as _tradeoff_runs

try:
    # The trade-off study has a config of its own (target `tradeoff`, not part of `all`).
    _EXPERIMENTS = load_experiments(config, getattr(workflow, "configfiles", None) or [],
                                    Path(workflow.basedir) / "config" / "tradeoff.yaml")
except ConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None
MAIN_EXPERIMENTS = _EXPERIMENTS.main

# A config given on the command line is said as it was read: several are merged (a key in a
# later file replaces the earlier's), and keys it leaves to the schema's defaults where the
# default scene sets another value are named (a user who copied some sections only).
_GIVEN = [str(p) for p in (workflow.overwrite_configfiles or [])]
if len(_GIVEN) > 1:
    print(f"nutshake: config files merged in this order, a key in a later one replacing the "
          f"earlier's: {', '.join(_GIVEN)}", file=sys.stderr)
if _GIVEN and not any(Path(p).resolve() == (Path(workflow.basedir) / "config" / "params.yaml")
                      .resolve() for p in _GIVEN):
    _UNLIKE = defaults_unlike(config, load_yaml(Path(workflow.basedir) / "config"
                                                / "params.yaml"))
    if _UNLIKE:
        print(f"nutshake: {', '.join(_GIVEN)} leaves {len(_UNLIKE)} key(s) to the schema's "
              f"defaults, unlike config/params.yaml: " + "; ".join(_UNLIKE), file=sys.stderr)
# The experiments whose rise times the target `collapse` puts against A omega and Gamma.
COLLAPSE = list(config.get("collapse") or [])
TRADEOFF_EXPERIMENTS = _EXPERIMENTS.tradeoff
EXPERIMENTS = _EXPERIMENTS.all
# Runs that are the very simulation of an earlier one (the study's friction rule makes the
# wall-friction sweep's 0.5, 0.7 and 0.9 one run): simulated once, read by every experiment.
SAME = same_runs(MAIN_EXPERIMENTS)

def _one_of(names):
    """A wildcard constraint matching exactly these names (nothing when there are none)."""
    import re
    return "|".join(re.escape(n) for n in names) or "(?!x)x"


# Tracer and bidisperse experiments shake with different outputs (the tracer's upper-layer
# record), so their shake rules are told apart by the experiment wildcard.
TRACER_EXPERIMENTS = _one_of(n for n, e in EXPERIMENTS.items() if e.scene_kind == "tracer")
BIDISPERSE_EXPERIMENTS = _one_of(n for n, e in EXPERIMENTS.items() if e.scene_kind != "tracer")
# Experiments whose every run writes snapshots have them written as a ParaView series by the
# post (two jobs a run); where only some runs write them, a job of their own does it.
_SNAPSHOTS = {n: [bool(r.scene["shake"]["snapshot_every"]) for r in e.runs]
              for n, e in EXPERIMENTS.items()}
SERIES_EXPERIMENTS = _one_of(n for n, s in _SNAPSHOTS.items() if s and all(s))
NO_SERIES_EXPERIMENTS = _one_of(n for n, s in _SNAPSHOTS.items() if not (s and all(s)))
SOME_SERIES_EXPERIMENTS = _one_of(n for n, s in _SNAPSHOTS.items() if any(s) and not all(s))

RESULTS = layout.RESULTS
if Path(RESULTS).exists() and not Path(RESULTS).is_dir():
    raise WorkflowError(f"'{Path(RESULTS).resolve()}' is a file, where the results folder "
                        f"should be: move it away (nothing was run)")

# Finished results made from another scene than the config's now (an edit under the same
# name), read from the results folder itself: named at the start (a dry run too) and moved
# under <experiment>/earlier/ when a run that remakes them starts, before any job removes an
# output. (The stages re-run through their view records: `view_record` below.)
_REPLACED = (replaced.find_replaced(MAIN_EXPERIMENTS, RESULTS, SAME)
             if workflow.is_main_process else [])
if _REPLACED:
    print(f"nutshake: {len(_REPLACED)} finished result(s) were made from another scene than "
          f"the config's; a run that remakes them keeps them under "
          f"<experiment>/{layout.EARLIER}/ first: " + "; ".join(r.line() for r in _REPLACED),
          file=sys.stderr)


onstart:
    gc.enable()
    if not workflow.touch:
        _jobs = list(workflow.dag.needrun_jobs())
        _read = [str(f) for j in _jobs for f in j.input]
        _remade = [str(f) for j in _jobs for f in j.output]
        for line in replaced.keep(replaced.planned(_REPLACED, _remade), _read, _remade):
            print(f"nutshake: kept {line}", file=sys.stderr)
        replaced.drop_other_views(_read)
        for _job in _jobs:
            if _job.rule.name == "post":
                # A post record written before records kept the scene: the scene added where
                # a post is to run (no cost to planning; its time kept).
                replaced.add_scene(_job.input.view, RUNS[(_job.wildcards.exp,
                                                          _job.wildcards.run)].scene)


# A settled bed damaged or edited since its relax wrote it is named here, before Snakemake
# removes the outputs of the shakes that read it: once, where the workflow starts (a job that
# parses the workflow again on a cluster node does not hash every bed again).
try:
    if workflow.is_main_process:
        check_settled_beds(RESULTS)
except DamagedBed as exc:
    raise WorkflowError(f"damaged settled bed: {exc}") from None
RUNS = {(e.name, r.name): r for e in EXPERIMENTS.values() for r in e.runs}
BEDS = {(e.name, b): s for e in EXPERIMENTS.values() for b, s in e.beds.items()}

wildcard_constraints:
    exp="[A-Za-z0-9][A-Za-z0-9_.-]*",
    bed="[A-Za-z0-9][A-Za-z0-9_.-]*",
    run="[A-Za-z0-9][A-Za-z0-9_.-]*",

BED_DIR = layout.bed_dir("{exp}", "{bed}", RESULTS)
RUN_DIR = layout.run_dir("{exp}", "{run}", RESULTS)


def bed_path(name):
    """A file of the bed folder (a pattern with the exp and bed wildcards)."""
    return layout.join(BED_DIR, name)


def run_path(name):
    """A file of the run folder (a pattern with the exp and run wildcards)."""
    return layout.join(RUN_DIR, name)


def bed_scene(wildcards):
    return BEDS[(wildcards.exp, wildcards.bed)]


def run_scene(wildcards):
    return RUNS[(wildcards.exp, wildcards.run)].scene


@functools.lru_cache(maxsize=None)
def _bed_view(exp, bed, stage):
    return stage_view(BEDS[(exp, bed)], stage)


@functools.lru_cache(maxsize=None)
def _run_view(exp, run, stage):
    return stage_view(RUNS[(exp, run)].scene, stage)


def view_key(stage):
    """params: the key of the stage's view of the scene (every physical value the stage uses),
    the name of the record it reads its view from (`view_record`): Snakemake's params trigger
    sees an edit in 12 characters, not in the whole view."""
    def key(wildcards):
        return Path(view_record(stage)(wildcards)).name.split(".")[1]
    return key


def bed_of(wildcards):
    """The settled bed a run shakes."""
    bed = RUNS[(wildcards.exp, wildcards.run)].bed
    return layout.bed_dir(wildcards.exp, bed, RESULTS)


def bed_mesh(wildcards):
    """The container mesh of a bed, if its walls are a mesh (none for analytic walls)."""
    if BEDS[(wildcards.exp, wildcards.bed)]["container"]["walls"] != "mesh":
        return []
    return layout.join(layout.bed_dir(wildcards.exp, wildcards.bed, RESULTS), layout.CONTAINER_MESH)


def run_mesh(wildcards):
    if RUNS[(wildcards.exp, wildcards.run)].scene["container"]["walls"] != "mesh":
        return []
    return layout.join(bed_of(wildcards), layout.CONTAINER_MESH)


@functools.lru_cache(maxsize=None)
def _digest_of(engine, stage):
    return tuple((p.name, file_sha256(p)[:16]) for p in template_files(engine, stage))


def _template_digest(scene, stage):
    """The templates of a stage's deck by content (none for post, which renders no deck)."""
    return {} if stage == "post" else dict(_digest_of(scene["engine"], stage))


def view_record(stage):
    """input: the record of the stage's view of the scene and of its deck templates' content,
    named by their key (nutshake.run.replaced): a config or template edit names another record,
    written at the workflow's start newer than the stage's outputs, so the stage runs again,
    judged from the results folder alone (no Snakemake record needed). A stage that has no
    output yet gets its record where the plan first asks for it (no job of its own: a sweep
    plans as many jobs as it simulates and figures). The templates are not inputs: a fresh
    clone's template files are newer than a results folder restored into it, and their
    modification time says nothing about what the decks print."""
    def path(wildcards):
        return _view_record_of(_stage_key(wildcards, stage), stage)
    return path


def _stage_key(wildcards, stage):
    """(experiment, "bed" or "run", its name): what a stage's view is of."""
    if stage in ("pack", "relax"):
        return (wildcards.exp, "bed", wildcards.bed)
    return (wildcards.exp, "run", wildcards.run)


def _kept_scene(of, stage):
    """The whole scene a stage's record keeps: the post's (its run's scene.json), else none."""
    return RUNS[(of[0], of[2])].scene if stage == "post" else None


@functools.lru_cache(maxsize=None)
def _view_of(of, stage):
    """(the view, its templates' digest, the folder, the record's path) of a stage."""
    exp, kind, name = of
    if kind == "bed":
        scene, view = BEDS[(exp, name)], _bed_view(exp, name, stage)
        folder = layout.bed_dir(exp, name, RESULTS)
    else:
        scene, view = RUNS[(exp, name)].scene, _run_view(exp, name, stage)
        folder = layout.run_dir(exp, name, RESULTS)
    digest = _template_digest(scene, stage)
    return view, digest, folder, layout.view_file(folder, stage, replaced.view_key(view, digest))


@functools.lru_cache(maxsize=None)
def _view_record_of(of, stage):
    view, digest, _, record = _view_of(of, stage)
    if workflow.is_main_process and not Path(record).exists():
        # A stage with no output yet (its outputs on disk were given their record at the
        # start, below): written where the plan first asks for it, by the main process alone.
        replaced.write_view(view, digest, record, _kept_scene(of, stage))
    return record


# The stages' outputs already on disk whose view the config now changes get the record of the
# new view here, newer than them (nutshake.run.replaced.ensure_view): Snakemake plans them by
# modification time, with or without its own record of the earlier run.
if workflow.is_main_process and Path(RESULTS).is_dir():
    _stages = [((*k[:1], "bed", k[1]), s) for k in BEDS for s in ("pack", "relax")]
    _stages += [((*k[:1], "run", k[1]), s) for k in RUNS if k not in SAME
                for s in ("shake", "post")]
    _renew = {(r.start_folder.as_posix(), r.first_stage) for r in _REPLACED}
    for _of, _stage in _stages:
        _view, _digest, _folder, _record = _view_of(_of, _stage)
        if Path(_folder).is_dir():
            replaced.ensure_view(_record, _view, _digest,
                                 layout.join(_folder, layout.FIRST_OUTPUT[_stage]),
                                 renew=(Path(_folder).as_posix(), _stage) in _renew,
                                 scene=_kept_scene(_of, _stage))


def _per_bed(value_of):
    """A pack's or relax's threads or resource: one value where every bed gives the same (as a
    sweep's do: nothing to evaluate job by job while planning), else a function of the job."""
    values = {value_of(scene) for scene in BEDS.values()}
    if len(values) == 1:
        return values.pop()
    return lambda wildcards: value_of(BEDS[(wildcards.exp, wildcards.bed)])


def _per_run(value_of):
    """A shake's threads or resource: one value where every run gives the same, else a function
    of the job."""
    values = {value_of(run.scene) for run in RUNS.values()}
    if len(values) == 1:
        return values.pop()
    return lambda wildcards: value_of(RUNS[(wildcards.exp, wildcards.run)].scene)


def _ranks(scene):
    return scene["numerics"]["mpi_ranks"]


bed_ranks, run_ranks = _per_bed(_ranks), _per_run(_ranks)


def experiment_runs(name, pattern):
    """``pattern`` (a path under the run directory) for every run of an experiment: a run that
    is the same simulation as an earlier one is read from that one's directory."""
    return run_files(RESULTS, EXPERIMENTS[name], SAME, pattern)


def simulated_beds(name):
    """The beds of an experiment that some run of it shakes in its own directory."""
    return sorted({r.bed for r in EXPERIMENTS[name].runs if (name, r.name) not in SAME})


def all_targets():
    """Every experiment's tables and figures: they read every run's post, which writes the
    run's tables, scene file and figures (and, where every run of the experiment writes
    snapshots, their series) in one job, so a run's own files are not named one by one (a
    sweep's target names a few files an experiment, not five a run); the series of an
    experiment where only some runs write snapshots are named, made by a job of their own."""
    out = []
    for name, exp in MAIN_EXPERIMENTS.items():
        out += [layout.experiment_table(name, RESULTS), layout.experiment_summary(name, RESULTS),
                layout.experiment_figure(name, "trajectories", RESULTS)]
        if exp.x_key:
            out.append(layout.experiment_figure(name, "segregation_time", RESULTS))
        if exp.scene_kind == "tracer":
            out.append(layout.experiment_figure(name, "paths", RESULTS))
        if exp.figure:
            out.append(layout.experiment_figure(name, exp.figure, RESULTS))
        # The shake's snapshots as a ParaView time series, where only some runs write them.
        if not all(_SNAPSHOTS[name]):
            out += snapshot_series(name, exp)
    if COLLAPSE:
        out.append(layout.collapse_file("figure", RESULTS))
    return out


def derived_info(name):
    """Per run of an experiment: what its derived figure needs (nutshake.studies.collapse)."""
    return {r.name: {"size_across": r.scene["container"]["half_width"] * 2.0,
                     "density_ratio": r.scene["tracer"]["density"] / r.scene["bed"]["density"],
                     "tracer_radius": r.scene["tracer"]["radius"],
                     "start": r.scene["tracer"]["start"]}
            for r in EXPERIMENTS[name].runs}


def vtk_targets():
    out = []
    for name, exp in MAIN_EXPERIMENTS.items():
        out += [layout.vtk_of(layout.join(layout.bed_dir(name, b, RESULTS), layout.BED_DUMP))
                for b in simulated_beds(name)]
        out += experiment_runs(name, layout.vtk_of(layout.FINAL_DUMP))
        out += snapshot_series(name, exp)
    return out


def snapshot_series(name, exp):
    """The ParaView series of an experiment's runs that write snapshots (run.snapshot_interval)."""
    return [layout.join(layout.run_dir(name, r.name, RESULTS), layout.SNAPSHOT_SERIES)
            for r in exp.runs
            if r.scene["shake"]["snapshot_every"] and (name, r.name) not in SAME]


def tradeoff_runs(name):
    """What the trade-off report reads for each run (nutshake.run.workflow.tradeoff_runs)."""
    return _tradeoff_runs(EXPERIMENTS[name], RESULTS)


# --- input, params and resource functions of the rules (named, one place) -------------------

def bed_container(wildcards):
    """params of container_mesh: the bed's container."""
    return {"container": bed_scene(wildcards)["container"]}


bed_mpi, run_mpi = _per_bed(mpi_resource), _per_run(mpi_resource)
bed_mem_mb, run_mem_mb = _per_bed(mem_mb), _per_run(mem_mb)


def runtime_of(stage):
    """The runtime resource of a simulation stage (nutshake.studies.resources), longer at each
    retry."""
    def runtime(wildcards, attempt):
        scene = run_scene(wildcards) if stage == "shake" else bed_scene(wildcards)
        return runtime_minutes(scene, stage, attempt)
    return runtime


def shake_inputs(wildcards):
    """input of the shake (one function: a sweep plans a shake a run): its view's record, the
    container mesh if any, and the settled bed's restart and summary."""
    return {"view": view_record("shake")(wildcards), "mesh": run_mesh(wildcards),
            "restart": settled_file(layout.RELAX_RESTART)(wildcards),
            "bed": settled_file(layout.BED_SUMMARY)(wildcards)}


def post_inputs(wildcards):
    """input of the post besides the shake's outputs: its view's record, the settled bed's
    summary and dump (the slice figure's "before"), and a tracer run's upper-layer record."""
    bed = bed_of(wildcards)
    return {"view": view_record("post")(wildcards),
            "bed": layout.join(bed, layout.BED_SUMMARY),
            "before": layout.join(bed, layout.BED_DUMP),
            "surface": run_surface_record(wildcards)}


def settled_file(name):
    """A file of the settled bed a run shakes (``name``: a bed folder's file in nutshake.io.layout).
    """
    def path(wildcards):
        return layout.join(bed_of(wildcards), name)
    return path


def of_every_run(pattern):
    """``pattern`` under every run of the experiment of the wildcards."""
    def paths(wildcards):
        return experiment_runs(wildcards.exp, pattern)
    return paths


def run_surface_record(wildcards):
    """The upper-layer record of a tracer run (none for a bidisperse one)."""
    if run_scene(wildcards)["scene"] != "tracer":
        return []
    return [layout.join(layout.run_dir(wildcards.exp, wildcards.run, RESULTS), layout.SURFACE)]


def run_snapshots(wildcards):
    return layout.join(layout.run_dir(wildcards.exp, wildcards.run, RESULTS), layout.SNAPSHOTS)


def experiment_info(wildcards):
    """What an experiment's figures need: its runs, keys and extent."""
    e = EXPERIMENTS[wildcards.exp]
    return {"name": e.name, "kind": e.scene_kind, "swept": e.swept, "x": e.x_key,
            "group": e.group_key, "runs": [r.name for r in e.runs],
            "periods": max(r.scene["shake"]["periods"] for r in e.runs),
            "radius": max(r.scene["container"]["half_width"] for r in e.runs),
            "periodic": any(r.scene["container"]["shape"] == "periodic_box" for r in e.runs)}


def derived_runs(wildcards):
    return derived_info(wildcards.exp)


def experiment_title(wildcards):
    return f"{wildcards.exp}: {EXPERIMENTS[wildcards.exp].description}"


def experiment_swept(wildcards):
    return EXPERIMENTS[wildcards.exp].swept


def experiment_run_values(wildcards):
    """[name, bed, swept values, the run it is simulated as ("experiment/run", or None)]
    per run of the experiment."""
    return table_rows(EXPERIMENTS[wildcards.exp], SAME)


def tradeoff_results(wildcards):
    return [r["result"] for r in tradeoff_runs(wildcards.exp)]


def tradeoff_beds(wildcards):
    return sorted({r["bed"] for r in tradeoff_runs(wildcards.exp)})


def tradeoff_params(wildcards):
    return tradeoff_runs(wildcards.exp)


def tradeoff_reference(wildcards):
    return EXPERIMENTS[wildcards.exp].reference

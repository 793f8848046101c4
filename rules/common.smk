# Shared helpers: config validation, the derived scenes, and the input/param functions.
import sys
from pathlib import Path

sys.path.insert(0, workflow.basedir)

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from nutshake.config import SCHEMA_PATH, ConfigError, resolve_config
from nutshake.render import template_path
from nutshake.scene import derive_scene, stage_view

try:
    RESOLVED = resolve_config(config)
    validate(RESOLVED, str(SCHEMA_PATH))
    SCENES = {RESOLVED["name"]: derive_scene(RESOLVED, resolved=True)}
except ConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

RESULTS = "results"

wildcard_constraints:
    run="[A-Za-z0-9][A-Za-z0-9_.-]*",


def scene_of(wildcards):
    return SCENES[wildcards.run]


def stage_params(stage):
    """params: function giving the stage's view of the scene (every physical value it uses)."""
    return lambda wildcards: stage_view(SCENES[wildcards.run], stage)


def templates(stage):
    """The deck template of a stage and the shared macros, so a template edit re-runs it."""
    def inputs(wildcards):
        engine = SCENES[wildcards.run]["engine"]
        return [str(template_path(engine, stage)), str(template_path(engine, stage).with_name("_common.j2"))]
    return inputs


def ranks(wildcards):
    return SCENES[wildcards.run]["numerics"]["mpi_ranks"]


def all_targets():
    out = []
    for run in SCENES:
        out += [
            f"{RESULTS}/{run}/scene.json",
            f"{RESULTS}/{run}/post/tracer.csv",
            f"{RESULTS}/{run}/post/rise_time.csv",
            f"{RESULTS}/{run}/plots/tracer_z.png",
        ]
    return out

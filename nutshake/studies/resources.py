"""Resources of the simulation jobs for Snakemake executors (local or SLURM).

The runtime of a stage is the plan's upper bound (:mod:`nutshake.studies.plan`: the stage's steps
and grains at the throughput measured on this project's machine, for its engine, walls and state,
with 0.9 parallel efficiency per doubling of the MPI ranks; the relaxation up to run.relax_max_time,
the shake to its last period). Estimates are doubled, plus 10 minutes, so that a job is not killed
for running a little slow; ``NUTSHAKE_RUNTIME_SCALE`` (default 1) multiplies them for a site whose
cores are slower or faster than this project's. A job that SLURM kills for its time limit is retried
(the profile's ``retries``) with 4 times the runtime, and its shake resumes from its last
checkpoint.
"""
from __future__ import annotations

import math
import os
from typing import Mapping

from nutshake.studies import plan as _plan
from nutshake.studies.plan import n_atoms


RETRY_RUNTIME_FACTOR = 4


def runtime_minutes(scene: Mapping, stage: str, attempt: int = 1) -> int:
    """Minutes to ask the scheduler for: the bound, doubled, plus 10 minutes (times the site's
    NUTSHAKE_RUNTIME_SCALE), and RETRY_RUNTIME_FACTOR times more at each retry."""
    seconds = _plan.stage_seconds(scene, stage, bound=True)
    scale = float(os.environ.get("NUTSHAKE_RUNTIME_SCALE", "1"))
    first = max(1, int(math.ceil(scale * (2.0 * seconds / 60.0 + 10.0))))
    return first * RETRY_RUNTIME_FACTOR ** (max(1, int(attempt)) - 1)


def mpi_resource(scene: Mapping) -> str:
    """The job's ``mpi`` resource, which the SLURM executor reads: "srun" for a multi-rank
    simulation (an MPI job: the job runs in its allocation's batch step and the engine starts
    its ranks with srun), "" for a one-rank one (a plain one-task job; the executor refuses an
    MPI job of one task). The engine's launcher is chosen where it runs (nutshake.run.engine:
    srun inside a SLURM job, mpirun elsewhere), so this resource changes nothing locally."""
    return "srun" if int(scene["numerics"]["mpi_ranks"]) > 1 else ""


def mem_mb(scene: Mapping) -> int:
    return 1000 + n_atoms(scene) // 10

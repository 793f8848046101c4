"""Resources of the simulation jobs for Snakemake executors (local or SLURM).

The runtime of a stage is the plan's estimate (:mod:`nutshake.plan`: the stage's steps and
grains at the throughput measured on this project's machine, for its engine, walls and state,
with 0.9 parallel efficiency per doubling of the MPI ranks), the relaxation counted up to
run.relax_max_time. Estimates are doubled, plus 10 minutes, so that a job is not killed for
running a little slow.
"""
from __future__ import annotations

import math
import os
from typing import Mapping

from . import plan as _plan
from .plan import n_atoms, stage_steps  # noqa: F401  (re-exported for the rules)


def runtime_minutes(scene: Mapping, stage: str) -> int:
    seconds = _plan.stage_seconds(scene, stage, bound=(stage == "relax"))
    return int(math.ceil(2.0 * seconds / 60.0 + 10.0))


def mem_mb(scene: Mapping) -> int:
    return 1000 + n_atoms(scene) // 10


def ranks_for_job(configured: int, threads: int | None) -> int:
    """MPI ranks a job runs: inside a SLURM allocation, its tasks; elsewhere the configured
    ranks capped by the job's threads, so that `snakemake -j2` never oversubscribes 2 cores."""
    if os.environ.get("SLURM_NTASKS"):
        return max(1, int(os.environ["SLURM_NTASKS"]))
    return max(1, min(int(configured), int(threads))) if threads else max(1, int(configured))

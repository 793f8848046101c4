"""Resources of the simulation jobs for Snakemake executors (local or SLURM).

The runtime of a stage is estimated from its step count and the number of grains at the engine
speed measured on this project's reference machine (LIGGGHTS 3.8 and LAMMPS 2021, one core):
about 5e6 particle-steps per second for a dense bed (850 steps/s for 6400 grains at rest), and a
parallel efficiency of 0.9 per doubling of the MPI ranks. Estimates are doubled, plus 10 minutes,
so that a job is not killed for running a little slow.
"""
from __future__ import annotations

import math
import os
from typing import Mapping

PARTICLE_STEPS_PER_SECOND = 5.0e6
EFFICIENCY_PER_DOUBLING = 0.9


def n_atoms(scene: Mapping) -> int:
    big = 1 if scene["scene"] == "tracer" else scene["large"]["grain_count"]
    return int(scene["bed"]["grain_count"]) + int(big)


def stage_steps(scene: Mapping, stage: str) -> int:
    if stage == "pack":
        return int(scene["pack"]["steps"]) * 2
    if stage == "relax":
        return int(scene["relax"]["max_steps"])
    if stage == "shake":
        return int(scene["shake"]["steps"]) + scene["shake"]["settle_checks"] * \
            int(scene["relax"]["check_steps"])
    raise ValueError(stage)


def speed(ranks: int) -> float:
    """Particle-steps per second on ``ranks`` MPI ranks."""
    doublings = math.log2(max(1, ranks))
    return PARTICLE_STEPS_PER_SECOND * ranks * EFFICIENCY_PER_DOUBLING ** doublings


def runtime_minutes(scene: Mapping, stage: str) -> int:
    ranks = int(scene["numerics"]["mpi_ranks"])
    seconds = stage_steps(scene, stage) * n_atoms(scene) / speed(ranks)
    return int(math.ceil(2.0 * seconds / 60.0 + 10.0))


def mem_mb(scene: Mapping) -> int:
    return 1000 + n_atoms(scene) // 10


def ranks_for_job(configured: int, threads: int | None) -> int:
    """MPI ranks a job runs: inside a SLURM allocation, its tasks; elsewhere the configured
    ranks capped by the job's threads, so that `snakemake -j2` never oversubscribes 2 cores."""
    if os.environ.get("SLURM_NTASKS"):
        return max(1, int(os.environ["SLURM_NTASKS"]))
    return max(1, min(int(configured), int(threads))) if threads else max(1, int(configured))

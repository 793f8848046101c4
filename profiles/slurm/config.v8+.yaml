# Snakemake 9 profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --profile profiles/slurm all --configfile config/thesis-fast.yaml
#
# What your site must fill in or check (the only lines to edit):
#   slurm_account, slurm_partition   below, under default-resources;
#   slurm-status-command             squeue works without accounting as long as the cluster's
#                                    MinJobAge (scontrol show config) is a few minutes; with
#                                    accounting (slurmdbd) `sacct` is the more robust choice;
#   NUTSHAKE_RUNTIME_SCALE           (environment, default 1) if your cores are much slower or
#                                    faster than a 2020s desktop core.
#
# What it does: only the simulations (pack, relax, shake) go to SLURM; the light jobs run where
# Snakemake runs (the Snakefile's localrules). A simulation asks for numerics.mpi_ranks tasks of
# one CPU each (tasks = ranks, threads = 1): a one-rank scene is a plain one-task job, a
# multi-rank one runs its engine with `srun -n <ranks>` inside its allocation. Its runtime and
# memory come from nutshake.cluster (the plan's bound, doubled, plus 10 minutes). A job that
# fails, or that SLURM kills for its time limit, is resubmitted once (retries: 1) with 4 times
# the runtime, and a shake resumes from its last checkpoint; with slurm-requeue SLURM itself
# requeues a job whose node failed or that was preempted.
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
keep-going: true
rerun-incomplete: true
slurm-requeue: true
slurm-status-command: squeue
default-resources:
  slurm_account: "CHANGE-ME"
  slurm_partition: "CHANGE-ME"
  mem_mb: 1000
  runtime: 30
set-threads:
  pack: 1
  relax: 1
  shake: 1
  shake_tracer: 1

# Snakemake 9 profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --profile profiles/slurm all --configfile config/thesis.yaml
# Every simulation job asks for numerics.mpi_ranks tasks of one CPU each (tasks = ranks,
# threads = 1) and runs the engine with `srun -n <ranks>`; its runtime (minutes) and memory are
# estimated by nutshake.cluster from the scene's step count and grain count. Set your account
# and partition below (or with --default-resources on the command line).
executor: slurm
jobs: 200
latency-wait: 60
retries: 1
keep-going: true
rerun-incomplete: true
default-resources:
  slurm_account: "CHANGE-ME"
  slurm_partition: "CHANGE-ME"
  mem_mb: 1000
  runtime: 30
  mpi: "srun"
set-threads:
  pack: 1
  relax: 1
  shake: 1
set-resources:
  pack:
    mpi: "srun"
  relax:
    mpi: "srun"
  shake:
    mpi: "srun"
  shake_tracer:
    mpi: "srun"

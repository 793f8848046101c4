# Snakemake 9 profile for one machine: `snakemake --profile profiles/local all`.
# Simulation jobs take numerics.mpi_ranks cores each (threads = MPI ranks), so `cores` bounds
# the ranks running at once and nothing is oversubscribed.
cores: 2
keep-going: true
rerun-incomplete: true
printshellcmds: true
default-resources:
  mpi: "mpirun"

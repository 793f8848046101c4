# nutshake's workflow profile: Snakemake 9 loads profiles/default (next to the Snakefile) by
# itself for every run of this workflow, `make run` included, and lays it over any --profile
# (profiles/slurm too), so it holds only what every run wants:
#   - keep-going: one failed simulation does not stop the others of a sweep;
#   - rerun-incomplete: after an interruption (even SIGKILL) the same command resumes; the shake
#     restarts from its last checkpoint (README, "Interrupted runs").
# The engine is started with mpirun on one machine (srun under the SLURM profile, which sets the
# `mpi` resource); `-j` (cores) stays on the command line: `snakemake -j2 all`.
keep-going: true
rerun-incomplete: true
printshellcmds: true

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
# A stage re-runs when its inputs are newer than its outputs (mtime), among them the record of
# its view of the scene and of its templates' content (views/, docs/outputs.md), or when its
# params changed (the key of that view: every value its deck or its post-processing reads).
# Not on Snakemake's `code` trigger (a script under scripts/ newer than the outputs: those are
# short calls into the package, and a fresh clone's scripts are newer than a results folder
# restored into it) nor its `input` trigger (the set of input files changed: every input path
# here follows from the scene, whose key the params carry), so that results made before the
# view records existed, or restored into a clone, are not re-run for a record's sake
# (docs/reliability.md).
rerun-triggers: [mtime, params, software-env]

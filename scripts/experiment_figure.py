from nutshake.figures import experiment
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    experiment.experiment_figure(snakemake.params.figure, snakemake.params.experiment,
                                 snakemake.input.table, snakemake.input.trajectories,
                                 snakemake.output.figure)

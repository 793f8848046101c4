from nutshake import plot
from nutshake.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    plot.experiment_figure(snakemake.params.figure, snakemake.params.experiment,
                           snakemake.input.table, snakemake.input.trajectories,
                           snakemake.output.figure)

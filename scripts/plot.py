from nutshake.figures import trajectory as run_figure
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    run_figure.figure(snakemake.params.scene, snakemake.input.table, snakemake.input.result,
                      snakemake.output.figure, flights_file=snakemake.input.flights)

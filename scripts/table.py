from nutshake.measure import tables
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    tables.experiment_table(snakemake.input.results, snakemake.params.runs,
                            snakemake.params.swept, snakemake.output.table,
                            snakemake.output.summary)

from nutshake.studies import tradeoff
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    tradeoff.tradeoff_report(snakemake.params.runs, snakemake.params.reference,
                             snakemake.output.runs, snakemake.output.table,
                             snakemake.output.figure, snakemake.output.summary)

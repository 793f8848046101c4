from nutshake import stages
from nutshake.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    stages.figure(snakemake.params.scene, snakemake.input.table, snakemake.input.result,
                  snakemake.output.figure)

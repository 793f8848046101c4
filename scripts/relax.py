from nutshake.run import stages
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    stages.relax(snakemake.params.scene, snakemake.input.mesh or None, snakemake.input.restart,
                 snakemake.output.restart, snakemake.output.bed_dump, snakemake.output.bed,
                 ranks=snakemake.threads)

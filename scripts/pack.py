from nutshake.run import stages
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    stages.pack(snakemake.params.scene, snakemake.input.mesh or None, snakemake.output.restart,
                ranks=snakemake.threads)

from nutshake.run import stages
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    stages.write_mesh(snakemake.params.scene, snakemake.output.mesh)

from nutshake.figures import slices
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    slices.bed_slices(snakemake.params.scene, snakemake.input.before, snakemake.input.after,
                      snakemake.output.figure)

from nutshake import plot
from nutshake.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    plot.bed_slices(snakemake.params.scene, snakemake.input.before, snakemake.input.after,
                    snakemake.output.figure)

from nutshake.run import stages
from nutshake.run.replaced import read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    view = read_view(snakemake.input.view)
    stages.relax(view, snakemake.input.mesh or None, snakemake.input.restart,
                 snakemake.output.restart, snakemake.output.bed_dump, snakemake.output.bed,
                 ranks=snakemake.threads)

from nutshake.run import stages
from nutshake.run.replaced import read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    view = read_view(snakemake.input.view)
    stages.pack(view, snakemake.input.mesh or None, snakemake.output.restart,
                ranks=snakemake.threads)

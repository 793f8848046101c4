from nutshake.run import stages
from nutshake.run.replaced import read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    view = read_view(snakemake.input.view)
    stages.shake(view, snakemake.input.mesh or None, snakemake.input.restart,
                 snakemake.output.series, snakemake.output.final_dump,
                 snakemake.output.restart, ranks=snakemake.threads,
                 bed_file=snakemake.input.bed,
                 surface_out=snakemake.output.get("surface"))

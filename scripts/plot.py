from nutshake.figures import slices
from nutshake.figures import trajectory as run_figure
from nutshake.run.replaced import read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    view = read_view(snakemake.input.view)
    run_figure.figure(view, snakemake.input.table, snakemake.input.result,
                      snakemake.output.trajectory, flights_file=snakemake.input.flights)
    slices.bed_slices(view, snakemake.input.before, snakemake.input.after,
                      snakemake.output.slice)

from nutshake.figures import vtk
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    vtk.dump_to_vtk(snakemake.input.dump, snakemake.output.vtk)

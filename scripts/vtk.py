from nutshake import vtk
from nutshake.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    vtk.dump_to_vtk(snakemake.input.dump, snakemake.output.vtk)

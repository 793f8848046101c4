from nutshake.figures import vtk
from nutshake.run.replaced import read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]) as log:
    view = read_view(snakemake.input.view)
    times = vtk.dump_to_pvd(snakemake.params.snapshots, view,
                            snakemake.output.pvd)
    log.info("%d snapshots, t = %.4g to %.4g periods", len(times), times[0] if times else 0,
             times[-1] if times else 0)

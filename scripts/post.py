from pathlib import Path

from nutshake.figures import slices, vtk
from nutshake.figures import trajectory as run_figure
from nutshake.measure.post import post
from nutshake.run.stages import release_shake_kit, write_scene
from nutshake.run.replaced import read_scene, read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]) as log:
    view = read_view(snakemake.input.view)
    out = snakemake.output
    post(view, snakemake.input.series, snakemake.input.bed,
         out.table, out.result, snakemake.input.final_dump,
         snakemake.input.surface[0] if snakemake.input.surface else None,
         flights_out=out.flights)
    write_scene(read_scene(snakemake.input.view), out.scene)
    run_figure.figure(view, out.table, out.result, out.trajectory, flights_file=out.flights)
    slices.bed_slices(view, snakemake.input.before, snakemake.input.final_dump, out.slice)
    if "pvd" in out.keys():
        times = vtk.dump_to_pvd(snakemake.params.snapshots, view, out.pvd)
        log.info("%d snapshots as a ParaView series, t = %.4g to %.4g periods", len(times),
                 times[0] if times else 0, times[-1] if times else 0)
    release_shake_kit(Path(snakemake.input.series).parent)

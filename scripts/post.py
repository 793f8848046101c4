from pathlib import Path

from nutshake.measure.post import post
from nutshake.run.stages import release_shake_kit, write_scene
from nutshake.run.replaced import read_scene, read_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    view = read_view(snakemake.input.view)
    post(view, snakemake.input.series, snakemake.input.bed,
         snakemake.output.table, snakemake.output.result, snakemake.input.final_dump,
         snakemake.input.surface[0] if snakemake.input.surface else None,
         flights_out=snakemake.output.flights)
    write_scene(read_scene(snakemake.input.view), snakemake.output.scene)
    release_shake_kit(Path(snakemake.input.series).parent)

from pathlib import Path

from nutshake.measure.post import post
from nutshake.run.stages import release_shake_kit
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    post(snakemake.params.scene, snakemake.input.series, snakemake.input.bed,
         snakemake.output.table, snakemake.output.result, snakemake.input.final_dump,
         snakemake.input.surface[0] if snakemake.input.surface else None,
         flights_out=snakemake.output.flights)
    release_shake_kit(Path(snakemake.input.series).parent)

from nutshake.run import stages
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    stages.post(snakemake.params.scene, snakemake.input.series, snakemake.input.bed,
                snakemake.output.table, snakemake.output.result, snakemake.input.final_dump,
                snakemake.input.surface[0] if snakemake.input.surface else None,
                flights_out=snakemake.output.flights)

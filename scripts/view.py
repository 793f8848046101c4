from nutshake.run.replaced import write_view
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]):
    write_view(snakemake.params.record["view"], snakemake.params.record["templates"],
               snakemake.output.record)

from nutshake.studies import collapse
from nutshake.run.workflow import rule_logging

with rule_logging(snakemake.log[0]) as log:
    fits = collapse.write_collapse(dict(zip(snakemake.params.experiments, snakemake.input.tables)),
                                   snakemake.params.vibrations, snakemake.output.table,
                                   snakemake.output.fits, snakemake.output.figure)
    log.info("collapse:\n%s", fits.to_string(index=False))

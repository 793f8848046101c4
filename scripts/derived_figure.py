from nutshake.studies import collapse
from nutshake.io.files import atomic_path
from nutshake.run.workflow import rule_logging

import pandas as pd

with rule_logging(snakemake.log[0]):
    rows = collapse.derived_figure(snakemake.wildcards.figure,
                                   pd.read_csv(snakemake.input.table), snakemake.params.runs,
                                   snakemake.params.title, snakemake.output.figure)
    with atomic_path(snakemake.output.table) as tmp:
        rows.to_csv(tmp, index=False, float_format="%.6g")

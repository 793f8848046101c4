# nutshake: vibrated-bed DEM pipeline (pack -> relax -> shake -> post -> plot).
# This file only wires: config, validation, one rule file per stage, and the target rule.
from snakemake.utils import min_version

min_version("9.0")

configfile: "config/params.yaml"

include: "rules/common.smk"
include: "rules/pack.smk"
include: "rules/relax.smk"
include: "rules/shake.smk"
include: "rules/post.smk"
include: "rules/plot.smk"


rule all:
    input:
        all_targets(),
    default_target: True

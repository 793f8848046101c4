# nutshake: vibrated-bed DEM pipeline (pack -> relax -> shake -> post -> plot).
# This file only wires: config, validation, one rule file per stage, and the target rule.
from snakemake.utils import min_version

min_version("9.0")

# The default scene, unless configs are given with --configfile (they replace it, not merge).
if not workflow.overwrite_configfiles:

    configfile: "config/params.yaml"


# The HTML report (snakemake --report): the workflow's description above its categories.
report: "report/workflow.rst"


include: "rules/common.smk"
include: "rules/pack.smk"
include: "rules/relax.smk"
include: "rules/shake.smk"
include: "rules/post.smk"
include: "rules/plot.smk"
include: "rules/tradeoff.smk"


# The light jobs run where Snakemake runs, also with the SLURM profile: only the simulations
# (pack, relax, shake) go to the scheduler.
localrules:
    all,
    vtk,
    tradeoff,
    tradeoff_report,
    container_mesh,
    post,
    post_series,
    experiment_table,
    experiment_trajectories,
    experiment_segregation_time,
    experiment_paths,
    dump_to_vtk,
    snapshots_to_pvd,
    experiment_derived_figure,
    collapse,


rule all:
    """Every experiment's runs, tables and figures (and the collapse, where configured)."""
    input:
        all_targets(),
    default_target: True


rule vtk:
    """The settled and final beds as VTK files, and the snapshots as ParaView series."""
    input:
        vtk_targets(),

# Stage 5: figures of each experiment (a run's own are made by its post), and the ParaView files.


rule experiment_trajectories:
    """Every run's trajectory of an experiment, a panel per group."""
    input:
        table=rules.experiment_table.output.table,
        trajectories=of_every_run(layout.TRAJECTORY),
    output:
        figure=report(layout.experiment_figure("{exp}", "trajectories", RESULTS),
                      category="Experiments",
                      subcategory="{exp}", caption="../report/trajectories.rst"),
    params:
        experiment=experiment_info,
        figure="trajectories",
    log:
        layout.experiment_file("{exp}", "figures/trajectories.log", RESULTS),
    script:
        "../scripts/experiment_figure.py"


rule experiment_segregation_time:
    """The rise or crossing time against the experiment's swept value."""
    input:
        table=rules.experiment_table.output.table,
        trajectories=of_every_run(layout.TRAJECTORY),
    output:
        figure=report(layout.experiment_figure("{exp}", "segregation_time", RESULTS),
                      category="Experiments",
                      subcategory="{exp}", caption="../report/segregation_time.rst"),
    params:
        experiment=experiment_info,
        figure="segregation_time",
    log:
        layout.experiment_file("{exp}", "figures/segregation_time.log", RESULTS),
    script:
        "../scripts/experiment_figure.py"


rule experiment_paths:
    """The tracer's paths in the (r, z) plane, every run of an experiment."""
    input:
        table=rules.experiment_table.output.table,
        trajectories=of_every_run(layout.TRAJECTORY),
    output:
        figure=report(layout.experiment_figure("{exp}", "paths", RESULTS), category="Experiments",
                      subcategory="{exp}", caption="../report/paths.rst"),
    params:
        experiment=experiment_info,
        figure="paths",
    log:
        layout.experiment_file("{exp}", "figures/paths.log", RESULTS),
    script:
        "../scripts/experiment_figure.py"


rule dump_to_vtk:
    """A snapshot (settled bed, final bed) as a legacy VTK file for ParaView."""
    input:
        dump="{path}.dump",
    output:
        vtk="{path}.vtk",
    log:
        "{path}.vtk.log",
    script:
        "../scripts/vtk.py"


rule snapshots_to_pvd:
    """The shake's snapshots (run.snapshot_interval) as a ParaView time series, for the
    experiments where only some runs write snapshots (elsewhere the post writes them)."""
    input:
        view=view_record("post"),
        series=rules.shake.output.series,
    output:
        pvd=run_path(layout.SNAPSHOT_SERIES),
        frames=directory(run_path(layout.SNAPSHOT_FRAMES)),
    params:
        snapshots=run_snapshots,
        view=view_key("post"),
    wildcard_constraints:
        exp=SOME_SERIES_EXPERIMENTS,
    log:
        run_path(layout.SNAPSHOT_SERIES + ".log"),
    script:
        "../scripts/pvd.py"


rule experiment_derived_figure:
    """Rise times against a derived quantity (the experiment's `figure`: aspect_ratio or
    density_ratio), with the rows drawn as a table beside the figure."""
    input:
        table=rules.experiment_table.output.table,
    output:
        figure=report(layout.experiment_figure("{exp}", "{figure}", RESULTS),
                      category="Experiments",
                      subcategory="{exp}", caption="../report/derived.rst"),
        table=layout.experiment_file("{exp}", "{figure}.csv", RESULTS),
    wildcard_constraints:
        figure="aspect_ratio|density_ratio",
    params:
        runs=derived_runs,
        title=experiment_title,
    log:
        layout.experiment_file("{exp}", "figures/{figure}.log", RESULTS),
    script:
        "../scripts/derived_figure.py"


rule collapse:
    """The tracer rise times of the experiments named by the config's `collapse` against the
    vibration velocity A omega and against Gamma, with a power law fitted to each."""
    input:
        tables=[layout.experiment_table(name, RESULTS) for name in COLLAPSE],
    output:
        table=layout.collapse_file("table", RESULTS),
        fits=report(layout.collapse_file("fits", RESULTS), category="Results tables"),
        figure=report(layout.collapse_file("figure", RESULTS), category="Experiments",
                      subcategory="collapse", caption="../report/collapse.rst"),
    params:
        experiments=COLLAPSE,
        vibrations={name: {r.name: run_vibration(r.scene) for r in EXPERIMENTS[name].runs}
                    for name in COLLAPSE},
    log:
        layout.join(RESULTS, "collapse/collapse.log"),
    script:
        "../scripts/collapse.py"

# Stage 5: figures of each run and of each experiment.


rule plot_trajectory:
    """The run's figure: the tracer's height with the free surface and the three rules, or the families, over a strip of the bed's state."""
    input:
        table=f"{RUN_DIR}/post/trajectory.csv",
        result=f"{RUN_DIR}/post/segregation.csv",
        flights=f"{RUN_DIR}/post/flights.csv",
    output:
        figure=report(f"{RUN_DIR}/plots/trajectory.png", caption="../report/trajectory.rst",
                      category="Runs", subcategory="{exp}", labels={"run": "{run}"}),
    params:
        scene=run_params("post"),
    log:
        f"{RUN_DIR}/plots/trajectory.log",
    script:
        "../scripts/plot.py"


rule plot_slice:
    """The bed cut through the container's axis, before and after shaking."""
    input:
        before=settled_file("bed.dump"),
        after=f"{RUN_DIR}/shake/final.dump",
    output:
        figure=report(f"{RUN_DIR}/plots/slice.png", caption="../report/slice.rst",
                      category="Bed slices", subcategory="{exp}", labels={"run": "{run}"}),
    params:
        scene=run_params("post"),
    log:
        f"{RUN_DIR}/plots/slice.log",
    script:
        "../scripts/slice.py"


rule experiment_trajectories:
    """Every run's trajectory of an experiment, a panel per group."""
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=of_every_run("post/trajectory.csv"),
    output:
        figure=report(f"{RESULTS}/{{exp}}/figures/trajectories.png", category="Experiments",
                      subcategory="{exp}", caption="../report/trajectories.rst"),
    params:
        experiment=experiment_info,
        figure="trajectories",
    log:
        f"{RESULTS}/{{exp}}/figures/trajectories.log",
    script:
        "../scripts/experiment_figure.py"


rule experiment_segregation_time:
    """The rise or crossing time against the experiment's swept value."""
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=of_every_run("post/trajectory.csv"),
    output:
        figure=report(f"{RESULTS}/{{exp}}/figures/segregation_time.png", category="Experiments",
                      subcategory="{exp}", caption="../report/segregation_time.rst"),
    params:
        experiment=experiment_info,
        figure="segregation_time",
    log:
        f"{RESULTS}/{{exp}}/figures/segregation_time.log",
    script:
        "../scripts/experiment_figure.py"


rule experiment_paths:
    """The tracer's paths in the (r, z) plane, every run of an experiment."""
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=of_every_run("post/trajectory.csv"),
    output:
        figure=report(f"{RESULTS}/{{exp}}/figures/paths.png", category="Experiments",
                      subcategory="{exp}", caption="../report/paths.rst"),
    params:
        experiment=experiment_info,
        figure="paths",
    log:
        f"{RESULTS}/{{exp}}/figures/paths.log",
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
    """The shake's snapshots (run.snapshot_interval) as a ParaView time series."""
    input:
        series=f"{RUN_DIR}/shake/series.dat",
    output:
        pvd=f"{RUN_DIR}/shake/snapshots.pvd",
        frames=directory(f"{RUN_DIR}/shake/snapshots"),
    params:
        snapshots=run_snapshots,
        scene=run_params("post"),
    log:
        f"{RUN_DIR}/shake/snapshots.pvd.log",
    script:
        "../scripts/pvd.py"


rule experiment_derived_figure:
    """Rise times against a derived quantity (the experiment's `figure`: aspect_ratio or
    density_ratio), with the rows drawn as a table beside the figure."""
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
    output:
        figure=report(f"{RESULTS}/{{exp}}/figures/{{figure}}.png", category="Experiments",
                      subcategory="{exp}", caption="../report/derived.rst"),
        table=f"{RESULTS}/{{exp}}/{{figure}}.csv",
    wildcard_constraints:
        figure="aspect_ratio|density_ratio",
    params:
        runs=derived_runs,
        title=experiment_title,
    log:
        f"{RESULTS}/{{exp}}/figures/{{figure}}.log",
    script:
        "../scripts/derived_figure.py"


rule collapse:
    """The tracer rise times of the experiments named by the config's `collapse` against the
    vibration velocity A omega and against Gamma, with a power law fitted to each."""
    input:
        tables=[f"{RESULTS}/{name}/segregation.csv" for name in COLLAPSE],
    output:
        table=f"{RESULTS}/collapse/collapse.csv",
        fits=report(f"{RESULTS}/collapse/collapse_fits.csv", category="Results tables"),
        figure=report(f"{RESULTS}/collapse/collapse.png", category="Experiments",
                      subcategory="collapse", caption="../report/collapse.rst"),
    params:
        experiments=COLLAPSE,
        vibrations={name: {r.name: run_vibration(r.scene) for r in EXPERIMENTS[name].runs}
                    for name in COLLAPSE},
    log:
        f"{RESULTS}/collapse/collapse.log",
    script:
        "../scripts/collapse.py"

# Stage 5: figures of each run and of each experiment.


rule plot_trajectory:
    input:
        table=f"{RUN_DIR}/post/trajectory.csv",
        result=f"{RUN_DIR}/post/segregation.csv",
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
    input:
        before=lambda w: f"{bed_of(w)}/relax/bed.dump",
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


def experiment_info(w):
    e = EXPERIMENTS[w.exp]
    return {"name": e.name, "kind": e.scene_kind, "swept": e.swept, "x": e.x_key,
            "group": e.group_key, "runs": [r.name for r in e.runs],
            "periods": max(r.scene["shake"]["periods"] for r in e.runs),
            "radius": max(r.scene["container"]["half_width"] for r in e.runs),
            "periodic": any(r.scene["container"]["shape"] == "periodic_box" for r in e.runs)}


rule experiment_trajectories:
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=lambda w: experiment_runs(w.exp, "post/trajectory.csv"),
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
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=lambda w: experiment_runs(w.exp, "post/trajectory.csv"),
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
    input:
        table=f"{RESULTS}/{{exp}}/segregation.csv",
        trajectories=lambda w: experiment_runs(w.exp, "post/trajectory.csv"),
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
        snapshots=lambda w: f"{RESULTS}/{w.exp}/runs/{w.run}/shake/snapshots.dump.gz",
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
        runs=lambda w: derived_info(w.exp),
        title=lambda w: f"{w.exp}: {EXPERIMENTS[w.exp].description}",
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
        vibrations={name: {r.name: {k: r.scene["vibration"][k]
                                    for k in ("gamma", "amplitude", "omega")}
                           for r in EXPERIMENTS[name].runs} for name in COLLAPSE},
    log:
        f"{RESULTS}/collapse/collapse.log",
    script:
        "../scripts/collapse.py"

# Stage 4: per run, the trajectory table, the segregation result (rise or crossing time) and
# the run's figures; per experiment, the table of every run and its summary over seeds.


# The post's outputs, named once: rule post's, and post_series's with the snapshots' series.
POST_OUTPUTS = dict(
    table=run_path(layout.TRAJECTORY),
    result=run_path(layout.SEGREGATION),
    flights=run_path(layout.FLIGHTS),
    scene=run_path(layout.SCENE),
    trajectory=report(run_path(layout.TRAJECTORY_FIGURE), caption="../report/trajectory.rst",
                      category="Runs", subcategory="{exp}", labels={"run": "{run}"}),
    slice=report(run_path(layout.SLICE_FIGURE), caption="../report/slice.rst",
                 category="Bed slices", subcategory="{exp}", labels={"run": "{run}"}),
)


rule post:
    """The trajectory table (heights from the floor, rest samples), the run's rise or crossing time
    and its bed state, the bed's flight period by period, the run's derived scene (every value
    the decks print) as its scene file, and the run's figures: the tracer's height with the free
    surface and the three rules (or the families) over a strip of the bed's state, and the bed
    cut through the container's axis before and after shaking. One job a run besides its shake:
    a sweep plans two jobs a run."""
    input:
        unpack(post_inputs),
        series=rules.shake.output.series,
        final_dump=rules.shake.output.final_dump,
    output:
        **POST_OUTPUTS,
    params:
        # The post's view carries the whole scene's hash (its record keeps the scene): any
        # edit re-writes the scene file.
        view=view_key("post"),
    wildcard_constraints:
        exp=NO_SERIES_EXPERIMENTS,
    log:
        layout.stage_log(RUN_DIR, "post"),
    script:
        "../scripts/post.py"


use rule post as post_series with:
    # The experiments whose every run writes snapshots (run.snapshot_interval): their post also
    # writes the snapshots as a ParaView time series (an experiment where only some runs do
    # has them written by `snapshots_to_pvd`).
    output:
        **POST_OUTPUTS,
        pvd=run_path(layout.SNAPSHOT_SERIES),
        frames=directory(run_path(layout.SNAPSHOT_FRAMES)),
    params:
        view=view_key("post"),
        snapshots=run_snapshots,
    wildcard_constraints:
        exp=SERIES_EXPERIMENTS,


rule experiment_table:
    """One row per run of an experiment, and the summary over seeds."""
    input:
        results=of_every_run(layout.SEGREGATION),
    output:
        table=report(layout.experiment_table("{exp}", RESULTS), category="Results tables",
                     subcategory="{exp}", caption="../report/segregation.rst",
                     labels={"table": "a row per run"}),
        summary=report(layout.experiment_summary("{exp}", RESULTS), category="Results tables",
                       subcategory="{exp}", caption="../report/summary.rst",
                       labels={"table": "over the seeds"}),
    params:
        swept=experiment_swept,
        runs=experiment_run_values,
    log:
        layout.experiment_file("{exp}", "table.log", RESULTS),
    script:
        "../scripts/table.py"

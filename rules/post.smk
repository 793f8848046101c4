# Stage 4: per run, the trajectory table and the segregation result (rise or crossing time);
# per experiment, the table of every run and its summary over seeds.


rule post:
    """The trajectory table (heights from the floor, rest samples), the run's rise or crossing time
    and its bed state, the bed's flight period by period, and the run's derived scene (every
    value the decks print) as its scene file."""
    input:
        unpack(post_inputs),
        series=rules.shake.output.series,
        final_dump=rules.shake.output.final_dump,
    output:
        table=run_path(layout.TRAJECTORY),
        result=run_path(layout.SEGREGATION),
        flights=run_path(layout.FLIGHTS),
        scene=run_path(layout.SCENE),
    params:
        # The post's view carries the whole scene's hash (its record keeps the scene): any
        # edit re-writes the scene file.
        view=view_key("post"),
    log:
        layout.stage_log(RUN_DIR, "post"),
    script:
        "../scripts/post.py"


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

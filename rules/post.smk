# Stage 4: per run, the trajectory table and the segregation result (rise or crossing time);
# per experiment, the table of every run and its summary over seeds.


rule post:
    """The trajectory table (heights from the floor, rest samples), the run's rise or crossing time and its bed state, and the bed's flight period by period."""
    input:
        view=view_record("post"),
        series=f"{RUN_DIR}/shake/series.dat",
        final_dump=f"{RUN_DIR}/shake/final.dump",
        bed=settled_file("bed.json"),
        surface=run_surface_record,
    output:
        table=f"{RUN_DIR}/post/trajectory.csv",
        result=f"{RUN_DIR}/post/segregation.csv",
        flights=f"{RUN_DIR}/post/flights.csv",
    params:
        scene=run_params("post"),
    log:
        f"{RUN_DIR}/post/rule.log",
    script:
        "../scripts/post.py"


rule experiment_table:
    """One row per run of an experiment, and the summary over seeds."""
    input:
        results=of_every_run("post/segregation.csv"),
    output:
        table=report(f"{RESULTS}/{{exp}}/segregation.csv", category="Results tables",
                     subcategory="{exp}", caption="../report/segregation.rst",
                     labels={"table": "a row per run"}),
        summary=report(f"{RESULTS}/{{exp}}/summary.csv", category="Results tables",
                       subcategory="{exp}", caption="../report/summary.rst",
                       labels={"table": "over the seeds"}),
    params:
        swept=experiment_swept,
        runs=experiment_run_values,
    log:
        f"{RESULTS}/{{exp}}/table.log",
    script:
        "../scripts/table.py"

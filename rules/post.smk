# Stage 4: per run, the trajectory table and the segregation result (rise or crossing time);
# per experiment, the table of every run and its summary over seeds.


rule post:
    input:
        series=f"{RUN_DIR}/shake/series.dat",
        final_dump=f"{RUN_DIR}/shake/final.dump",
        bed=lambda w: f"{bed_of(w)}/relax/bed.json",
        surface=lambda w: ([f"{RESULTS}/{w.exp}/runs/{w.run}/shake/surface.dump.gz"]
                           if run_scene(w)["scene"] == "tracer" else []),
    output:
        table=f"{RUN_DIR}/post/trajectory.csv",
        result=f"{RUN_DIR}/post/segregation.csv",
    params:
        scene=run_params("post"),
    log:
        f"{RUN_DIR}/post/rule.log",
    script:
        "../scripts/post.py"


rule experiment_table:
    input:
        results=lambda w: experiment_runs(w.exp, "post/segregation.csv"),
    output:
        table=report(f"{RESULTS}/{{exp}}/segregation.csv", category="Results tables",
                     subcategory="{exp}", caption="../report/segregation.rst",
                     labels={"table": "a row per run"}),
        summary=report(f"{RESULTS}/{{exp}}/summary.csv", category="Results tables",
                       subcategory="{exp}", caption="../report/summary.rst",
                       labels={"table": "over the seeds"}),
    params:
        swept=lambda w: EXPERIMENTS[w.exp].swept,
        runs=lambda w: [[r.name, r.bed, r.values] for r in EXPERIMENTS[w.exp].runs],
    log:
        f"{RESULTS}/{{exp}}/table.log",
    script:
        "../scripts/table.py"

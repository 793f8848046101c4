# Stage 4: the tracer table (heights from the floor, bed surface) and the rise-time table.


rule post:
    input:
        series=f"{RESULTS}/{{run}}/shake/tracer.dat",
        bed=f"{RESULTS}/{{run}}/relax/bed.json",
    output:
        table=f"{RESULTS}/{{run}}/post/tracer.csv",
        rise=f"{RESULTS}/{{run}}/post/rise_time.csv",
    params:
        scene=stage_params("post"),
    log:
        f"{RESULTS}/{{run}}/post/rule.log",
    script:
        "../scripts/post.py"

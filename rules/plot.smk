# Stage 5: figures.


rule plot_tracer:
    input:
        table=f"{RESULTS}/{{run}}/post/tracer.csv",
        rise=f"{RESULTS}/{{run}}/post/rise_time.csv",
    output:
        figure=report(f"{RESULTS}/{{run}}/plots/tracer_z.png",
                      caption="../report/tracer_z.rst", category="Tracer"),
    params:
        scene=stage_params("post"),
    log:
        f"{RESULTS}/{{run}}/plots/rule.log",
    script:
        "../scripts/plot.py"

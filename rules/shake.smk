# Stage 3: the container is shaken; the tracer series is written at the output cadence.


rule shake:
    input:
        mesh=f"{RESULTS}/{{run}}/container.stl",
        restart=f"{RESULTS}/{{run}}/relax/relax.restart",
        templates=templates("shake"),
    output:
        series=f"{RESULTS}/{{run}}/shake/tracer.dat",
        final_dump=f"{RESULTS}/{{run}}/shake/final.dump",
        restart=f"{RESULTS}/{{run}}/shake/shake.restart",
    params:
        scene=stage_params("shake"),
    threads: ranks
    resources:
        mpi=ranks,
    log:
        f"{RESULTS}/{{run}}/shake/rule.log",
    benchmark:
        f"{RESULTS}/{{run}}/shake/benchmark.tsv"
    script:
        "../scripts/shake.py"

# Stage 3: the container is shaken; the tracer (or family) series is written at the cadence,
# and, for a tracer scene, the upper-layer record the free surface is measured from.


rule shake:
    """The container shaken by the floor law; the series at the output cadence, early stop and checkpoints."""
    input:
        view=view_record("shake"),
        mesh=run_mesh,
        restart=settled_file("relax.restart"),
        bed=settled_file("bed.json"),
    output:
        series=f"{RUN_DIR}/shake/series.dat",
        final_dump=f"{RUN_DIR}/shake/final.dump",
        restart=f"{RUN_DIR}/shake/shake.restart",
    params:
        scene=run_params("shake"),
    wildcard_constraints:
        exp=BIDISPERSE_EXPERIMENTS,
    threads: run_ranks
    resources:
        tasks=run_ranks,
        mpi=run_mpi,
        runtime=runtime_of("shake"),
        mem_mb=run_mem_mb,
    log:
        f"{RUN_DIR}/shake/rule.log",
    benchmark:
        f"{RUN_DIR}/shake/benchmark.tsv"
    script:
        "../scripts/shake.py"


use rule shake as shake_tracer with:
    output:
        series=f"{RUN_DIR}/shake/series.dat",
        final_dump=f"{RUN_DIR}/shake/final.dump",
        restart=f"{RUN_DIR}/shake/shake.restart",
        surface=f"{RUN_DIR}/shake/surface.dump.gz",
    wildcard_constraints:
        exp=TRACER_EXPERIMENTS,

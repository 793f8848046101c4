# Stage 3: the container is shaken; the tracer (or family) series is written at the cadence,
# and, for a tracer scene, the upper-layer record the free surface is measured from.


rule shake:
    """The container shaken by the floor law; the series at the output cadence, early stop and
    checkpoints."""
    input:
        unpack(shake_inputs),
    output:
        series=run_path(layout.SERIES),
        final_dump=run_path(layout.FINAL_DUMP),
        restart=run_path(layout.SHAKE_RESTART),
    params:
        view=view_key("shake"),
    wildcard_constraints:
        exp=BIDISPERSE_EXPERIMENTS,
    threads: run_ranks
    resources:
        tasks=run_ranks,
        mpi=run_mpi,
        runtime=runtime_of("shake"),
        mem_mb=run_mem_mb,
    log:
        layout.stage_log(RUN_DIR, "shake"),
    benchmark:
        layout.stage_benchmark(RUN_DIR, "shake")
    script:
        "../scripts/shake.py"


use rule shake as shake_tracer with:
    output:
        series=run_path(layout.SERIES),
        final_dump=run_path(layout.FINAL_DUMP),
        restart=run_path(layout.SHAKE_RESTART),
        surface=run_path(layout.SURFACE),
    wildcard_constraints:
        exp=TRACER_EXPERIMENTS,

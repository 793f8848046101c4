# Stage 2: the bed settles under gravity until its kinetic energy per unit mass is below threshold.


rule relax:
    """The poured bed settles until its kinetic energy per unit mass is below the threshold; its
    snapshot and summary."""
    input:
        view=view_record("relax"),
        mesh=bed_mesh,
        restart=rules.pack.output.restart,
    output:
        restart=bed_path(layout.RELAX_RESTART),
        bed_dump=bed_path(layout.BED_DUMP),
        bed=bed_path(layout.BED_SUMMARY),
    params:
        view=view_key("relax"),
    threads: bed_ranks
    resources:
        tasks=bed_ranks,
        mpi=bed_mpi,
        runtime=runtime_of("relax"),
        mem_mb=bed_mem_mb,
    log:
        layout.stage_log(BED_DIR, "relax"),
    benchmark:
        layout.stage_benchmark(BED_DIR, "relax")
    script:
        "../scripts/relax.py"

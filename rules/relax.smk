# Stage 2: the bed settles under gravity until its kinetic energy per unit mass is below threshold.


rule relax:
    """The poured bed settles until its kinetic energy per unit mass is below the threshold; its snapshot and summary."""
    input:
        view=view_record("relax"),
        mesh=bed_mesh,
        restart=f"{BED_DIR}/pack/pack.restart",
    output:
        restart=f"{BED_DIR}/relax/relax.restart",
        bed_dump=f"{BED_DIR}/relax/bed.dump",
        bed=f"{BED_DIR}/relax/bed.json",
    params:
        scene=bed_params("relax"),
    threads: bed_ranks
    resources:
        tasks=bed_ranks,
        mpi=bed_mpi,
        runtime=runtime_of("relax"),
        mem_mb=bed_mem_mb,
    log:
        f"{BED_DIR}/relax/rule.log",
    benchmark:
        f"{BED_DIR}/relax/benchmark.tsv"
    script:
        "../scripts/relax.py"

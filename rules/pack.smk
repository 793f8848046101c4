# Stage 1: the container mesh and the poured bed (one per shared bed of an experiment).


rule container_mesh:
    """The container's wall as an ASCII STL mesh (a moving mesh's walls only: LIGGGHTS in the lab
    frame)."""
    output:
        mesh=bed_path(layout.CONTAINER_MESH),
    params:
        scene=bed_container,
    log:
        bed_path("container.log"),
    script:
        "../scripts/mesh.py"


rule pack:
    """Grains poured into the container (and the tracer on the floor, or the large family) until the
    bed's count is in."""
    input:
        view=view_record("pack"),
        mesh=bed_mesh,
    output:
        restart=bed_path(layout.PACK_RESTART),
    params:
        view=view_key("pack"),
    threads: bed_ranks
    resources:
        tasks=bed_ranks,
        mpi=bed_mpi,
        runtime=runtime_of("pack"),
        mem_mb=bed_mem_mb,
    log:
        layout.stage_log(BED_DIR, "pack"),
    benchmark:
        layout.stage_benchmark(BED_DIR, "pack")
    script:
        "../scripts/pack.py"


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
        scene=bed_params("pack"),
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


rule run_scene:
    """The run's derived scene (every value the decks print), as its scene file beside its outputs.
    """
    input:
        # The post's view carries the whole scene's hash: any edit re-writes the scene file.
        view=view_record("post"),
    output:
        scene=run_path(layout.SCENE),
    params:
        scene=run_scene,
    log:
        run_path("scene.log"),
    script:
        "../scripts/scene.py"

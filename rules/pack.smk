# Stage 1: the container mesh and the poured bed (one per shared bed of an experiment).


rule container_mesh:
    """The container's wall as an ASCII STL mesh (a moving mesh's walls only: LIGGGHTS in the lab frame)."""
    output:
        mesh=f"{BED_DIR}/container.stl",
    params:
        scene=bed_container,
    log:
        f"{BED_DIR}/container.log",
    script:
        "../scripts/mesh.py"


rule pack:
    """Grains poured into the container (and the tracer on the floor, or the large family) until the bed's count is in."""
    input:
        view=view_record("pack"),
        mesh=bed_mesh,
    output:
        restart=f"{BED_DIR}/pack/pack.restart",
    params:
        scene=bed_params("pack"),
    threads: bed_ranks
    resources:
        tasks=bed_ranks,
        mpi=bed_mpi,
        runtime=runtime_of("pack"),
        mem_mb=bed_mem_mb,
    log:
        f"{BED_DIR}/pack/rule.log",
    benchmark:
        f"{BED_DIR}/pack/benchmark.tsv"
    script:
        "../scripts/pack.py"


rule run_scene:
    """The run's derived scene (every value the decks print), as scene.json beside its outputs."""
    input:
        # The post's view carries the whole scene's hash: any edit re-writes scene.json.
        view=view_record("post"),
    output:
        scene=f"{RUN_DIR}/scene.json",
    params:
        scene=run_scene,
    log:
        f"{RUN_DIR}/scene.log",
    script:
        "../scripts/scene.py"

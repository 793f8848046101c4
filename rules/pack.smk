# Stage 1: the container mesh and the poured bed (one per shared bed of an experiment).


rule container_mesh:
    output:
        mesh=f"{BED_DIR}/container.stl",
    params:
        scene=lambda w: {"container": BEDS[(w.exp, w.bed)]["container"]},
    log:
        f"{BED_DIR}/container.log",
    script:
        "../scripts/mesh.py"


rule pack:
    input:
        mesh=bed_mesh,
        templates=templates("pack"),
    output:
        restart=f"{BED_DIR}/pack/pack.restart",
    params:
        scene=bed_params("pack"),
    threads: bed_ranks
    resources:
        tasks=bed_ranks,
        mpi=lambda w: mpi_resource(bed_scene(w)),
        runtime=lambda w, attempt: runtime_minutes(bed_scene(w), "pack", attempt),
        mem_mb=lambda w: mem_mb(bed_scene(w)),
    log:
        f"{BED_DIR}/pack/rule.log",
    benchmark:
        f"{BED_DIR}/pack/benchmark.tsv"
    script:
        "../scripts/pack.py"


rule run_scene:
    output:
        scene=f"{RUN_DIR}/scene.json",
    params:
        scene=run_scene,
    log:
        f"{RUN_DIR}/scene.log",
    script:
        "../scripts/scene.py"

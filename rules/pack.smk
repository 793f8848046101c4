# Stage 1: the derived scene, the container mesh, and the poured bed.


rule scene:
    output:
        scene=f"{RESULTS}/{{run}}/scene.json",
    params:
        scene=scene_of,
    log:
        f"{RESULTS}/{{run}}/scene.log",
    script:
        "../scripts/scene.py"


rule container_mesh:
    output:
        mesh=f"{RESULTS}/{{run}}/container.stl",
    params:
        scene=lambda w: {"container": SCENES[w.run]["container"]},
    log:
        f"{RESULTS}/{{run}}/container.log",
    script:
        "../scripts/mesh.py"


rule pack:
    input:
        mesh=f"{RESULTS}/{{run}}/container.stl",
        templates=templates("pack"),
    output:
        restart=f"{RESULTS}/{{run}}/pack/pack.restart",
    params:
        scene=stage_params("pack"),
    threads: ranks
    resources:
        mpi=ranks,
    log:
        f"{RESULTS}/{{run}}/pack/rule.log",
    benchmark:
        f"{RESULTS}/{{run}}/pack/benchmark.tsv"
    script:
        "../scripts/pack.py"

# Stage 2: the bed settles under gravity until its kinetic energy per grain is below threshold.


rule relax:
    input:
        mesh=f"{RESULTS}/{{run}}/container.stl",
        restart=f"{RESULTS}/{{run}}/pack/pack.restart",
        templates=templates("relax"),
    output:
        restart=f"{RESULTS}/{{run}}/relax/relax.restart",
        bed_dump=f"{RESULTS}/{{run}}/relax/bed.dump",
        bed=f"{RESULTS}/{{run}}/relax/bed.json",
    params:
        scene=stage_params("relax"),
    threads: ranks
    resources:
        mpi=ranks,
    log:
        f"{RESULTS}/{{run}}/relax/rule.log",
    benchmark:
        f"{RESULTS}/{{run}}/relax/benchmark.tsv"
    script:
        "../scripts/relax.py"

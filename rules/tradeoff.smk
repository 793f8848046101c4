# The speed-accuracy trade-off study (config/tradeoff.yaml): per trade-off experiment, the
# per-run and per-variant tables, the Pareto figure and the recommended fast setting.


rule tradeoff_report:
    """The speed-accuracy trade of a trade-off experiment: tables, Pareto figure, recommended setting."""
    input:
        results=tradeoff_results,
        beds=tradeoff_beds,
        # The shakes' outputs stand for their benchmark files (written when a job ends).
        shakes=of_every_run("shake/series.dat"),
    output:
        runs=f"{RESULTS}/{{exp}}/tradeoff_runs.csv",
        table=report(f"{RESULTS}/{{exp}}/tradeoff.csv", category="Trade-off",
                     caption="../report/tradeoff.rst"),
        figure=report(f"{RESULTS}/{{exp}}/pareto.png", category="Trade-off",
                      caption="../report/pareto.rst"),
        summary=f"{RESULTS}/{{exp}}/recommended.txt",
    params:
        runs=tradeoff_params,
        reference=tradeoff_reference,
    log:
        f"{RESULTS}/{{exp}}/tradeoff.log",
    script:
        "../scripts/tradeoff.py"


rule tradeoff:
    """Every trade-off experiment's report (config/tradeoff.yaml)."""
    input:
        [f"{RESULTS}/{name}/{f}" for name, e in TRADEOFF_EXPERIMENTS.items()
         if e.reference for f in ("tradeoff.csv", "pareto.png", "recommended.txt")],

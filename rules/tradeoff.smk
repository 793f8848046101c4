# The speed-accuracy trade-off study (config/tradeoff.yaml): per trade-off experiment, the
# per-run and per-variant tables, the Pareto figure and the recommended fast setting.


rule tradeoff_report:
    """The speed-accuracy trade of a trade-off experiment: tables, Pareto figure, recommended
    setting."""
    input:
        results=tradeoff_results,
        beds=tradeoff_beds,
        # The shakes' outputs stand for their benchmark files (written when a job ends).
        shakes=of_every_run(layout.SERIES),
    output:
        runs=layout.tradeoff_file("{exp}", "runs", RESULTS),
        table=report(layout.tradeoff_file("{exp}", "table", RESULTS), category="Trade-off",
                     caption="../report/tradeoff.rst"),
        figure=report(layout.tradeoff_file("{exp}", "figure", RESULTS), category="Trade-off",
                      caption="../report/pareto.rst"),
        summary=layout.tradeoff_file("{exp}", "summary", RESULTS),
    params:
        runs=tradeoff_params,
        reference=tradeoff_reference,
    log:
        layout.experiment_file("{exp}", "tradeoff.log", RESULTS),
    script:
        "../scripts/tradeoff.py"


rule tradeoff:
    """Every trade-off experiment's report (config/tradeoff.yaml)."""
    input:
        [layout.tradeoff_file(name, f, RESULTS) for name, e in TRADEOFF_EXPERIMENTS.items()
         if e.reference for f in ("table", "figure", "summary")],

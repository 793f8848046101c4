# The speed-accuracy trade-off study (config/tradeoff.yaml): per trade-off experiment, the
# per-run and per-variant tables, the Pareto figure and the recommended fast setting.


rule tradeoff_report:
    input:
        results=lambda w: [r["result"] for r in tradeoff_runs(w.exp)],
        beds=lambda w: sorted({r["bed"] for r in tradeoff_runs(w.exp)}),
        # The shakes' outputs stand for their benchmark files (written when a job ends).
        shakes=lambda w: experiment_runs(w.exp, "shake/series.dat"),
    output:
        runs=f"{RESULTS}/{{exp}}/tradeoff_runs.csv",
        table=report(f"{RESULTS}/{{exp}}/tradeoff.csv", category="Trade-off",
                     caption="../report/tradeoff.rst"),
        figure=report(f"{RESULTS}/{{exp}}/pareto.png", category="Trade-off",
                      caption="../report/pareto.rst"),
        summary=f"{RESULTS}/{{exp}}/recommended.txt",
    params:
        runs=lambda w: tradeoff_runs(w.exp),
        reference=lambda w: EXPERIMENTS[w.exp].reference,
    log:
        f"{RESULTS}/{{exp}}/tradeoff.log",
    script:
        "../scripts/tradeoff.py"


rule tradeoff:
    input:
        [f"{RESULTS}/{name}/{f}" for name, e in TRADEOFF_EXPERIMENTS.items()
         if e.reference for f in ("tradeoff.csv", "pareto.png", "recommended.txt")],

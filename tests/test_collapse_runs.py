"""bench/collapse_runs.py: the collapse of an unfinished experiment's finished runs, on hand-made
rise times in a results folder laid out as the pipeline's, with config/thesis-fast.yaml's runs."""
from pathlib import Path

import pandas as pd
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parent.parent
import collapse_runs  # noqa: E402


def test_the_finished_runs_of_an_unfinished_sweep_are_fitted(tmp_path, capsys):
    results = tmp_path / "results"
    rises = {"tracer4_gamma2": 100.0, "tracer4_gamma3": 50.0, "tracer4_gamma5": 25.0,
             "tracer3_gamma3": 70.0}
    for run, t in rises.items():
        post = results / "tracer_gamma" / "runs" / run / "post"
        post.mkdir(parents=True)
        pd.DataFrame([{"run": run, "arrived_surface": True, "rise_time_surface_periods": t,
                       "periods_run": t + 3}]).to_csv(post / "segregation.csv", index=False)
    out = tmp_path / "collapse"
    assert collapse_runs.main([str(results), "--config", str(ROOT / "config" / "thesis-fast.yaml"),
                               "--out", str(out), "--experiments", "tracer_gamma"]) == 0
    assert "tracer_gamma: 4 of 18 runs finished" in capsys.readouterr().out
    table = pd.read_csv(out / "collapse.csv")
    assert sorted(table["run"]) == sorted(rises)
    assert_allclose(table.set_index("run").loc["tracer4_gamma3", "velocity"], 6.0 ** 0.5,
                    rtol=1e-5)                   # A omega = sqrt(Gamma g A), written to 6 digits
    fits = pd.read_csv(out / "collapse_fits.csv")
    four = fits[(fits["tracer"] == "tracer 4 d") & (fits["units"] == "periods")
                & (fits["variable"] == "Gamma")].iloc[0]
    assert four["points"] == 3 and four["exponent"] < -1.0    # 100, 50, 25 T at Gamma 2, 3, 5
    assert (out / "collapse.png").stat().st_size > 10_000

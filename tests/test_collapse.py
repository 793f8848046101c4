"""The vibration-velocity collapse and the derived figures, on synthetic rise times."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

from nutshake.studies import collapse


def _vibration(gamma, amplitude):
    omega = math.sqrt(gamma / amplitude)
    return {"gamma": gamma, "amplitude": amplitude, "omega": omega}


def _sweeps(law, noise=0.0, seed=0):
    """A Gamma sweep at A = 2 and an amplitude sweep at Gamma = 3, rise times from ``law``
    (of the vibration), with multiplicative noise."""
    rng = np.random.default_rng(seed)
    settings = {"gamma_sweep": [(g, 2.0) for g in (2.0, 3.0, 5.0, 9.0)],
                "amplitude_sweep": [(3.0, a) for a in (1.2, 2.0, 2.7, 6.0)]}
    results, vibrations = {}, {}
    for exp, pairs in settings.items():
        rows, vib = [], {}
        for i, (g, a) in enumerate(pairs):
            v = _vibration(g, a)
            t = law(v) * math.exp(noise * rng.standard_normal())
            rows.append({"run": f"r{i}", "arrived_surface": True,
                         "rise_time_surface_periods": t, "periods_run": 60})
            vib[f"r{i}"] = v
        results[exp] = pd.DataFrame(rows)
        vibrations[exp] = vib
    return results, vibrations


def test_power_law_fit_recovers_the_law():
    x = np.array([0.5, 1.0, 2.0, 4.0, 8.0])
    fit = collapse.power_law_fit(x, 30.0 * x ** -1.2)
    assert fit["exponent"] == pytest.approx(-1.2) and fit["prefactor"] == pytest.approx(30.0)
    assert fit["scatter_factor"] == pytest.approx(1.0, abs=1e-9) and fit["points"] == 5
    assert math.isnan(collapse.power_law_fit([1.0, 2.0], [1.0, 2.0])["exponent"])


def test_rise_times_set_by_the_velocity_collapse_against_it_and_not_against_gamma():
    results, vib = _sweeps(lambda v: 40.0 * (v["amplitude"] * v["omega"]) ** -1.5, noise=0.02)
    table = collapse.collapse_table(results, vib)
    both = collapse.collapse(table)
    fits = both[both["units"] == "periods"].set_index("variable")
    assert fits.loc["A omega", "exponent"] == pytest.approx(-1.5, abs=0.1)
    # In time units the rise time is the periods times 2 pi / omega, fitted apart.
    assert_allclose(table["rise_time"], table["rise_time_periods"] * 2 * np.pi
                    / table["omega"], rtol=1e-12)
    assert set(both[both["units"] == "time"]["variable"]) == {"A omega", "Gamma"}
    assert fits.loc["A omega", "scatter_factor"] < 1.05
    assert fits.loc["Gamma", "scatter_factor"] > 1.3          # the amplitude sweep spreads out
    # And the other way round: rise times set by Gamma collapse against Gamma.
    results, vib = _sweeps(lambda v: 50.0 * v["gamma"] ** -1.0, noise=0.02, seed=1)
    fits = collapse.collapse(collapse.collapse_table(results, vib))
    fits = fits[fits["units"] == "periods"].set_index("variable")
    assert fits.loc["Gamma", "scatter_factor"] < fits.loc["A omega", "scatter_factor"]


def test_censored_runs_are_counted_not_fitted(tmp_path):
    results, vib = _sweeps(lambda v: 40.0 / (v["amplitude"] * v["omega"]))
    results["gamma_sweep"].loc[0, "arrived_surface"] = False
    results["gamma_sweep"].loc[0, "rise_time_surface_periods"] = float("nan")
    paths = {}
    for exp, df in results.items():
        paths[exp] = tmp_path / f"{exp}.csv"
        df.to_csv(paths[exp], index=False)
    fits = collapse.write_collapse(paths, vib, tmp_path / "c.csv", tmp_path / "f.csv",
                                   tmp_path / "c.png")
    assert set(fits["censored"]) == {1} and set(fits["points"]) == {6} and len(fits) == 4
    assert (tmp_path / "c.png").stat().st_size > 10_000
    table = pd.read_csv(tmp_path / "c.csv")
    # Gamma 3 at A = 2 is in both sweeps: the same run, counted once.
    assert len(table) == 7 and table["velocity"].iloc[0] == pytest.approx(2.0 * 1.0)


def test_derived_rows_and_figure(tmp_path):
    table = pd.DataFrame({
        "run": ["a", "b", "c", "d"], "arrived_surface": [True, True, False, True],
        "rise_time_surface_periods": [20.0, 30.0, float("nan"), 0.0],
        "periods_run": [60, 60, 60, 30], "bed_height_before": [8.0, 8.0, 8.0, 8.0],
        "final_surface": [8.0, 8.0, 8.0, 8.0], "final_height": [6.5, 6.4, 2.0, 4.0]})
    runs = {"a": {"size_across": 10.0, "density_ratio": 1.0, "tracer_radius": 1.5,
                  "start": "floor"},
            "b": {"size_across": 10.0, "density_ratio": 1.0, "tracer_radius": 1.5,
                  "start": "floor"},
            "c": {"size_across": 10.0, "density_ratio": 4.0, "tracer_radius": 1.5,
                  "start": "floor"},
            "d": {"size_across": 10.0, "density_ratio": 4.0, "tracer_radius": 1.5,
                  "start": "top"}}
    rows = collapse.derived_figure("density_ratio", table, runs, "t", tmp_path / "d.png")
    assert rows["aspect_ratio"].tolist() == pytest.approx([0.8] * 4)
    # The top of a tracer centred at 4 d (radius 1.5) under a surface at 8 d: 2.5 d deep.
    assert rows.set_index("run").loc["d", "final_depth"] == pytest.approx(2.5)
    assert (tmp_path / "d.png").stat().st_size > 10_000
    collapse.derived_figure("aspect_ratio", table, runs, "t", tmp_path / "a.png")
    assert (tmp_path / "a.png").exists()


def test_tracers_of_several_sizes_are_fitted_each_alone_as_well(tmp_path):
    """Two tracer sizes on the same sweeps, the larger rising twice as fast at every vibration:
    each size alone collapses exactly, with its own prefactor; every run together scatters by
    the size, and the figure draws both sizes."""
    results, vibrations = {}, {}
    for d, c in ((2.0, 80.0), (4.0, 40.0)):
        res, vib = _sweeps(lambda v: c * (v["amplitude"] * v["omega"]) ** -1.5)
        for exp in res:
            res[exp]["run"] = [f"tracer{d:g}_{r}" for r in res[exp]["run"]]
            results.setdefault(exp, []).append(res[exp])
            vibrations.setdefault(exp, {}).update(
                {f"tracer{d:g}_{r}": {**v, "tracer_diameter": d} for r, v in vib[exp].items()})
    results = {exp: pd.concat(parts, ignore_index=True) for exp, parts in results.items()}
    table = collapse.collapse_table(results, vibrations)
    assert len(table) == 14                       # Gamma 3 at A = 2: once per tracer size
    fits = collapse.collapse(table)
    assert list(dict.fromkeys(fits["tracer"])) == ["all", "tracer 2 d", "tracer 4 d"]
    per = fits[(fits["units"] == "periods") & (fits["variable"] == "A omega")].set_index("tracer")
    assert_allclose(per.loc[["tracer 2 d", "tracer 4 d"], "exponent"], [-1.5, -1.5], rtol=1e-9)
    assert_allclose(per.loc[["tracer 2 d", "tracer 4 d"], "prefactor"], [80.0, 40.0], rtol=1e-9)
    assert_allclose(per.loc[["tracer 2 d", "tracer 4 d"], "scatter_factor"], 1.0, atol=1e-9)
    assert per.loc["all", "scatter_factor"] > 1.3     # sizes together: a factor 2 apart
    assert set(per["points"]) == {14, 7}
    collapse.figures.collapse_figure(table, fits, tmp_path / "c.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000


@pytest.mark.parametrize("named,why", [("bidisperse_gamma", "a bidisperse experiment"),
                                       ("tracer_wall_friction", "sweeps no vibration key"),
                                       ("no_such_experiment", "not an experiment")])
def test_collapse_naming_an_experiment_it_cannot_use_is_a_config_error(named, why):
    """Before any rule's params: a `collapse` entry that is not a tracer experiment sweeping
    the vibration is refused with its key, not a KeyError in the rule."""
    from pathlib import Path

    from nutshake.derive.config import ConfigError, load_yaml
    from nutshake.derive.experiments import expand
    config = load_yaml(Path(__file__).resolve().parent.parent / "config" / "thesis-fast.yaml")
    config["collapse"] = ["tracer_gamma", named]
    with pytest.raises(ConfigError) as err:
        expand(config)
    assert err.value.key == "collapse[1]", why
    assert "name tracer experiments of this config" in str(err.value)

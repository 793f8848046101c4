"""`nutshake tables --results A B`: an experiment's runs in several folders (batches of a study,
other seeds) read as one table, each cell led by the mean ± sd over its seeds."""
import subprocess
import sys

import pandas as pd


def write(folder, seed, time, periods_run=60):
    """One seed's run of the 4 d tracer at Gamma 3; ``time`` None: it did not arrive."""
    (folder / "tracer_gamma").mkdir(parents=True)
    pd.DataFrame([{"run": f"tracer4_gamma3_seed{seed}", "bed": f"tracer4_seed{seed}",
                   "tracer.diameter": 4.0, "vibration.gamma": 3.0, "seed": seed,
                   "simulated_as": "", "periods_run": periods_run,
                   "arrived_surface": time is not None,
                   "rise_time_surface_periods": time, "stays": True, "final_height": 15.0,
                   "start_height": 2.0}]).to_csv(folder / "tracer_gamma" / "segregation.csv",
                                                 index=False)


def test_tables_over_two_folders_give_mean_and_sd(tmp_path):
    write(tmp_path / "seed1", 1, 50.0)
    write(tmp_path / "seed2", 2, 54.0)
    proc = subprocess.run([sys.executable, "-m", "nutshake", "tables", "--results",
                           str(tmp_path / "seed1"), str(tmp_path / "seed2")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "| 4 d | **52.0 ± 2.8 T** (2 of 2): 50.0 T; 54.0 T |" in proc.stdout
    one = subprocess.run([sys.executable, "-m", "nutshake", "tables", "--results",
                          str(tmp_path / "seed1")], capture_output=True, text=True)
    assert "| 4 d | 50.0 T |" in one.stdout
    # A folder whose table holds some of the experiment's runs says so above the table.
    assert "partial table" not in proc.stdout
    (tmp_path / "seed2" / "tracer_gamma" / "table.log").write_text(
        "partial table: 1 of 18 runs collected; missing: tracer2_gamma1\nbuilt by ...\n")
    part = subprocess.run([sys.executable, "-m", "nutshake", "tables", "--results",
                           str(tmp_path / "seed1"), str(tmp_path / "seed2")],
                          capture_output=True, text=True)
    assert (f"{tmp_path / 'seed2'}: partial table: 1 of 18 runs collected (its other runs "
            "not there; table.log names them)") in part.stdout
    assert str(tmp_path / "seed1") + ":" not in part.stdout


def test_figures_over_two_folders_draw_the_mean_the_sd_and_every_seed(tmp_path):
    from nutshake.figures.experiment import segregation_time_over_folders
    write(tmp_path / "seed1", 1, 50.0)
    write(tmp_path / "seed2", 2, 54.0)
    drawn = segregation_time_over_folders([tmp_path / "seed1", tmp_path / "seed2"],
                                          tmp_path / "figures")
    (path, lines), = drawn.items()
    assert path == tmp_path / "figures" / "tracer_gamma_segregation_time.png"
    assert path.stat().st_size > 10_000
    # A tracer experiment: one panel per rule side by side, so the figure is wide.
    from matplotlib.image import imread
    height, width = imread(path).shape[:2]
    assert width > 2 * height
    surface = next(l for l in lines if "surface rule" in l["label"])
    assert surface["panel"] == "surface rule"
    assert surface["x"] == [3.0] and surface["mean"] == [52.0]
    assert abs(surface["sd"][0] - 2.828) < 1e-3
    assert sorted(surface["points"]) == [(3.0, 50.0), (3.0, 54.0)]
    assert surface["censored"] == []
    proc = subprocess.run([sys.executable, "-m", "nutshake", "figures", "--results",
                           str(tmp_path / "seed1"), "--out", str(tmp_path / "one")],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "one" / "tracer_gamma_segregation_time.png").exists()
    empty = subprocess.run([sys.executable, "-m", "nutshake", "figures", "--results",
                            str(tmp_path / "nothing"), "--out", str(tmp_path / "none")],
                           capture_output=True, text=True)
    assert empty.returncode == 1 and "no experiment tables" in empty.stderr


def test_figure_marks_every_censored_seed_at_the_period_its_run_ended(tmp_path):
    from nutshake.figures.experiment import segregation_time_over_folders
    write(tmp_path / "seed1", 1, 50.0)
    write(tmp_path / "seed2", 2, None, periods_run=60)
    write(tmp_path / "seed3", 3, None, periods_run=80)
    drawn = segregation_time_over_folders([tmp_path / f"seed{s}" for s in (1, 2, 3)],
                                          tmp_path / "figures")
    (path, lines), = drawn.items()
    surface = next(l for l in lines if "surface rule" in l["label"])
    # Two seeds of three censored: not "the mean of the one that arrived" but no answer yet
    # (the Kaplan-Meier median is not reached), so no marker; the run that arrived keeps its
    # point and each censored seed its own triangle.
    assert surface["mean"] == [] and surface["points"] == [(3.0, 50.0)]
    assert sorted(surface["censored"]) == [(3.0, 60.0), (3.0, 80.0)]


def test_figures_with_a_config_mark_runs_of_another_scene(tmp_path):
    """`nutshake figures --config`: a run whose scene the config does not derive (here: a
    table written before the hash was recorded) is named on stderr, in the figure's title and
    in its PNG text chunk "Stale"; without --config nothing is marked."""
    from PIL import Image

    from conftest import ROOT
    write(tmp_path / "seed1", 1, 50.0)
    cmd = [sys.executable, "-m", "nutshake", "figures", "--results", str(tmp_path / "seed1")]
    plain = subprocess.run(cmd + ["--out", str(tmp_path / "plain")], capture_output=True,
                           text=True)
    assert plain.returncode == 0 and "scene hash" not in plain.stderr
    png = tmp_path / "plain" / "tracer_gamma_segregation_time.png"
    assert "Stale" not in Image.open(png).text
    marked = subprocess.run(cmd + ["--out", str(tmp_path / "marked"), "--config",
                                   str(ROOT / "tests" / "configs" / "tiny.yaml")],
                            capture_output=True, text=True)
    assert marked.returncode == 0, marked.stderr
    assert "tracer_gamma: these results carry no scene hash" in marked.stderr
    text = Image.open(tmp_path / "marked" / "tracer_gamma_segregation_time.png").text
    assert "carry no scene hash" in text["Stale"]
    assert text["Scene"] == "unknown"

"""bench/collect_study.py --tables: a study collected run by run (batches of runs on machines
that lost the earlier batches' results folder) gets its experiments' tables from the runs'
own results, the same tables the pipeline's rule writes. Checked against the two tables of
docs/study/thesis-fast-seed1 that Snakemake wrote (tracer_gamma: 18 runs; the wall sweep of
the bidisperse bed, three of whose runs are another experiment's simulation)."""
import gzip
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "docs" / "study" / "thesis-fast-seed1"
CONFIG = ROOT / "config" / "thesis-fast.yaml"


def _copy_runs(out: Path, experiment: str) -> None:
    for result in (STUDY / experiment / "runs").glob("*/post/segregation.csv"):
        dest = out / result.relative_to(STUDY)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(result, dest)


def _build(out: Path, *more: str) -> str:
    proc = subprocess.run([sys.executable, str(ROOT / "bench" / "collect_study.py"), str(out),
                           "--tables", str(CONFIG), *more], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.mark.parametrize("experiment,others", [("tracer_gamma", []),
                                               ("bidisperse_wall_friction", ["bidisperse_gamma"])])
def test_tables_built_from_runs_are_the_pipeline_tables(tmp_path, experiment, others):
    for name in [experiment, *others]:
        _copy_runs(tmp_path, name)
    stdout = _build(tmp_path)
    assert experiment in stdout.split("tables written:")[1].splitlines()[0]
    built = pd.read_csv(tmp_path / experiment / "segregation.csv")
    golden = pd.read_csv(STUDY / experiment / "segregation.csv")
    assert list(built.columns) == list(golden.columns)
    assert list(built["run"]) == list(golden["run"])
    for column in golden.columns:
        if pd.api.types.is_numeric_dtype(golden[column]) and not \
                pd.api.types.is_bool_dtype(golden[column]):
            np.testing.assert_allclose(built[column].to_numpy(float),
                                       golden[column].to_numpy(float), rtol=1e-5,
                                       equal_nan=True, err_msg=column)
        else:
            assert built[column].fillna("").astype(str).tolist() == \
                golden[column].fillna("").astype(str).tolist(), column
    summary = pd.read_csv(tmp_path / experiment / "summary.csv")
    assert len(summary) == len(pd.read_csv(STUDY / experiment / "summary.csv"))
    assert "experiment_table" in (tmp_path / experiment / "table.log").read_text()


def test_an_experiment_with_a_missing_run_gets_no_table(tmp_path):
    _copy_runs(tmp_path, "bidisperse_wall_friction")     # its 0.5-0.9 are bidisperse_gamma's
    stdout = _build(tmp_path)
    assert not (tmp_path / "bidisperse_wall_friction" / "segregation.csv").exists()
    line = next(l for l in stdout.splitlines() if l.startswith("bidisperse_wall_friction:"))
    assert "3 missing: mu_gw0.5, mu_gw0.7, mu_gw0.9" in line


def test_a_table_already_written_is_kept(tmp_path):
    _copy_runs(tmp_path, "tracer_gamma")
    (tmp_path / "tracer_gamma" / "segregation.csv").write_text("run\nkept\n")
    _build(tmp_path)
    assert (tmp_path / "tracer_gamma" / "segregation.csv").read_text() == "run\nkept\n"


def test_a_partial_table_holds_the_runs_collected_and_gives_way_to_the_whole(tmp_path):
    """--partial: a seed run in part gets a table of its runs, marked partial, rebuilt once
    the others arrive; a whole table is never replaced by it."""
    _copy_runs(tmp_path, "tracer_gamma")
    runs = tmp_path / "tracer_gamma" / "runs"
    held = tmp_path / "held"
    shutil.move(runs / "tracer2_gamma5", held)
    stdout = _build(tmp_path, "--partial")
    assert "tracer_gamma (partial, 17 of 18 runs)" in stdout
    table = pd.read_csv(tmp_path / "tracer_gamma" / "segregation.csv")
    golden = pd.read_csv(STUDY / "tracer_gamma" / "segregation.csv")
    assert list(table["run"]) == [r for r in golden["run"] if r != "tracer2_gamma5"]
    np.testing.assert_allclose(
        table["rise_time_surface_periods"].to_numpy(float),
        golden[golden["run"] != "tracer2_gamma5"]["rise_time_surface_periods"].to_numpy(float),
        rtol=1e-5, equal_nan=True)
    log = (tmp_path / "tracer_gamma" / "table.log").read_text()
    assert log.startswith("partial table: 17 of 18 runs collected; missing: tracer2_gamma5")
    # Without --partial nothing is built from a part, and the missing run is named.
    assert "1 missing: tracer2_gamma5" in _build(tmp_path)
    # The run arrives: the next build writes the whole table in place of the partial one.
    shutil.move(held, runs / "tracer2_gamma5")
    assert "tracer_gamma\n" in _build(tmp_path).split("tables written: ")[1]
    assert len(pd.read_csv(tmp_path / "tracer_gamma" / "segregation.csv")) == 18
    assert not (tmp_path / "tracer_gamma" / "table.log").read_text().startswith("partial")
    # ... and a whole table stays whole.
    _build(tmp_path, "--partial")
    assert len(pd.read_csv(tmp_path / "tracer_gamma" / "segregation.csv")) == 18


def test_a_run_collected_again_loses_the_files_its_new_run_has_not(tmp_path):
    """A run stopped by hand, collected, then shaken again from the start (which removes its
    stop_by_hand): collected again, its copy keeps no stop_by_hand, but keeps the notes added
    by hand beside it."""
    results, out = tmp_path / "results", tmp_path / "out"
    shake = results / "tracer_gamma" / "runs" / "tracer4_gamma3" / "shake"
    (shake.parent / "post").mkdir(parents=True)
    shake.mkdir()
    (shake / "stop_by_hand").write_text("out of time\n")
    (shake / "series.dat").write_text("# time z\n0 1\n")
    (shake.parent / "post" / "segregation.csv").write_text("run,periods_run\ntracer4_gamma3,34\n")
    run = [sys.executable, str(ROOT / "bench" / "collect_study.py"), str(results), str(out),
           "--partial"]
    assert subprocess.run(run, capture_output=True, text=True).returncode == 0
    copy = out / "tracer_gamma" / "runs" / "tracer4_gamma3" / "shake"
    assert (copy / "stop_by_hand").read_text() == "out of time\n"
    (copy / "STOPPED.md").write_text("a note\n")
    (shake / "stop_by_hand").unlink()                  # shaken again from the start
    (shake / "series.dat").write_text("# time z\n0 1\n1 2\n")
    assert subprocess.run(run, capture_output=True, text=True).returncode == 0
    assert not (copy / "stop_by_hand").exists()
    # The series is kept gzipped, the same bytes from the same file (no time in its header).
    packed = (copy / "series.dat.gz").read_bytes()
    assert gzip.decompress(packed).decode().endswith("1 2\n")
    assert not (copy / "series.dat").exists()
    assert (copy / "STOPPED.md").exists()
    (shake / "series.dat").write_text("# time z\n0 1\n1 2\n")     # written again, the same
    assert subprocess.run(run, capture_output=True, text=True).returncode == 0
    assert (copy / "series.dat.gz").read_bytes() == packed
    (shake / "series.dat").unlink()                   # gone from the source: gone from the copy
    assert subprocess.run(run, capture_output=True, text=True).returncode == 0
    assert not (copy / "series.dat.gz").exists()

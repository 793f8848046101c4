"""The Snakemake workflow without simulating: dry runs, refusal of bad configs, atomic outputs."""
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from nutshake.run.engine import EngineError, command_line, run_deck

ROOT = Path(__file__).resolve().parent.parent


def snakemake(workdir, *args):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
           *args]
    return subprocess.run(cmd, capture_output=True, text=True)


def jobs_of(dry_run_stdout):
    table = re.search(r"Job stats:\n(.*?)\n\n", dry_run_stdout, re.S).group(1)
    return {m[0]: int(m[1]) for m in re.findall(r"^(\w+)\s+(\d+)$", table, re.M)}


def test_default_config_dry_run(tmp_path):
    proc = snakemake(tmp_path, "all", "-n", "--configfile", str(ROOT / "config" / "params.yaml"))
    assert proc.returncode == 0, proc.stderr
    jobs = jobs_of(proc.stdout)
    # The records of each stage's view (nutshake.run.replaced) are no jobs: written where
    # the plan asks for them.
    # Two jobs a run: the shake, and the post, which also makes the run's figures and, where
    # every run of the experiment writes snapshots, their ParaView series.
    assert jobs == {"container_mesh": 1, "pack": 1, "relax": 1, "shake_tracer": 1,
                    "post_series": 1, "experiment_table": 1, "experiment_trajectories": 1,
                    "experiment_paths": 1, "all": 1, "total": 9}
    views = sorted(p.name.split(".")[0] for p in tmp_path.glob("results/*/*/*/views/*.json"))
    assert views == ["pack", "post", "relax", "shake"], views


def test_the_post_writes_the_series_where_every_run_has_snapshots(tmp_path):
    """Every run of an experiment writes snapshots: its post writes their ParaView series (two
    jobs a run). Only some do: a job of its own writes each series. None do: no series."""
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    cfg["experiments"] = {
        "every": {"sweep": {"vibration.gamma": [2.0, 3.0]}},
        # (Gammas of its own: a run that is the very simulation of another experiment's is
        # read from that one's folder.)
        "some": {"sweep": {"vibration.gamma": [2.5, 3.5]},
                 "overrides": [{"when": {"vibration.gamma": 3.5},
                                "set": {"run": {"snapshot_interval": None}}}]},
        "none": {"set": {"run": {"snapshot_interval": None}},
                 "sweep": {"vibration.gamma": [2.0, 3.0]}}}
    path = tmp_path / "series.yaml"
    path.write_text(yaml.safe_dump(cfg))
    proc = snakemake(tmp_path, "all", "-n", "--configfile", str(path))
    assert proc.returncode == 0, proc.stderr
    jobs = jobs_of(proc.stdout)
    assert jobs["post_series"] == 2 and jobs["post"] == 4 and jobs["snapshots_to_pvd"] == 1, jobs
    made = {(m[0], m[1]) for m in re.findall(
        r"^rule (\w+):\n(?:.*\n)*?\s+output: [^\n]*?results/(\w+)/runs/", proc.stdout, re.M)}
    assert made >= {("post_series", "every"), ("post", "some"), ("post", "none"),
                    ("snapshots_to_pvd", "some")}, made
    series = set(re.findall(r"results/(\w+/runs/[\w.]+)/shake/snapshots\.pvd", proc.stdout))
    assert series == {"every/runs/gamma2", "every/runs/gamma3", "some/runs/gamma2.5"}, series


def test_thesis_mini_config_dry_run(tmp_path):
    proc = snakemake(tmp_path, "all", "-n", "--configfile",
                     str(ROOT / "config" / "thesis-mini.yaml"))
    assert proc.returncode == 0, proc.stderr
    jobs = jobs_of(proc.stdout)
    # 45 tracer runs shake with the upper-layer record (rule shake_tracer), 30 bidisperse ones
    # without it; 9 of them are the very simulation of a Gamma-sweep run at Gamma 3 (the
    # amplitude sweep's A = 2 in the co-moving frame, the friction sweeps' 0.5), shaken once,
    # and the 5 friction beds only they would shake are not settled.
    assert jobs["shake_tracer"] == 45 - 6 and jobs["shake"] == 30 - 3
    assert jobs["post"] == 75 - 9 and jobs["pack"] == 35 - 5


def test_thesis_config_dry_run(tmp_path):
    proc = snakemake(tmp_path, "all", "-n", "-j2", "--configfile", str(ROOT / "config" / "thesis.yaml"))
    assert proc.returncode == 0, proc.stderr
    jobs = jobs_of(proc.stdout)
    # The seven experiments: 78 runs (3 x 6 tracer runs with the study's Gamma 4.70, 3 x 5
    # twice, 3 x 5 + 3 x 5 bidisperse runs), on 35 settled beds (Gamma and amplitude sweeps
    # share a bed; friction does not). Under the study's friction rule the wall sweeps' 0.5,
    # 0.7 and 0.9 and the grain sweep's 0.5 are the Gamma sweep's Gamma 3 run on an identical
    # bed (4 x 3 + 1 runs, 13 beds): 65 simulations on 22 beds. (The amplitude sweep's A = 2
    # is not: its bed's box is sized for A = 6.)
    assert jobs["shake_tracer"] + jobs["shake"] == 65 and jobs["post"] == 65
    assert jobs["pack"] == jobs["relax"] == 22
    assert jobs["experiment_table"] == 7
    assert "results/tracer_wall_friction/runs/tracer4_mu_gw0.9/" not in proc.stdout
    assert "results/tracer_amplitude/runs/tracer4_A2/shake/series.dat" in proc.stdout
    assert "results/tracer_gamma/runs/tracer3_gamma5/shake/series.dat" in proc.stdout
    # Two MPI ranks per simulation, as configured.
    assert re.search(r"rule shake_tracer:.*?tasks=2", proc.stdout, re.S)
    assert re.search(r"rule shake:.*?tasks=2", proc.stdout, re.S)


@pytest.mark.parametrize("edit,key", [
    ({"container": {"diameter": -3.0}}, "container.diameter"),
    ({"vibration": {"gama": 3.0}}, "vibration.gama"),
    ({"numerics": {"timestep": 0.01, "timestep_fraction": None}}, "numerics.timestep"),
])
def test_bad_config_is_refused_before_anything_runs(tmp_path, edit, key):
    cfg = yaml.safe_load((ROOT / "config" / "params.yaml").read_text())
    for section, values in edit.items():
        cfg[section].update(values)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(cfg))
    (tmp_path / "results").mkdir()
    sentinel = tmp_path / "results" / "earlier.csv"
    sentinel.write_text("kept\n")
    proc = snakemake(tmp_path, "all", "-j1", "--configfile", str(bad))
    assert proc.returncode != 0
    out = proc.stdout + proc.stderr
    assert f"config key '{key}'" in out, out[-2000:]
    assert sorted(p.name for p in (tmp_path / "results").iterdir()) == ["earlier.csv"]
    assert sentinel.read_text() == "kept\n"


@pytest.mark.engine
def test_failed_engine_run_leaves_no_output(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    (tmp_path / "result.dat").write_text("an earlier result\n")
    deck = "units lj\nprint \"start\"\nthis_is_not_a_command 1 2\nprint \"x\" file result.dat.part\n"
    with pytest.raises(EngineError, match="Unknown command"):
        run_deck(deck, tmp_path, engine="liggghts", stage="pack", run="t",
                 outputs=["result.dat"], total_steps=1, poll=0.2)
    assert not (tmp_path / "result.dat.part").exists()
    assert (tmp_path / "result.dat").read_text() == "an earlier result\n"
    assert '"status": "failed"' in (tmp_path / "progress.json").read_text()


@pytest.mark.engine
def test_engine_run_renames_outputs_on_success(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    deck = "units lj\nprint \"hello\" file result.dat.part\n"
    run_deck(deck, tmp_path, engine="liggghts", stage="pack", run="t", outputs=["result.dat"],
             total_steps=1, poll=0.2)
    assert (tmp_path / "result.dat").read_text().strip() == "hello"


@pytest.mark.engine
def test_missing_output_is_a_failure(tmp_path):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    with pytest.raises(EngineError, match="missing outputs"):
        run_deck("units lj\n", tmp_path, engine="liggghts", stage="pack", run="t",
                 outputs=["result.dat"], total_steps=1, poll=0.2)


@pytest.mark.engine
def test_mpi_command_line():
    if shutil.which("liggghts") is None or shutil.which("mpirun") is None:
        pytest.fail("LIGGGHTS or Open MPI is not installed: run `bash scripts/setup.sh`")
    one = command_line("liggghts", "in.shake", "liggghts.log", 1)
    assert one[1:] == ["-in", "in.shake", "-log", "liggghts.log", "-screen", "/dev/null",
                       "-var", "nutshake_python", sys.executable]
    two = command_line("liggghts", "in.shake", "liggghts.log", 2)
    assert two[1:3] == ["-np", "2"] and two[0].endswith("mpirun")
    assert two[-9:] == one[-9:]


def test_a_config_of_a_few_sections_is_told_which_defaults_it_gets(tmp_path):
    """A config that sets only Gamma gets the schema's 1200 grains, not the default scene's
    1000: the workflow says so, key by key; two config files are said to be merged, in their
    order; the default scene itself gets no such note."""
    few = tmp_path / "few.yaml"
    # The schema's rise height (the full-size study's 20 d) above the schema's 1200 grains'
    # bed of about 14.9 d: refused before anything runs, naming the key and the height to set.
    few.write_text("name: few\nvibration: {gamma: 2.0, amplitude: 2.0}\n")
    proc = snakemake(tmp_path, "all", "-n", "--configfile", str(few))
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out
    assert "invalid config: config key 'analysis.rise_height' = 20.0: run few/base: its " \
           "settled bed is about 14.9 d deep" in out and "set at most 17.4 d" in out, out
    few.write_text("name: few\nvibration: {gamma: 2.0, amplitude: 2.0}\n"
                   "analysis: {rise_height: 15.0}\n")
    proc = snakemake(tmp_path, "all", "-n", "--configfile", str(few))
    assert proc.returncode == 0, proc.stderr
    assert "leaves 3 key(s) to the schema's defaults, unlike config/params.yaml" in proc.stderr
    assert "bed.grain_count: 1200 (the schema's default; 1000 in the default scene)" in proc.stderr
    both = snakemake(tmp_path, "all", "-n", "--configfile", str(few),
                     str(ROOT / "config" / "thesis-mini.yaml"))
    assert both.returncode == 0, both.stderr
    assert (f"config files merged in this order, a key in a later one replacing the "
            f"earlier's: {few}, {ROOT / 'config' / 'thesis-mini.yaml'}") in both.stderr
    plain = snakemake(tmp_path, "all", "-n", "--configfile", str(ROOT / "config" / "params.yaml"))
    assert "nutshake:" not in plain.stderr


def test_a_file_where_the_results_folder_should_be_is_named(tmp_path):
    """A plain file named `results` in the working folder: one line naming it, no traceback."""
    (tmp_path / "results").write_text("not a folder\n")
    proc = snakemake(tmp_path, "all", "-n", "--configfile", str(ROOT / "config" / "params.yaml"))
    assert proc.returncode != 0
    assert f"'{tmp_path / 'results'}' is a file, where the results folder should be" in \
        proc.stderr + proc.stdout
    assert "Traceback" not in proc.stderr

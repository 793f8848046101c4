"""End to end: the real Snakemake pipeline on real LIGGGHTS, on a tiny scene.

One pipeline run (a module fixture, about half a minute) is checked for physical facts: grains
conserved and inside the cylinder, a plausible settled packing, the configured radius
distribution, the wall moving with the configured amplitude and period, and well-formed tracer
and rise-time tables.
"""
import json
import math
import re
import shutil
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from numpy.testing import assert_allclose

from nutshake.derive.config import load_config
from nutshake.derive.mesh import read_stl
from nutshake.io.readers import DumpReader
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "tests" / "configs" / "tiny.yaml"

pytestmark = pytest.mark.engine


def snakemake(workdir, *args):
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(workdir),
           *args]
    return subprocess.run(cmd, capture_output=True, text=True)


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    work = tmp_path_factory.mktemp("pipeline")
    # The catalog's test data (.test/: its config is the tiny scene), run as CI runs it.
    shutil.copytree(ROOT / ".test", work, dirs_exist_ok=True)
    assert (work / "config" / "params.yaml").read_text() == TINY.read_text()
    proc = snakemake(work, "-j2", "all")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    (work / "snakemake.out").write_text(proc.stdout + proc.stderr)
    scene = derive_scene(load_config(TINY))
    return work, Layout(work / "results" / scene["name"]), scene


class Layout:
    """Paths of a one-run experiment: its bed and its run are both named 'base'."""

    def __init__(self, root):
        self.root = root
        self.bed = root / "beds" / "base"
        self.run = root / "runs" / "base"

    def __truediv__(self, rel):
        first = str(rel).split("/")[0]
        if first in ("pack", "relax", "container.stl"):
            return self.bed / rel
        return self.run / rel

    def glob(self, pattern):
        return self.root.glob(pattern)


def test_outputs_logs_and_benchmarks_exist(pipeline):
    work, res, scene = pipeline
    for f in ["scene.json", "container.stl", "pack/pack.restart", "relax/relax.restart",
              "relax/bed.json", "relax/bed.dump", "shake/series.dat", "shake/final.dump",
              "post/trajectory.csv", "post/segregation.csv", "plots/trajectory.png",
              "plots/slice.png"]:
        assert (res / f).stat().st_size > 0, f
    for f in ["segregation.csv", "summary.csv", "figures/trajectories.png", "figures/paths.png"]:
        assert (res.root / f).stat().st_size > 0, f
    for stage in ("pack", "relax", "shake"):
        assert (res / stage / "rule.log").exists()
        bench = pd.read_csv(res / stage / "benchmark.tsv", sep="\t")
        assert bench["s"].iloc[0] > 0
        progress = json.loads((res / stage / "progress.json").read_text())
        assert progress["status"] == "done"
    assert not list(res.glob("**/*.part")), "partial outputs left behind"
    shake_log = (res / "shake" / "rule.log").read_text()
    assert "shake finished" in shake_log


def test_terminal_shows_each_simulation_live(pipeline):
    """The terminal of `snakemake all` gets each simulation's progress (start, end, and a line
    every 30 s between), not only the rule logs."""
    work, out, scene = pipeline
    text = (work / "snakemake.out").read_text()
    name = scene["name"]
    for where, stage in ((f"results/{name}/beds/base/pack", "pack"),
                         (f"results/{name}/beds/base/relax", "relax"),
                         (f"results/{name}/runs/base/shake", "shake")):
        assert re.search(rf"\] {re.escape(where)}: {stage} started \(\d+ steps", text), text[-3000:]
        assert re.search(rf"\] {re.escape(where)}: {stage} finished in \S+ \(\d+ steps\)", text)
    periods = scene["shake"]["periods"]
    assert f"shake started ({scene['shake']['steps']} steps, {periods} periods)" in text
    # The rule log keeps the same lines.
    assert "shake started" in (out.run / "shake" / "rule.log").read_text()


def test_grain_count_conserved_and_grains_inside_cylinder(pipeline):
    _, res, scene = pipeline
    n = scene["bed"]["grain_count"]
    bed = json.loads((res / "relax" / "bed.json").read_text())
    assert bed["n_bed"] == n and bed["n_large"] == 1
    frame = DumpReader(res / "shake" / "final.dump")[-1]
    assert frame.n_atoms == n + 1
    assert np.sum(frame["type"] == 1) == n and np.sum(frame["type"] == 2) == 1
    R = scene["container"]["radius"]
    rr = np.hypot(frame["x"], frame["y"])
    # After a whole number of periods the floor is back at z = 0.
    assert np.all(rr + frame["radius"] <= R + 0.02), (rr + frame["radius"]).max()
    assert np.all(frame["z"] - frame["radius"] >= -0.02), (frame["z"] - frame["radius"]).min()
    assert np.all(frame["z"] < scene["container"]["height"])


def test_settled_packing_fraction_is_plausible(pipeline):
    _, res, scene = pipeline
    bed = json.loads((res / "relax" / "bed.json").read_text())
    assert bed["ke_per_mass"] < scene["relax"]["ke_threshold"]
    # Random packings of frictional spheres: loose 0.55 to close 0.64 in the bulk; the whole
    # bed of a 6 d cylinder is looser near the wall.
    assert 0.52 < bed["packing_fraction_bulk"] < 0.65, bed
    assert 0.45 < bed["packing_fraction"] < 0.64, bed
    assert 0.5 * scene["bed"]["height_estimate"] < bed["bed_height"] < \
        1.5 * scene["bed"]["height_estimate"]


def test_bed_radius_distribution_matches_config(pipeline):
    _, res, scene = pipeline
    frame = DumpReader(res / "relax" / "bed.dump")[-1]
    radii = frame["radius"][frame["type"] == 1]
    classes = np.array([c["radius"] for c in scene["bed"]["classes"]])
    # Every grain is of one of the configured classes...
    assert np.all(np.min(np.abs(radii[:, None] - classes[None, :]), axis=1) < 1e-6)
    # ...in equal numbers (a number distribution, not LIGGGHTS's default mass weighting): each
    # class count within 4 binomial standard deviations of n / k.
    n, k = len(radii), len(classes)
    counts = np.array([np.sum(np.isclose(radii, c)) for c in classes])
    sigma = math.sqrt(n * (1 / k) * (1 - 1 / k))
    assert np.all(np.abs(counts - n / k) < 4 * sigma), counts
    # A mass-weighted draw would put about 2.6 times more small grains than large ones by
    # number; the number-based one puts about as many.
    assert 0.6 < counts[0] / counts[-1] < 1.6, counts
    assert_allclose(radii.mean(), 0.5 * scene["bed"]["mean_diameter"], rtol=0.02)
    assert_allclose(radii.std(), classes.std(), rtol=0.15)
    tracer = frame["radius"][frame["type"] == 2]
    assert_allclose(tracer, [scene["tracer"]["radius"]])


def test_wall_moves_with_configured_amplitude_and_period(pipeline):
    _, res, scene = pipeline
    v, sh = scene["vibration"], scene["shake"]
    frames = sorted((res / "shake" / "mesh").glob("container_*.stl"),
                    key=lambda p: int(re.findall(r"(\d+)", p.stem)[-1]))
    assert len(frames) >= sh["periods"] * 8
    t, floor = [], []
    for p in frames:
        step = int(re.findall(r"(\d+)", p.stem)[-1])
        tris = read_stl(p)
        # The floor: triangles whose three vertices share one z.
        flat = np.ptp(tris[:, :, 2], axis=1) < 1e-9
        t.append(step * sh["timestep"])
        floor.append(tris[flat][:, :, 2].mean())
    t, floor = np.array(t), np.array(floor)
    expected = v["amplitude"] * (np.cos(v["omega"] * t + v["phase"]) - math.cos(v["phase"]))
    assert_allclose(floor, expected, atol=1e-3 * v["amplitude"])
    assert_allclose((floor.max() - floor.min()) / 2, v["amplitude"], rtol=0.01)
    # Period: the floor is back at its starting height after each whole period.
    whole = np.isclose(t / v["period"], np.round(t / v["period"]), atol=1e-6)
    assert whole.sum() >= sh["periods"]
    assert_allclose(floor[whole], 0.0, atol=1e-6)
    # The tracer series carries the same wall height at its output times.
    series = pd.read_csv(res / "post" / "trajectory.csv")
    assert_allclose(series["wall_z"], v["amplitude"] * (np.cos(v["omega"] * series["time"])
                                                       - 1.0), atol=1e-4)


def test_tracer_and_rise_tables_are_well_formed(pipeline):
    _, res, scene = pipeline
    table = pd.read_csv(res / "post" / "trajectory.csv")
    expected_cols = {"time", "time_periods", "time_reduced", "x", "y", "z", "vx", "vy", "vz",
                     "wall_z", "bed_zcm", "surface_height", "tracer_top", "at_surface",
                     "rest_sample", "above_rise_height"}
    assert expected_cols <= set(table.columns)
    n = scene["shake"]["periods"] * scene["shake"]["outputs_per_period"]
    assert len(table) == n
    assert np.all(np.diff(table["time"]) > 0)
    assert_allclose(table["time_periods"].iloc[-1], scene["shake"]["periods"], rtol=1e-9)
    assert_allclose(np.diff(table["time_periods"]), scene["run"]["output_interval"]
                    if "run" in scene else 1 / scene["shake"]["outputs_per_period"], rtol=1e-6)
    # At Gamma 3 the bed lands every period: a rest sample in each, with the free surface.
    rest = table[table["rest_sample"]]
    assert len(rest) == scene["shake"]["periods"]
    assert np.all(table["z"] > 0) and np.all(rest["surface_height"] > 0)
    assert table.loc[~table["rest_sample"], "surface_height"].isna().all()
    assert np.all(np.hypot(table["x"], table["y"]) < scene["container"]["radius"])
    rise = pd.read_csv(res / "post" / "segregation.csv")
    assert len(rise) == 1
    row = rise.iloc[0]
    assert row["periods_run"] == scene["shake"]["periods"]
    # The row's answer is the table's: the first known rest sample at the surface, or none.
    known = rest[~rest["tracer_in_flight"].astype(bool)]
    hits = known[known["at_surface"].astype(bool)]
    assert bool(row["arrived_surface"]) == (len(hits) > 0)
    if len(hits):
        assert_allclose(row["rise_time_surface_periods"], hits["time_periods"].iloc[0])
    else:
        assert math.isnan(row["rise_time_surface_periods"])
        assert row["result_surface"] == f"not within {scene['shake']['periods']} periods"
    assert "rise_time_fixed_height_periods" in row and row["rest_samples"] == len(rest)


def test_status_lists_finished_simulations(pipeline):
    work, res, _ = pipeline
    out = subprocess.run([sys.executable, "-m", "nutshake", "status", "--results",
                          str(work / "results")], capture_output=True, text=True, check=True)
    lines = [ln for ln in out.stdout.splitlines() if "/tiny/" in ln]
    assert len(lines) == 3 and all(" done " in ln for ln in lines), out.stdout


def test_config_edit_reruns_exactly_the_affected_stages(pipeline):
    work, _, _ = pipeline
    proc = snakemake(work, "-n", "all")
    assert proc.returncode == 0 and "Nothing to be done" in proc.stdout + proc.stderr
    cfg = yaml.safe_load(TINY.read_text())
    cfg["vibration"]["gamma"] = 2.5           # same amplitude: only shaking changes
    edited = work / "edited.yaml"
    edited.write_text(yaml.safe_dump(cfg))
    proc = snakemake(work, "all", "-n", "--configfile", str(edited))
    assert proc.returncode == 0, proc.stderr
    # The finished result the edit would replace is named first (its scene's hash), and where
    # a run keeps it.
    assert "1 finished result(s) were made from another scene than the config's" in \
        proc.stderr and "tiny/base (made from scene " in proc.stderr, proc.stderr[-2000:]
    assert "from shake on; kept in results/tiny/earlier/runs/base." in proc.stderr
    jobs = set(re.findall(r"^rule (\w+):", proc.stdout, re.M))
    assert jobs == {"shake_tracer", "post_series", "experiment_table", "experiment_trajectories",
                    "experiment_paths", "all"}, proc.stdout[-2000:]


@pytest.mark.parametrize("damage", ["truncated bed.json", "edited relax.restart"])
def test_a_damaged_settled_bed_is_named_before_anything_is_removed(pipeline, tmp_path, damage):
    """A settled bed damaged on disk or edited after its relax: the workflow names the file and
    how to rebuild it at its start, and the finished shake on that bed keeps its outputs."""
    work, res, _ = pipeline
    copy = tmp_path / "work"
    shutil.copytree(work, copy, symlinks=True)
    bed = Layout(copy / "results" / res.root.name)
    target = bed / ("relax/bed.json" if damage.endswith("bed.json") else "relax/relax.restart")
    data = target.read_bytes()
    target.write_bytes(data[: len(data) // 2] if damage.startswith("truncated")
                       else data[:-8] + b"12345678")
    series = bed / "shake/series.dat"
    before = series.read_bytes()
    for args in (["-n", "all"], ["-j1", "all"]):
        proc = snakemake(copy, *args)
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0
        assert "damaged settled bed" in out and str(target.relative_to(copy)) in out, out[-2000:]
        assert "--forcerun relax" in out and "Traceback" not in out
        assert series.read_bytes() == before


@pytest.mark.parametrize("key,value,stages", [
    ("analysis.surface_tolerance", 0.6, {"post"}),
    ("run.relax_ke_threshold", 2.0e-6, {"relax", "shake_tracer", "post"}),
    ("seed", 2, {"pack", "relax", "shake_tracer", "post"}),
])
def test_a_dry_run_plans_the_stages_the_edit_table_gives(pipeline, tmp_path, key, value,
                                                         stages):
    """Three rows of docs/outputs.md's edit table against what Snakemake plans."""
    work, _, _ = pipeline
    cfg = yaml.safe_load(TINY.read_text())
    node = cfg
    *parents, leaf = key.split(".")
    for p in parents:
        node = node.setdefault(p, {})
    node[leaf] = value
    edited = tmp_path / "edited.yaml"
    edited.write_text(yaml.safe_dump(cfg))
    proc = snakemake(work, "all", "-n", "--configfile", str(edited))
    assert proc.returncode == 0, proc.stderr[-2000:]
    # (The tiny scene writes snapshots: its post is the rule that also writes their series.)
    jobs = {j.replace("post_series", "post")
            for j in re.findall(r"^rule (\w+):", proc.stdout, re.M)}
    assert jobs & {"pack", "relax", "shake_tracer", "post"} == stages, proc.stdout[-2000:]


def test_every_result_knows_its_scene_and_the_tables_mark_a_stale_one(pipeline, tmp_path):
    """The result row carries the hash of the scene it came from; `nutshake tables --config`
    says nothing of a result its config still derives, and names a run whose scene it does
    not (Gamma edited in the config, the old result still there)."""
    from nutshake.derive.experiments import expand
    from nutshake.derive.scene import scene_hash
    work, res, scene = pipeline
    row = pd.read_csv(res / "post/segregation.csv").iloc[0]
    run = expand(yaml.safe_load(TINY.read_text()))[scene["name"]].runs[0]
    assert row["scene_hash"] == scene_hash(run.scene) and len(row["scene_hash"]) == 12
    tables = [sys.executable, "-m", "nutshake", "tables", "--results", str(work / "results")]
    same = subprocess.run(tables + ["--config", str(TINY)], capture_output=True, text=True)
    assert same.returncode == 0 and "STALE" not in same.stdout, same.stdout + same.stderr
    cfg = yaml.safe_load(TINY.read_text())
    cfg["vibration"]["gamma"] = 2.5
    edited = tmp_path / "edited.yaml"
    edited.write_text(yaml.safe_dump(cfg))
    other = subprocess.run(tables + ["--config", str(edited)], capture_output=True, text=True)
    assert other.returncode == 0
    assert f"STALE, made from another scene than the config's: base (made from " \
           f"{row['scene_hash']}" in other.stdout, other.stdout


def test_snapshots_read_alike_with_both_readers(pipeline):
    """Snapshots (gzip) read with nutshake's reader and with MDAnalysis's LAMMPSDUMP reader give
    the same heights above the floor once MDAnalysis's box shift is undone."""
    import MDAnalysis as mda

    from nutshake.derive.vibration import floor_in_run_frame
    from nutshake.io.readers import heights_from_floor
    _, res, scene = pipeline
    path = res / "shake" / "snapshots.dump.gz"
    ours = DumpReader(path)
    assert len(ours) == scene["shake"]["periods"] + 1      # the start of shaking, then each period
    u = mda.Universe(str(path), format="LAMMPSDUMP", additional_columns=["radius"])
    assert len(u.trajectory) == len(ours)
    for ts, frame in zip(u.trajectory, ours):
        floor = float(floor_in_run_frame(scene["vibration"], frame.step * scene["shake"]["timestep"]))
        order = np.argsort(u.atoms.ids)
        ours_z = heights_from_floor(frame.positions(), frame.box[:, 0], floor, shifted=False)
        mda_z = heights_from_floor(u.atoms.positions[order], frame.box[:, 0], floor,
                                   shifted=True)
        assert_allclose(mda_z, ours_z, atol=1e-4)
        assert np.all(ours_z - frame["radius"] > -0.02)
        assert_allclose(ts.data["radius"][order], frame["radius"], atol=1e-6)


def test_html_report(pipeline):
    work, _, _ = pipeline
    proc = snakemake(work, "all", "--report", str(work / "report.html"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    html = (work / "report.html").read_text(errors="replace")
    for name in ("trajectory.png", "slice.png", "trajectories.png", "segregation.csv"):
        assert name in html, name
    # The workflow's description, and the tables under their named category.
    assert "measures the Brazil-nut effect" in html
    for category in ("Results tables", "Runs", "Bed slices", "Experiments"):
        assert category in html, category


def test_vtk_target_writes_snapshots(pipeline):
    """`snakemake vtk`: the settled bed and the bed after shaking as VTK files, and the shake's
    snapshots as a ParaView time series with the moving container, read back with meshio."""
    import xml.etree.ElementTree as ET

    import meshio
    work, res, scene = pipeline
    proc = snakemake(work, "-j1", "vtk")
    assert proc.returncode == 0, proc.stderr[-2000:]
    for path, dump in ((res.bed / "relax" / "bed.vtk", res.bed / "relax" / "bed.dump"),
                       (res.run / "shake" / "final.vtk", res.run / "shake" / "final.dump")):
        mesh = meshio.read(path)
        frame = DumpReader(dump)[-1]
        assert len(mesh.points) == frame.n_atoms == 251
        assert_allclose(mesh.points, frame.positions(), rtol=1e-8)
        assert_allclose(mesh.point_data["radius"], frame["radius"], rtol=1e-8)
    frames = list(DumpReader(res.run / "shake" / "snapshots.dump.gz"))
    pvd = ET.parse(res.run / "shake" / "snapshots.pvd").getroot()
    sets = pvd.findall("./Collection/DataSet")
    grains = [d for d in sets if d.get("name") == "grains"]
    walls = [d for d in sets if d.get("name") == "container"]
    assert len(grains) == len(walls) == len(frames) > 1
    # The series' times in periods since shaking began.
    times = [float(d.get("timestep")) * scene["vibration"]["period"] for d in grains]
    assert_allclose(times, [f.step * scene["shake"]["timestep"] for f in frames], rtol=1e-8)
    series = pd.read_csv(res.run / "post" / "trajectory.csv")
    for g, w, f, t in list(zip(grains, walls, frames, times))[-3:]:
        bed = meshio.read(res.run / "shake" / g.get("file"))
        assert len(bed.points) == f.n_atoms
        assert_allclose(bed.point_data["radius"], f["radius"], rtol=1e-8)
        assert set(bed.point_data) >= {"radius", "type", "id", "velocity"}
        # The container's floor sits at the floor height the series records at that time.
        wall = meshio.read(res.run / "shake" / w.get("file"))
        floor = wall.points[:, 2].min()
        row = series.iloc[(series["time"] - t).abs().argmin()]
        assert abs(row["time"] - t) < 1e-4          # the series prints 4 decimals of time
        assert floor == pytest.approx(row["wall_z"], abs=1e-3)
        # and the grains lie above it, inside the container's radius.
        lowest = (bed.points[:, 2] - bed.point_data["radius"]).min()
        assert lowest > floor - 0.05
        assert np.hypot(bed.points[:, 0], bed.points[:, 1]).max() < scene["container"]["radius"]
    paraview_reads(res)


PV_READ = """
import sys
from paraview.simple import LegacyVTKReader, PVDReader, servermanager
for f in sys.argv[1:]:
    r = (PVDReader(FileName=f) if f.endswith(".pvd") else LegacyVTKReader(FileNames=[f]))
    r.UpdatePipeline()
    d = servermanager.Fetch(r)
    while d.IsA("vtkMultiBlockDataSet"):      # the series: grains, then the container
        d = d.GetBlock(0)
    p = d.GetPointData()
    print(f, d.GetNumberOfPoints(), sorted(p.GetArrayName(i) for i in range(p.GetNumberOfArrays())))
"""


def paraview_reads(res):
    """ParaView itself (pvpython, no display needed to read) opens the pipeline's own files
    with every point array: the legacy VTK beds (their ids as int64: ParaView 5.11 drops every
    array of a file with meshio's int32) and the snapshot series."""
    exe = shutil.which("pvpython")
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("pvpython is not installed: run `bash scripts/setup.sh`")
        return
    files = [res.bed / "relax" / "bed.vtk", res.run / "shake" / "final.vtk",
             res.run / "shake" / "snapshots.pvd"]
    script = res.root.parent.parent / "pv_read.py"
    script.write_text(PV_READ)
    proc = subprocess.run([exe, "--force-offscreen-rendering", str(script), *map(str, files)],
                          capture_output=True, text=True, timeout=300)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(str(res.root))]
    assert len(lines) == 3, proc.stdout + proc.stderr
    for line in lines:
        assert "'id', 'radius', 'type', 'velocity'" in line and " 251 " in line, line
    assert "Unsupported data type" not in proc.stdout + proc.stderr


def test_the_readme_results_tree_names_what_the_run_writes(pipeline):
    """Every file name in the README's results tree is written by the run (after `snakemake
    vtk`, which the test above ran): <step> stands for a step number. container.stl is the
    mesh of LIGGGHTS's lab frame, which the tiny scene has."""
    import re
    work, res, scene = pipeline
    readme = (ROOT / "README.md").read_text()
    tree = re.search(r"## Results\n\n```\n(.*?)```", readme, re.S).group(1)
    # segregation_time.png needs a swept value, which the tiny one-run experiment has not.
    names = set(re.findall(r"[A-Za-z_<>]+(?:\.[a-z]+)+", tree)) - {"segregation_time.png"}
    assert {"series.dat", "trajectory.png", "snapshots.pvd", "bed.json"} <= names
    written = {p.name for p in res.root.rglob("*") if p.is_file()}
    for name in sorted(names):
        pattern = re.escape(name).replace(re.escape("<step>"), r"\d+")
        assert any(re.fullmatch(pattern, w) for w in written), \
            f"the README names {name}; the run wrote no such file"


def test_a_copied_checkout_keeps_its_results(tmp_path, raw_config):
    """A checkout with a finished run, copied elsewhere, plans nothing: every input path
    Snakemake records is relative to the working directory (the templates' too), for `all` and
    for `vtk` (tiny scene, 2 periods)."""
    first = tmp_path / "checkout"
    first.mkdir()
    for item in ("Snakefile", "rules", "scripts", "templates", "nutshake", "profiles", "report"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, first / item)
    cfg = raw_config("tiny")
    cfg["run"].update(periods=2)
    (first / "config").mkdir()
    (first / "config" / "params.yaml").write_text(__import__("yaml").safe_dump(cfg))
    run = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(first / "Snakefile"),
                          "-d", str(first), "-j2", "all", "vtk"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    moved = tmp_path / "elsewhere" / "deeper" / "moved"
    shutil.copytree(first, moved, symlinks=True)
    for target in ("all", "vtk"):
        proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(moved / "Snakefile"),
                               "-d", str(moved), "-n", target], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert "Nothing to be done" in proc.stdout + proc.stderr, \
            (proc.stdout + proc.stderr)[-3000:]


def _fresh_clone(dest, config_text):
    """The workflow's files copied as a clone makes them: new modification times, no
    .snakemake/ record."""
    dest.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    for item in ("Snakefile", "rules", "scripts", "templates", "nutshake", "profiles", "report"):
        src = ROOT / item
        if src.is_dir():
            shutil.copytree(src, dest / item, copy_function=shutil.copy, ignore=ignore)
        else:
            shutil.copy(src, dest / item)
    (dest / "config").mkdir()
    (dest / "config" / "params.yaml").write_text(config_text)
    return dest


def _clone_snakemake(clone, *args):
    env = {**os.environ, "PYTHONPATH": str(clone)}
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(clone / "Snakefile"),
                           "-d", str(clone), *args], capture_output=True, text=True, env=env)


def test_a_results_folder_restored_into_a_fresh_clone_is_its_own_record(pipeline, tmp_path):
    """The tiny scene's results copied with their times (cp -a) into a fresh clone, which has
    no Snakemake record and newer templates and scripts: nothing is planned while the config
    derives the scene the results came from; an edited vibration re-plans the shake and what
    follows it (not the bed); running it keeps the earlier result, readable, under earlier/."""
    work, res, _ = pipeline
    clone = _fresh_clone(tmp_path / "clone", TINY.read_text())
    shutil.copytree(work / "results", clone / "results", symlinks=True)   # copy2: times kept
    assert not (clone / ".snakemake").exists()
    proc = _clone_snakemake(clone, "-n", "all")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-3000:]

    cfg = yaml.safe_load(TINY.read_text())
    cfg["vibration"]["gamma"] = 2.5
    (clone / "config" / "params.yaml").write_text(yaml.safe_dump(cfg))
    proc = _clone_snakemake(clone, "-n", "all")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = set(re.findall(r"^rule (\w+):", proc.stdout, re.M))
    assert {"shake_tracer", "post_series", "experiment_table"} <= jobs, proc.stdout[-3000:]
    assert not jobs & {"pack", "relax", "container_mesh"}, jobs
    assert "1 finished result(s) were made from another scene" in proc.stderr

    old_row = (res / "post/segregation.csv").read_bytes()
    old_hash = pd.read_csv(res / "post/segregation.csv")["scene_hash"].iloc[0]
    proc = _clone_snakemake(clone, "-j2", "all")
    assert proc.returncode == 0, proc.stderr[-3000:]
    kept = clone / "results" / "tiny" / "earlier" / "runs" / f"base.{old_hash}"
    assert f"nutshake: kept tiny/base -> results/tiny/earlier/runs/base.{old_hash}" in \
        proc.stderr, proc.stderr[-3000:]
    assert (kept / "post" / "segregation.csv").read_bytes() == old_row
    assert (kept / "shake" / "series.dat").stat().st_size > 0
    new = pd.read_csv(clone / "results/tiny/runs/base/post/segregation.csv")
    assert new["scene_hash"].iloc[0] != old_hash
    assert json.loads((clone / "results/tiny/runs/base/scene.json").read_text())[
        "vibration"]["gamma"] == pytest.approx(2.5)
    # Only the new run's records of each stage's view are left beside it.
    views = sorted(p.name.split(".")[0] for p in
                   (clone / "results/tiny/runs/base/views").glob("*.json"))
    assert views == ["post", "shake"], views
    proc = _clone_snakemake(clone, "-n", "all")
    assert "Nothing to be done" in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-3000:]
    # Edited back: the earlier scene's records are gone, so the shake is planned again.
    (clone / "config" / "params.yaml").write_text(TINY.read_text())
    proc = _clone_snakemake(clone, "-n", "all")
    assert "rule shake_tracer:" in proc.stdout, proc.stdout[-3000:]


def test_a_post_only_edit_keeps_the_earlier_tables_and_the_shake(pipeline, tmp_path):
    """A post-processing threshold edited: the run keeps the earlier post-processing and
    figures under earlier/ and re-reads the very shake (its series untouched)."""
    work, res, _ = pipeline
    copy = tmp_path / "work"
    shutil.copytree(work, copy, symlinks=True)
    series = copy / "results/tiny/runs/base/shake/series.dat"
    before = (series.stat().st_mtime_ns, series.read_bytes())
    old_hash = pd.read_csv(copy / "results/tiny/runs/base/post/segregation.csv")[
        "scene_hash"].iloc[0]
    cfg = yaml.safe_load(TINY.read_text())
    cfg.setdefault("analysis", {})["surface_tolerance"] = 0.6
    (copy / "config" / "params.yaml").unlink()
    (copy / "config" / "params.yaml").write_text(yaml.safe_dump(cfg))
    proc = snakemake(copy, "-j2", "all")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "from post on" in proc.stderr, proc.stderr[-3000:]
    kept = copy / "results/tiny/earlier/runs" / f"base.{old_hash}"
    assert sorted(p.name for p in kept.iterdir()) == ["plots", "post", "scene.json", "views"]
    assert (kept / "plots" / "trajectory.png").stat().st_size > 0
    assert (series.stat().st_mtime_ns, series.read_bytes()) == before
    assert "rule shake_tracer" not in proc.stdout


def test_every_table_and_figure_names_the_scene_it_came_from(pipeline):
    """The run's hash (post's view: every stage's view of the scene) in each CSV's column and in
    each PNG's text chunk "Scene", the per-run figures' and the experiment's."""
    from PIL import Image

    _, res, _ = pipeline
    # The row's hash is the one the config derives (test_every_result_knows_its_scene_...).
    want = pd.read_csv(res / "post/segregation.csv")["scene_hash"].iloc[0]
    assert re.fullmatch(r"[0-9a-f]{12}", want)
    for f in ("post/segregation.csv", "post/trajectory.csv", "post/flights.csv"):
        hashes = set(pd.read_csv(res / f)["scene_hash"])
        assert hashes == {want}, (f, hashes)
    assert set(pd.read_csv(res.root / "segregation.csv")["scene_hash"]) == {want}
    for png in ("plots/trajectory.png", "plots/slice.png"):
        assert Image.open(res / png).text["Scene"] == want, png
    for png in ("trajectories.png", "paths.png"):
        assert Image.open(res.root / "figures" / png).text["Scene"] == f"base {want}", png

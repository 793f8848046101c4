"""Grains leaving an open container (checks.escapes): 'remove' counts them and goes on, and
ends the run once more than checks.max_escapes have left, with a result that says so; 'stop'
(the default) fails it at the first. A real scene: Gamma 9 at A = 6 d throws grains over the rim of a short open cylinder."""
import shutil

import pytest

from nutshake.derive.config import deep_merge
from nutshake.studies.extremes import BASE
from nutshake.io.readers import read_series
from nutshake.measure import sampling
from nutshake.derive.scene import derive_scene
from nutshake.run.local import run_scene
from nutshake.run.stages import PhysicsError

pytestmark = pytest.mark.engine


def scene(**checks):
    cfg = deep_merge(BASE, {"vibration": {"gamma": 9.0, "amplitude": 6.0},
                        "container": {"height": 20.0, "headroom": 10.0},
                        "run": {"periods": 3, "checkpoint_interval": 3},
                        "checks": checks})
    return derive_scene(cfg)


@pytest.fixture(autouse=True)
def engine():
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")


def test_removed_grains_are_counted_and_the_run_goes_on(tmp_path):
    s = scene(escapes="remove", max_escapes=300)
    out = run_scene(s, tmp_path)
    series = read_series(tmp_path / "shake" / "series.dat")
    assert "n_atoms" in series
    assert series["n_atoms"].iloc[0] <= s["checks"]["atoms"]
    lost = s["checks"]["atoms"] - series["n_atoms"].min()
    assert lost > 0                          # grains did leave over the rim
    row = out["result"]
    assert row["escaped_grains"] >= lost and row["periods_run"] == 3
    # The short open cylinder's grains leave over its rim (beyond the wall, then lost).
    routes = sampling.escape_routes(series)
    assert 0 < routes["over_rim"] <= routes["lost"] <= lost
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    assert "NUTSHAKE early_stop period" in log and "lost ignore" in log


def test_more_escapes_than_the_bound_end_the_run_with_a_censored_result(tmp_path):
    s = scene(escapes="remove", max_escapes=0)
    out = run_scene(s, tmp_path)
    log = (tmp_path / "shake" / "liggghts.log").read_text()
    # It stopped at the first check after the escape, before the run's end, and that is a
    # result (a study goes on), which says so.
    assert "NUTSHAKE shake stopped early" in log
    row = out["result"]
    assert row["escape_stop"] and row["escaped_grains"] > 0
    assert row["periods_run"] < s["shake"]["periods"]
    assert "more than checks.max_escapes (0)" in row["result"]
    assert "grains had left the container" in out["shake"]["stop_reason"]
    series = read_series(tmp_path / "shake" / "series.dat")
    assert series["n_atoms"].min() < s["checks"]["atoms"]


def test_a_failed_shake_keeps_what_it_computed_beside_its_outputs(tmp_path):
    # An overlap bound no contact can meet: the checks fail the run after the engine ends.
    s = scene(escapes="remove", max_escapes=1000, max_overlap=1e-9)
    with pytest.raises(PhysicsError, match="exceeds checks.max_overlap"):
        run_scene(s, tmp_path)
    assert not (tmp_path / "shake" / "series.dat").exists()
    # Not an output (nothing downstream takes it for a finished run), but kept for a look.
    kept = read_series(tmp_path / "shake" / "series.dat.failed")
    assert len(kept) > 0


BOILERPLATE = {
    "liggghts": "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\n"
                "communicate single vel yes\nunits si\n",
    "lammps": "atom_style sphere\natom_modify map array\nboundary f f f\ncomm_modify vel yes\n"
              "units lj\n",
}


@pytest.mark.parametrize("engine,exe", [("liggghts", "liggghts"), ("lammps", "lmp")])
def test_the_lowest_grain_is_one_within_the_wall_not_one_thrown_over_the_rim(tmp_path, engine,
                                                                            exe):
    """The shake deck's own lines for the lowest grain centre, run by the engine on two grains:
    one in the bed at z = 1, one thrown over the rim that has fallen outside the cylinder to
    z = -3, below the floor's height (a full-size Gamma 9 run was failed as 'a grain fell
    through the floor' by such a grain). The lowest centre is the bed's."""
    from nutshake.derive.scene import stage_view
    from nutshake.run.render import render_deck
    import subprocess
    s = derive_scene(deep_merge(BASE, {"engine": engine}))
    files = {"mesh_file": "../container.stl", "restart_in": "in.restart",
             "restart_out": "out.restart.part", "series_out": "series.dat.part",
             "final_dump": "final.dump.part", "mesh_dump": "mesh/container_*.stl",
             "checkpoint": "checkpoint.*.restart", "resume_step": None,
             "snapshots": "snapshots.dump.part", "es": None, "sr": None}
    deck = render_deck(engine, "shake", stage_view(s, "shake"), **files)
    lines = [ln for ln in deck.splitlines()
             if ln.startswith(("region          within_wall", "variable        z_lowest"))]
    assert len(lines) == 2 and "bound(all,zmin,within_wall)" in lines[1], lines
    r = s["checks"]["escape_radius"]
    deck = (BOILERPLATE[engine]
            + f"region box block {-r - 5} {r + 5} {-r - 5} {r + 5} -10 10 units box\n"
            + "create_box 1 box\n"
            + "create_atoms 1 single 0 0 1 units box\n"
            + f"create_atoms 1 single {r + 2} 0 -3 units box\n"
            + "\n".join(lines) + "\n"
            + 'print "LOWEST ${z_lowest}"\n')
    (tmp_path / "in.test").write_text(deck)
    proc = subprocess.run([exe, "-in", "in.test", "-log", "none"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    printed = [ln for ln in proc.stdout.splitlines() if ln.startswith("LOWEST ")]
    assert printed, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert float(printed[0].split()[1]) == pytest.approx(1.0)

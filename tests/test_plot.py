"""The figures' own logic, on tiny dumps: the slice goes through the tracer's centre in each
frame (the nut is in the picture before and after) and carries a radius colorbar."""
from pathlib import Path

import matplotlib.image
import pytest

from nutshake.figures import experiment, slices

HEADER = """ITEM: TIMESTEP
{step}
ITEM: NUMBER OF ATOMS
{n}
ITEM: BOX BOUNDS ff ff ff
-6.0 6.0
-6.0 6.0
-5.0 60.0
ITEM: ATOMS id type x y z vx vy vz radius
"""


def write_dump(path: Path, step: int, rows: list[tuple]) -> Path:
    text = HEADER.format(step=step, n=len(rows))
    text += "".join(" ".join(str(v) for v in r) + "\n" for r in rows)
    path.write_text(text)
    return path


def scene(kind: str = "tracer") -> dict:
    return {"name": "tiny", "scene": kind, "container": {"radius": 5.0, "height": 20.0},
            "vibration": {"frame": "comoving", "law": "cosine", "amplitude": 1.0,
                          "omega": 1.0, "phase": 0.0},
            "shake": {"steps": 10, "timestep": 0.1}}


@pytest.fixture
def dumps(tmp_path):
    # The tracer off the axis (y = 1.5 before, y = -2.0 after); bed grains on both planes and
    # one (id 5) on neither.
    before = write_dump(tmp_path / "before.dump", 0, [
        (1, 2, 0.0, 1.5, 1.5, 0, 0, 0, 1.5), (2, 1, 2.0, 1.4, 0.5, 0, 0, 0, 0.45),
        (3, 1, -2.0, 0.0, 0.5, 0, 0, 0, 0.55), (4, 1, 3.0, -2.1, 0.5, 0, 0, 0, 0.5),
        (5, 1, 0.0, 4.0, 0.5, 0, 0, 0, 0.4)])
    after = write_dump(tmp_path / "after.dump", 100, [
        (1, 2, 0.5, -2.0, 6.0, 0, 0, 0, 1.5), (2, 1, 2.0, 1.4, 0.5, 0, 0, 0, 0.45),
        (3, 1, -2.0, 0.0, 0.5, 0, 0, 0, 0.55), (4, 1, 3.0, -2.1, 0.5, 0, 0, 0, 0.5),
        (5, 1, 0.0, 4.0, 0.5, 0, 0, 0, 0.4)])
    return before, after


def test_slice_through_the_tracer_in_each_frame(dumps, tmp_path):
    out = tmp_path / "slice.png"
    panels = slices.bed_slices(scene(), *dumps, out)
    assert [p["plane_y"] for p in panels] == pytest.approx([1.5, -2.0])
    assert all(2 in p["types_cut"] for p in panels)        # the nut is in both pictures
    assert [p["grains_cut"] for p in panels] == [2, 2]     # tracer + grain 2, tracer + grain 4
    image = matplotlib.image.imread(out)
    assert image.shape[1] > image.shape[0] * 0.6            # two panels and a colorbar


def test_bidisperse_slice_through_the_axis(dumps, tmp_path):
    panels = slices.bed_slices(scene("bidisperse"), *dumps, tmp_path / "slice.png")
    assert [p["plane_y"] for p in panels] == [0.0, 0.0]
    assert panels[0]["grains_cut"] == 1                     # only grain 3 (y = 0) is cut
    assert panels[0]["types_cut"] == [1]                    # the off-axis tracer is not


def _experiment(tmp_path, x_values, radius=5.0):
    import pandas as pd
    runs, files = [], []
    for i, g in enumerate(x_values):
        name = f"tracer3_gamma{g:g}"
        t = pd.DataFrame({"time_periods": [0.5, 1.0, 1.5, 2.0], "x": [0.0, 0.3, -0.2, 0.1],
                          "z": [1.5, 2.0, 2.5, 3.0 + i], "separation": 0.0,
                          "rest_sample": [False, True, False, True]})
        path = tmp_path / f"{name}.csv"
        t.to_csv(path, index=False)
        runs.append(name)
        files.append(path)
    table = pd.DataFrame({"run": runs, "tracer.diameter": 3.0, "vibration.gamma": x_values})
    table.to_csv(tmp_path / "segregation.csv", index=False)
    exp = {"name": "tracer_gamma", "kind": "tracer", "x": "vibration.gamma",
           "group": "tracer.diameter", "runs": runs, "periods": 2, "radius": radius}
    return exp, tmp_path / "segregation.csv", files


def test_paths_show_the_container_and_name_the_runs(tmp_path):
    exp, table, files = _experiment(tmp_path, [3.0, 5.0])
    panels = experiment.experiment_figure("paths", exp, table, files, tmp_path / "paths.png")
    assert panels[0]["xlim"] == pytest.approx((-5.5, 5.5))       # a 10 d cylinder, not +-10 d
    assert panels[0]["labels"] == ["Γ 3", "Γ 5"]          # by the swept value
    panels = experiment.experiment_figure("trajectories", exp, table, files, tmp_path / "t.png")
    assert panels[0]["labels"] == ["Γ 3", "Γ 5"]


def test_one_run_experiment_has_no_legend_of_base(tmp_path):
    exp, table, files = _experiment(tmp_path, [3.0])
    exp.update(x=None, group=None)
    panels = experiment.experiment_figure("paths", exp, table, files, tmp_path / "paths.png")
    assert panels[0]["labels"] == []

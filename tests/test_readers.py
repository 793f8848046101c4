"""Readers on tiny committed files, and against MDAnalysis's LAMMPSDUMP reader."""
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.io.readers import DumpReader, read_series

DATA = Path(__file__).resolve().parent / "data"


@pytest.mark.parametrize("name", ["two_frames.dump", "two_frames.dump.gz"])
def test_dump_reader_maps_columns_and_sorts_by_id(name):
    reader = DumpReader(DATA / name)
    assert len(reader) == 2
    first, last = reader[0], reader[-1]
    assert (first.step, last.step) == (0, 5922)
    assert_allclose(first.box, [[-6, 6], [-6, 6], [-5, 60]])
    assert list(first["id"]) == [1, 2, 3, 4]
    assert list(first["type"]) == [2, 1, 1, 1]
    assert_allclose(first["radius"], [1.5, 0.5, 0.42, 0.58])
    assert_allclose(first["z"], [1.5, 0.4, 0.5, 1.2])     # the box's own frame, not shifted
    assert_allclose(last.positions()[0], [0.1, 0.0, 1.9])
    assert [f.step for f in reader] == [0, 5922]


def test_dump_reader_accepts_changing_atom_counts_and_column_order():
    reader = DumpReader(DATA / "growing.dump")
    assert [f.n_atoms for f in reader] == [1, 3]
    assert_allclose(reader[1]["radius"], [1.5, 0.5, 0.42])
    assert_allclose(reader[1]["z"], [1.5, 20.0, 22.0])


def test_dump_reader_errors_are_clear(tmp_path):
    with pytest.raises(ValueError, match="expected 3 rows"):
        DumpReader(DATA / "truncated.dump")[0]
    bad = tmp_path / "x.dump"
    bad.write_text("hello\n")
    with pytest.raises(ValueError, match="not a LAMMPS dump"):
        len(DumpReader(bad))
    with pytest.raises(IndexError):
        DumpReader(DATA / "two_frames.dump")[2]
    with pytest.raises(KeyError, match="no column 'omegax'"):
        DumpReader(DATA / "two_frames.dump")[0]["omegax"]
    with pytest.raises(FileNotFoundError):
        DumpReader(tmp_path / "missing.dump")


def test_offsets_are_lazy():
    reader = DumpReader(DATA / "two_frames.dump")
    assert reader._offsets is None
    reader[1]
    assert len(reader._offsets) == 2


def test_agrees_with_mdanalysis_up_to_its_box_shift():
    mda = pytest.importorskip("MDAnalysis")
    u = mda.Universe(str(DATA / "two_frames.dump"), format="LAMMPSDUMP",
                     additional_columns=["radius"])
    ours = DumpReader(DATA / "two_frames.dump")
    lower = ours[0].box[:, 0]
    for ts, frame in zip(u.trajectory, ours):
        order = np.argsort(u.atoms.ids)
        # MDAnalysis shifts positions by the box's lower corner; heights must be corrected.
        assert_allclose(u.atoms.positions[order] + lower, frame.positions(), atol=1e-5)
        assert_allclose(ts.data["radius"][order], frame["radius"], atol=1e-6)


def test_read_series():
    df = read_series(DATA / "series.dat")
    assert list(df.columns) == ["time", "x", "y", "z", "vx", "vy", "vz", "bed_zcm", "wall_z"]
    assert_allclose(df["z"], [1.5, 1.6])


def test_read_series_drops_rows_repeated_by_a_restart(tmp_path):
    path = tmp_path / "s.dat"
    path.write_text((DATA / "series.dat").read_text() + "1.0 0 0 1.7 0 0 0.1 6.1 -0.3\n")
    df = read_series(path)
    assert len(df) == 2 and df["z"].iloc[-1] == 1.7


def test_read_series_errors(tmp_path):
    path = tmp_path / "s.dat"
    path.write_text("0.5 0 0\n")
    with pytest.raises(ValueError, match="expected 9 values"):
        read_series(path)


def test_vtk_snapshot(tmp_path):
    """The last frame as a legacy VTK file (written by meshio), read back by meshio."""
    import meshio
    from nutshake.figures.vtk import dump_to_vtk
    out = tmp_path / "bed.vtk"
    dump_to_vtk(DATA / "two_frames.dump", out)
    assert out.read_text().startswith("# vtk DataFile")
    mesh = meshio.read(out)
    assert len(mesh.points) == 4
    assert_allclose(mesh.points[0], [0.1, 0.0, 1.9])
    assert_allclose(mesh.point_data["radius"], [1.5, 0.5, 0.42, 0.58])
    assert mesh.point_data["velocity"].shape == (4, 3)
    assert list(mesh.point_data["type"]) == [2, 1, 1, 1]


def test_whole_series_lines_stop_at_the_first_row_that_is_not_whole():
    """The resume's reading of a series: a short row, a value that is no number, or a last
    line with no newline ends the whole rows; the header is kept."""
    from nutshake.io.readers import whole_series_lines
    columns, lines = whole_series_lines("# time a b\n1 2 3\n2 3 4\n3 4")
    assert columns == ["time", "a", "b"] and lines == ["# time a b\n", "1 2 3\n", "2 3 4\n"]
    assert whole_series_lines("# time a b\n1 2 3\n2 3\n3 4 5\n")[1] == ["# time a b\n", "1 2 3\n"]
    assert whole_series_lines("# time a b\n1 2 x\n")[1] == ["# time a b\n"]


def test_a_series_value_that_is_not_finite_is_refused_by_line_and_column(tmp_path):
    from nutshake.io.readers import read_series
    path = tmp_path / "series.dat"
    path.write_text("# time x y z\n0.1 0 0 1.0\n0.2 0 0 nan\n")
    with pytest.raises(ValueError, match=r"series.dat:3: column z is nan"):
        read_series(path)

"""The results folder as its own record (nutshake.run.replaced), on synthetic folders: which
finished results an edit replaces and from which stage, what a run keeps, and the view
records' keys. The real workflow is run on them in test_pipeline.py."""
import copy
import json
import os

import pytest

from nutshake.derive.config import load_config
from nutshake.derive.experiments import Experiment, Run
from nutshake.derive.scene import derive_scene, scene_hash, stage_view
from nutshake.io import layout
from nutshake.run import replaced

from conftest import ROOT

TINY = ROOT / "tests" / "configs" / "tiny.yaml"


@pytest.fixture(scope="module")
def scene():
    return derive_scene(load_config(TINY))


def _edited(scene, section, key, value):
    cfg = load_config(TINY)
    cfg.setdefault(section, {})[key] = value
    return derive_scene(cfg)


def _finished(results, scene, made=None):
    """A run folder as post leaves it: its scene.json and a result row with the scene's hash."""
    run = results / "tiny" / "runs" / "base"
    (run / "post").mkdir(parents=True, exist_ok=True)
    (run / "shake").mkdir(exist_ok=True)
    (run / "plots").mkdir(exist_ok=True)
    (run / "scene.json").write_text(json.dumps(scene, default=str))
    (run / "post" / "segregation.csv").write_text(
        f"run,rise_time_surface_periods,scene_hash\nbase,12.5,{made or scene_hash(scene)}\n")
    (run / "shake" / "series.dat").write_text("# step z\n0 1.0\n")
    (run / "plots" / "trajectory.png").write_bytes(b"png")
    bed = results / "tiny" / "beds" / "base" / "relax"
    bed.mkdir(parents=True, exist_ok=True)
    (bed / "relax.restart").write_bytes(b"restart")
    return run


def _experiments(scene):
    exp = Experiment("tiny", "", "tracer", [], runs=[Run("tiny", "base", "base", {}, scene)],
                     beds={"base": scene})
    return {"tiny": exp}


@pytest.mark.parametrize("section,key,value,first", [
    ("vibration", "gamma", 2.5, "shake"),
    ("analysis", "surface_tolerance", 0.6, "post"),
    ("run", "relax_ke_threshold", 2.0e-6, "relax"),
    ("seed", None, 2, "pack"),
])
def test_an_edit_is_found_from_its_first_changed_stage(tmp_path, scene, section, key, value,
                                                       first):
    _finished(tmp_path, scene)
    if key is None:
        cfg = load_config(TINY)
        cfg[section] = value
        now = derive_scene(cfg)
    else:
        now = _edited(scene, section, key, value)
    found = replaced.find_replaced(_experiments(now), tmp_path, {})
    assert [(r.run, r.first_stage) for r in found] == [("base", first)]
    assert found[0].made == scene_hash(scene) and found[0].now == scene_hash(now)
    assert f"from {first} on; kept in " in found[0].line()


def test_an_unchanged_scene_or_an_unfinished_run_is_not_replaced(tmp_path, scene):
    assert replaced.find_replaced(_experiments(scene), tmp_path, {}) == []
    _finished(tmp_path, scene)
    assert replaced.find_replaced(_experiments(scene), tmp_path, {}) == []
    # A run read from another one's folder is that one's.
    now = _edited(scene, "vibration", "gamma", 2.5)
    assert replaced.find_replaced(_experiments(now), tmp_path,
                                  {("tiny", "base"): ("other", "base")}) == []


def test_a_scene_record_of_another_run_falls_back_to_the_shake(tmp_path, scene):
    """scene.json rewritten by a later, interrupted run: the row's scene is not known, the run
    is shaken again on its bed as it stands."""
    run = _finished(tmp_path, scene)
    later = _edited(scene, "run", "relax_ke_threshold", 3.0e-6)
    (run / "scene.json").write_text(json.dumps(later, default=str))
    now = _edited(scene, "run", "relax_ke_threshold", 2.0e-6)
    [r] = replaced.find_replaced(_experiments(now), tmp_path, {})
    assert r.first_stage == "shake"


def test_keep_moves_the_run_and_copies_back_what_the_new_run_reads(tmp_path, scene):
    run = _finished(tmp_path, scene)
    views = run / "views"
    views.mkdir()
    (views / "shake.aaaaaaaaaaaa.json").write_text("{}")
    now = _edited(scene, "vibration", "gamma", 2.5)
    [r] = replaced.find_replaced(_experiments(now), tmp_path, {})
    remade = [str(run / "shake" / "series.dat"), str(run / "post" / "segregation.csv")]
    assert replaced.planned([r], remade) == [r]
    assert replaced.planned([r], [str(run / "post" / "segregation.csv")]) == []
    read = [str(views / "shake.aaaaaaaaaaaa.json"), str(run / "scene.json")]
    lines = replaced.keep([r], read, remade)
    dest = tmp_path / "tiny" / "earlier" / "runs" / f"base.{scene_hash(scene)}"
    assert lines == [f"tiny/base -> {dest}"]
    assert (dest / "post" / "segregation.csv").read_text().endswith(f"{scene_hash(scene)}\n")
    assert (dest / "shake" / "series.dat").exists() and (dest / "plots").is_dir()
    # Back in the run folder: what the planned jobs read and do not remake, nothing else.
    assert sorted(p.relative_to(run).as_posix() for p in run.rglob("*") if p.is_file()) == \
        ["scene.json", "views/shake.aaaaaaaaaaaa.json"]
    # The same hash kept a second time goes beside the first, not over it.
    run2 = _finished(tmp_path, scene)
    assert replaced.keep([r], [], remade) == [f"tiny/base -> {dest}.2"]
    assert not run2.exists() or not any(run2.rglob("*.csv"))


def test_keep_of_a_post_only_edit_leaves_the_shake(tmp_path, scene):
    run = _finished(tmp_path, scene)
    now = _edited(scene, "analysis", "surface_tolerance", 0.6)
    [r] = replaced.find_replaced(_experiments(now), tmp_path, {})
    replaced.keep([r])
    dest = tmp_path / "tiny" / "earlier" / "runs" / f"base.{scene_hash(scene)}"
    assert sorted(p.name for p in dest.iterdir()) == ["plots", "post", "scene.json"]
    assert (run / "shake" / "series.dat").exists() and (run / "scene.json").exists()
    assert not (run / "post").exists()


def test_keep_of_a_bed_edit_moves_the_bed_once(tmp_path, scene):
    _finished(tmp_path, scene)
    now = _edited(scene, "run", "relax_ke_threshold", 2.0e-6)
    [r] = replaced.find_replaced(_experiments(now), tmp_path, {})
    lines = replaced.keep([r, r])
    bed_dest = tmp_path / "tiny" / "earlier" / "beds" / f"base.{scene_hash(scene)}"
    assert f"tiny/beds/base -> {bed_dest}" in lines
    assert (bed_dest / "relax" / "relax.restart").read_bytes() == b"restart"
    assert not (tmp_path / "tiny" / "beds" / "base").exists()


def test_a_view_record_is_keyed_by_the_view_and_the_templates(tmp_path, scene):
    view = stage_view(scene, "shake")
    key = replaced.view_key(view, {"shake.j2": "0" * 16})
    assert key == replaced.view_key(copy.deepcopy(view), {"shake.j2": "0" * 16})
    assert key != replaced.view_key(view, {"shake.j2": "1" * 16})
    assert key != replaced.view_key(stage_view(_edited(scene, "vibration", "gamma", 2.5),
                                               "shake"), {"shake.j2": "0" * 16})
    rec = layout.view_file(tmp_path, "shake", key)
    with pytest.raises(ValueError, match="the view's key is"):
        replaced.write_view(view, {}, rec)
    replaced.write_view(view, {"shake.j2": "0" * 16}, rec)
    data = json.loads(open(rec).read())
    assert data["key"] == key and data["view"]["vibration"]["gamma"] == pytest.approx(3.0)


def test_a_record_is_written_newer_than_an_output_made_from_another_view(tmp_path, scene):
    made = tmp_path / "shake" / "series.dat"
    view = stage_view(scene, "shake")
    rec = layout.view_file(tmp_path, "shake", replaced.view_key(view, {}))
    assert not replaced.ensure_view(rec, view, {}, made)          # nothing made: nothing to do
    made.parent.mkdir()
    made.write_text("0 1\n")
    os.utime(made, (1.0e9, 1.0e9))
    # No record of the stage at all (made before the records existed): trusted, as old as it.
    assert replaced.ensure_view(rec, view, {}, made)
    assert os.path.getmtime(rec) < os.path.getmtime(made)
    first = open(rec).read()
    assert not replaced.ensure_view(rec, view, {}, made)          # there: left as it is
    assert replaced.ensure_view(rec, view, {}, made, renew=True)  # a known stale result
    assert open(rec).read() != first                              # new bytes, new checksum
    assert os.path.getmtime(rec) > os.path.getmtime(made)
    # Another view, beside the record of the one the output was made from: newer than it.
    edited = stage_view(_edited(scene, "vibration", "gamma", 2.5), "shake")
    other = layout.view_file(tmp_path, "shake", replaced.view_key(edited, {}))
    assert replaced.ensure_view(other, edited, {}, made)
    assert os.path.getmtime(other) > os.path.getmtime(made)


def test_a_run_drops_the_records_of_other_views(tmp_path):
    views = tmp_path / "views"
    views.mkdir()
    for name in ("shake.aaaaaaaaaaaa.json", "shake.aaaaaaaaaaaa.log", "shake.bbbbbbbbbbbb.json",
                 "shake.bbbbbbbbbbbb.log", "post.cccccccccccc.json"):
        (views / name).write_text("{}")
    gone = replaced.drop_other_views([str(views / "shake.aaaaaaaaaaaa.json"),
                                      str(tmp_path / "shake" / "series.dat")])
    assert sorted(p.name for p in gone) == ["shake.bbbbbbbbbbbb.json", "shake.bbbbbbbbbbbb.log"]
    assert sorted(p.name for p in views.iterdir()) == [
        "post.cccccccccccc.json", "shake.aaaaaaaaaaaa.json", "shake.aaaaaaaaaaaa.log"]


def test_a_stage_reads_its_view_and_the_post_its_scene_from_the_record(tmp_path, scene):
    """The stages run from their records (their params carry only the key): the view and, in
    the post's record, the whole scene come back as derived, JSON's round trip exact; a record
    edited since it was written, or one keeping another scene, is refused with its path."""
    for stage in ("pack", "relax", "shake"):
        view = stage_view(scene, stage)
        rec = layout.view_file(tmp_path, stage, replaced.view_key(view, {"t": "x"}))
        replaced.write_view(view, {"t": "x"}, rec)
        assert replaced.read_view(rec) == view
    view = stage_view(scene, "post")
    rec = layout.view_file(tmp_path, "post", replaced.view_key(view, {}))
    replaced.write_view(view, {}, rec, scene)
    assert replaced.read_view(rec) == view and replaced.read_scene(rec) == scene
    data = json.loads(open(rec).read())
    data["view"]["scene_hash"] = "0" * 12
    open(rec, "w").write(json.dumps(data))
    with pytest.raises(ValueError, match=r"post\.[0-9a-f]{12}\.json: its view's key"):
        replaced.read_view(rec)
    other = _edited(scene=None, section="vibration", key="gamma", value=2.5)
    replaced.write_view(view, {}, rec, other)
    with pytest.raises(ValueError, match="keeps no scene of its view's hash"):
        replaced.read_scene(rec)


def test_a_post_record_made_without_the_scene_gets_it_and_keeps_its_time(tmp_path, scene):
    view = stage_view(scene, "post")
    rec = layout.view_file(tmp_path, "post", replaced.view_key(view, {}))
    replaced.write_view(view, {}, rec)
    os.utime(rec, (1.0e9, 1.0e9))
    with pytest.raises(ValueError, match="keeps no scene"):
        replaced.read_scene(rec)
    assert replaced.add_scene(rec, scene) and not replaced.add_scene(rec, scene)
    assert os.stat(rec).st_mtime == 1.0e9 and replaced.read_scene(rec) == scene

"""Decks rendered from two fixed configs against committed golden files.

Numbers are compared with a relative tolerance (so a change in the last printed digit of a
derived value is not a failure, a change of physics is); every other token must match exactly.
Regenerate after an intended change with NUTSHAKE_UPDATE_GOLDEN=1 pytest tests/test_golden.py,
and review the diff.
"""
import os
import re
from pathlib import Path

import pytest

from nutshake.config import load_config
from nutshake.render import STAGES, render_deck
from nutshake.scene import derive_scene, stage_view

HERE = Path(__file__).resolve().parent
CONFIGS = ["golden_reference", "golden_restitution", "golden_lammps"]
FILES = {"mesh_file": "../container.stl", "restart_in": "in.restart",
         "restart_out": "out.restart.part", "bed_dump": "bed.dump.part",
         "series_out": "tracer.dat.part", "final_dump": "final.dump.part",
         "mesh_dump": "mesh/container_*.stl", "checkpoint": "checkpoint.*.restart",
         "resume_step": None, "snapshots": "snapshots.dump.part",
         "data_file": "cloud.data", "es": None}
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def tokens(text):
    return [ln.split() for ln in text.splitlines()]


def assert_same_deck(got, want, rel=1e-9):
    g, w = tokens(got), tokens(want)
    assert len(g) == len(w), f"{len(g)} lines, golden has {len(w)}"
    for n, (lg, lw) in enumerate(zip(g, w), 1):
        assert len(lg) == len(lw), f"line {n}: {' '.join(lg)!r} != {' '.join(lw)!r}"
        for a, b in zip(lg, lw):
            if NUMBER.match(a) and NUMBER.match(b):
                fa, fb = float(a), float(b)
                assert abs(fa - fb) <= rel * max(abs(fa), abs(fb)), f"line {n}: {a} != {b}"
            else:
                assert a == b, f"line {n}: {' '.join(lg)!r} != {' '.join(lw)!r}"


@pytest.mark.parametrize("stage", STAGES)
@pytest.mark.parametrize("name", CONFIGS)
def test_deck_matches_golden(name, stage):
    scene = derive_scene(load_config(HERE / "configs" / f"{name}.yaml"))
    deck = render_deck(scene["engine"], stage, stage_view(scene, stage), **FILES)
    golden = HERE / "golden" / f"{name}.{stage}.in"
    if os.environ.get("NUTSHAKE_UPDATE_GOLDEN"):
        golden.write_text(deck)
    assert golden.exists(), f"missing golden file {golden}"
    assert_same_deck(deck, golden.read_text())


def test_resumed_shake_deck_matches_golden():
    scene = derive_scene(load_config(HERE / "configs" / "golden_reference.yaml"))
    files = dict(FILES, restart_in="checkpoint.397440.restart", resume_step=397440)
    deck = render_deck("liggghts", "shake", stage_view(scene, "shake"), **files)
    golden = HERE / "golden" / "golden_reference.shake-resumed.in"
    if os.environ.get("NUTSHAKE_UPDATE_GOLDEN"):
        golden.write_text(deck)
    assert_same_deck(deck, golden.read_text())
    assert "reset_timestep" not in deck and " append tracer.dat.part" in deck


def test_comparison_catches_a_changed_value():
    with pytest.raises(AssertionError):
        assert_same_deck("timestep 1.0e-4\n", "timestep 1.1e-4\n")
    with pytest.raises(AssertionError):
        assert_same_deck("fix a all gravity\n", "fix b all gravity\n")
    assert_same_deck("timestep 1.00000000001e-4\n", "timestep 1e-4\n")


def test_decks_render_only_what_the_scene_uses():
    ref = derive_scene(load_config(HERE / "configs" / "golden_reference.yaml"))
    shake = render_deck("liggghts", "shake", stage_view(ref, "shake"), **FILES)
    assert "mesh/stl" not in shake            # no mesh dump unless configured
    assert "viblin" in shake and "wiggle amplitude" not in shake
    assert "gamman_abs" in shake and "absolute_damping on" in shake
    res = derive_scene(load_config(HERE / "configs" / "golden_restitution.yaml"))
    shake = render_deck("liggghts", "shake", stage_view(res, "shake"), **FILES)
    assert "dump            mesh_dump all mesh/stl" in shake
    assert "wiggle amplitude" in shake and "viblin" not in shake
    assert "gamman_abs" not in shake and "absolute_damping off" in shake
    for stage in STAGES:   # no periodic dump of the bed in any stage: only one-off snapshots
        deck = render_deck("liggghts", stage, stage_view(ref, stage), **FILES)
        assert not [ln for ln in deck.splitlines() if ln.startswith("dump ")]


def test_lammps_decks_map_the_contact_and_the_walls():
    scene = derive_scene(load_config(HERE / "configs" / "golden_lammps.yaml"))
    shake = render_deck("lammps", "shake", stage_view(scene, "shake"), **FILES)
    # Absolute damping is 'damping velocity'; the tangential damping a ratio of the normal one.
    assert "pair_coeff      * * hooke 100000 16.75 tangential linear_history 50000 0.5 0.4 " \
           "damping velocity limit_damping" in shake
    # Walls: the wall friction, moving as A (cos wt - 1) = a - a cos wt with a = -A.
    assert "linear_history 50000 0.5 0.7 damping velocity limit_damping zcylinder 6 wiggle z -1 " \
        in shake
    assert shake.count("wiggle z -1 ") == 2             # side and floor move together
    assert "large_zcm equal xcm(large,z)" in shake and "tx equal" not in shake
    assert "dump            snapshots all custom" in shake
    restitution = derive_scene({"engine": "lammps", "contact": {"damping": "mass_scaled"}})
    pack = render_deck("lammps", "pack", stage_view(restitution, "pack"), **FILES)
    assert "damping mass_velocity" in pack and "read_data       cloud.data" in pack

"""Decks rendered from fixed configs against committed golden files.

Numbers are compared with a relative tolerance (so a change in the last printed digit of a
derived value is not a failure, a change of physics is); every other token must match exactly.
Regenerate after an intended change with NUTSHAKE_UPDATE_GOLDEN=1 pytest tests/test_golden.py,
and review the diff.
"""
import os
import re
from pathlib import Path

import pytest

from nutshake.derive.config import load_config
from nutshake.run.render import STAGES, render_deck
from nutshake.derive.scene import derive_scene, stage_view
from nutshake.run.stages import early_stop_plan, surface_plan

HERE = Path(__file__).resolve().parent
CONFIGS = ["golden_reference", "golden_restitution", "golden_lammps", "golden_comoving",
           "golden_lammps_comoving", "golden_periodic", "golden_lammps_periodic", "golden_yade",
           "golden_yade_bidisperse"]
FILES = {"mesh_file": "../container.stl", "restart_in": "in.restart",
         "restart_out": "out.restart.part", "bed_dump": "bed.dump.part",
         "series_out": "tracer.dat.part", "final_dump": "final.dump.part",
         "mesh_dump": "mesh/container_*.stl", "checkpoint": "checkpoint.*.restart",
         "resume_step": None, "snapshots": "snapshots.dump.part",
         "data_file": "cloud.data", "es": None,
         "sr": {"record": "surface.dump.part", "window_offset": 1.5}}
# A settled bed for the decks that read one (the early stop's plan, the surface record's window).
BED = {"bed_height": 10.0, "bed_zcm": 5.0, "surface_height": 9.5}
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
    files = dict(FILES, es=early_stop_plan(scene, None),
                 sr=surface_plan(scene, BED, "surface.dump.part"))
    deck = render_deck(scene["engine"], stage, stage_view(scene, stage), **files)
    golden = HERE / "golden" / f"{name}.{stage}.in"
    update(golden, deck)
    assert golden.exists(), f"missing golden file {golden}"
    assert_same_deck(deck, golden.read_text())


def test_resumed_shake_deck_matches_golden():
    scene = derive_scene(load_config(HERE / "configs" / "golden_reference.yaml"))
    files = dict(FILES, restart_in="checkpoint.397440.restart", resume_step=397440)
    deck = render_deck("liggghts", "shake", stage_view(scene, "shake"), **files)
    golden = HERE / "golden" / "golden_reference.shake-resumed.in"
    update(golden, deck)
    assert_same_deck(deck, golden.read_text())
    assert "reset_timestep" not in deck and " append tracer.dat.part" in deck


def update(golden: Path, deck: str) -> None:
    """With NUTSHAKE_UPDATE_GOLDEN set, rewrite the golden file and skip: a rewritten file is
    no pass (review the diff). In CI the variable is an error: CI compares, never rewrites."""
    if not os.environ.get("NUTSHAKE_UPDATE_GOLDEN"):
        return
    if os.environ.get("CI"):
        pytest.fail("NUTSHAKE_UPDATE_GOLDEN is set in CI: the golden decks would not be compared")
    golden.write_text(deck)
    pytest.skip(f"rewrote {golden.name}: review the diff")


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
    for stage in STAGES:   # no periodic dump of the whole bed in any stage: one-off snapshots
        deck = render_deck("liggghts", stage, stage_view(ref, stage), **FILES)
        dumps = [ln for ln in deck.splitlines() if ln.startswith("dump ")]
        # ... and the tracer shake's record of the bed's upper layers (two columns).
        assert dumps == (["dump            surface bed custom 4968 surface.dump.part "
                          "v_grain_height radius"] if stage == "shake" else [])
    # A bidisperse bed has no free-surface test: no record.
    bi = derive_scene(load_config(HERE / "configs" / "golden_lammps.yaml"))
    assert bi["scene"] == "bidisperse"
    shake = render_deck("lammps", "shake", stage_view(bi, "shake"), **FILES)
    assert "surface" not in shake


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


def test_comoving_decks_hold_the_container_still_and_modulate_gravity():
    scene = derive_scene(load_config(HERE / "configs" / "golden_comoving.yaml"))
    assert scene["container"]["walls"] == "analytic" and scene["box"]["zlo"] == -1.0
    es = early_stop_plan(scene, None)
    for stage in STAGES:        # no mesh anywhere, no moving wall
        deck = render_deck("liggghts", stage, stage_view(scene, stage), **dict(FILES, es=es))
        assert "mesh/surface" not in deck and "move/mesh" not in deck
        assert "primitive type 3 zcylinder 5 0 0" in deck and "zplane 50 " in deck
    shake = render_deck("liggghts", "shake", stage_view(scene, "shake"), **dict(FILES, es=es))
    v = scene["vibration"]
    # Sine law as a cosine of phase -pi/2: g_eff = g (1 - Gamma sin wt), the floor at A sin wt.
    assert f"g_eff equal 1*(1-{v['gamma']:.12g}*cos(" in shake
    assert "fix             gravity all gravity v_g_eff vector 0 0 -1" in shake
    # The bed at rest in the lab starts at -A omega in the container's frame, and gets it back.
    shifts = [ln.split()[5] for ln in shake.splitlines() if ln.startswith("velocity")]
    assert [float(x) for x in shifts] == pytest.approx([-v["amplitude"] * v["omega"],
                                                        v["amplitude"] * v["omega"]])
    # The series stays in the lab frame: positions and velocities shifted by the floor's.
    assert "tz equal z[1]+v_wall_z" in shake and "tvz equal vz[1]+v_wall_vz" in shake
    assert "bed_zcm equal xcm(bed,z)+v_wall_z" in shake
    assert "wall/gran/local" not in shake and "v_lid_overlap" in shake
    lammps = derive_scene(load_config(HERE / "configs" / "golden_lammps_comoving.yaml"))
    shake = render_deck("lammps", "shake", stage_view(lammps, "shake"), **FILES)
    assert "wiggle" not in shake and "zplane NULL 50" in shake
    assert "fix             gravity all gravity v_g_eff vector 0 0 -1" in shake
    assert "\nvelocity" not in shake        # cosine law, phase 0: the floor starts at rest

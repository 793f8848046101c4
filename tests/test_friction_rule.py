"""contact.friction_rule: pair (as configured) or materials_min (YADE's rule with the reference
study's materials: a grain-wall contact takes the smaller of the grains' and the wall's
friction), in the scene and in both engines' decks."""
import re

import pytest

from nutshake.run.render import render_deck
from nutshake.derive.scene import derive_scene, stage_view


def scene(rule, mu_gg, mu_gw, engine="liggghts"):
    return derive_scene({"engine": engine, "contact": {
        "friction_rule": rule, "friction_grain_grain": mu_gg, "friction_grain_wall": mu_gw}})


@pytest.mark.parametrize("mu_gg, mu_gw, pair, materials_min", [
    (0.5, 0.9, 0.9, 0.5),     # the study's wall sweep above its grains: really 0.5
    (0.5, 0.7, 0.7, 0.5),
    (0.5, 0.3, 0.3, 0.3),     # below the grains: the wall's
    (0.1, 0.5, 0.5, 0.1),     # the grain sweep at wall 0.5: lowering the grains lowers both
])
def test_grain_wall_friction_by_rule(mu_gg, mu_gw, pair, materials_min):
    assert scene("pair", mu_gg, mu_gw)["contact"]["friction_grain_wall"] == pair
    s = scene("materials_min", mu_gg, mu_gw)["contact"]
    assert s["friction_grain_wall"] == materials_min
    assert s["friction_grain_grain"] == mu_gg and s["friction_wall_material"] == mu_gw


def _render(s):
    return render_deck(s["engine"], "relax", stage_view(s, "relax"), mesh_file="container.stl",
                       restart_in="pack.restart", restart_out="relax.restart.part",
                       bed_dump="bed.dump.part")


def test_liggghts_deck_carries_the_rule():
    deck = _render(scene("materials_min", 0.5, 0.9))
    matrix = re.search(r"coefficientFriction peratomtypepair 3 (.*)", deck).group(1).split()
    # Types 1 bed, 2 tracer, 3 wall: grain-grain 0.5, grain-wall the smaller, 0.5.
    assert [float(v) for v in matrix] == [0.5] * 9
    assert "friction (materials_min)" in deck
    pair = _render(scene("pair", 0.5, 0.9))
    assert [float(v) for v in re.search(r"coefficientFriction peratomtypepair 3 (.*)",
                                         pair).group(1).split()][2] == 0.9
    assert "materials_min" not in pair


def test_lammps_deck_carries_the_rule():
    deck = _render(scene("materials_min", 0.5, 0.9, engine="lammps"))
    walls = re.findall(r"^fix\s+wall_\w+ all wall/gran granular hooke .*? linear_history \S+ \S+ (\S+)",
                       deck, re.M)
    assert walls and all(float(mu) == 0.5 for mu in walls)


def test_materials_min_makes_the_studys_high_wall_friction_runs_the_05_run():
    """Under materials_min the wall friction 0.7 and 0.9 runs of tracer_wall_friction render the
    very decks of the 0.5 run (same seed, same bed): their results can only be the 0.5 run's."""
    decks = {mu: _render(scene("materials_min", 0.5, mu)) for mu in (0.5, 0.7, 0.9)}
    strip = lambda d: "\n".join(l for l in d.splitlines() if "wall material" not in l)  # noqa: E731
    assert strip(decks[0.7]) == strip(decks[0.5]) == strip(decks[0.9])


def _yade_pack(s):
    return render_deck("yade", "pack", stage_view(s, "pack"), restart_out="pack.restart.part",
                       data_file="cloud.data")


def test_yade_script_carries_the_rule():
    """YADE: 'pair' sets each pair's angle with a frictAngle MatchMaker; 'materials_min' gives the
    materials their own angles and leaves the contact to YADE's rule, the smaller one."""
    import math
    pair = _yade_pack(scene("pair", 0.5, 0.9, engine="yade"))
    assert "IP2 = Ip2_ViscElMat_ViscElMat_ViscElPhys(frictAngle=FRICTION)" in pair
    matches = re.search(r"MatchMaker\(matches=\((.*?)\)\)\n", pair, re.S).group(1)
    angles = {tuple(m[:2]): float(m[2]) for m in
              re.findall(r"\((\w+), (\w+), ([-\d.e]+)\)", matches)}
    assert angles[("GRAIN", "GRAIN")] == pytest.approx(math.atan(0.5), rel=1e-9)
    assert angles[("GRAIN", "WALL")] == pytest.approx(math.atan(0.9), rel=1e-9)
    assert angles[("LARGE", "WALL")] == pytest.approx(math.atan(0.9), rel=1e-9)
    low = _yade_pack(scene("materials_min", 0.5, 0.9, engine="yade"))
    assert "MatchMaker" not in low and "IP2 = Ip2_ViscElMat_ViscElMat_ViscElPhys()" in low
    wall = re.search(r"^WALL = .*frictionAngle=([-\d.e]+)", low, re.M).group(1)
    grain = re.search(r"^GRAIN = .*frictionAngle=([-\d.e]+)", low, re.M).group(1)
    assert float(wall) == pytest.approx(math.atan(0.9)) and float(grain) == pytest.approx(
        math.atan(0.5))

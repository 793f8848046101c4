"""Two-body checks: restitution and contact duration measured in LIGGGHTS and in LAMMPS within
1 % of the closed forms, for both damping conventions, with and without limitForce (LAMMPS:
limit_damping)."""
import shutil

import pytest

from nutshake.derive.scene import derive_scene
from nutshake.studies.twobody import measure

pytestmark = pytest.mark.engine

CONTACTS = {
    "absolute (seed)": {"damping": "absolute", "kn": 1.0e5, "kt": 5.0e4, "gamma_n": 16.75,
                        "gamma_t": 8.375},
    "absolute, no limitForce": {"damping": "absolute", "limit_force": False},
    "mass_scaled": {"damping": "mass_scaled", "kn": 1.0e5, "kt": 5.0e4, "gamma_n": 60.0,
                    "gamma_t": 30.0},
    "restitution 0.5, mass_scaled": {"specify": "restitution", "restitution": 0.5,
                                     "collision_time": 0.01, "damping": "mass_scaled"},
}


@pytest.mark.parametrize("engine", ["liggghts", "lammps"])
@pytest.mark.parametrize("pair", ["grain-grain", "grain-wall"])
@pytest.mark.parametrize("name", list(CONTACTS))
def test_collision_matches_prediction(tmp_path, name, pair, engine):
    if shutil.which({"liggghts": "liggghts", "lammps": "lmp"}[engine]) is None:
        pytest.fail(f"{engine} is not installed: run `bash scripts/setup.sh`")
    # With mass-scaled damping the damping ratio grows as sqrt(m_eff): a 3 d tracer on the wall
    # would be overdamped at e = 0.5 (refused), so these scenes use a 1.5 d tracer.
    scene = derive_scene({"contact": CONTACTS[name], "tracer": {"diameter": 1.5},
                          "engine": engine})
    m = measure(scene, pair, tmp_path)
    assert abs(m["restitution_error"]) < 0.01, m
    assert abs(m["collision_time_error"]) < 0.01, m


@pytest.mark.parametrize("engine", ["liggghts", "lammps", "yade"])
@pytest.mark.parametrize("wall, rule, expected", [(0.3, "pair", 0.3),
                                                  (0.9, "materials_min", 0.5)])
def test_a_sliding_grain_loses_the_coulomb_share_of_its_speed(tmp_path, engine, wall, rule,
                                                              expected):
    """A grain flying at the plate with 10 times its approach speed along it slides through
    the whole contact (more than 3.5 mu (1 + e) needed): the tangential speed it loses over
    the normal impulse per unit mass is the contact's friction coefficient, in each engine.
    With the study's rule (materials_min) a wall of 0.9 against grains of 0.5 is 0.5."""
    if shutil.which({"liggghts": "liggghts", "lammps": "lmp", "yade": "yade"}[engine]) is None:
        pytest.fail(f"{engine} is not installed: run `bash scripts/setup.sh`")
    cfg = {"tracer": {"diameter": 1.5}, "engine": engine,
           "contact": {"friction_grain_wall": wall, "friction_rule": rule}}
    if engine == "yade":
        cfg["checks"] = {"escapes": "stop"}
    scene = derive_scene(cfg)
    m = measure(scene, "grain-wall", tmp_path, slide=1.0)
    assert m["friction"] == pytest.approx(expected, rel=0.01), m
    assert m["slide_after"] > 0.5                  # still sliding forward: Coulomb throughout
    assert abs(m["restitution_error"]) < 0.01, m


def test_a_coarse_step_errs_by_where_in_a_step_the_contact_begins(tmp_path):
    """Six steps a collision (thesis-fast's t_c/6 lever): the restitution depends on the
    phase of the first touch within a step (the engine's error, not noise), stays within 5 %
    of the closed form at every phase, and within 0.5 % at 400 steps."""
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    scene = derive_scene({"contact": CONTACTS["absolute (seed)"], "tracer": {"diameter": 1.5}})
    coarse = [measure(scene, "grain-wall", tmp_path / f"c{k}", steps_per_collision=6,
                      phase=k / 4)["restitution_error"] for k in range(4)]
    fine = [measure(scene, "grain-wall", tmp_path / f"f{k}", steps_per_collision=400,
                    phase=k / 4)["restitution_error"] for k in range(2)]
    assert max(coarse) - min(coarse) > 0.005, coarse       # the phase moves the answer
    assert max(abs(e) for e in coarse) < 0.05, coarse
    assert max(abs(e) for e in fine) < 0.005, fine

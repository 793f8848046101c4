"""An experiment's overrides (nutshake.derive.experiments): keys set for some runs of a sweep
only, such as the lab frame's moving facets at Gamma 9 in a sweep run in the co-moving frame;
and the errors that name the key and the reason before anything runs."""
import copy

import pytest

from nutshake.derive.config import ConfigError
from nutshake.derive.experiments import expand, same_runs


def config(overrides=None):
    spec = {"sweep": {"tracer.diameter": [2.0, 3.0], "vibration.gamma": [3.0, 9.0]}}
    if overrides is not None:
        spec["overrides"] = overrides
    return {"vibration": {"frame": "comoving", "gamma": 3.0, "amplitude": 2.0},
            "bed": {"grain_count": 300}, "analysis": {"rise_height": 5.0},
            "experiments": {"sweep": spec}}


AT_GAMMA_9_LAB = [{"when": {"vibration.gamma": 9.0}, "set": {"vibration": {"frame": "lab"}}}]


def test_an_override_sets_its_keys_on_the_matching_runs_only():
    exp = expand(config(AT_GAMMA_9_LAB))["sweep"]
    frames = {r.name: (r.scene["vibration"]["frame"], r.scene["container"]["walls"])
              for r in exp.runs}
    assert frames == {"tracer2_gamma3": ("comoving", "analytic"),
                      "tracer2_gamma9": ("lab", "mesh"),
                      "tracer3_gamma3": ("comoving", "analytic"),
                      "tracer3_gamma9": ("lab", "mesh")}
    # The lab-frame runs settle a bed of their own (another container); the co-moving runs
    # still share the one of their tracer.
    beds = {r.name: r.bed for r in exp.runs}
    assert beds["tracer2_gamma9"] != beds["tracer2_gamma3"]
    assert len(set(beds.values())) == 4
    # Without the override every run is co-moving, and each tracer's Gammas share one bed.
    plain = expand(config())["sweep"]
    assert {r.scene["vibration"]["frame"] for r in plain.runs} == {"comoving"}
    assert len({r.bed for r in plain.runs}) == 2


def test_an_override_on_two_swept_keys_needs_both():
    exp = expand(config([{"when": {"vibration.gamma": 9.0, "tracer.diameter": 3.0},
                          "set": {"vibration": {"frame": "lab"}}}]))["sweep"]
    assert [r.name for r in exp.runs if r.scene["vibration"]["frame"] == "lab"] == [
        "tracer3_gamma9"]


def test_overridden_runs_are_not_taken_for_the_same_simulation():
    same = same_runs(expand(config(AT_GAMMA_9_LAB)))
    assert not same


@pytest.mark.parametrize("overrides, key, reason", [
    ({"when": {}}, "experiments.sweep.overrides", "a list"),
    ([{"when": {"vibration.gamma": 9.0}}], "experiments.sweep.overrides[0]", "exactly the keys"),
    ([{"when": {"vibration.amplitude": 2.0}, "set": {"vibration": {"frame": "lab"}}}],
     "experiments.sweep.overrides[0].when.vibration.amplitude", "not a swept key"),
    ([{"when": {"vibration.gamma": 5.0}, "set": {"vibration": {"frame": "lab"}}}],
     "experiments.sweep.overrides[0].when.vibration.gamma", "no run would take"),
    ([{"when": {"vibration.gamma": 9.0}, "set": {}}],
     "experiments.sweep.overrides[0].set", "a mapping"),
    ([{"when": {"vibration.gamma": 9.0}, "set": {"name": "x"}}],
     "experiments.sweep.overrides[0].set", "physical keys"),
    ([{"when": {"vibration.gamma": 9.0}, "set": {"vibration": {"gamma": 5.0}}}],
     "experiments.sweep.overrides[0].set.vibration.gamma", "a swept key"),
])
def test_a_bad_override_is_refused_naming_the_key(overrides, key, reason):
    with pytest.raises(ConfigError) as err:
        expand(config(overrides))
    assert err.value.key == key and reason in str(err.value)


def test_an_override_that_sets_a_bad_value_names_the_key_and_the_run():
    bad = [{"when": {"vibration.gamma": 9.0}, "set": {"vibration": {"frame": "sideways"}}}]
    with pytest.raises(ConfigError) as err:
        expand(config(bad))
    assert err.value.key == "vibration.frame" and "tracer2_gamma9" in str(err.value)


def test_thesis_fast_keeps_the_studys_rim_where_the_floor_throws_grains_over_it():
    """config/thesis-fast.yaml: the exact cylinder (co-moving frame) at t_c/6 everywhere but
    where the floor's peak speed A omega reaches sqrt(18 g d) (Gamma 9 at A = 2 d, A = 6 d at
    Gamma 3): there the study's moving 64-facet cylinder, whose rim the grains fly over, at
    t_c/10."""
    from pathlib import Path
    from nutshake.derive.config import load_yaml
    cfg = load_yaml(Path(__file__).resolve().parent.parent / "config" / "thesis-fast.yaml")
    lab, comoving = set(), set()
    for exp in expand(cfg).values():
        for r in exp.runs:
            v = r.scene["vibration"]
            (lab if v["frame"] == "lab" else comoving).add((exp.name, r.name))
            assert (v["frame"] == "lab") == (v["amplitude"] * v["omega"] > 4.0), (r.name, v)
            assert r.scene["container"]["walls"] == ("mesh" if v["frame"] == "lab"
                                                     else "analytic")
            # t_c/6 in the exact cylinder, t_c/10 in the facets (thesis-fast's former settings)
            f = r.scene["numerics"]["timestep_over_min_collision_time"]
            assert f == pytest.approx(0.1 if v["frame"] == "lab" else 1 / 6, rel=1e-3), (r.name, f)
    assert len(lab) == 3 + 3 + 3 + 1 and len(comoving) == 78 - 10
    assert ("tracer_gamma", "tracer4_gamma9") in lab and ("tracer_amplitude", "tracer4_A6") in lab

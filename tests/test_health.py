"""The run's health in its result row: the bed's flight against a perfectly inelastic bed's,
and grains above the rim (nutshake.measure.health.flight_report)."""
import math

import numpy as np
from numpy.testing import assert_allclose

from nutshake.derive.scene import derive_scene
from nutshake.derive.vibration import inelastic_flight
from nutshake.measure.health import flight_report, flight_words


def test_inelastic_flight_of_the_bouncing_ball():
    """Gamma 3, A = 2: take-off where the floor decelerates at g (cos = 1/3) with 0.943 A
    omega; the largest gap to the floor on the way is 4.74 d (computed numerically); no flight
    at Gamma <= 1; it grows with Gamma."""
    s = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 2.0}})
    v = s["vibration"]
    assert_allclose(inelastic_flight(v), 4.74, atol=0.01)
    # Above the take-off point alone the ballistic rise is (0.943 A omega)^2 / 2 = 2.67 d.
    assert inelastic_flight(v) > (v["amplitude"] * v["omega"]) ** 2 * (1 - 1 / 9) / 2
    assert inelastic_flight({**v, "gamma": 1.0}) == 0.0
    low = derive_scene({"vibration": {"gamma": 2.0, "amplitude": 2.0}})["vibration"]
    assert inelastic_flight(low) < inelastic_flight(v)


def test_a_bed_flying_higher_than_an_inelastic_one_is_reported():
    s = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 2.0},
                      "container": {"height": 30.0}, "bed": {"grain_count": 300}})
    bed = {"bed_zcm": 6.0}
    t = np.linspace(0.1, 10.0, 100)
    wall = np.zeros_like(t)
    calm = {"time": t, "bed_zcm": 6.0 + 2.0 * np.abs(np.sin(t)), "wall_z": wall,
            "z_highest": np.full_like(t, 20.0)}
    r = flight_report(calm, s, bed)
    assert_allclose(r["flight_max"], 2.0, atol=0.01)
    assert not r["flies_high"] and not r["reached_rim"] and flight_words(r, s) == ""
    # Twice the inelastic bed's 4.74 d is the bound: 9 d is below it, 10 d above.
    below = dict(calm, bed_zcm=6.0 + 9.0 * np.abs(np.sin(t)))
    assert not flight_report(below, s, bed)["flies_high"]
    wild = dict(calm, bed_zcm=6.0 + 10.0 * np.abs(np.sin(t)), z_highest=np.full_like(t, 31.0))
    r = flight_report(wild, s, bed)
    assert r["flies_high"] and r["reached_rim"]
    words = flight_words(r, s)
    assert "the bed flew 10.0 d above rest, more than twice a perfectly inelastic bed's 4.7 d" in words
    assert "grains rose above the rim (highest centre 31.0 d above the floor, rim at 30 d)" in words
    # A lid closes the rim: no grain can leave over it.
    lid = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 2.0},
                        "container": {"height": 30.0, "lid": True}, "bed": {"grain_count": 300}})
    assert not flight_report(wild, lid, bed)["reached_rim"]
    assert math.isfinite(r["flight_bound"])

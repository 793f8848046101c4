"""The scene derivation against closed forms and direct integration."""
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from nutshake.derive.contact import collision, stiffness_from_restitution
from nutshake.derive.grains import is_prime, prime_seeds, size_classes
from nutshake.derive.scene import derive_scene, stage_view


def integrate_collision(kn, c, m_eff, limit_force, dt=None):
    """Velocity-Verlet integration of a head-on Hooke collision: (restitution, duration)."""
    omega0 = math.sqrt(kn / m_eff)
    dt = dt or 1e-4 / omega0
    x, v, t = 0.0, 1.0, 0.0        # overlap, its rate, time
    def force(x, v):
        f = -kn * x - c * v
        return max(f, 0.0) if limit_force else f   # repulsive only (force on the overlap < 0)
    # Sign convention: the overlap grows with v > 0; the contact pushes it back (f < 0).
    def force_signed(x, v):
        f = kn * x + c * v
        if limit_force:
            f = max(f, 0.0)
        return -f
    a = force_signed(x, v) / m_eff
    while True:
        v_half = v + 0.5 * dt * a
        x += dt * v_half
        t += dt
        a = force_signed(x, v_half) / m_eff
        v = v_half + 0.5 * dt * a
        if x <= 0.0:
            return -v, t


@pytest.mark.parametrize("limit_force", [False, True])
@pytest.mark.parametrize("m_eff,c", [(0.5, 16.75), (1.0, 16.75), (0.2, 40.0), (27.0, 16.75)])
def test_collision_closed_forms_match_integration(m_eff, c, limit_force):
    kn = 1e5
    col = collision(kn, c, m_eff, absolute=True, limit_force=limit_force)
    e, tc = integrate_collision(kn, c, m_eff, limit_force)
    assert_allclose(col.restitution, e, rtol=2e-4)
    assert_allclose(col.collision_time, tc, rtol=2e-4)


def test_plain_hooke_closed_form():
    kn, c, m = 1e5, 16.75, 0.5
    col = collision(kn, c, m, absolute=True, limit_force=False)
    beta = c / (2 * m)
    omega = math.sqrt(kn / m - beta ** 2)
    assert_allclose(col.collision_time, math.pi / omega, rtol=1e-12)
    assert_allclose(col.restitution, math.exp(-beta * math.pi / omega), rtol=1e-12)
    # The reference digest: two unit grains, t_c about 7.0e-3 and e about 0.89.
    assert 6.9e-3 < col.collision_time < 7.1e-3
    assert 0.885 < col.restitution < 0.895


def test_mass_scaled_damping_multiplies_by_m_eff():
    a = collision(1e5, 10.0, 0.25, absolute=False, limit_force=False)
    b = collision(1e5, 2.5, 0.25, absolute=True, limit_force=False)
    assert_allclose(a.restitution, b.restitution, rtol=1e-12)
    assert_allclose(a.damping_abs, 2.5)


@pytest.mark.parametrize("limit_force", [False, True])
def test_restitution_inversion_roundtrip(limit_force):
    kn, c = stiffness_from_restitution(0.8, 0.01, 0.5, limit_force=limit_force)
    col = collision(kn, c, 0.5, absolute=True, limit_force=limit_force)
    assert_allclose(col.restitution, 0.8, rtol=1e-9)
    assert_allclose(col.collision_time, 0.01, rtol=1e-9)


def test_vibration_from_any_two_of_three():
    s1 = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 2.0}})["vibration"]
    assert_allclose(s1["omega"], math.sqrt(1.5))
    assert_allclose(s1["period"], 2 * math.pi / math.sqrt(1.5))
    s2 = derive_scene({"vibration": {"gamma": 3.0, "frequency": s1["frequency"]}})["vibration"]
    assert_allclose(s2["amplitude"], 2.0)
    s3 = derive_scene({"vibration": {"amplitude": 2.0, "frequency": s1["frequency"]}})["vibration"]
    assert_allclose(s3["gamma"], 3.0)
    # Cosine law with phase phi: z = A (cos(wt + phi) - cos phi).
    s4 = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 2.0, "phase": 0.5}})["vibration"]
    assert_allclose(s4["displacement_min"], -2.0 * (1 + math.cos(0.5)))
    assert_allclose(s4["displacement_max"], 2.0 * (1 - math.cos(0.5)))


def test_timestep_divides_period_into_whole_outputs():
    s = derive_scene({"numerics": {"timestep": 1e-4}, "run": {"output_interval": 0.125}})
    n, sh = s["numerics"], s["shake"]
    assert n["timestep"] == 1e-4          # settling runs at the nominal step
    assert sh["steps_per_period"] == 8 * sh["steps_per_output"]
    assert_allclose(sh["timestep"] * sh["steps_per_period"], s["vibration"]["period"], rtol=1e-12)
    assert sh["timestep"] <= 1e-4 and sh["timestep"] > 1e-4 * (1 - 1e-3)
    frac = derive_scene({"numerics": {"timestep_fraction": 0.02}})
    assert_allclose(frac["numerics"]["timestep_over_min_collision_time"], 0.02, rtol=1e-3)


def test_min_collision_time_is_smallest_grain_pair():
    s = derive_scene({})
    pairs = {p["name"]: p for p in s["contact"]["pairs"]}
    assert set(pairs) == {"grain-grain", "grain-wall", "tracer-grain", "tracer-wall",
                          "smallest grain-grain"}
    assert s["contact"]["min_collision_time"] == pairs["smallest grain-grain"]["collision_time"]
    m_min = 1.91 * math.pi * 0.84 ** 3 / 6
    assert_allclose(pairs["smallest grain-grain"]["m_eff"], m_min / 2)
    m_t = 1.91 * math.pi * 27 / 6
    assert_allclose(pairs["tracer-wall"]["m_eff"], m_t)
    assert_allclose(pairs["tracer-grain"]["m_eff"], m_t * pairs["grain-wall"]["m_eff"]
                    / (m_t + pairs["grain-wall"]["m_eff"]))


def test_grain_count_from_fill_height():
    s = derive_scene({"container": {"diameter": 10.0}, "bed": {"fill_height": 12.0,
                                                               "packing_fraction": 0.6}})
    v_mean = s["bed"]["mean_volume"]
    v_t = math.pi * 27 / 6
    expected = (0.6 * math.pi * 25 * 12.0 - v_t) / v_mean
    assert abs(s["bed"]["grain_count"] - expected) <= 0.5
    assert_allclose(s["bed"]["height_estimate"], 12.0, atol=0.01)


def test_size_classes_number_distribution():
    cl = size_classes(1.0, 0.2, 5)
    d = np.array([c["diameter"] for c in cl])
    assert_allclose(d, [0.84, 0.92, 1.0, 1.08, 1.16])
    assert_allclose(sum(c["number_fraction"] for c in cl), 1.0)
    assert_allclose(d.mean(), 1.0)
    # Variance of the discrete classes tends to that of the uniform law, (2 s r)^2 / 12.
    fine = np.array([c["diameter"] for c in size_classes(1.0, 0.2, 20)])
    assert_allclose(fine.var(), 0.4 ** 2 / 12, rtol=0.01)
    assert len(size_classes(1.0, 0.0, 5)) == 1


def test_seeds_are_distinct_primes_above_10000():
    seeds = prime_seeds(0, 8)
    assert len(set(seeds)) == 8
    assert all(p > 10000 and is_prime(p) for p in seeds)
    assert prime_seeds(1, 3) != prime_seeds(2, 3)
    s = derive_scene({"seed": 5})["seeds"]
    assert all(is_prime(p) and p > 10000 for p in [s["insertion"], s["distribution"],
                                                   *s["templates"]])


def test_box_covers_lowest_wall_position_and_headroom():
    s = derive_scene({"vibration": {"gamma": 3.0, "amplitude": 3.0},
                      "container": {"height": 50.0, "headroom": 15.0}})
    assert s["box"]["zlo"] < -6.0
    assert s["box"]["zhi"] >= 65.0
    assert s["box"]["xhi"] > s["container"]["radius"]


def test_stage_views_hold_only_what_the_stage_uses():
    s = derive_scene({})
    assert "vibration" not in stage_view(s, "pack")
    assert "vibration" not in stage_view(s, "relax")
    assert "vibration" in stage_view(s, "shake")
    # Editing Gamma at fixed amplitude changes the shake view only.
    t = derive_scene({"vibration": {"gamma": 4.0, "amplitude": 2.0}})
    assert stage_view(s, "pack") == stage_view(t, "pack")
    assert stage_view(s, "relax") == stage_view(t, "relax")
    assert stage_view(s, "shake") != stage_view(t, "shake")

"""Closed forms of the linear spring-dashpot (Hooke) normal contact.

A normal collision of two bodies of reduced mass m_eff obeys m_eff x'' = -k x - c x', with c the
absolute dashpot constant. With zeta = c / (2 sqrt(k m_eff)) < 1 the overlap is a damped
oscillation of angular frequency omega = omega0 sqrt(1 - zeta^2), omega0 = sqrt(k / m_eff).

* Plain law (the contact ends when the overlap returns to zero):
  t_c = pi / omega, e = exp(-zeta omega0 t_c) = exp(-pi zeta / sqrt(1 - zeta^2)).
* ``limit_force`` (LIGGGHTS limitForce on): the normal force is clamped at zero, so the bodies
  stop interacting when k x + c x' = 0, i.e. when x'' = 0, at omega t* = pi - atan2(2 zeta
  sqrt(1 - zeta^2), 1 - 2 zeta^2); they then separate freely at the velocity they had at t*.
  The restitution is |x'(t*)| / v0 and the contact lasts t* + x(t*) / |x'(t*)| (Schwager and
  Poschel 2007).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, TypedDict

from nutshake.derive.config import ConfigError
from nutshake.derive.grains import BED, LARGE, N_TYPES, WALL, Grains, big_family, sphere_mass


@dataclass(frozen=True)
class Collision:
    m_eff: float
    kn: float
    damping_abs: float   # absolute dashpot constant c (force = c v)
    zeta: float          # damping ratio c / (2 sqrt(k m_eff))
    collision_time: float
    restitution: float


def reduced_mass(m1: float, m2: float | None) -> float:
    """Reduced mass of a pair; ``m2 = None`` is a wall (infinite mass)."""
    if m2 is None:
        return m1
    return m1 * m2 / (m1 + m2)


def _dimensionless(zeta: float, limit_force: bool) -> tuple[float, float]:
    """(restitution, omega0 * collision time) of a collision with damping ratio zeta."""
    if not 0.0 <= zeta < 1.0:
        raise ValueError(f"damping ratio {zeta:.4g} is not underdamped (must be in [0, 1))")
    w = math.sqrt(1.0 - zeta * zeta)       # omega / omega0
    if not limit_force or zeta == 0.0:
        return math.exp(-math.pi * zeta / w), math.pi / w
    t_star = (math.pi - math.atan2(2.0 * zeta * w, 1.0 - 2.0 * zeta * zeta)) / w
    decay = math.exp(-zeta * t_star)
    x = decay * math.sin(w * t_star) / w                       # overlap per unit v0 / omega0
    v = decay * (math.cos(w * t_star) - zeta / w * math.sin(w * t_star))  # velocity per v0
    e = -v
    return e, t_star + x / e


def collision(kn: float, damping: float, m_eff: float, *, absolute: bool,
              limit_force: bool) -> Collision:
    """Collision time and restitution of a pair of reduced mass ``m_eff``.

    ``damping`` is gamma_n in the chosen convention: the absolute dashpot constant when
    ``absolute``, else the mass-scaled one (LIGGGHTS gamman, multiplied by m_eff).
    """
    c = damping if absolute else damping * m_eff
    omega0 = math.sqrt(kn / m_eff)
    zeta = c / (2.0 * math.sqrt(kn * m_eff))
    e, tau = _dimensionless(zeta, limit_force)
    return Collision(m_eff=m_eff, kn=kn, damping_abs=c, zeta=zeta,
                     collision_time=tau / omega0, restitution=e)


def stiffness_from_restitution(restitution: float, collision_time: float, m_eff: float, *,
                               limit_force: bool) -> tuple[float, float]:
    """(kn, absolute dashpot c) giving ``restitution`` and ``collision_time`` for ``m_eff``.

    The restitution fixes the damping ratio (found by bisection, the map is monotone), the
    collision time then fixes omega0.
    """
    if not 0.0 < restitution <= 1.0:
        raise ValueError("restitution must be in (0, 1]")
    lo, hi = 0.0, 0.999999
    if restitution < _dimensionless(hi, limit_force)[0]:
        raise ValueError(f"restitution {restitution} is below what an underdamped contact gives")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _dimensionless(mid, limit_force)[0] > restitution:
            lo = mid
        else:
            hi = mid
    zeta = 0.5 * (lo + hi)
    _, tau = _dimensionless(zeta, limit_force)
    omega0 = tau / collision_time
    kn = m_eff * omega0 * omega0
    c = 2.0 * zeta * math.sqrt(kn * m_eff)
    return kn, c


class Contact(TypedDict):
    model: str
    damping: str                  # 'absolute' | 'mass'
    absolute_damping: bool
    limit_force: bool
    kn: float
    kt: float
    gamma_n: float
    gamma_t: float
    gamma_t_over_gamma_n: float   # LAMMPS's tangential damping, a ratio to the normal one
    friction_grain_grain: float
    friction_grain_wall: float    # the grain-wall contacts' value (after the friction rule)
    friction_rule: str
    friction_wall_material: float
    matrix: dict                  # N_TYPES x N_TYPES per-type-pair values (LIGGGHTS)
    pairs: list                   # per pair type: m_eff, zeta, collision time, restitution
    min_collision_time: float


def _pair(name: str, types: tuple[int, int], m1: float, m2: float | None, kn: float,
          gamma_n: float, absolute: bool, limit: bool) -> dict:
    m_eff = reduced_mass(m1, m2)
    try:
        c = collision(kn, gamma_n, m_eff, absolute=absolute, limit_force=limit)
    except ValueError as exc:
        raise ConfigError("contact.gamma_n", gamma_n, f"the {name} contact is {exc}") from None
    return {"name": name, "types": list(types), "m_eff": m_eff, "zeta": c.zeta,
            "damping_abs": c.damping_abs, "collision_time": c.collision_time,
            "restitution": c.restitution}


def _matrix(value_of: Mapping[tuple[int, int], float]) -> list[float]:
    """Row-major N_TYPES x N_TYPES values for ``fix property/global ... peratomtypepair``."""
    return [value_of[(min(i, j), max(i, j))] for i in range(1, N_TYPES + 1)
            for j in range(1, N_TYPES + 1)]


def contact_coefficients(con: Mapping, m_ref: float) -> tuple[float, float, float, float]:
    """(kn, kt, gamma_n, gamma_t) of the config's contact: given, or from the restitution and
    collision time of two mean grains (reduced mass ``m_ref``)."""
    if con["specify"] != "restitution":
        return con["kn"], con["kt"], con["gamma_n"], con["gamma_t"]
    limit = bool(con["limit_force"])
    try:
        kn, c_abs = stiffness_from_restitution(con["restitution"], con["collision_time"], m_ref,
                                               limit_force=limit)
    except ValueError as exc:
        raise ConfigError("contact.restitution", con["restitution"], str(exc)) from None
    gamma_n = c_abs if con["damping"] == "absolute" else c_abs / m_ref
    return kn, kn * con["kt_over_kn"], gamma_n, gamma_n * con["gammat_over_gamman"]


def pair_friction(con: Mapping) -> tuple[float, float]:
    """(grain-grain, grain-wall) friction of the contacts. Under ``materials_min`` (YADE's
    rule) the two values are the materials' frictions, and a grain-wall contact takes the
    smaller (tan is monotonic: tan(min phi) = min tan phi)."""
    mu_gg, mu_gw = con["friction_grain_grain"], con["friction_grain_wall"]
    if con["friction_rule"] == "materials_min":
        mu_gw = min(mu_gg, mu_gw)
    return mu_gg, mu_gw


def derive_contact(cfg: Mapping, grains: Grains) -> Contact:
    """The contact law of every pair type present, and the collision times that bound the
    time step."""
    con, kind, bed = cfg["contact"], cfg["scene"], grains["bed"]
    absolute = con["damping"] == "absolute"
    limit = bool(con["limit_force"])
    m_mean = bed["grain_mass"]
    m_min = sphere_mass(bed["min_diameter"], bed["density"])
    m_big = grains["tracer"]["mass"] if kind == "tracer" else grains["large"]["grain_mass"]
    kn, kt, gamma_n, gamma_t = contact_coefficients(con, reduced_mass(m_mean, m_mean))
    # LAMMPS's granular pair style takes the tangential damping as a ratio to the normal one:
    # a tangential dashpot without a normal one cannot be written there.
    if gamma_n == 0 and gamma_t != 0 and cfg["engine"] == "lammps":
        raise ConfigError("contact.gamma_t", gamma_t,
                          "LAMMPS (pair_style granular) sets the tangential damping as a ratio "
                          "to gamma_n, which is 0 here: give gamma_n > 0 or gamma_t = 0, or use "
                          "engine: liggghts")
    if cfg["engine"] == "yade" and not con["limit_force"]:
        raise ConfigError("contact.limit_force", con["limit_force"],
                          "YADE's Law2_ScGeom_ViscElPhys_Basic never pulls two bodies together "
                          "(measured: its restitution is the clamped law's, tests/test_twobody.py)"
                          ": use limit_force true")
    if cfg["engine"] == "yade" and con["damping"] != "absolute":
        raise ConfigError("contact.damping", con["damping"],
                          "YADE's ViscElMat dashpot is absolute (cn, cs): use damping "
                          "'absolute'")
    big = big_family(kind)
    pair = lambda name, types, m1, m2: _pair(name, types, m1, m2, kn, gamma_n,  # noqa: E731
                                             absolute, limit)
    pairs = [
        pair("grain-grain", (BED, BED), m_mean, m_mean),
        pair("grain-wall", (BED, WALL), m_mean, None),
        pair(f"{big}-grain", (BED, LARGE), m_big, m_mean),
        pair(f"{big}-wall", (LARGE, WALL), m_big, None),
        *([pair("large-large", (LARGE, LARGE), m_big, m_big)] if kind == "bidisperse" else []),
        # The stiffest case, which bounds the time step: two grains of the smallest class.
        pair("smallest grain-grain", (BED, BED), m_min, m_min),
    ]
    mu_gg, mu_gw = pair_friction(con)
    yade = None
    if cfg["engine"] == "yade":
        # ViscElMat combines the two materials of a contact in series (k = k1 k2 / (k1 + k2)):
        # materials of twice the contact's values give every contact exactly kn, kt, gamma_n,
        # gamma_t. Friction: the pair values through a frictAngle MatchMaker ('pair'), or the
        # materials' angles and YADE's own rule, the smaller of the two ('materials_min').
        yade = {"material_kn": 2.0 * kn, "material_ks": 2.0 * kt,
                "material_cn": 2.0 * gamma_n, "material_cs": 2.0 * gamma_t,
                "friction_angle_grains": math.atan(mu_gg),
                "friction_angle_walls": math.atan(mu_gw),
                "friction_angle_wall_material": math.atan(con["friction_grain_wall"]),
                "match_maker": con["friction_rule"] == "pair"}
    friction = {(1, 1): mu_gg, (1, 2): mu_gg, (2, 2): mu_gg,
                (1, 3): mu_gw, (2, 3): mu_gw, (3, 3): mu_gw}
    same = lambda v: {k: v for k in friction}  # noqa: E731  (one spring for every pair type)
    return Contact(
        model="hooke/stiffness", damping=con["damping"], absolute_damping=absolute,
        limit_force=limit, kn=kn, kt=kt, gamma_n=gamma_n, gamma_t=gamma_t,
        gamma_t_over_gamma_n=gamma_t / gamma_n if gamma_n else 0.0,
        friction_grain_grain=mu_gg, friction_grain_wall=mu_gw,
        friction_rule=con["friction_rule"],
        friction_wall_material=con["friction_grain_wall"],
        matrix={"kn": _matrix(same(kn)), "kt": _matrix(same(kt)),
                "gamman": _matrix(same(gamma_n)), "gammat": _matrix(same(gamma_t)),
                "friction": _matrix(friction)},
        pairs=pairs, min_collision_time=min(p["collision_time"] for p in pairs),
        **({"yade": yade} if yade else {}))

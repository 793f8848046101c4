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

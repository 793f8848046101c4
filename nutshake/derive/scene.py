"""The one place where a config becomes numbers: the derived scene, section by section.

:func:`derive_scene` takes a config and returns a plain, JSON-serialisable dict, the contract
between the config and everything downstream (the decks print it, the analysis reads it). Each
section is derived by one small function, in this order, and each refuses physics that cannot
work with a :class:`~nutshake.derive.config.ConfigError` naming the key, before any simulation starts:

============  ==============================  ====================================================
section       function                        what it decides
============  ==============================  ====================================================
bed, tracer,  :func:`derive_grains`           size classes, grain counts, masses, settled height
large
contact       :func:`derive_contact`          kn, kt, damping, friction per pair type, collision
                                              time and restitution of every pair present
vibration     :func:`nutshake.derive.vibration.      Gamma, A, omega, period, the floor law z(t)
              derive_vibration`
container     :func:`derive_container`        walls (mesh or analytic) the engine and frame allow
numerics,     :func:`derive_cadence`          time steps, steps per period and per output,
shake                                         snapshots, early stop: the shake plan
box, pack     :func:`derive_box`,             the simulation box, the insertion cloud, the large
              :func:`derive_pack`             family's lattice, the fall time
relax         :func:`derive_relax`            relaxation checks
checks        :func:`derive_checks`           health bounds of a shaken run
seeds         :func:`derive_seeds`            the primes LIGGGHTS requires
============  ==============================  ====================================================

Atom types: 1 = bed grain, 2 = large grain (the tracer, or the large family of a bidisperse
bed), 3 = container wall (the mesh's material).
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import random
from typing import Any, Mapping, TypedDict

from nutshake.derive.config import ConfigError, resolve_config
from nutshake.derive.contact import collision, reduced_mass, stiffness_from_restitution
from nutshake.derive.grains import (cross_section, family_classes, lattice_positions, mean_volume, prime_seeds, sphere_mass,
                     sphere_volume)
from nutshake.derive.vibration import GRAVITY, Vibration, derive_vibration

BED, LARGE, WALL = 1, 2, 3
N_TYPES = 3
log = logging.getLogger("nutshake.derive.scene")


# --- the contract: the sections every engine prints and the analysis reads ------------------

class Bed(TypedDict):
    grain_count: int
    mean_diameter: float          # d (the unit of length)
    size_spread: float
    density: float
    classes: list                 # [{diameter, radius, mass, number_fraction}]
    min_diameter: float
    max_diameter: float
    mean_volume: float
    grain_mass: float             # mass of a grain of the mean diameter
    packing_fraction_assumed: float
    height_estimate: float        # settled height from the assumed packing, d


class Tracer(TypedDict):
    diameter: float
    radius: float
    density: float
    mass: float
    x: float
    y: float
    z: float                      # centre at insertion
    size_ratio: float
    start: str                    # 'floor' (under the bed) | 'top' (dropped onto it)


class Large(TypedDict):
    grain_count: int
    mean_diameter: float
    size_spread: float
    density: float
    classes: list
    grain_mass: float
    mean_volume: float
    size_ratio: float


class Grains(TypedDict):
    bed: Bed
    tracer: Tracer | None
    large: Large | None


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


class Cadence(TypedDict):
    numerics: dict                # settling time step, its ratio to t_c, skin, ranks, grid
    shake: dict                   # the shake plan: time step, steps, outputs, early stop


def big_family(kind: str) -> str:
    """What atom type 2 is called in a scene: the tracer, or the large family."""
    return "tracer" if kind == "tracer" else "large"


def _warn_once(message: str, _seen: set[str] = set()) -> None:
    """A surprising value the physics allows: said once in the log, and the run goes on."""
    if message not in _seen:
        _seen.add(message)
        log.warning("%s", message)


def _count_key(cfg: Mapping) -> str:
    """The key that sets the bed's grain count (given, or from the fill height)."""
    return "bed.grain_count" if cfg["bed"]["grain_count"] is not None else "bed.fill_height"


# --- grains --------------------------------------------------------------------------------

def _check_tracer_fits(cont: Mapping, d_t: float, d_min: float, d_max: float, what: str,
                       size_key: str) -> None:
    """A tracer fits its container: in a periodic box, not wider than half of it (its periodic
    image's neighbours); in a cylinder, with room beside it for the smallest grain."""
    if cont["shape"] == "periodic_box":
        radius = 0.5 * cont["width"]
        if d_t > radius:
            raise ConfigError("tracer.diameter", d_t,
                              f"a tracer wider than half the {what} meets its own periodic "
                              f"image's neighbours across the box: at most {radius:g} d (or "
                              f"raise {size_key})")
        return
    if d_t >= cont["diameter"] - d_max:
        raise ConfigError("tracer.diameter", d_t,
                          f"the tracer does not fit the container: it must be smaller than "
                          f"the container diameter minus a grain "
                          f"({cont['diameter'] - d_max:g} d)")
    if 0.5 * (cont["diameter"] - d_t) < d_min:
        raise ConfigError("tracer.diameter", d_t,
                          f"a tracer of {d_t:g} d centred in the {cont['diameter']:g} d "
                          f"container leaves a gap of {0.5 * (cont['diameter'] - d_t):.3g} d "
                          f"to the wall, less than the smallest grain ({d_min:.3g} d): no "
                          f"grain can pass it (at most "
                          f"{cont['diameter'] - 2 * d_min:.3g} d)")


def derive_grains(cfg: Mapping) -> Grains:
    """The bed's size classes and grain count, and the tracer or the large family."""
    cont, bed, tr = cfg["container"], cfg["bed"], cfg["tracer"]
    kind = cfg["scene"]
    periodic = cont["shape"] == "periodic_box"
    # The container's size across: the cylinder's diameter, or the periodic box's side.
    span = cont["width"] if periodic else cont["diameter"]
    size_key = "container.width" if periodic else "container.diameter"
    what = f"{span:g} d periodic box" if periodic else f"{span:g} d container"
    radius = 0.5 * span
    d_mean = bed["grain_diameter"]
    classes = family_classes(bed)
    d_min = min(c["diameter"] for c in classes)
    d_max = max(c["diameter"] for c in classes)
    v_mean = mean_volume(classes)
    if d_max >= radius:
        raise ConfigError("bed.grain_diameter", d_mean,
                          f"grains up to {d_max:g} d do not fit a {what}")
    area = cross_section(cont)
    phi = bed["packing_fraction"]

    tracer = large = None
    if kind == "tracer":
        d_t = tr["diameter"]
        _check_tracer_fits(cont, d_t, d_min, d_max, what, size_key)
        # A tracer dropped on top gets its height from the pack (derive_pack).
        tracer = Tracer(diameter=d_t, radius=0.5 * d_t, density=tr["density"],
                        mass=sphere_mass(d_t, tr["density"]), x=0.0, y=0.0,
                        z=(tr["start_height"] or 0.0) + 0.5 * d_t, size_ratio=d_t / d_mean,
                        start=tr["start"])
        v_t = sphere_volume(d_t)
    else:
        lg = cfg["large"]
        large_classes = family_classes(lg)
        d_lmax = max(c["diameter"] for c in large_classes)
        if d_lmax >= radius:
            raise ConfigError("large.grain_diameter", lg["grain_diameter"],
                              f"large grains up to {d_lmax:g} d do not fit a {what}")
        v_large = mean_volume(large_classes)
        d_t = lg["grain_diameter"]
        v_t = 0.0

    if bed["grain_count"] is not None:
        n_grains = int(bed["grain_count"])
    else:
        n_grains = int(round((phi * area * bed["fill_height"] - v_t) / v_mean))
        if n_grains < 1:
            raise ConfigError("bed.fill_height", bed["fill_height"],
                              "the fill height holds no grain once the tracer is in")
    if kind == "tracer":
        large_solid = v_t
    else:
        # Equal settled heights: as much solid volume in the large family as in the small one.
        n_large = (int(lg["grain_count"]) if lg["grain_count"] is not None
                   else max(1, int(round(n_grains * v_mean / v_large))))
        large_solid = n_large * v_large
        large = Large(grain_count=n_large, mean_diameter=d_t, size_spread=lg["size_spread"],
                      density=lg["density"], classes=large_classes,
                      grain_mass=sphere_mass(d_t, lg["density"]), mean_volume=v_large,
                      size_ratio=d_t / d_mean)
    height = (n_grains * v_mean + large_solid) / (phi * area)
    if kind == "tracer" and n_grains * v_mean / (phi * area) < d_t:
        raise ConfigError(_count_key(cfg), n_grains,
                          f"a bed of {n_grains} grains is about "
                          f"{n_grains * v_mean / (phi * area):.2g} d deep, shallower than "
                          f"the {d_t:g} d tracer: there is no bed for it to rise through")
    _check_analysis(cfg, d_mean)
    if height >= cont["height"]:
        raise ConfigError(_count_key(cfg), n_grains,
                          f"a settled bed of {n_grains} grains would be about "
                          f"{height:.1f} d tall, not below the container height "
                          f"{cont['height']:g} d")
    return Grains(
        bed=Bed(grain_count=n_grains, mean_diameter=d_mean, size_spread=bed["size_spread"],
                density=bed["density"], classes=classes, min_diameter=d_min, max_diameter=d_max,
                mean_volume=v_mean, grain_mass=sphere_mass(d_mean, bed["density"]),
                packing_fraction_assumed=phi, height_estimate=height),
        tracer=tracer, large=large)


def _check_analysis(cfg: Mapping, d_mean: float) -> None:
    """Thresholds tied to the scene's scales, so that "settled" and "arrived" mean what they
    say."""
    run, ana = cfg["run"], cfg["analysis"]
    ke_max = 0.01 * GRAVITY * d_mean
    if run["relax_ke_threshold"] > ke_max:
        raise ConfigError("run.relax_ke_threshold", run["relax_ke_threshold"],
                          f"a bed with this kinetic energy per unit mass is not at rest: it "
                          f"must be at most 1 % of g d ({ke_max:g}; grains moving at "
                          f"{math.sqrt(2 * ke_max):.2g} sqrt(g d))")
    if ana["surface_tolerance"] > 2.0 * d_mean:
        raise ConfigError("analysis.surface_tolerance", ana["surface_tolerance"],
                          f"a tracer whose top is this far under the surface has not arrived: "
                          f"at most two grain diameters ({2.0 * d_mean:g} d)")


# --- contact -------------------------------------------------------------------------------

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


# --- container -----------------------------------------------------------------------------

def derive_container(cfg: Mapping, vibration: Vibration) -> dict:
    """The container and its walls. LIGGGHTS moves an STL mesh in the lab frame; primitive
    walls cannot move, so the co-moving frame uses them (no mesh at all). LAMMPS's walls are
    always analytic, moved by ``fix wall/gran ... wiggle``. A periodic box has a floor (and a
    lid) and no side wall: analytic planes, in a box periodic in x and y."""
    cont, engine, frame = cfg["container"], cfg["engine"], vibration["frame"]
    if engine == "yade":
        # The study's own set-up: facets (geom.facetCylinder) moved by a HarmonicMotionEngine.
        if cont["shape"] != "cylinder":
            raise ConfigError("container.shape", cont["shape"],
                              "the YADE scripts build the study's facet cylinder only")
        if frame != "lab":
            raise ConfigError("vibration.frame", frame,
                              "the YADE scripts move the facets (HarmonicMotionEngine) in the "
                              "lab frame, as the study did")
        if cfg["run"]["mesh_dump_interval"] is not None:
            raise ConfigError("run.mesh_dump_interval", cfg["run"]["mesh_dump_interval"],
                              "the YADE scripts write no mesh dumps")
        if cfg["checks"]["escapes"] != "stop":
            raise ConfigError("checks.escapes", cfg["checks"]["escapes"],
                              "the YADE scripts stop at the first grain that leaves (no box "
                              "holds YADE's grains to remove them from)")
    if cont["shape"] == "periodic_box":
        if engine == "liggghts" and frame == "lab":
            raise ConfigError("vibration.frame", frame,
                              "a periodic box's floor is an analytic plane, which LIGGGHTS "
                              "cannot move (and a mesh floor cannot span a periodic box): use "
                              "vibration.frame 'comoving' (the floor stands still, gravity "
                              "carries the vibration) or engine lammps")
        if engine == "lammps" and frame == "lab" and cont["lid"]:
            raise ConfigError("container.lid", True,
                              "the LAMMPS decks do not support a moving lid; use "
                              "vibration.frame 'comoving' or an open box")
        if engine == "lammps" and frame == "lab" and (vibration["law"] != "cosine"
                                                      or vibration["phase"] != 0.0):
            raise ConfigError("vibration.law", vibration["law"],
                              "the LAMMPS decks move the floor with fix wall/gran wiggle: the "
                              "cosine law with phase 0 only")
        if cont.get("walls", "auto") != "auto":
            raise ConfigError("container.walls", cont["walls"],
                              "a periodic box has analytic planes only (no side wall, no mesh)")
        w = cont["width"]
        return {"shape": "periodic_box", "width": w, "half_width": 0.5 * w, "diameter": None,
                "radius": None, "area": w * w, "height": cont["height"],
                "mesh_segments": None, "headroom": cont["headroom"], "lid": cont["lid"],
                "walls": "analytic"}
    walls = "mesh" if (engine in ("liggghts", "yade") and frame == "lab") else "analytic"
    asked = cont.get("walls", "auto")
    if asked == "mesh" and engine == "lammps":
        raise ConfigError("container.walls", asked,
                          "the LAMMPS decks have no mesh walls (fix wall/gran's analytic "
                          "cylinder, moved by wiggle in the lab frame); use 'auto' or 'analytic'")
    if asked == "analytic" and walls == "mesh":
        raise ConfigError("container.walls", asked,
                          f"{engine} in the lab frame moves a mesh: its analytic walls cannot "
                          "move; use vibration.frame 'comoving' for the exact cylinder")
    if asked == "mesh" and engine == "liggghts":
        walls = "mesh"           # in the co-moving frame the mesh stands still
    if engine == "lammps" and frame == "lab":
        if cont["lid"]:
            # Seen here: with a wiggling lid (fix wall/gran zplane NULL h) LAMMPS lost 56 of 201
            # grains in one step of a shaken shallow bed; refused until that is understood.
            raise ConfigError("container.lid", True,
                              "the LAMMPS decks do not support a moving lid (a wiggling lid "
                              "lost grains in a test); use vibration.frame 'comoving' (the lid "
                              "stands still), engine liggghts, or an open container")
        # fix wall/gran ... wiggle moves a wall by a - a cos(omega t): the cosine law, phase 0.
        if vibration["law"] != "cosine":
            raise ConfigError("vibration.law", vibration["law"],
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which gives the cosine law only")
        if vibration["phase"] != 0.0:
            raise ConfigError("vibration.phase", vibration["phase"],
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which has no phase")
    return {"shape": "cylinder", "diameter": cont["diameter"], "radius": 0.5 * cont["diameter"],
            "half_width": 0.5 * cont["diameter"], "area": cross_section(cont),
            "height": cont["height"],
            "mesh_segments": cont["mesh_segments"] if walls == "mesh" else None,
            "headroom": cont["headroom"], "lid": cont["lid"], "walls": walls}


# --- time steps and the shake plan ---------------------------------------------------------

def _check_run_size(cfg: Mapping, steps_per_period: int, outputs_per_period: int,
                    snapshot_every: int | None, mesh_every: int | None, dt_key: str) -> None:
    """Refuse a shake that would take more steps, or write more outputs, than the limits."""
    lim, run = cfg["limits"], cfg["run"]
    periods = run["periods"]
    steps = steps_per_period * periods
    if steps > lim["max_steps"]:
        if steps_per_period * 100 > lim["max_steps"]:
            # The time step itself is the problem (a very stiff contact or a tiny step).
            key = dt_key if dt_key == "numerics.timestep" else (
                "contact.kn" if cfg["contact"]["specify"] == "stiffness"
                else "contact.collision_time")
            value = (cfg["numerics"]["timestep"] if key == "numerics.timestep" else
                     cfg["contact"][key.split(".")[1]])
            raise ConfigError(key, value, f"a period takes {steps_per_period:.3g} time steps "
                              f"(the time step follows the collision time), so {periods} "
                              f"periods take {steps:.3g}, above limits.max_steps "
                              f"({lim['max_steps']})")
        raise ConfigError("run.periods", periods,
                          f"{periods} periods of {steps_per_period} steps are {steps:.3g} steps, "
                          f"above limits.max_steps ({lim['max_steps']}); raise it on purpose")
    checks = [("run.output_interval", outputs_per_period * periods, "series rows")]
    if snapshot_every:
        checks.append(("run.snapshot_interval", steps // snapshot_every, "snapshot frames"))
    if mesh_every:
        checks.append(("run.mesh_dump_interval", steps // mesh_every, "mesh files"))
    for key, count, what in checks:
        if count > lim["max_outputs"]:
            raise ConfigError(key, run[key.split(".")[1]],
                              f"{periods} periods would write {count:.3g} {what}, above "
                              f"limits.max_outputs ({lim['max_outputs']})")
    if run["checkpoint_interval"] > periods:
        _warn_once(f"run.checkpoint_interval = {run['checkpoint_interval']} is longer than the "
                   f"run ({periods} periods): the shake writes no checkpoint, a killed shake "
                   f"starts over")


def early_stop_rule(run: Mapping, analysis: Mapping | None = None) -> dict | None:
    """The early stop checked at the end of every period by nutshake.measure.early_stop, on the rest
    samples (nutshake.measure.sampling), the same test as the analysis; the stall test stops a run
    that has not arrived and, at its recent rate, cannot."""
    if run["early_stop_periods"] is None and run["stall_stop_periods"] is None:
        return None
    rule = {"stay_periods": run["early_stop_periods"]}
    window = (analysis or {}).get("after_arrival_periods")
    if run["early_stop_periods"] is not None and window is not None:
        # Followed after the arrival: the run ends `window` periods after it.
        rule["after_periods"] = window
    if run["stall_stop_periods"] is not None:
        if run["stall_stop_periods"] >= run["periods"]:
            raise ConfigError("run.stall_stop_periods", run["stall_stop_periods"],
                              f"the stall test needs a window shorter than the run "
                              f"({run['periods']} periods)")
        rule.update(stall_periods=run["stall_stop_periods"], stall_margin=run["stall_margin"])
    return rule


def derive_cadence(cfg: Mapping, contact: Contact, vibration: Vibration,
                   container: Mapping) -> Cadence:
    """The time steps and the shake plan. Settling (pack, relax) runs at the nominal time step,
    which does not depend on the vibration; shaking runs at the largest step not above it that
    divides the period into a whole number of steps and of outputs, so that samples fall at
    fixed phases."""
    num, run = cfg["numerics"], cfg["run"]
    t_c_min = contact["min_collision_time"]
    period = vibration["period"]
    per_output = run["output_interval"]
    outputs_per_period = round(1.0 / per_output)
    if abs(outputs_per_period * per_output - 1.0) > 1e-9:
        raise ConfigError("run.output_interval", per_output,
                          "1 / output_interval must be a whole number of outputs per period")
    if num["timestep"] is not None:
        dt, dt_key = num["timestep"], "numerics.timestep"
    else:
        dt, dt_key = num["timestep_fraction"] * t_c_min, "numerics.timestep_fraction"
    steps_per_output = max(1, math.ceil(period / dt / outputs_per_period))
    steps_per_period = steps_per_output * outputs_per_period
    if dt > num["max_timestep_fraction"] * t_c_min * (1 + 1e-12):
        raise ConfigError(dt_key, num["timestep"] if num["timestep"] is not None
                          else num["timestep_fraction"],
                          f"time step {dt:.4g} is {dt / t_c_min:.3g} of the smallest collision "
                          f"time {t_c_min:.4g} (smallest grain-grain pair); the limit "
                          f"numerics.max_timestep_fraction is {num['max_timestep_fraction']:g}")
    if steps_per_output < 4:
        raise ConfigError("run.output_interval", per_output,
                          f"an output every {steps_per_output} steps cannot resolve a period of "
                          f"{period:.4g}; use a longer period or a smaller time step")
    early_stop = early_stop_rule(run, cfg.get("analysis"))
    snapshot_every = None
    if run["snapshot_interval"] is not None:
        snapshot_every = max(1, round(run["snapshot_interval"] * steps_per_period))
    mesh_every = None
    if run["mesh_dump_interval"] is not None:
        if container["walls"] != "mesh":
            raise ConfigError("run.mesh_dump_interval", run["mesh_dump_interval"],
                              "the container has no mesh to dump: its walls are analytic "
                              f"(engine {cfg['engine']}, vibration.frame {vibration['frame']})")
        mesh_every = max(1, round(run["mesh_dump_interval"] * steps_per_period))
    _check_run_size(cfg, steps_per_period, outputs_per_period, snapshot_every, mesh_every,
                    dt_key)
    numerics = {"timestep": dt, "timestep_over_min_collision_time": dt / t_c_min,
                "skin": num["skin"], "mpi_ranks": num["mpi_ranks"], "processors": "* * 1"}
    shake = {"timestep": period / steps_per_period, "periods": run["periods"],
             "steps_per_period": steps_per_period, "outputs_per_period": outputs_per_period,
             "steps_per_output": steps_per_output, "steps": steps_per_period * run["periods"],
             "duration": period * run["periods"], "mesh_dump_every": mesh_every,
             "snapshot_every": snapshot_every, "early_stop": early_stop,
             "checkpoint_every": run["checkpoint_interval"] * steps_per_period}
    return Cadence(numerics=numerics, shake=shake)


# --- box, pack, relax, checks, seeds -------------------------------------------------------

def derive_box(cfg: Mapping, vibration: Vibration,
               envelope: tuple[float, float] | None = None) -> dict:
    """The simulation box: the container with a margin, the floor's travel (``envelope``, the
    lowest and highest floor positions of every run sharing the bed, or this run's own) and
    the headroom above the rim. The co-moving container stands still."""
    cont = cfg["container"]
    periodic = cont["shape"] == "periodic_box"
    # A periodic box is the container itself across; a cylinder gets a margin around it.
    half, margin = ((0.5 * cont["width"], 0.0) if periodic else (0.5 * cont["diameter"], 1.0))
    own = (vibration["displacement_min"], vibration["displacement_max"])
    lo, hi = envelope if envelope is not None else own
    lo, hi = min(lo, own[0]), max(hi, own[1], 0.0)
    if vibration["frame"] == "comoving":
        lo = hi = 0.0
    return {"xlo": -half - margin, "xhi": half + margin,
            "ylo": -half - margin, "yhi": half + margin,
            "zlo": lo - 1.0, "zhi": cont["height"] + hi + cont["headroom"],
            "boundary": "p p f" if periodic else "f f f"}


def derive_pack(cfg: Mapping, grains: Grains, box: Mapping, timestep: float) -> dict:
    """Where the grains start and how long they fall. A tracer sits on the floor under the
    bed's cloud; a large family sits on a jittered lattice at the bottom (random insertion of
    big grains in a narrow cylinder needs a very tall, dilute cloud), the small family's cloud
    above it, and they fall together. Large classes are dealt in a shuffled, equal-number
    order."""
    cont, run, bed = cfg["container"], cfg["run"], grains["bed"]
    periodic = cont["shape"] == "periodic_box"
    radius = 0.5 * (cont["width"] if periodic else cont["diameter"])
    d_max = bed["max_diameter"]
    n_grains = bed["grain_count"]
    large_region = None
    tracer = grains["tracer"]
    if tracer is not None and tracer["start"] == "top":
        ins_zlo = 0.05
    elif tracer is not None:
        ins_zlo = cfg["tracer"]["start_height"] + tracer["diameter"] + 0.05
    else:
        lg = grains["large"]
        classes = lg["classes"]
        spacing = 1.1 * max(c["diameter"] for c in classes)
        sites = lattice_positions(lg["grain_count"], radius - 0.05, spacing,
                                  0.5 * spacing + 0.05, cfg["seed"], square=periodic)
        order = [i % len(classes) for i in range(lg["grain_count"])]
        random.Random(cfg["seed"] + 1).shuffle(order)
        atoms = [{"x": x, "y": y, "z": z, "diameter": classes[c]["diameter"]}
                 for (x, y, z), c in zip(sites, order)]
        l_zhi = max(a["z"] for a in atoms) + 0.5 * spacing
        large_region = {"zhi": l_zhi, "atoms": atoms}
        ins_zlo = l_zhi + 0.5 * d_max + 0.05
    frac = run["insertion_fraction"]
    # The cloud's cross-section: a cylinder, or a square whose grains stay clear of their
    # periodic images across the box's sides.
    ins_radius = radius - 0.5 * d_max - 0.05
    cloud = frac * (2.0 * ins_radius) ** 2 if periodic else frac * math.pi * ins_radius ** 2
    ins_zhi = ins_zlo + n_grains * bed["mean_volume"] / cloud
    top = ins_zhi
    tracer_z = None
    if tracer is not None and tracer["start"] == "top":
        # Dropped just above the cloud, the tracer falls with it and lands on the bed.
        tracer_z = ins_zhi + 0.5 * tracer["diameter"] + 0.05
        top = tracer_z + 0.5 * tracer["diameter"]
    # The cloud may reach above the rim of an open cylinder (it falls inside), not out of the
    # box; under a lid it must stay below the lid.
    ceiling = cont["height"] - d_max if cont["lid"] else box["zhi"] - d_max
    if top > ceiling:
        raise ConfigError(_count_key(cfg), n_grains,
                          f"too many grains for the fill region: {n_grains} grains at insertion "
                          f"fraction {frac:g} need a cloud up to {top:.1f} d, above "
                          f"{'the lid' if cont['lid'] else 'the top of the box'} "
                          f"({ceiling:.1f} d) "
                          f"(raise container.height, container.headroom or "
                          f"run.insertion_fraction)")
    fall_time = math.sqrt(2.0 * top / GRAVITY) + 2.0
    steps = math.ceil(fall_time / timestep)
    region = ({"shape": "block", "half_width": ins_radius} if periodic
              else {"shape": "cylinder", "radius": ins_radius})
    return {"insertion_region": {**region, "zlo": ins_zlo, "zhi": ins_zhi},
            "tracer_z": tracer_z, "large_region": large_region, "insertion_fraction": frac, "time": fall_time,
            "steps": steps, "thermo_every": (steps // 20) or 1,
            "expected_large": 1 if grains["tracer"] is not None
            else grains["large"]["grain_count"]}


def derive_relax(cfg: Mapping, timestep: float) -> dict:
    """The relaxation's checks of the kinetic energy (and the settling after a shake, which
    gets a quarter of them)."""
    run = cfg["run"]
    check_steps = math.ceil(run["relax_check_interval"] / timestep)
    max_checks = max(1, math.ceil(run["relax_max_time"] / run["relax_check_interval"]))
    for key, steps in (("run.relax_max_time", check_steps * max_checks),
                       ("run.relax_check_interval", check_steps)):
        if steps > cfg["limits"]["max_steps"]:
            raise ConfigError(key, run[key.split(".")[1]],
                              f"the relaxation would take up to {steps:.3g} steps of "
                              f"{timestep:.3g}, above limits.max_steps "
                              f"({cfg['limits']['max_steps']})")
    return {"check_steps": check_steps, "max_checks": max_checks,
            "ke_threshold": run["relax_ke_threshold"], "max_steps": check_steps * max_checks}


def derive_checks(cfg: Mapping, grains: Grains, vibration: Vibration) -> dict:
    """The health bounds of a shaken run (nutshake.run.stages.check_series)."""
    chk, bed = cfg["checks"], grains["bed"]
    n_big = 1 if grains["tracer"] is not None else grains["large"]["grain_count"]
    return {"max_overlap": chk["max_overlap"] * bed["mean_diameter"],
            "max_kinetic_energy": chk["max_kinetic_energy"] * 0.5
            * (vibration["amplitude"] * vibration["omega"]) ** 2,
            # No side wall to leave through in a periodic box (grains leave over the top only).
            "escape_radius": (None if cfg["container"]["shape"] == "periodic_box"
                              else 0.5 * cfg["container"]["diameter"]),
            "escapes": chk["escapes"],
            "max_escapes": chk["max_escapes"], "atoms": bed["grain_count"] + n_big}


def derive_seeds(cfg: Mapping, grains: Grains) -> dict:
    """Distinct primes above 10000 for LIGGGHTS's random streams, from the run seed."""
    n_bed = len(grains["bed"]["classes"])
    n_large = len(grains["large"]["classes"]) if grains["large"] is not None else 0
    seeds = prime_seeds(cfg["seed"], 4 + n_bed + n_large)
    return {"run": cfg["seed"], "insertion": seeds[0], "distribution": seeds[1],
            "large_insertion": seeds[2], "large_distribution": seeds[3],
            "templates": seeds[4:4 + n_bed], "large_templates": seeds[4 + n_bed:]}


# --- the scene -----------------------------------------------------------------------------

def derive_scene(config: Mapping[str, Any], *, resolved: bool = False,
                 envelope: tuple[float, float] | None = None) -> dict:
    """The derived scene of a config. ``envelope`` (lowest, highest floor position) sizes the
    simulation box for every run that shares the bed (an amplitude sweep), instead of this
    run's own vibration."""
    cfg = dict(config) if resolved else resolve_config(config)
    grains = derive_grains(cfg)
    contact = derive_contact(cfg, grains)
    vibration = derive_vibration(cfg["vibration"])
    container = derive_container(cfg, vibration)
    cadence = derive_cadence(cfg, contact, vibration, container)
    dt = cadence["numerics"]["timestep"]
    box = derive_box(cfg, vibration, envelope)
    pack = derive_pack(cfg, grains, box, dt)
    if pack["tracer_z"] is not None:
        grains = Grains(bed=grains["bed"], tracer=Tracer(**{**grains["tracer"],
                                                              "z": pack["tracer_z"]}),
                        large=grains["large"])
    relax = derive_relax(cfg, dt)
    # The bed settles after the shake with the relaxation's budget and threshold.
    shake = {**cadence["shake"], "settle_checks": relax["max_checks"]}
    return {
        "name": cfg["name"], "scene": cfg["scene"], "engine": cfg["engine"],
        "units": {"length": "d (bed mean diameter = %g)" % grains["bed"]["mean_diameter"],
                  "time": "sqrt(d/g)", "mass": "m", "g": GRAVITY},
        "types": {"bed": BED, "large": LARGE, "wall": WALL, "count": N_TYPES},
        "container": container, "box": box, **grains, "contact": contact,
        "vibration": vibration, "numerics": cadence["numerics"], "pack": pack,
        "relax": relax, "shake": shake, "analysis": dict(cfg["analysis"]),
        "checks": derive_checks(cfg, grains, vibration), "seeds": derive_seeds(cfg, grains),
    }


SHAKE_ANALYSIS_KEYS = ("surface_tolerance", "rest_dilation", "rest_velocity", "surface_window")


def stage_view(scene: Mapping, stage: str, with_hash: bool = True) -> dict:
    """The part of the scene a stage uses: what goes into a rule's ``params``, so that a config
    edit re-runs exactly the stages it affects."""
    common = ("name", "scene", "engine", "units", "types", "container", "box", "contact",
              "numerics")
    keys = {
        "pack": common + ("bed", "tracer", "large", "pack", "seeds"),
        "relax": common + ("bed", "tracer", "large", "relax"),
        "shake": common + ("bed", "vibration", "shake", "checks", "relax", "tracer", "large",
                           "analysis"),
        "post": ("name", "scene", "units", "types", "container", "bed", "tracer", "large",
                 "vibration", "shake", "analysis", "checks"),
    }[stage]
    view = {k: scene[k] for k in keys}
    if stage == "post" and with_hash:
        # The result knows the whole scene it came from (every stage's view), by its hash.
        view["scene_hash"] = scene_hash(scene)
    if stage == "shake":
        # The shake reads only the analysis keys of its record (a tracer scene's upper-layer
        # window) and, when its deck runs the check of every period (an early stop, or grains
        # to count out with checks.escapes 'remove'), of that check's test: a change of any
        # other rule (the fixed height, the stay fraction; the rest test where no check runs)
        # re-runs the post-processing, not the simulation.
        checked = scene["shake"]["early_stop"] or scene["checks"]["escapes"] == "remove"
        needed = (SHAKE_ANALYSIS_KEYS if checked else
                  ("surface_window",) if scene["scene"] == "tracer" else ())
        view["analysis"] = {k: scene["analysis"][k] for k in needed}
    return view


STAGES = ("pack", "relax", "shake", "post")
"""The stages whose ``params`` carry a view of the scene (:func:`stage_view`), in order."""


def stages_reading(before: Mapping, after: Mapping) -> list[str]:
    """The stages an edit re-runs, from two derived scenes: the first stage whose view of the
    scene differs (what Snakemake's params trigger compares) and every stage after it, whose
    inputs that one remakes."""
    changed = [i for i, s in enumerate(STAGES) if stage_view(before, s) != stage_view(after, s)]
    return list(STAGES[changed[0]:]) if changed else []


def scene_hash(scene: Mapping) -> str:
    """The scene a result came from, as 12 hex digits: the SHA-256 of every stage's view of it
    (:func:`stage_view`), so that a key no stage reads leaves it unchanged. Post writes it into
    every result row (``scene_hash``); ``nutshake tables --config`` marks the rows whose scene
    the config no longer derives."""
    views = {s: stage_view(scene, s, with_hash=False) for s in STAGES}
    blob = json.dumps(views, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:12]

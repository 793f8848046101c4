"""The one place where a config becomes numbers: the scene derivation.

:func:`derive_scene` takes a resolved config (see :mod:`nutshake.config`) and returns a plain,
JSON-serialisable dict with everything the decks print and the analysis needs: angular
frequency, period, time step, steps per period and per output, the bed's size classes and grain
count, collision time and restitution of every pair type present, the simulation box, the
insertion region, and the prime seeds LIGGGHTS requires. Physics that cannot work is refused
here, with a :class:`~nutshake.config.ConfigError` naming the key, before any simulation starts.

Atom types: 1 = bed grain, 2 = tracer, 3 = container wall (the mesh's material).
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import logging

from .config import ConfigError, resolve_config
from .contact import collision, reduced_mass, stiffness_from_restitution

BED, TRACER, WALL = 1, 2, 3
N_TYPES = 3
GRAVITY = 1.0   # reduced units: g = 1
log = logging.getLogger("nutshake.scene")


def sphere_mass(diameter: float, density: float) -> float:
    return density * math.pi * diameter ** 3 / 6.0


def sphere_volume(diameter: float) -> float:
    return math.pi * diameter ** 3 / 6.0


def is_prime(n: int) -> bool:
    if n < 2:
        return False
    if n % 2 == 0:
        return n == 2
    f = 3
    while f * f <= n:
        if n % f == 0:
            return False
        f += 2
    return True


def prime_seeds(seed: int, count: int) -> list[int]:
    """``count`` distinct primes above 10000 for the run seed ``seed`` (LIGGGHTS needs primes
    above 10000; a non-prime seed makes it abort without a message)."""
    n = 10000 + 1000 * int(seed)
    out: list[int] = []
    while len(out) < count:
        n += 1
        if is_prime(n):
            out.append(n)
    return out


def size_classes(mean_diameter: float, spread: float, n_classes: int) -> list[dict]:
    """Discrete diameters approximating radii uniform in [r(1-s), r(1+s)], equal number weights.

    Class i takes the centre of the i-th of ``n`` equal-width bins, so the class mean equals the
    distribution mean and the class variance tends to the uniform one as n grows."""
    if spread == 0.0:
        n_classes = 1
    lo = mean_diameter * (1.0 - spread)
    width = 2.0 * spread * mean_diameter / n_classes
    return [{"diameter": lo + (i + 0.5) * width, "number_fraction": 1.0 / n_classes}
            for i in range(n_classes)]


def _pair(name: str, types: tuple[int, int], m1: float, m2: float | None, contact: Mapping,
          absolute: bool, limit: bool) -> dict:
    m_eff = reduced_mass(m1, m2)
    try:
        c = collision(contact["kn_value"], contact["gamma_n_value"], m_eff,
                      absolute=absolute, limit_force=limit)
    except ValueError as exc:
        raise ConfigError("contact.gamma_n", contact["gamma_n_value"],
                          f"the {name} contact is {exc}") from None
    return {"name": name, "types": list(types), "m_eff": m_eff, "zeta": c.zeta,
            "damping_abs": c.damping_abs, "collision_time": c.collision_time,
            "restitution": c.restitution}


def _matrix(value_of: Mapping[tuple[int, int], float]) -> list[float]:
    """Row-major N_TYPES x N_TYPES values for ``fix property/global ... peratomtypepair``."""
    return [value_of[(min(i, j), max(i, j))] for i in range(1, N_TYPES + 1)
            for j in range(1, N_TYPES + 1)]


def lattice_positions(count: int, radius: float, spacing: float, z0: float,
                      seed: int) -> list[list[float]]:
    """``count`` sites of a stacked triangular lattice of ``spacing`` inside a cylinder of
    ``radius`` (centres at least spacing / 2 from the wall), filled layer by layer from ``z0``
    up, shifted by a small random jitter (deterministic in ``seed``) so that the grains do not
    settle as a crystal. Each layer takes the lattice offset that fits most sites."""
    import random
    rng = random.Random(seed)
    reach = radius - 0.5 * spacing
    h = spacing * math.sqrt(3.0) / 2.0
    n = int(math.ceil(reach / spacing)) + 2

    def layer(ox, oy):
        pts = []
        for j in range(-n, n + 1):
            for i in range(-n, n + 1):
                x = (i + 0.5 * (j % 2)) * spacing + ox
                y = j * h + oy
                if math.hypot(x, y) <= reach:
                    pts.append((x, y))
        return pts

    offsets = [(0.0, 0.0), (0.5 * spacing, 0.0), (0.5 * spacing, h / 3.0), (0.0, h / 3.0),
               (0.25 * spacing, h / 6.0)]
    layers = sorted((layer(*o) for o in offsets), key=len, reverse=True)
    if not layers[0]:
        raise ValueError("no lattice site fits the cylinder")
    sites, k = [], 0
    jitter = 0.04 * spacing
    while len(sites) < count:
        z = z0 + k * spacing
        for x, y in layers[0]:
            if len(sites) == count:
                break
            sites.append([x + rng.uniform(-jitter, jitter), y + rng.uniform(-jitter, jitter),
                          z + rng.uniform(-jitter, jitter)])
        k += 1
    return sites


def _family(section: Mapping) -> list[dict]:
    classes = size_classes(section["grain_diameter"], section["size_spread"],
                           section["size_classes"])
    for c in classes:
        c["radius"] = 0.5 * c["diameter"]
        c["mass"] = sphere_mass(c["diameter"], section["density"])
    return classes


def displacement_range(vibration: Mapping) -> tuple[float, float]:
    """Lowest and highest floor positions of a (derived) vibration."""
    amp, phase = vibration["amplitude"], vibration["phase"]
    if vibration["law"] == "sine":
        return -amp, amp
    return amp * (-1.0 - math.cos(phase)), amp * (1.0 - math.cos(phase))


def wall_height(vibration: Mapping, t):
    """Height of the container's floor at time ``t`` since shaking began (the configured law)."""
    import numpy as np
    amp, omega, phase = vibration["amplitude"], vibration["omega"], vibration["phase"]
    if vibration["law"] == "sine":
        return amp * np.sin(omega * np.asarray(t))
    return amp * (np.cos(omega * np.asarray(t) + phase) - math.cos(phase))


def floor_in_run_frame(vibration: Mapping, t):
    """Height of the floor in the coordinates of the run's dumps at time ``t``: the law's
    height in the lab frame, 0 in the co-moving frame (where the container stands still)."""
    import numpy as np
    if vibration.get("frame", "lab") == "comoving":
        return np.zeros_like(np.asarray(t, dtype=float))
    return wall_height(vibration, t)


_WARNED: set[str] = set()


def _warn_once(message: str) -> None:
    """A surprising value the physics allows: said once in the log, and the run goes on."""
    if message not in _WARNED:
        _WARNED.add(message)
        log.warning("%s", message)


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


def _check_analysis(cfg: Mapping, d_mean: float, d_tracer: float | None) -> None:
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


def derive_scene(config: Mapping[str, Any], *, resolved: bool = False,
                 envelope: tuple[float, float] | None = None) -> dict:
    """The derived scene of a config. ``envelope`` (lowest, highest floor position) sizes the
    simulation box for every run that shares the bed (an amplitude sweep), instead of this
    run's own vibration."""
    cfg = dict(config) if resolved else resolve_config(config)
    cont, bed, tr, con = cfg["container"], cfg["bed"], cfg["tracer"], cfg["contact"]
    vib, num, run, ana = cfg["vibration"], cfg["numerics"], cfg["run"], cfg["analysis"]
    chk = cfg["checks"]

    # --- container and grains ------------------------------------------------------------
    kind = cfg["scene"]
    radius = 0.5 * cont["diameter"]
    d_mean = bed["grain_diameter"]
    classes = _family(bed)
    d_min = min(c["diameter"] for c in classes)
    d_max = max(c["diameter"] for c in classes)
    mean_volume = sum(sphere_volume(c["diameter"]) * c["number_fraction"] for c in classes)
    m_mean = sphere_mass(d_mean, bed["density"])
    m_min = sphere_mass(d_min, bed["density"])
    if d_max >= radius:
        raise ConfigError("bed.grain_diameter", d_mean,
                          f"grains up to {d_max:g} d do not fit a {cont['diameter']:g} d container")
    area = math.pi * radius ** 2
    phi = bed["packing_fraction"]

    if kind == "tracer":
        d_t = tr["diameter"]
        m_t = sphere_mass(d_t, tr["density"])
        v_t = sphere_volume(d_t)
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
        large_solid = v_t
    else:
        lg = cfg["large"]
        large_classes = _family(lg)
        d_lmax = max(c["diameter"] for c in large_classes)
        if d_lmax >= radius:
            raise ConfigError("large.grain_diameter", lg["grain_diameter"],
                              f"large grains up to {d_lmax:g} d do not fit a "
                              f"{cont['diameter']:g} d container")
        large_volume = sum(sphere_volume(c["diameter"]) * c["number_fraction"]
                           for c in large_classes)
        d_t = lg["grain_diameter"]
        m_t = sphere_mass(d_t, lg["density"])
        v_t = 0.0

    if bed["grain_count"] is not None:
        n_grains = int(bed["grain_count"])
    else:
        n_grains = int(round((phi * area * bed["fill_height"] - v_t) / mean_volume))
        if n_grains < 1:
            raise ConfigError("bed.fill_height", bed["fill_height"],
                              "the fill height holds no grain once the tracer is in")
    if kind == "bidisperse":
        # Equal settled heights: as much solid volume in the large family as in the small one.
        n_large = (int(lg["grain_count"]) if lg["grain_count"] is not None
                   else max(1, int(round(n_grains * mean_volume / large_volume))))
        large_solid = n_large * large_volume
    bed_height_estimate = (n_grains * mean_volume + large_solid) / (phi * area)
    if kind == "tracer" and n_grains * mean_volume / (phi * area) < d_t:
        raise ConfigError("bed.grain_count" if bed["grain_count"] is not None else
                          "bed.fill_height", n_grains,
                          f"a bed of {n_grains} grains is about "
                          f"{n_grains * mean_volume / (phi * area):.2g} d deep, shallower than "
                          f"the {d_t:g} d tracer: there is no bed for it to rise through")
    _check_analysis(cfg, d_mean, d_t if kind == "tracer" else None)
    if bed_height_estimate >= cont["height"]:
        raise ConfigError("bed.grain_count" if bed["grain_count"] is not None else
                          "bed.fill_height", n_grains,
                          f"a settled bed of {n_grains} grains would be about "
                          f"{bed_height_estimate:.1f} d tall, not below the container height "
                          f"{cont['height']:g} d")

    # --- contact law ---------------------------------------------------------------------
    absolute = con["damping"] == "absolute"
    limit = bool(con["limit_force"])
    m_ref = reduced_mass(m_mean, m_mean)
    if con["specify"] == "restitution":
        try:
            kn, c_abs = stiffness_from_restitution(con["restitution"], con["collision_time"],
                                                   m_ref, limit_force=limit)
        except ValueError as exc:
            raise ConfigError("contact.restitution", con["restitution"], str(exc)) from None
        kt = kn * con["kt_over_kn"]
        gamma_n = c_abs if absolute else c_abs / m_ref
        gamma_t = gamma_n * con["gammat_over_gamman"]
    else:
        kn, kt, gamma_n, gamma_t = con["kn"], con["kt"], con["gamma_n"], con["gamma_t"]
    values = {"kn_value": kn, "gamma_n_value": gamma_n}
    # LAMMPS's granular pair style takes the tangential damping as a ratio to the normal one:
    # a tangential dashpot without a normal one cannot be written there.
    if gamma_n == 0 and gamma_t != 0 and cfg["engine"] == "lammps":
        raise ConfigError("contact.gamma_t", gamma_t,
                          "LAMMPS (pair_style granular) sets the tangential damping as a ratio "
                          "to gamma_n, which is 0 here: give gamma_n > 0 or gamma_t = 0, or use "
                          "engine: liggghts")
    gamma_t_over_gamma_n = gamma_t / gamma_n if gamma_n else 0.0

    big = "tracer" if kind == "tracer" else "large"
    pairs = [
        _pair("grain-grain", (BED, BED), m_mean, m_mean, values, absolute, limit),
        _pair("grain-wall", (BED, WALL), m_mean, None, values, absolute, limit),
        _pair(f"{big}-grain", (BED, TRACER), m_t, m_mean, values, absolute, limit),
        _pair(f"{big}-wall", (TRACER, WALL), m_t, None, values, absolute, limit),
        *([_pair("large-large", (TRACER, TRACER), m_t, m_t, values, absolute, limit)]
          if kind == "bidisperse" else []),
        # The stiffest case, which bounds the time step: two grains of the smallest class.
        _pair("smallest grain-grain", (BED, BED), m_min, m_min, values, absolute, limit),
    ]
    t_c_min = min(p["collision_time"] for p in pairs)

    mu_gg, mu_gw = con["friction_grain_grain"], con["friction_grain_wall"]
    # materials_min (YADE's rule): the two values are the materials' frictions, and a
    # grain-wall contact takes the smaller (tan is monotonic: tan(min phi) = min tan phi).
    rule = con["friction_rule"]
    wall_material = mu_gw
    if rule == "materials_min":
        mu_gw = min(mu_gg, mu_gw)
    friction = {(1, 1): mu_gg, (1, 2): mu_gg, (2, 2): mu_gg,
                (1, 3): mu_gw, (2, 3): mu_gw, (3, 3): mu_gw}
    same = lambda v: {k: v for k in friction}  # noqa: E731  (one spring for every pair type)
    contact = {
        "model": "hooke/stiffness",
        "damping": con["damping"],
        "absolute_damping": absolute,
        "limit_force": limit,
        "kn": kn, "kt": kt, "gamma_n": gamma_n, "gamma_t": gamma_t,
        "gamma_t_over_gamma_n": gamma_t_over_gamma_n,
        "friction_grain_grain": mu_gg, "friction_grain_wall": mu_gw,
        "friction_rule": rule, "friction_wall_material": wall_material,
        "matrix": {"kn": _matrix(same(kn)), "kt": _matrix(same(kt)),
                   "gamman": _matrix(same(gamma_n)), "gammat": _matrix(same(gamma_t)),
                   "friction": _matrix(friction)},
        "pairs": pairs,
        "min_collision_time": t_c_min,
    }

    # --- vibration -----------------------------------------------------------------------
    g = GRAVITY
    gamma, amp, freq = vib["gamma"], vib["amplitude"], vib["frequency"]
    if freq is None:
        omega = math.sqrt(gamma * g / amp)
    elif amp is None:
        omega = 2.0 * math.pi * freq
        amp = gamma * g / omega ** 2
    else:
        omega = 2.0 * math.pi * freq
    gamma = amp * omega ** 2 / g
    period = 2.0 * math.pi / omega
    phase = float(vib["phase"])
    if vib["law"] == "sine":
        if phase != 0.0:
            raise ConfigError("vibration.phase", phase,
                              "the 'sine' law (LIGGGHTS wiggle) has no phase; use law 'cosine'")
        disp_min, disp_max = -amp, amp
    else:
        disp_min = amp * (-1.0 - math.cos(phase))
        disp_max = amp * (1.0 - math.cos(phase))

    frame = vib["frame"]
    # Walls: LIGGGHTS moves an STL mesh in the lab frame; primitive walls cannot move, so the
    # co-moving frame uses them (no mesh at all). LAMMPS's walls are always analytic.
    walls = "mesh" if (cfg["engine"] == "liggghts" and frame == "lab") else "analytic"
    if cfg["engine"] == "lammps" and cont["lid"] and frame == "lab":
        # Seen here: with a wiggling lid (fix wall/gran zplane NULL h) LAMMPS lost 56 of 201
        # grains in one step of a shaken shallow bed; refused until that is understood.
        raise ConfigError("container.lid", True,
                          "the LAMMPS decks do not support a moving lid (a wiggling lid lost "
                          "grains in a test); use vibration.frame 'comoving' (the lid stands "
                          "still), engine liggghts, or an open container")
    if cfg["engine"] == "lammps" and frame == "lab":
        # fix wall/gran ... wiggle moves a wall by a - a cos(omega t): the cosine law, phase 0.
        if vib["law"] != "cosine":
            raise ConfigError("vibration.law", vib["law"],
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which gives the cosine law only")
        if phase != 0.0:
            raise ConfigError("vibration.phase", phase,
                              "the LAMMPS decks move the walls with fix wall/gran wiggle, "
                              "which has no phase")

    # --- time step and cadence -------------------------------------------------------------
    per_output = run["output_interval"]
    outputs_per_period = round(1.0 / per_output)
    if abs(outputs_per_period * per_output - 1.0) > 1e-9:
        raise ConfigError("run.output_interval", per_output,
                          "1 / output_interval must be a whole number of outputs per period")
    if num["timestep"] is not None:
        dt_wanted, dt_key = num["timestep"], "numerics.timestep"
    else:
        dt_wanted, dt_key = num["timestep_fraction"] * t_c_min, "numerics.timestep_fraction"
    # Settling (pack, relax) runs at the nominal time step, which does not depend on the
    # vibration; shaking runs at the largest step not above it that divides the period into a
    # whole number of steps and of outputs, so that samples fall at fixed phases.
    dt = dt_wanted
    steps_per_output = max(1, math.ceil(period / dt_wanted / outputs_per_period))
    steps_per_period = steps_per_output * outputs_per_period
    dt_shake = period / steps_per_period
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
    # Early stop: checked at the end of every period by nutshake.early_stop, on the rest samples
    # (nutshake.sampling), the same test as the analysis.
    # The stall test stops a run that has not arrived and, at its recent rate, cannot.
    early_stop = None
    if run["early_stop_periods"] is not None or run["stall_stop_periods"] is not None:
        early_stop = {"stay_periods": run["early_stop_periods"]}
        if run["stall_stop_periods"] is not None:
            if run["stall_stop_periods"] >= run["periods"]:
                raise ConfigError("run.stall_stop_periods", run["stall_stop_periods"],
                                  f"the stall test needs a window shorter than the run "
                                  f"({run['periods']} periods)")
            early_stop.update(stall_periods=run["stall_stop_periods"],
                              stall_margin=run["stall_margin"])
    snapshot_every = None
    if run["snapshot_interval"] is not None:
        snapshot_every = max(1, round(run["snapshot_interval"] * steps_per_period))
    mesh_every = None
    if run["mesh_dump_interval"] is not None:
        if walls != "mesh":
            raise ConfigError("run.mesh_dump_interval", run["mesh_dump_interval"],
                              "the container has no mesh to dump: its walls are analytic "
                              f"(engine {cfg['engine']}, vibration.frame {frame})")
        mesh_every = max(1, round(run["mesh_dump_interval"] * steps_per_period))
    _check_run_size(cfg, steps_per_period, outputs_per_period, snapshot_every, mesh_every,
                    dt_key)

    # --- box, insertion, stage lengths -----------------------------------------------------
    margin = 1.0
    lo, hi = envelope if envelope is not None else (disp_min, disp_max)
    lo, hi = min(lo, disp_min), max(hi, disp_max, 0.0)
    if frame == "comoving":
        lo = hi = 0.0   # the container stands still in its own frame
    box = {"xlo": -radius - margin, "xhi": radius + margin,
           "ylo": -radius - margin, "yhi": radius + margin,
           "zlo": lo - margin, "zhi": cont["height"] + hi + cont["headroom"]}
    frac = run["insertion_fraction"]
    if kind == "tracer":
        tracer_z = tr["start_height"] + 0.5 * d_t
        ins_zlo = tr["start_height"] + d_t + 0.05
        large_region = None
    else:
        # The large family on a jittered lattice at the bottom (random insertion of big
        # grains in a narrow cylinder needs a very tall, dilute cloud), the small family's
        # cloud above it; they fall together. Classes are dealt in a shuffled, equal-number
        # order.
        import random
        tracer_z = None
        spacing = 1.1 * d_lmax
        sites = lattice_positions(n_large, radius - 0.05, spacing, 0.5 * spacing + 0.05,
                                  cfg["seed"])
        order = [i % len(large_classes) for i in range(n_large)]
        random.Random(cfg["seed"] + 1).shuffle(order)
        large_atoms = [{"x": x, "y": y, "z": z, "diameter": large_classes[c]["diameter"]}
                       for (x, y, z), c in zip(sites, order)]
        l_zhi = max(a["z"] for a in large_atoms) + 0.5 * spacing
        large_region = {"zhi": l_zhi, "atoms": large_atoms}
        ins_zlo = l_zhi + 0.5 * d_max + 0.05
    ins_radius = radius - 0.5 * d_max - 0.05
    ins_height = n_grains * mean_volume / (frac * math.pi * ins_radius ** 2)
    ins_zhi = ins_zlo + ins_height
    # The cloud may reach above the rim of an open cylinder (it falls inside), not out of the
    # box; under a lid it must stay below the lid.
    ceiling = cont["height"] - d_max if cont["lid"] else box["zhi"] - d_max
    if ins_zhi > ceiling:
        raise ConfigError("bed.grain_count" if bed["grain_count"] is not None else
                          "bed.fill_height", n_grains,
                          f"too many grains for the fill region: {n_grains} grains at insertion "
                          f"fraction {run['insertion_fraction']:g} need a cloud up to "
                          f"{ins_zhi:.1f} d, above {'the lid' if cont['lid'] else 'the top of the box'} "
                          f"({ceiling:.1f} d) "
                          f"(raise container.height, container.headroom or "
                          f"run.insertion_fraction)")
    fall_time = math.sqrt(2.0 * ins_zhi / g) + 2.0
    relax_check_steps = math.ceil(run["relax_check_interval"] / dt)
    relax_max_checks = max(1, math.ceil(run["relax_max_time"] / run["relax_check_interval"]))

    for key, steps in (("run.relax_max_time", relax_check_steps * relax_max_checks),
                       ("run.relax_check_interval", relax_check_steps)):
        if steps > cfg["limits"]["max_steps"]:
            raise ConfigError(key, run[key.split(".")[1]],
                              f"the relaxation would take up to {steps:.3g} steps of "
                              f"{dt:.3g}, above limits.max_steps ({cfg['limits']['max_steps']})")
    n_large_classes = len(large_classes) if kind == "bidisperse" else 0
    seeds = prime_seeds(cfg["seed"], 4 + len(classes) + n_large_classes)

    scene = {
        "name": cfg["name"],
        "scene": kind,
        "engine": cfg["engine"],
        "units": {"length": "d (bed mean diameter = %g)" % d_mean, "time": "sqrt(d/g)",
                  "mass": "m", "g": g},
        "types": {"bed": BED, "tracer": TRACER, "wall": WALL, "count": N_TYPES},
        "container": {"diameter": cont["diameter"], "radius": radius, "height": cont["height"],
                      "mesh_segments": cont["mesh_segments"] if walls == "mesh" else None,
                      "headroom": cont["headroom"], "lid": cont["lid"], "walls": walls},
        "box": box,
        "bed": {"grain_count": n_grains, "mean_diameter": d_mean, "size_spread": bed["size_spread"],
                "density": bed["density"], "classes": classes, "min_diameter": d_min,
                "max_diameter": d_max, "mean_volume": mean_volume, "grain_mass": m_mean,
                "packing_fraction_assumed": phi, "height_estimate": bed_height_estimate},
        "tracer": ({"diameter": d_t, "radius": 0.5 * d_t, "density": tr["density"], "mass": m_t,
                    "x": 0.0, "y": 0.0, "z": tracer_z, "size_ratio": d_t / d_mean}
                   if kind == "tracer" else None),
        "large": ({"grain_count": n_large, "mean_diameter": d_t, "size_spread": lg["size_spread"],
                   "density": lg["density"], "classes": large_classes, "grain_mass": m_t,
                   "mean_volume": large_volume, "size_ratio": d_t / d_mean}
                  if kind == "bidisperse" else None),
        "contact": contact,
        "vibration": {"gamma": gamma, "amplitude": amp, "omega": omega,
                      "frequency": omega / (2.0 * math.pi), "period": period, "phase": phase,
                      "law": vib["law"], "displacement_min": disp_min,
                      "displacement_max": disp_max, "frame": frame,
                      # The floor's velocity at the start (and at every whole period): in the
                      # co-moving frame the grains' velocities are shifted by it when shaking
                      # starts and back when it stops.
                      "start_velocity": (amp * omega if vib["law"] == "sine"
                                         else -amp * omega * math.sin(phase)),
                      # Both laws as z = A (cos(omega t + cos_phase) - cos_offset).
                      "cos_phase": -0.5 * math.pi if vib["law"] == "sine" else phase,
                      "cos_offset": 0.0 if vib["law"] == "sine" else math.cos(phase)},
        "numerics": {"timestep": dt, "timestep_over_min_collision_time": dt / t_c_min,
                     "skin": num["skin"], "mpi_ranks": num["mpi_ranks"],
                     "processors": "* * 1"},
        "pack": {"insertion_region": {"radius": ins_radius, "zlo": ins_zlo, "zhi": ins_zhi},
                 "large_region": large_region,
                 "insertion_fraction": run["insertion_fraction"], "time": fall_time,
                 "steps": math.ceil(fall_time / dt)},
        "relax": {"check_steps": relax_check_steps, "max_checks": relax_max_checks,
                  "ke_threshold": run["relax_ke_threshold"],
                  "max_steps": relax_check_steps * relax_max_checks},
        "shake": {"timestep": dt_shake, "periods": run["periods"],
                  "steps_per_period": steps_per_period,
                  "outputs_per_period": outputs_per_period, "steps_per_output": steps_per_output,
                  "steps": steps_per_period * run["periods"],
                  "duration": period * run["periods"], "mesh_dump_every": mesh_every,
                  "snapshot_every": snapshot_every, "early_stop": early_stop,
                  "checkpoint_every": run["checkpoint_interval"] * steps_per_period,
                  "settle_checks": max(1, relax_max_checks // 4)},
        "analysis": dict(ana),
        "checks": {"max_overlap": chk["max_overlap"] * d_mean,
                   "max_kinetic_energy": chk["max_kinetic_energy"] * 0.5 * (amp * omega) ** 2,
                   "escape_radius": radius, "escapes": chk["escapes"],
                   "max_escapes": chk["max_escapes"],
                   "atoms": n_grains + (1 if kind == "tracer" else n_large)},
        "seeds": {"run": cfg["seed"], "insertion": seeds[0], "distribution": seeds[1],
                  "large_insertion": seeds[2], "large_distribution": seeds[3],
                  "templates": seeds[4:4 + len(classes)],
                  "large_templates": seeds[4 + len(classes):]},
    }
    return scene


def stage_view(scene: Mapping, stage: str) -> dict:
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
    if stage == "shake":
        # The shake reads only the analysis keys of its record and of the early stop's test:
        # a change of the other rules (the fixed height, the stay fraction) re-runs the
        # post-processing, not the simulation.
        view["analysis"] = {k: scene["analysis"][k] for k in SHAKE_ANALYSIS_KEYS}
    return view


SHAKE_ANALYSIS_KEYS = ("surface_tolerance", "rest_dilation", "surface_window")

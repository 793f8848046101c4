"""The one place where a config becomes numbers: the derived scene, section by section.

:func:`derive_scene` takes a config and returns a plain, JSON-serialisable dict, the contract
between the config and everything downstream (the decks print it, the analysis reads it). This
module only assembles: each section is derived in its own module, in this order, and each
refuses physics that cannot work with a :class:`~nutshake.derive.config.ConfigError` naming the
key, before any simulation starts:

============  ===========================  ===================================================
section       function (module)            what it decides
============  ===========================  ===================================================
bed, tracer,  ``derive_grains`` (grains)   size classes, grain counts, masses, settled height
large
contact       ``derive_contact``           kn, kt, damping, friction per pair type, collision
              (contact)                    time and restitution of every pair present
vibration     ``derive_vibration``         Gamma, A, omega, period, the floor law z(t)
              (vibration)
container     ``derive_container``         walls (mesh or analytic) the engine and frame allow
              (container)
numerics,     ``derive_cadence``           time steps, steps per period and per output,
shake         (cadence)                    snapshots, early stop: the shake plan
box, pack     ``derive_box``,              the simulation box, the insertion cloud, the large
              ``derive_pack`` (pack)       family's lattice, the fall time
relax         ``derive_relax`` (checks)    relaxation checks
checks        ``derive_checks`` (checks)   health bounds of a shaken run
seeds         ``derive_seeds`` (grains)    the primes LIGGGHTS requires
============  ===========================  ===================================================

Atom types (:mod:`nutshake.derive.grains`): 1 = bed grain, 2 = large grain (the tracer, or the
large family of a bidisperse bed), 3 = container wall (the mesh's material).
"""
from __future__ import annotations

import hashlib
import json
from typing import Any, Mapping

from nutshake.derive.cadence import derive_cadence
from nutshake.derive.checks import derive_checks, derive_relax
from nutshake.derive.config import resolve_config
from nutshake.derive.contact import derive_contact
from nutshake.derive.container import derive_container
from nutshake.derive.grains import (BED, LARGE, N_TYPES, WALL, Grains, Tracer, derive_grains,
                                    derive_seeds)
from nutshake.derive.pack import derive_box, derive_pack
from nutshake.derive.vibration import GRAVITY, derive_vibration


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

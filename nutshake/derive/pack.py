"""The box and pack sections of the scene: the simulation box, the insertion cloud, the large
family's lattice and the fall time."""
from __future__ import annotations

import math
import random
from typing import Mapping

from nutshake.derive.config import ConfigError
from nutshake.derive.grains import Grains, count_key, lattice_positions
from nutshake.derive.vibration import GRAVITY, Vibration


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
        raise ConfigError(count_key(cfg), n_grains,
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
            "tracer_z": tracer_z, "large_region": large_region, "insertion_fraction": frac,
            "time": fall_time,
            "steps": steps, "thermo_every": (steps // 20) or 1,
            "expected_large": 1 if grains["tracer"] is not None
            else grains["large"]["grain_count"]}

"""Grains: sphere masses and volumes, the size classes of a family, lattice sites, seeds."""
from __future__ import annotations

import math
import random
from typing import Mapping, TypedDict

from nutshake.derive.config import ConfigError
from nutshake.derive.vibration import GRAVITY


def sphere_mass(diameter: float, density: float) -> float:
    return density * math.pi * diameter ** 3 / 6.0


def sphere_volume(diameter: float) -> float:
    return math.pi * diameter ** 3 / 6.0


def cross_section(container: Mapping) -> float:
    """The container's horizontal cross-section, of a config's container or a derived one:
    pi R^2 for the cylinder, width^2 for a periodic box."""
    if container.get("shape", "cylinder") == "periodic_box":
        return float(container["width"]) ** 2
    radius = container.get("radius") or 0.5 * container["diameter"]
    return math.pi * radius ** 2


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


def family_classes(section: Mapping) -> list[dict]:
    """The size classes of a config family (``bed`` or ``large``) with radius and mass."""
    classes = size_classes(section["grain_diameter"], section["size_spread"],
                           section["size_classes"])
    for c in classes:
        c["radius"] = 0.5 * c["diameter"]
        c["mass"] = sphere_mass(c["diameter"], section["density"])
    return classes


def mean_volume(classes: list[dict]) -> float:
    """Mean grain volume of a family drawn by number."""
    return sum(sphere_volume(c["diameter"]) * c["number_fraction"] for c in classes)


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


def lattice_positions(count: int, radius: float, spacing: float, z0: float,
                      seed: int, square: bool = False) -> list[list[float]]:
    """``count`` sites of a stacked triangular lattice of ``spacing`` inside a cylinder of
    ``radius`` (``square``: inside the square |x|, |y| <= radius) with centres at least
    spacing / 2 from its edge, filled layer by layer from ``z0`` up, shifted by a small random
    jitter (deterministic in ``seed``) so that the grains do not settle as a crystal. Each
    layer takes the lattice offset that fits most sites."""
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
                if (max(abs(x), abs(y)) if square else math.hypot(x, y)) <= reach:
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


# --- the grains' sections of the scene -----------------------------------------------------

# Atom types: 1 = bed grain, 2 = large grain (the tracer, or the large family of a bidisperse
# bed), 3 = container wall (the mesh's material).
BED, LARGE, WALL = 1, 2, 3
N_TYPES = 3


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


def big_family(kind: str) -> str:
    """What atom type 2 is called in a scene: the tracer, or the large family."""
    return "tracer" if kind == "tracer" else "large"


def count_key(cfg: Mapping) -> str:
    """The key that sets the bed's grain count (given, or from the fill height)."""
    return "bed.grain_count" if cfg["bed"]["grain_count"] is not None else "bed.fill_height"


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
        raise ConfigError(count_key(cfg), n_grains,
                          f"a bed of {n_grains} grains is about "
                          f"{n_grains * v_mean / (phi * area):.2g} d deep, shallower than "
                          f"the {d_t:g} d tracer: there is no bed for it to rise through")
    _check_analysis(cfg, d_mean)
    if height >= cont["height"]:
        raise ConfigError(count_key(cfg), n_grains,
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


def derive_seeds(cfg: Mapping, grains: Grains) -> dict:
    """Distinct primes above 10000 for LIGGGHTS's random streams, from the run seed."""
    n_bed = len(grains["bed"]["classes"])
    n_large = len(grains["large"]["classes"]) if grains["large"] is not None else 0
    seeds = prime_seeds(cfg["seed"], 4 + n_bed + n_large)
    return {"run": cfg["seed"], "insertion": seeds[0], "distribution": seeds[1],
            "large_insertion": seeds[2], "large_distribution": seeds[3],
            "templates": seeds[4:4 + n_bed], "large_templates": seeds[4 + n_bed:]}


# --- the scene -----------------------------------------------------------------------------

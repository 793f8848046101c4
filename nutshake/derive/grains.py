"""Grains: sphere masses and volumes, the size classes of a family, lattice sites, seeds."""
from __future__ import annotations

import math
import random
from typing import Mapping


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

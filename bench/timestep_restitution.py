"""The restitution a coarse time step gives, in the engine: one head-on collision of two mean
bed grains (and of a grain with a flat wall) of config/thesis-fast.yaml, resolved by N steps,
the first touch at several places within a step (nutshake.studies.twobody.measure, LIGGGHTS).

    .venv/bin/python bench/timestep_restitution.py [--steps 50 10 6 5] [--phases 8]

Prints, for each N, the mean restitution's error against the closed form and its spread over
where in a step the contact begins. thesis-fast's time step is t_c/10 of the smallest pair
(t_c/N here is of the mean pair: a pair of smaller grains is resolved by fewer steps, of
larger ones by more)."""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from nutshake.derive.config import load_config  # noqa: E402
from nutshake.derive.scene import derive_scene  # noqa: E402
from nutshake.studies import twobody  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "thesis-fast.yaml")
    ap.add_argument("--steps", type=int, nargs="+", default=[50, 10, 8, 6, 5])
    ap.add_argument("--phases", type=int, default=8)
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    cfg.pop("experiments", None)
    scene = derive_scene(cfg)
    print("| pair | steps per collision | restitution, closed form | mean measured (error) | "
          "spread over the step's phase (sd) | largest error |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for pair in twobody.PAIRS:
            for n in args.steps:
                got = [twobody.measure(scene, pair, Path(tmp) / f"{pair}_{n}_{k}",
                                       steps_per_collision=n, phase=k / args.phases)
                       for k in range(args.phases)]
                e = np.array([g["restitution"] for g in got])
                ref = got[0]["predicted_restitution"]
                err = e / ref - 1.0
                print(f"| {pair} | {n} | {ref:.5f} | {e.mean():.5f} ({100 * err.mean():+.2f} %) | "
                      f"{100 * err.std(ddof=1):.2f} % | {100 * np.abs(err).max():.2f} % |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The vibration-velocity collapse (target `collapse`) of the finished runs of a results
folder, for experiments that have not finished (no experiment table yet).

    .venv/bin/python bench/collapse_runs.py RESULTS --config CONFIG --out DIR \
        [--experiments tracer_gamma tracer_amplitude]

Every run of the named experiments (default: the config's `collapse`) whose
``post/segregation.csv`` is written is put against A omega and Gamma by the same function as
the rule (:func:`nutshake.studies.collapse.write_collapse`), each run's vibration and tracer
size derived from ``CONFIG``; a run that is the same simulation as another is read from that
one's folder. Writes DIR/collapse.csv, DIR/collapse_fits.csv and DIR/collapse.png and prints
the fits.
"""
from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parent.parent

from nutshake.derive.experiments import run_files, same_runs  # noqa: E402
from nutshake.run.workflow import load_experiments  # noqa: E402
from nutshake.io import layout  # noqa: E402
from nutshake.studies import collapse  # noqa: E402
from nutshake.derive.vibration import run_vibration  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--experiments", nargs="*")
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(args.config.read_text())
    ex = load_experiments(cfg, [str(args.config)], ROOT / "config" / "tradeoff.yaml").main
    names = args.experiments or list(cfg.get("collapse") or [])
    same = same_runs(ex)
    args.out.mkdir(parents=True, exist_ok=True)
    tables, vibrations = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            rows = []
            for run, path in zip(ex[name].runs,
                                 run_files(args.results, ex[name], same, layout.SEGREGATION)):
                if Path(path).exists():
                    rows.append(pd.read_csv(path).assign(run=run.name))
            if not rows:
                continue
            tables[name] = Path(tmp) / f"{name}.csv"
            pd.concat(rows, ignore_index=True).to_csv(tables[name], index=False)
            vibrations[name] = {r.name: run_vibration(r.scene) for r in ex[name].runs}
            print(f"{name}: {len(rows)} of {len(ex[name].runs)} runs finished")
        if not tables:
            raise SystemExit("no finished run of " + ", ".join(names))
        fits = collapse.write_collapse(tables, vibrations, *(args.out / layout.COLLAPSE_FILES[k]
                                         for k in ("table", "fits", "figure")))
    print(fits.to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

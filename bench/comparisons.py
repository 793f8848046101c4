"""The study's comparisons as tests, on the committed full-size seeds: which setting answers
sooner, by the log-rank test with the censored runs as "not before their last period".

    .venv/bin/python bench/comparisons.py [--folders docs/study/thesis-fast-seed1 ...]
        [--out docs/study/comparisons/comparisons.md]

For each comparison the findings make (the larger tracer rises sooner at each Gamma; the larger
size ratio crosses sooner; grain-wall friction 0.3 against 0.5), over the seeds of the folders
(the runs whose answer is known or censored; a run with no row is left out and counted): the
Kaplan-Meier median of each side with its 95 % interval (nutshake.measure.survival), the
log-rank p-value and which side answered sooner. With three seeds a side the smallest p the
test can give is 0.025 (every run of one side before every run of the other): a p of 0.025 is
as decided as three seeds allow, not more.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from nutshake.io import layout
from nutshake.measure.survival import logrank, median_answer

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = [ROOT / "docs" / "study" / f"thesis-fast-seed{s}" for s in (1, 2, 3)]

# (row of docs/findings.md, experiment, the column told apart, its two values, the other
# column fixed, its values, the answer's columns)
TRACER = ("arrived_surface", "rise_time_surface_periods")
CROSSING = ("crossed", "crossing_time_periods")
COMPARISONS = (
    [("4", "tracer_gamma", "tracer.diameter", a, b, "vibration.gamma", g, TRACER)
     for g in (2.0, 3.0, 4.7008, 5.0) for a, b in ((4.0, 3.0), (3.0, 2.0))]
    + [("15", "bidisperse_gamma", "large.grain_diameter", a, b, "vibration.gamma", g, CROSSING)
       for g in (2.0, 3.0, 5.0, 9.0) for a, b in ((4.0, 3.0), (3.0, 2.0))]
    + [("11", "tracer_wall_friction", "contact.friction_grain_wall", 0.3, 0.5,
        "tracer.diameter", d, TRACER) for d in (2.0, 3.0, 4.0)])


def seeds_table(folders, experiment: str) -> pd.DataFrame:
    parts = []
    for folder in folders:
        path = layout.experiment_table(experiment, Path(folder))
        if path.exists():
            t = pd.read_csv(path)
            t["folder"] = Path(folder).name
            parts.append(t)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def side(table: pd.DataFrame, key: str, value: float, fixed: str, at: float, answer):
    answered, measure = answer
    g = table[np.isclose(table[key], value) & np.isclose(table[fixed], at)]
    done = g[answered].astype(bool).to_numpy()
    times = np.where(done, g[measure].astype(float), g["periods_run"].astype(float))
    return times, done


def compare(folders) -> list[dict]:
    rows, cache = [], {}
    for row, exp, key, a, b, fixed, at, answer in COMPARISONS:
        table = cache.setdefault(exp, seeds_table(folders, exp))
        if table.empty:
            continue
        ta, da = side(table, key, a, fixed, at, answer)
        tb, db = side(table, key, b, fixed, at, answer)
        if not len(ta) or not len(tb):
            continue
        test = logrank(ta, da, tb, db)
        ma, mb = median_answer(ta, da), median_answer(tb, db)
        rows.append({"row": row, "experiment": exp, "at": f"{fixed} = {at:g}",
                     "a": f"{key} = {a:g}", "b": f"{key} = {b:g}",
                     "a_runs": f"{int(da.sum())}/{len(da)}", "b_runs": f"{int(db.sum())}/{len(db)}",
                     "a_median": ma["median"], "a_low": ma["median_low"],
                     "a_high": ma["median_high"], "b_median": mb["median"],
                     "b_low": mb["median_low"], "b_high": mb["median_high"],
                     "p": test["p"], "sooner": {"a": f"{key} = {a:g}", "b": f"{key} = {b:g}",
                                                "neither": "neither"}[test["sooner"]]})
    return rows


def _median(m, lo, hi) -> str:
    if not np.isfinite(m):
        return "not reached"
    top = "open" if not np.isfinite(hi) else f"{hi:.1f}"
    return f"{m:.1f} ({lo:.1f}-{top})"


def markdown(rows: list[dict]) -> str:
    lines = ["| row | at | A | B | A: arrived, median (95 %) T | B: arrived, median (95 %) T | "
             "log-rank p | sooner |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['row']} | {r['at']} | {r['a']} | {r['b']} | {r['a_runs']}, "
                     f"{_median(r['a_median'], r['a_low'], r['a_high'])} | {r['b_runs']}, "
                     f"{_median(r['b_median'], r['b_low'], r['b_high'])} | {r['p']:.3f} | "
                     f"{r['sooner']} |")
    return "\n".join(lines) + "\n"


GLANCE = (("tracer_gamma", "tracer.diameter", "vibration.gamma", TRACER, "tracer (d)", "Gamma"),
          ("tracer_amplitude", "tracer.diameter", "vibration.amplitude", TRACER, "tracer (d)",
           "A (d)"),
          ("bidisperse_gamma", "large.grain_diameter", "vibration.gamma", CROSSING,
           "size ratio", "Gamma"),
          ("tracer_wall_friction", "tracer.diameter", "contact.friction_grain_wall", TRACER,
           "tracer (d)", "wall friction"),
          ("bidisperse_grain_friction", None, "contact.friction_grain_grain", CROSSING,
           "size ratio 4", "grain friction"))


def glance(folders) -> str:
    """Compact tables of the answers over the seeds: a cell per setting, mean ± sd (T) of the
    runs that answered, how many did of how many ran (the Kaplan-Meier median where some did
    not)."""
    out = []
    for exp, rows_key, cols_key, answer, rows_name, cols_name in GLANCE:
        table = seeds_table(folders, exp)
        if table.empty:
            continue
        answered, measure = answer
        cols = sorted(table[cols_key].unique())
        rows = sorted(table[rows_key].unique()) if rows_key else [None]
        out += [f"**{exp}** ({measure.replace('_periods', '').replace('_', ' ')}, T)", "",
                f"| {rows_name} \\ {cols_name} | " + " | ".join(f"{c:g}" for c in cols) + " |",
                "|---|" + "---|" * len(cols)]
        for r in rows:
            cells = []
            for c in cols:
                g = table[np.isclose(table[cols_key], c)
                          & (np.isclose(table[rows_key], r) if rows_key else True)]
                done = g[answered].astype(bool)
                t = g.loc[done, measure].astype(float)
                if not len(g):
                    cells.append("")
                    continue
                text = (f"{t.mean():.1f}" + (f" ± {t.std(ddof=1):.1f}" if len(t) > 1 else "")
                        if len(t) else "–")
                if done.sum() < len(g):
                    km = median_answer(np.where(done, g[measure].astype(float),
                                                g["periods_run"].astype(float)), done.to_numpy())
                    text += (f" (median {km['median']:.0f})" if km["median_reached"]
                             else f" (not before {km['not_before']:.0f})")
                cells.append(f"{text}, {int(done.sum())}/{len(g)}")
            label = f"{r:g}" if r is not None else rows_name.rsplit(" ", 1)[-1]
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--folders", nargs="+", type=Path, default=FOLDERS)
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--glance", action="store_true",
                   help="print the compact tables of the answers instead")
    args = p.parse_args(argv)
    text = glance(args.folders) if args.glance else markdown(compare(args.folders))
    print(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

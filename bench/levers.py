"""The levers of thesis-fast at full size, on paired seeds: each setting against the study's own.

    .venv/bin/python bench/levers.py --work /work/fs [--seeds 1 2 3 4 5] [--periods 24]
        [--case tracer4] [--gamma 3] [--out docs/study/levers]

Reads the shakes of bench/fullsize_validation.py in ``--work`` (every setting shook the same
settled bed of each seed), and, for a (setting, seed) not there, the committed row of
docs/study/fullsize-validation (the same beds: packing and settling are deterministic here, and
the table says how far the shakes present in both agree). For each pair of settings it gives
the paired difference of the answer (the rise in the run; the crossing time of a bidisperse
bed), seed by seed, its mean, standard deviation and 95 % confidence interval (Student's t),
the study's seed-to-seed standard deviation, the CPU ratio (from the shakes both settings ran
in this run where there are such, so that the machine's load was the same), and a verdict:

* **inside the spread**: the mean difference is smaller than the study's seed-to-seed sd and the
  interval holds 0;
* **inside the spread, biased**: smaller than the sd, but the interval excludes 0;
* **outside the spread**: the mean difference is larger than the study's sd.

Where the study's settings did not shake a case, the spread is thesis-fast's seed-to-seed sd
(the table says which). The answer is the rise over the run, a bidisperse bed's crossing time,
or above Gamma 5 the rise time by the study's rule (``--answer``); a seed that did not arrive
in one of the two settings is left out of that pair and counted.

Writes ``OUT/levers_<case>[_gamma<G>].md`` and ``.csv`` (the per-seed rows) and prints the table.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
from nutshake.io import layout  # noqa: E402

import fullsize_validation as fv  # noqa: E402

# (setting, against, what the pair measures)
PAIRS = (("fast", "study", "time step t_c/10 (thesis-fast) against the study's 1e-4"),
         ("comoving_mesh", "fast", "the co-moving frame alone (64 facets standing still)"),
         ("comoving", "comoving_mesh", "the exact cylinder alone (co-moving frame)"),
         ("comoving", "fast", "co-moving frame and exact cylinder together"),
         ("comoving_mesh", "study", "co-moving frame, 64 facets, t_c/10"),
         ("comoving", "study", "co-moving frame, exact cylinder, t_c/10"),
         ("lammps", "study", "LAMMPS (Debian), its exact cylinder moving, t_c/10"),
         ("lammps", "fast", "LAMMPS against LIGGGHTS, both t_c/10 in the lab frame"),
         ("yade", "fast", "YADE against LIGGGHTS on the seed's bed, both t_c/10 in the lab frame"),
         ("fast_dt6", "fast", "time step t_c/6 against thesis-fast's t_c/10"),
         ("fast_dt6", "study", "time step t_c/6 against the study's 1e-4"),
         ("comoving_dt6", "comoving", "time step t_c/6 against t_c/10, both in the co-moving frame"),
         ("comoving_dt6", "fast", "co-moving frame, exact cylinder and t_c/6 against thesis-fast"),
         ("comoving_dt6", "study", "co-moving frame, exact cylinder and t_c/6 against the study"))
SETTINGS = ("study", "fast", "comoving_mesh", "comoving", "lammps", "yade", "fast_dt6",
            "comoving_dt6")
# Settings that shake a bed of their own (not the seed's shared one): compared unpaired.
OWN_BED = {"lammps"}
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262}


def committed(case: str, gamma: float) -> pd.DataFrame:
    suffix = ("" if case == "tracer4" else f"_{case}") + (
        "" if gamma == 3.0 else f"_gamma{gamma:g}")
    path = ROOT / "docs" / "study" / "fullsize-validation" / f"runs{suffix}.csv"
    return pd.read_csv(path) if path.exists() else pd.DataFrame()


def gather(work: Path, seeds, periods: int, case: str, gamma: float,
           early_stop: int | None) -> pd.DataFrame:
    old = committed(case, gamma)
    rows = []
    for setting in SETTINGS:
        for seed in seeds:
            out = work / f"{setting}_{fv._shake_tag(case, seed, gamma)}"
            if (out / layout.SEGREGATION).exists():
                row = fv.shake(work, seed, setting, periods, case, early_stop, gamma)
                rows.append({**row, "source": "this run"})
            elif len(old):
                hit = old[(old["setting"] == setting) & (old["seed"] == seed)]
                if len(hit):
                    rows.append({**hit.iloc[0].to_dict(), "source": "committed"})
    return pd.DataFrame(rows)


def answer_column(df: pd.DataFrame, case: str, answer: str = "auto",
                  gamma: float = 3.0) -> str:
    """The answer compared: a bidisperse bed's crossing time; a tracer's rise between rest
    samples over the run, or above Gamma 5 its rise time by the surface rule (there the bed
    rests in a few periods of 24 and flies over several, so the rise over a fixed run reads
    the flight's phase: those runs go to their arrival)."""
    if answer != "auto":
        return answer
    if case == "bidisperse4":
        return "rise_time_surface_periods"
    return "rise_time_study_rule_periods" if gamma > 5.0 else "rise"


def answer_name(col: str, case: str, periods: int) -> str:
    if col == "rise":
        return f"rise in {periods} T (d)"
    if col == "rise_time_study_rule_periods":
        return "rise time, the study's rule (T)"
    return "crossing time (T)" if case == "bidisperse4" else "rise time, surface rule (T)"


def paired(df: pd.DataFrame, case: str, col: str | None = None) -> list[dict]:
    col = col or answer_column(df, case)
    by = {s: g.set_index("seed") for s, g in df.groupby("setting")}
    # The spread a lever is held to: the study's seed-to-seed sd; where the study's settings
    # did not shake this case, thesis-fast's (the setting every lever is applied to), named.
    spread_of = "study" if "study" in by and len(by["study"]) > 1 else "fast"
    study_sd = (float(by[spread_of][col].dropna().std(ddof=1)) if spread_of in by
                else float("nan"))
    out = []
    for a, b, what in PAIRS:
        if a not in by or b not in by:
            continue
        # A seed whose run did not arrive in either setting is left out of the pair (and
        # counted: `censored`).
        common = sorted(set(by[a].index) & set(by[b].index))
        seeds = [s for s in common if np.isfinite(by[a].loc[s, col])
                 and np.isfinite(by[b].loc[s, col])]
        censored = len(common) - len(seeds)
        if len(seeds) < 2:
            continue
        d = np.array([by[a].loc[s, col] - by[b].loc[s, col] for s in seeds], float)
        n = len(d)
        mean, sd = float(d.mean()), float(d.std(ddof=1))
        half = T975[n - 1] * sd / np.sqrt(n)
        if a in OWN_BED or b in OWN_BED:
            # Beds of its own: the two settings' seeds are independent samples (Welch).
            xa, xb = by[a][col].to_numpy(float), by[b][col].to_numpy(float)
            va, vb = xa.var(ddof=1) / len(xa), xb.var(ddof=1) / len(xb)
            dof = (va + vb) ** 2 / (va ** 2 / (len(xa) - 1) + vb ** 2 / (len(xb) - 1))
            mean, sd = float(xa.mean() - xb.mean()), float(np.sqrt(va + vb))
            half = T975[max(1, min(9, int(dof)))] * sd
            seeds = sorted(set(by[a].index) | set(by[b].index))
            d = np.array([], float)
            n = len(xa)
        # The CPU ratio from the shakes of this run where both have them (the machine's load
        # then was the same for both), else from all the paired ones, flagged: shakes of
        # different runs ran under different loads, and their CPU seconds are not comparable.
        both = [s for s in seeds if s in by[a].index and s in by[b].index]
        fresh = [s for s in both if by[a].loc[s, "source"] == by[b].loc[s, "source"]
                 == "this run"]
        cpu = float(by[b].loc[fresh or both, "cpu_s"].mean()
                    / by[a].loc[fresh or both, "cpu_s"].mean())
        if n < 3:
            verdict = f"too few seeds to tell ({n})"
        elif not np.isfinite(study_sd):
            verdict = "no seed spread to compare with"
        elif abs(mean) >= study_sd:
            verdict = "outside the spread"
        elif mean - half > 0 or mean + half < 0:
            verdict = "inside the spread, biased"
        else:
            verdict = "inside the spread"
        out.append({"setting": a, "against": b, "what": what, "seeds": seeds, "n": n,
                    "differences": d.tolist(), "mean": mean, "sd": sd, "ci_low": mean - half,
                    "ci_high": mean + half, "study_sd": study_sd, "spread_of": spread_of,
                    "censored": censored,
                    "speedup": cpu, "speedup_side_by_side": bool(fresh),
                    "verdict": verdict})
    return out


def markdown(df: pd.DataFrame, pairs: list[dict], case: str, periods: int,
             gamma: float, col: str | None = None) -> str:
    col = col or answer_column(df, case)
    unit = "d" if col == "rise" else "T"
    name = answer_name(col, case, periods)
    # Where grains were lost, how: over the rim / through the box's top, per seed.
    routes = ("lost_over_rim" in df and "lost_through_top" in df
              and (df["lost_over_rim"].fillna(0) + df["lost_through_top"].fillna(0)).sum() > 0)
    lines = [f"Case {case}, Gamma {gamma:g}, {periods} periods; the answer: {name}.", "",
             "| setting | seeds | " + name + ", per seed | mean ± sd | CPU s a run (mean) |"
             + (" grains lost over the rim / through the top, per seed |" if routes else ""),
             "|---|---|---|---|---|" + ("---|" if routes else "")]
    for setting, g in df.groupby("setting", sort=False):
        g = g.sort_values("seed")
        lost = (" " + ", ".join("?" if not np.isfinite(r) else f"{r:.0f}/{t:.0f}"
                                for r, t in zip(g["lost_over_rim"], g["lost_through_top"]))
                + " |") if routes else ""
        lines.append(f"| {setting} | {', '.join(str(int(s)) for s in g['seed'])} | "
                     + ", ".join(f"{v:.2f}" if np.isfinite(v) else "not arrived"
                                 for v in g[col]) + " | "
                     f"{g[col].mean():.2f} ± {g[col].std(ddof=1):.2f} | {g['cpu_s'].mean():.0f} |"
                     + lost)
    lines += ["", "| lever | against | seeds | differences, per seed | mean ± sd | 95 % interval | "
              "the seed sd held to | CPU speed-up | verdict |", "|---|---|---|---|---|---|---|---|---|"]
    for p in pairs:
        n = f"{p['n']}" + (f" ({p['censored']} not arrived, left out)" if p.get("censored")
                           else "")
        lines.append(f"| {p['what']} | {p['against']} | {n} | "
                     + ", ".join(f"{v:+.2f}" for v in p["differences"])
                     + f" | {p['mean']:+.2f} ± {p['sd']:.2f} {unit} | [{p['ci_low']:+.2f}, "
                     f"{p['ci_high']:+.2f}] | {p['study_sd']:.2f} ({p['spread_of']}) | {p['speedup']:.2f}"
                     + ("" if p.get("speedup_side_by_side", True)
                        else " (shakes of other runs, other loads: not a measured speed-up)")
                     + " | "
                     f"{p['verdict']} |")
    src = df.groupby("source").size().to_dict()
    lines += ["", "Sources: " + ", ".join(f"{v} shakes {k}" for k, v in src.items()) + "."]
    return "\n".join(lines) + "\n"


def reproduced(df: pd.DataFrame, case: str, gamma: float, col: str | None = None) -> str:
    """How the shakes present both here and in the committed table agree."""
    old = committed(case, gamma)
    col = col or answer_column(df, case)
    if col not in old:
        return ""
    here = df[df["source"] == "this run"]
    both = [(r.setting, r.seed, getattr(r, col), float(old[(old.setting == r.setting)
                                                           & (old.seed == r.seed)][col].iloc[0]))
            for r in here.itertuples()
            if len(old) and len(old[(old.setting == r.setting) & (old.seed == r.seed)])]
    if not both:
        return ""
    worst = max(abs(a - b) for _, _, a, b in both)
    return (f"Shakes run again on the re-settled beds against the committed ones: {len(both)} "
            f"({', '.join(f'{s} seed {int(k)}' for s, k, _, _ in both)}), largest difference "
            f"{worst:.2g}.\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--periods", type=int, default=24)
    ap.add_argument("--case", default="tracer4", choices=sorted(fv.CASES))
    ap.add_argument("--gamma", type=float, default=3.0)
    ap.add_argument("--early-stop", type=int, default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "study" / "levers")
    ap.add_argument("--answer", default="auto", choices=["auto", "rise", "rise_time_surface_periods",
                             "rise_time_study_rule_periods"],
                    help="the answer compared (auto: the crossing time of a bidisperse bed, "
                         "a tracer's rise between rest samples, above Gamma 5 its rise time "
                         "by the study's rule)")
    args = ap.parse_args(argv)
    df = gather(args.work, args.seeds, args.periods, args.case, args.gamma, args.early_stop)
    if not len(df):
        print("no shakes found", file=sys.stderr)
        return 1
    col = answer_column(df, args.case, args.answer, args.gamma)
    pairs = paired(df, args.case, col)
    text = markdown(df, pairs, args.case, args.periods, args.gamma, col) + "\n" + reproduced(
        df, args.case, args.gamma, col)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = f"levers_{args.case}" + ("" if args.gamma == 3.0 else f"_gamma{args.gamma:g}")
    df.to_csv(args.out / f"{stem}.csv", index=False, float_format="%.6g")
    (args.out / f"{stem}.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

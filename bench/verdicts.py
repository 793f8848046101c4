"""The verdict of every row of docs/findings.md, from the tests of nutshake.measure.comparisons
on the committed full-size seeds.

    .venv/bin/python bench/verdicts.py [--out docs/study/verdicts]

Each row's statement is broken into the claims the runs can test:

- a comparison of two settings over their seeds ("the 4 d tracer before the 3 d one at Gamma
  3"): Welch's t-test, the paired t-test where both shake the same settled beds (a Gamma or
  amplitude sweep), the log-rank test where a seed is censored; reproduced, contradicted or
  inconclusive at the 5 % level (with the seeds a side that would decide it at the spreads
  measured, and their CPU hours); a setting with one seed has no test;
- a claim about every run ("no tracer rises at Gamma 1", "the 3 d tracer stays"): reproduced
  where every seed shows it (three or more), contradicted where every seed shows the opposite,
  inconclusive where they split or fewer than three ran.

A row's word: contradicted if any of its claims is, reproduced if all of them are, else
inconclusive; not tested where no run measures it. Writes claims.csv (a claim a line),
rows.csv (a row a line) and verdicts.md.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd

from comparisons import CROSSING, ROOT, TRACER
from nutshake.io import layout
from nutshake.measure import comparisons as tests
from nutshake.io.readers import read_table

STUDY = ROOT / "docs" / "study"
# The committed seeds of config/thesis-fast.yaml: docs/study/thesis-fast-seed<n>, by n.
SEED_FOLDERS = {int(p.name[len("thesis-fast-seed"):]): p
                for p in sorted(STUDY.glob("thesis-fast-seed*"))
                if p.name[len("thesis-fast-seed"):].isdigit()}
AFTER = STUDY / "after-arrival" / "runs.csv"
SEEDS = STUDY / "seeds" / "seeds.csv"
CHANNEL = SEED_FOLDERS[1] / "central_channel.md"
GAMMAS = (2.0, 3.0, 4.7008, 5.0, 9.0)


def _table(folder: Path, exp: str) -> pd.DataFrame:
    """An experiment's rows in one seed folder: its table, or its runs' rows where it has none."""
    path = Path(layout.experiment_table(exp, folder))
    if path.exists():
        return pd.read_csv(path)
    rows = sorted(Path(layout.experiment_dir(exp, folder)).glob(f"{layout.RUNS}/*/"
                                                                 f"{layout.SEGREGATION}"))
    return pd.concat([read_table(p) for p in rows], ignore_index=True) if rows else pd.DataFrame()


def seeds(exp: str) -> pd.DataFrame:
    parts = []
    for n, folder in SEED_FOLDERS.items():
        t = _table(folder, exp)
        if not t.empty:
            parts.append(t.assign(seed=n))
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def side(table: pd.DataFrame, where: dict, answer) -> pd.DataFrame:
    """The seeds of one setting: seed, value (the answer, or the run's end if censored), done."""
    g = table
    for key, value in where.items():
        col = next(c for c in (key, key.replace(".", "_"), key.split(".")[-1]) if c in g)
        g = g[np.isclose(g[col].astype(float), value)]
    done, measure = answer
    d = g[done].astype(bool).to_numpy()
    v = np.where(d, g[measure].astype(float), g["periods_run"].astype(float))
    return pd.DataFrame({"seed": g["seed"].to_numpy(), "value": v, "done": d})


def seed_cpu_h(exp: str, setting: str) -> float:
    s = pd.read_csv(SEEDS)
    hit = s[(s["experiment"] == exp) & (s["setting"] == setting)]
    return float(hit["cpu_h_a_seed"].iloc[0]) if len(hit) else math.nan


def compare_claim(row, claim, a: pd.DataFrame, b: pd.DataFrame, expected="a", paired=False,
                  cost=math.nan, null=False) -> dict:
    """A comparison claim: the test, p, the verdict and what would decide it. ``null``: the
    statement is that the two do not differ; a difference the test finds contradicts it, and
    none found leaves it inconclusive (no test shows two settings equal)."""
    if paired:
        both = sorted(set(a["seed"]) & set(b["seed"]))
        a, b = (x.set_index("seed").loc[both].reset_index() for x in (a, b))
    r = tests.compare(a["value"], a["done"], b["value"], b["done"], is_paired=paired)
    word = tests.verdict(r, expected)
    if null and word in ("reproduced", "contradicted"):
        word = "contradicted"
    more, n = "", None
    if word == "not tested" and len(a) and len(b):
        word, more, n = "inconclusive", "one seed a side: no test; a second seed of each", 2
    elif word == "inconclusive" and r["test"] != "log-rank":
        n = tests.seeds_to_decide(a["value"], b["value"])
        more = f"{n} seeds a side" if n else "not within 10 seeds a side"
    elif word == "inconclusive":
        more = "censored seeds: more seeds, or runs long enough to answer"
    if n and math.isfinite(cost):
        more += f", about {cost * (2 * n - len(a) - len(b)):.1f} CPU h"
    return {"row": row, "claim": claim, "kind": "comparison", "test": r["test"],
            "p": r["p"], "a": _cell(a), "b": _cell(b), "verdict": word, "would_decide": more}


def _cell(s: pd.DataFrame) -> str:
    done = s[s["done"]]["value"]
    mean = f"{done.mean():.2f}" if len(done) else "–"
    return f"{mean} ({int(s['done'].sum())}/{len(s)})"


def count_claim(row, claim, shown: list[bool], opposite: list[bool] | None = None,
                would_decide="") -> dict:
    """A claim about every run: ``shown`` per run (does it show the statement?)."""
    opposite = [not s for s in shown] if opposite is None else opposite
    n = len(shown)
    word = ("reproduced" if n >= 3 and all(shown) else
            "contradicted" if n >= 3 and all(opposite) else "inconclusive")
    if n == 0:
        word = "not tested"
    return {"row": row, "claim": claim, "kind": "every run", "test": f"{sum(shown)} of {n}",
            "p": math.nan, "a": "", "b": "", "verdict": word,
            "would_decide": would_decide if word == "inconclusive" else ""}


def _tracer(table, size, at, key="vibration.gamma"):
    return side(table, {"tracer.diameter": size, key: at}, TRACER)


def size_claims(exp_1: pd.DataFrame) -> list[dict]:
    """Rows 3-5: the rise falls with Gamma (paired: one bed per size and seed); the larger
    tracer first at each Gamma (rows 4); the exception at Gamma 5 and 4.70 (row 5)."""
    out = []
    for size in (2.0, 3.0, 4.0):
        # Each step of this sweep, and the study's own 3 -> 5 (it has no 4.70).
        for lo, hi in list(zip(GAMMAS, GAMMAS[1:])) + [(3.0, 5.0)]:
            setting = f"tracer{size:g}_gamma{hi:g}"
            out.append(compare_claim("3", f"{size:g} d: Gamma {hi:g} before {lo:g}",
                                     _tracer(exp_1, size, hi), _tracer(exp_1, size, lo),
                                     paired=True, cost=seed_cpu_h("tracer_gamma", setting)))
    for g in GAMMAS:
        for big, small in ((4.0, 3.0), (3.0, 2.0)):
            cost = np.nanmean([seed_cpu_h("tracer_gamma", f"tracer{s:g}_gamma{g:g}")
                               for s in (big, small)])
            out.append(compare_claim("4", f"Gamma {g:g}: {big:g} d before {small:g} d",
                                     _tracer(exp_1, big, g), _tracer(exp_1, small, g),
                                     cost=cost))
    for g in (4.7008, 5.0):
        cost = np.nanmean([seed_cpu_h("tracer_gamma", f"tracer{s:g}_gamma{g:g}")
                           for s in (3.0, 4.0)])
        out.append(compare_claim("5", f"Gamma {g:g}: the exception, 3 d before 4 d",
                                 _tracer(exp_1, 3.0, g), _tracer(exp_1, 4.0, g), cost=cost))
    return out


def every_run_claims(exp_1: pd.DataFrame, bidisperse: pd.DataFrame) -> list[dict]:
    """Rows 1, 2, 10, 14: statements about every run."""
    g1 = exp_1[np.isclose(exp_1["gamma"], 1.0)]
    g2 = exp_1[np.isclose(exp_1["gamma"], 2.0)]
    out = [count_claim("1", "Gamma 1: no tracer rises (2, 3, 4 d)",
                       [not a for a in g1["arrived_surface"].astype(bool)]),
           count_claim("2", "Gamma 2: every tracer rises (2, 3, 4 d)",
                       list(g2["arrived_surface"].astype(bool)))]
    channel = pd.read_csv(CHANNEL, sep="|", skiprows=[1], skipinitialspace=True).iloc[:, 1:-1]
    channel.columns = [c.strip() for c in channel.columns]
    exp1 = channel[channel["experiment"].str.strip() == "tracer_gamma"]
    central = exp1[[c for c in channel.columns if c.startswith("share")][0]].astype(float)
    out.append(count_claim("10", "experiment 1 (seed 1): every arrived tracer rose within the "
                           "central third", list(central >= 0.999)))
    b1 = bidisperse[np.isclose(bidisperse["gamma"], 1.0)]
    b2 = bidisperse[bidisperse["gamma"] >= 2.0]
    out += [count_claim("14", "Gamma 1: no size ratio crosses", [not c for c in
                                                                  b1["crossed"].astype(bool)]),
            count_claim("14", "Gamma 2-9: every size ratio crosses (runs with a result)",
                        list(b2["crossed"].astype(bool)))]
    return out


def after_claims() -> list[dict]:
    """Rows 6 and 7 on the runs followed past the arrival; rows 15 and 16's plateaus."""
    a = pd.read_csv(AFTER)
    a["case"] = a["run"].str.split("/").str[1].str.replace(r"_seed\d+$", "", regex=True)
    a["where"] = a["experiment"].str.replace("window_", "arrival_")

    def verdicts(where, case):
        return list(a[(a["where"] == where) & (a["case"] == case)]["after_verdict"])
    out = []
    for where, case, label in (("arrival_tracer_gamma3", "tracer3", "3 d, Gamma 3"),
                               ("arrival_tracer_gamma3", "tracer4", "4 d, Gamma 3"),
                               ("arrival_tracer_gamma2", "tracer3", "3 d, Gamma 2")):
        v = verdicts(where, case)
        out.append(count_claim("6", f"{label}: stays at the surface",
                               [x == "stays" for x in v], [x == "leaves" for x in v]))
    v = verdicts("arrival_tracer_gamma3", "tracer2")
    out.append(count_claim("7", "2 d, Gamma 3: rides the rolls (does not stay)",
                           [x != "stays" for x in v], [x == "stays" for x in v]))
    v = verdicts("arrival_tracer_gamma2", "tracer2")
    out.append(count_claim("7", "2 d, Gamma 2: sinks back", [x == "leaves" for x in v],
                           [x == "stays" for x in v]))
    out.append(count_claim("7", "2 d, Gamma 2: rises again after sinking", [False] * len(v),
                           [False] * len(v), "runs about 300 periods past the arrival, about "
                           "0.7 CPU h a seed (none rose again within 88 periods)"))
    out += plateau_claims(a)
    return out


def _after_side(a: pd.DataFrame, where: str, case: str, column: str) -> pd.DataFrame:
    g = a[(a["where"] == where) & (a["case"] == case)]
    done = g[column].notna().to_numpy()
    return pd.DataFrame({"seed": g["seed"].to_numpy(), "value": g[column].astype(float),
                         "done": done})


def _after_cost(a: pd.DataFrame, *cases) -> float:
    """The CPU hours of a seed of these runs followed past the arrival (their shakes)."""
    g = a[[(w, c) in cases for w, c in zip(a["where"], a["case"])]]
    return float((g["seconds_per_period"] * g["periods_run"]).mean() / 3600.0)


def plateau_claims(a: pd.DataFrame) -> list[dict]:
    """Rows 15, 16 after the arrival: the plateau of the separation (larger: further) and, for
    the grain friction, the crossing (size ratio 4 at Gamma 3; friction 0.5 is the Gamma
    sweep's run). Each setting its own beds: Welch's test."""
    out = []
    for big, small in ((4, 3), (3, 2)):
        hi, lo = (_after_side(a, "arrival_bidisperse_gamma3", f"large{r}", "plateau_separation")
                  for r in (big, small))
        cost = _after_cost(a, *(("arrival_bidisperse_gamma3", f"large{r}") for r in (big, small)))
        out.append(compare_claim("15", f"Gamma 3: ratio {big} separates further than {small}",
                                 lo, hi, expected="a", cost=cost))
    friction = {0.5: ("arrival_bidisperse_gamma3", "large4")}
    friction.update({m: ("arrival_bidisperse_grain_friction", f"mu_gg{m:g}")
                     for m in (0.3, 0.7, 0.9)})
    for lo, hi in ((0.3, 0.5), (0.5, 0.7), (0.7, 0.9)):
        cost = _after_cost(a, friction[lo], friction[hi])
        out.append(compare_claim("16", f"grain friction {hi:g} crosses before {lo:g}",
                                 _after_side(a, *friction[hi], "arrival_periods"),
                                 _after_side(a, *friction[lo], "arrival_periods"), cost=cost))
        out.append(compare_claim("16", f"grain friction {hi:g} separates further than {lo:g}",
                                 _after_side(a, *friction[lo], "plateau_separation"),
                                 _after_side(a, *friction[hi], "plateau_separation"),
                                 cost=cost))
    return out


def crossing_claims(bidisperse: pd.DataFrame) -> list[dict]:
    """Row 15: the larger size ratio crosses first, at each Gamma (different beds: Welch)."""
    out = []
    for g in (2.0, 3.0, 5.0, 9.0):
        for big, small in ((4.0, 3.0), (3.0, 2.0)):
            cost = np.nanmean([seed_cpu_h("bidisperse_gamma", f"large{s:g}_gamma{g:g}")
                               for s in (big, small)])
            sides = [side(bidisperse, {"large.grain_diameter": s, "vibration.gamma": g},
                          CROSSING) for s in (big, small)]
            out.append(compare_claim("15", f"Gamma {g:g}: ratio {big:g} crosses before "
                                     f"{small:g}", *sides, cost=cost))
    return out


def wall_claims(wall: pd.DataFrame) -> list[dict]:
    """Rows 11 and 13: the tracer's rise against the grain-wall friction (own beds: Welch,
    log-rank where a seed did not arrive)."""
    out = []
    key = "contact.friction_grain_wall"
    for size in (2.0, 3.0, 4.0):
        cost = seed_cpu_h("tracer_wall_friction", f"tracer{size:g}_mu_gw0.3")
        for lo, hi, row in ((0.3, 0.5, "11"), (0.1, 0.3, "11"), (0.1, 0.5, "13")):
            what = (f"{size:g} d: wall friction {hi:g} before {lo:g}" if row == "11" else
                    f"{size:g} d: slow at wall friction 0.1 (after 0.5)")
            out.append(compare_claim(row, what, _tracer(wall, size, hi, key),
                                     _tracer(wall, size, lo, key), cost=cost))
    out.append(count_claim("13", "wall friction 0.1: the convection asymmetric", [], [],
                           ""))
    return out


def one_seed_claims(exp_1: pd.DataFrame) -> list[dict]:
    """Rows 8, 9, 17, 18: the amplitude sweeps and the bidisperse wall friction, one seed."""
    amp = seeds("tracer_amplitude")
    # The amplitude sweep's A = 2 d is experiment 1's Gamma 3 run (the same simulation).
    at2 = exp_1[np.isclose(exp_1["gamma"], 3.0)].assign(amplitude=2.0)
    amp = pd.concat([amp, at2], ignore_index=True)
    key, out = "vibration.amplitude", []
    steps = (0.7, 1.2, 2.0, 2.7, 6.0)
    for size in (2.0, 3.0, 4.0):
        for lo, hi in zip(steps, steps[1:]):
            out.append(compare_claim("8", f"{size:g} d: A = {hi:g} d before {lo:g} d",
                                     _tracer(amp, size, hi, key), _tracer(amp, size, lo, key)))
    # The gap between sizes, 2 d against 4 d: a difference of single runs at each amplitude.
    for a, null in ((2.0, False), (6.0, True)):
        what = "the gap gone (2 d with 4 d)" if null else "the 4 d tracer before the 2 d"
        out.append(compare_claim("9", f"A = {a:g} d: {what}", _tracer(amp, 4.0, a, key),
                                 _tracer(amp, 2.0, a, key), null=null))
    wall = seeds("bidisperse_wall_friction")
    for mu in (0.1, 0.3):
        out.append(compare_claim("17", f"wall friction {mu:g} against 0.5: no effect on the "
                                 "crossing", *(side(wall, {"contact.friction_grain_wall": m},
                                                    CROSSING) for m in (0.5, mu)), null=True))
    bamp = seeds("bidisperse_amplitude")
    for lo, hi in zip(steps, steps[1:]):
        out.append(compare_claim("18", f"ratio 4, Gamma 3: A = {hi:g} d crosses before {lo:g}",
                                 *(side(bamp, {key: a}, CROSSING) for a in (hi, lo))))
    out.append(count_claim("12", "the rise saturates from wall friction 0.7 (under the study's "
                           "rule 0.7 and 0.9 are the 0.5 run: nothing measured)", [], []))
    return out


def all_claims() -> list[dict]:
    exp_1, bidisperse = seeds("tracer_gamma"), seeds("bidisperse_gamma")
    return (every_run_claims(exp_1, bidisperse) + size_claims(exp_1) + after_claims()
            + crossing_claims(bidisperse) + wall_claims(seeds("tracer_wall_friction"))
            + one_seed_claims(exp_1))


def row_verdicts(claims: pd.DataFrame) -> pd.DataFrame:
    """A row's word (module docstring) and its tally."""
    rows = []
    for row, g in claims.groupby("row", sort=False):
        words = list(g["verdict"])
        tested = [w for w in words if w != "not tested"]
        word = ("not tested" if not tested else "contradicted" if "contradicted" in words
                else "reproduced" if all(w == "reproduced" for w in tested)
                and len(tested) == len(words) else "inconclusive")
        tally = ", ".join(f"{words.count(w)} {w}" for w in tests.VERDICTS if words.count(w))
        rows.append({"row": row, "verdict": word, "claims": len(words), "tally": tally})
    return pd.DataFrame(rows).sort_values("row", key=lambda r: r.astype(int))


def markdown(claims: pd.DataFrame, rows: pd.DataFrame) -> str:
    lines = ["| row | verdict | claims |", "|---|---|---|"]
    lines += [f"| {r.row} | **{r.verdict}** | {r.tally} |" for r in rows.itertuples()]
    lines += ["", "| row | claim | test | p | A | B | verdict | would decide it |",
              "|---|---|---|---|---|---|---|---|"]
    for c in claims.itertuples():
        p = _p(c.p).removeprefix("p = ").removeprefix("p ")
        lines.append(f"| {c.row} | {c.claim} | {c.test} | {p} | {c.a} | {c.b} | {c.verdict} | "
                     f"{c.would_decide} |")
    return "\n".join(lines) + "\n"


BEGIN, END = "<!-- claims: bench/verdicts.py -->", "<!-- /claims -->"


def _p(p: float) -> str:
    return "" if not math.isfinite(p) else "p < 0.001" if p < 0.001 else f"p = {p:.3f}"


def _claim_line(c) -> str:
    p = f", {_p(c.p)}" if math.isfinite(c.p) else ""
    sides = f": {c.a} against {c.b}" if c.a else ""
    more = f"; would decide it: {c.would_decide}" if c.would_decide else ""
    return f"{c.claim} ({c.test}{p}{sides}){more}"


def findings_block(claims: pd.DataFrame, rows: pd.DataFrame) -> str:
    """The claims of each row by verdict, as docs/findings.md prints them."""
    lines = [BEGIN, ""]
    for r in rows.itertuples():
        g = claims[claims["row"] == r.row]
        parts = [f"**{w}**: " + "; ".join(_claim_line(c) for c in g[g["verdict"] == w]
                                         .itertuples())
                 for w in tests.VERDICTS if (g["verdict"] == w).any()]
        lines.append(f"- Row {r.row}, **{r.verdict}**. " + " ".join(p + "." for p in parts))
    return "\n".join(lines + ["", END])


def rewrite_findings(path: Path, claims: pd.DataFrame, rows: pd.DataFrame) -> str:
    """docs/findings.md with its rows' verdict cells and the claims block made anew."""
    text = path.read_text()
    word = dict(zip(rows["row"].astype(str), rows["verdict"]))
    tally = dict(zip(rows["row"].astype(str), rows["tally"]))
    out, table = [], False
    for line in text.splitlines():
        if line.startswith("| # | the study's statement"):
            table = True
        elif table and not line.startswith("|"):
            table = False
        cells = line.split(" | ")
        if table and line.startswith("| ") and cells[0][2:] in word:
            cells[-1] = f"**{word[cells[0][2:]]}** ({tally[cells[0][2:]]}) |"
            line = " | ".join(cells)
        out.append(line)
    text = "\n".join(out) + "\n"
    head, rest = text.split(BEGIN, 1)
    return head + findings_block(claims, rows) + rest.split(END, 1)[1]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--findings", type=Path, default=None,
                   help="rewrite this docs/findings.md's verdict cells and claims block")
    args = p.parse_args(argv)
    claims = pd.DataFrame(all_claims())
    rows = row_verdicts(claims)
    text = markdown(claims, rows)
    print(text)
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        claims.to_csv(args.out / "claims.csv", index=False, float_format="%.6g")
        rows.to_csv(args.out / "rows.csv", index=False)
        (args.out / "verdicts.md").write_text(text)
    if args.findings:
        args.findings.write_text(rewrite_findings(args.findings, claims, rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

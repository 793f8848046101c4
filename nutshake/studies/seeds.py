"""Seeds until each answer is decided: the config's ``seeds`` (min, max, target), round by round.

A setting is an experiment's run without its seed (``tracer3_gamma2``). Every setting first
runs ``seeds.min`` seeds; after each round the answer of each setting whose seeds have all
finished gets its 95 % interval (:func:`nutshake.measure.intervals.answer_interval`: Student's
where every seed answered, the Kaplan-Meier median's band where some were censored); a setting
whose interval is wider than the target gets more seeds (as many as its measured spread says the
target needs, at least one, at most ``seeds.max``), recorded in ``<experiment>/seeds.json``
beside its results. The workflow reads that record (a plain ``snakemake all`` runs the seeds it
holds), so an interrupted loop resumes where it stopped and a finished seed never runs again:
seeds are numbered 1, 2, ... and only appended.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Mapping

import pandas as pd

from nutshake.derive.experiments import Experiment, setting_of
from nutshake.io import layout
from nutshake.io.readers import read_seed_counts as read_counts
from nutshake.io.files import atomic_write_json
from nutshake.measure.intervals import answer_interval, seeds_needed, target_met
from nutshake.measure.rules import CROSSING_RULE, RULES_BY_NAME


def write_counts(results: str | Path, experiment: str, counts: Mapping[str, int],
                 rows: list[dict] | None = None) -> Path:
    """Record the seeds given to each setting of an experiment (and the round's intervals)."""
    path = Path(layout.experiment_file(experiment, layout.SEED_RECORD, Path(results)))
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(path, {"seeds": dict(sorted(counts.items())), "round": rows or []})
    return path


def _answer_columns(exp: Experiment, seeding: Mapping) -> tuple[str, str]:
    rule = RULES_BY_NAME[seeding["answer"]] if exp.scene_kind == "tracer" else CROSSING_RULE
    return rule.answered, rule.measure


def _interval_of(rows: pd.DataFrame, answered: str, measure: str) -> dict:
    done = rows[answered].astype(bool).to_numpy()
    times = rows[measure].where(rows[answered].astype(bool), rows["periods_run"]).astype(float)
    return answer_interval(times.to_numpy(), done)


def decide(exp: Experiment, table: pd.DataFrame | None, seeding: Mapping,
           counts: Mapping[str, int]) -> tuple[dict[str, int], list[dict]]:
    """One round's decision for an experiment: the seeds each setting is given next, and a row
    per setting (and per bed state where its seeds split) with n, the interval and the
    decision. ``table``: the experiment's table (a row per finished run), or None."""
    answered, measure = _answer_columns(exp, seeding)
    lo, hi = seeding["min"], seeding["max"]
    settings: dict[str, list] = {}
    for run in exp.runs:
        settings.setdefault(setting_of(run), []).append(run.name)
    new, rows = {}, []
    for setting, names in settings.items():
        n = min(max(int(counts.get(setting, lo)), lo), hi)
        have = (table[table["run"].isin(names)] if table is not None and "run" in table
                else pd.DataFrame())
        row = {"experiment": exp.name, "setting": setting, "seeds": n, "finished": len(have)}
        new[setting] = n
        if len(have) < n or answered not in have:
            rows.append({**row, "decision": "waiting for its seeds"})
            continue
        iv = _interval_of(have, answered, measure)
        row.update({k: iv[k] for k in ("answered", "censored", "estimate", "low", "high",
                                       "half_width", "method")})
        target = seeding["target"] * (iv["estimate"] if seeding["target_unit"] == "relative"
                                      else 1.0)
        if target_met(iv, seeding["target"], seeding["target_unit"]):
            row["decision"] = "decided"
        elif n >= hi:
            row["decision"] = f"undecided at seeds.max ({hi})"
        else:
            sd = (float(have[measure].astype(float).std(ddof=1)) if iv["method"] == "t"
                  else math.nan)
            want = seeds_needed(sd, target, n + 1, hi) if math.isfinite(target) else n + 1
            new[setting] = max(n + 1, want)
            row["decision"] = f"add {new[setting] - n} seed(s)"
        rows.append(row)
        if "state" in have and have["state"].nunique() > 1:
            for state, sub in have.groupby(have["state"].fillna("unknown")):
                s = _interval_of(sub, answered, measure)
                rows.append({"experiment": exp.name, "setting": setting, "state": state,
                             "seeds": len(sub), "finished": len(sub),
                             **{k: s[k] for k in ("answered", "censored", "estimate", "low",
                                                  "high", "half_width", "method")},
                             "decision": "(the seeds in this state)"})
    return new, rows


def read_table(results: str | Path, experiment: str) -> pd.DataFrame | None:
    path = Path(layout.experiment_table(experiment, Path(results)))
    return pd.read_csv(path) if path.exists() else None


def run_rounds(load: Callable[[dict], dict[str, Experiment]], seeding: Mapping,
               run_round: Callable[[dict[str, Experiment]], int], results: str | Path,
               rounds: int = 20, say: Callable[[str], None] = print) -> list[dict]:
    """The loop: expand the experiments with the seeds recorded (``load(counts)``), run them
    (``run_round``: the pipeline, or a test's stand-in, returning 0 when every run finished),
    decide, record, and again until no setting is given a seed more (or ``rounds`` rounds).
    Returns the last round's rows."""
    rows: list[dict] = []
    for k in range(1, rounds + 1):
        counts = read_counts(results)
        experiments = load(counts)
        rc = run_round(experiments)
        if rc != 0:
            raise RuntimeError(f"round {k}: the pipeline failed (exit code {rc}); the seeds "
                               f"recorded so far are kept: run again to resume")
        rows = []
        for name, exp in experiments.items():
            new, exp_rows = decide(exp, read_table(results, name), seeding,
                                   counts.get(name, {}))
            write_counts(results, name, new, exp_rows)
            rows += exp_rows
        added = [r for r in rows if str(r.get("decision", "")).startswith("add")]
        say(f"nutshake seeds: round {k}: {len(added)} setting(s) given more seeds")
        if not added:
            return rows
    return rows


def round_table(rows: list[dict]) -> str:
    """The round's rows as a markdown table."""
    head = ("| experiment | setting | state | seeds | answered | estimate (T) | 95 % interval "
            "(T) | half-width | method | decision |\n|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        est = r.get("estimate", math.nan)
        lo, hi = r.get("low", math.nan), r.get("high", math.nan)
        half = r.get("half_width", math.nan)
        lines.append(
            f"| {r['experiment']} | {r['setting']} | {r.get('state', '')} | {r['seeds']} | "
            f"{r.get('answered', '-')} | {est:.1f} | {lo:.1f} - {hi:.1f} | {half:.2f} | "
            f"{r.get('method', '-')} | {r['decision']} |")
    return "\n".join(lines)


def predicted_seeds(spread: float, target: float, n_max: int) -> int:
    """The seeds a setting whose seeds spread by ``spread`` (sd, T) needs for a target
    half-width ``target`` (T): the plan's estimate before any run."""
    return seeds_needed(spread, target, 2, n_max)

"""Experiment tables: one row per run with the swept values, and the summary over seeds."""
from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from nutshake.derive.experiments import GROUP_KEYS
from nutshake.io import layout
from nutshake.io.files import atomic_path
from nutshake.measure.intervals import answer_interval
from nutshake.measure.rules import CROSSING_RULE, DEFINITIONS, RULES_BY_NAME, is_tracer
from nutshake.measure.survival import median_answer


def experiment_table(result_files: Sequence[str], runs: Sequence, swept: Sequence[str],
                     table_out: str | Path, summary_out: str | Path) -> pd.DataFrame:
    """``runs`` are [name, bed, {swept key: value}] or [name, bed, values, simulated as] in
    the order of ``result_files``: a run that is the very simulation of another (the
    pipeline's SAME) is that one's result under its own name, with ``simulated_as`` naming
    the run that was shaken."""
    rows = []
    for path, (name, bed, values, *same) in zip(result_files, runs):
        row = pd.read_csv(path).iloc[0].to_dict()
        row["run"] = name
        row["bed"] = bed
        for k in swept:
            row[k] = values[k]
        row["simulated_as"] = same[0] if same and same[0] else ""
        rows.append(row)
    table = pd.DataFrame(rows)
    front = ["run", "bed", *swept, "simulated_as"]
    table = table[front + [c for c in table.columns if c not in front]]
    summary = summarise(table, swept)
    for df, out in ((table, table_out), (summary, summary_out)):
        with atomic_path(out) as tmp:
            df.to_csv(tmp, index=False, float_format="%.6g")
    return table


def summarise(table: pd.DataFrame, swept: Sequence[str]) -> pd.DataFrame:
    """Mean and spread over the seeds of each setting; censored runs (no arrival or crossing
    within the run) are counted, not averaged as numbers."""
    keys = [k for k in swept if k != "seed"]
    defs = DEFINITIONS["tracer" if is_tracer(table) else "bidisperse"]
    groups = table.groupby(keys, sort=False) if keys else [((), table)]
    rows = []
    for key, g in groups:
        key = key if isinstance(key, tuple) else (key,)
        row = dict(zip(keys, key))
        row["runs"] = len(g)
        row["periods_run"] = int(g["periods_run"].max())
        words = []
        for arrived, measure in defs:
            if arrived not in g:        # a table of runs analysed before the rule existed
                continue
            done = g[g[arrived].astype(bool)]
            row.update({
                arrived: len(done),
                f"{measure}_mean": float(done[measure].mean()) if len(done) else np.nan,
                f"{measure}_std": float(done[measure].std(ddof=1)) if len(done) > 1 else np.nan,
                f"{measure}_min": float(done[measure].min()) if len(done) else np.nan,
                f"{measure}_max": float(done[measure].max()) if len(done) else np.nan,
            })
            # Censored runs count as "not before their last period" (Kaplan-Meier).
            km = median_answer(np.where(g[arrived].astype(bool), g[measure].astype(float),
                                        g["periods_run"].astype(float)),
                               g[arrived].astype(bool).to_numpy())
            row.update({f"{measure}_km_median": km["median"],
                        f"{measure}_km_low": km["median_low"],
                        f"{measure}_km_high": km["median_high"],
                        f"{measure}_censored": km["censored"]})
            # The 95 % interval over the seeds (Student's, or the Kaplan-Meier band where some
            # are censored: nutshake.measure.intervals), and per bed state where seeds split.
            row.update(_interval_columns(g, arrived, measure))
            n_out = len(g) - len(done)
            words.append(f"{measure.replace('_periods', '')}: {len(done)}/{len(g)} within "
                         f"{row['periods_run']} periods"
                         + (f", mean {row[f'{measure}_mean']:.1f} T" if len(done) else "")
                         + (f" ({n_out} not within)" if n_out else ""))
        if "state" in g and g["state"].notna().any():
            states = g["state"].fillna("unknown").value_counts()
            row["states"] = ", ".join(f"{k}: {v}" for k, v in states.items())
            row["state_split"] = len(states) > 1
            if len(states) > 1:
                words.append("the seeds split by the bed's state: " + "; ".join(
                    _state_words(sub, defs[0], state) for state, sub in _by_state(g)))
        row["result"] = "; ".join(words)
        if "final_separation_rel" in g:
            row["final_separation_rel_mean"] = float(g["final_separation_rel"].mean())
            row["final_separation_rel_std"] = (float(g["final_separation_rel"].std(ddof=1))
                                               if len(g) > 1 else np.nan)
            row["inverted"] = int(g["inverted"].astype(bool).sum())
        if "stays" in g:
            row["stays"] = int(g["stays"].astype(bool).sum())
        rows.append(row)
    return pd.DataFrame(rows)


def _interval_of(g: pd.DataFrame, arrived: str, measure: str) -> dict:
    done = g[arrived].astype(bool)
    return answer_interval(g[measure].where(done, g["periods_run"]).astype(float).to_numpy(),
                           done.to_numpy())


def _interval_columns(g: pd.DataFrame, arrived: str, measure: str) -> dict:
    iv = _interval_of(g, arrived, measure)
    out = {f"{measure}_interval_low": iv["low"], f"{measure}_interval_high": iv["high"],
           f"{measure}_interval_half_width": iv["half_width"],
           f"{measure}_interval_method": iv["method"]}
    if "state" in g and g["state"].nunique() > 1:
        parts = []
        for state, sub in _by_state(g):
            s = _interval_of(sub, arrived, measure)
            parts.append(f"{state}: n={s['n']}" + (f", {s['low']:.1f}-{s['high']:.1f} T"
                                                    if np.isfinite(s["half_width"]) else
                                                    ", no interval"))
        out[f"{measure}_interval_by_state"] = "; ".join(parts)
    return out


STATE_TAGS = {"no flight": "rest", "period-1": "P1", "period-2": "P2", "period-3": "P3",
              "longer": "long", "irregular": "irr", "unknown": "?"}
"""The bed's state (nutshake.measure.state) in a table cell: ``[P2]`` after the answer."""


def state_of(row: Mapping) -> str | None:
    """The run's bed state, or None for a row analysed before the state was measured."""
    value = row.get("state") if hasattr(row, "get") else None
    return value if isinstance(value, str) and value else None


def _state_words(runs: pd.DataFrame, rule: tuple[str, str], state: str | None) -> str:
    """One state's seeds of a setting: how many, how many arrived, and their mean time."""
    arrived, measure = rule
    done = runs[runs[arrived].astype(bool)][measure].astype(float)
    mean = (f", {done.mean():.1f} ± {done.std(ddof=1):.1f} T" if len(done) > 1 else
            f", {done.iloc[0]:.1f} T" if len(done) else "")
    return f"{state} {len(done)}/{len(runs)}{mean}"


def cell_text(row: Mapping, definition: str = "surface") -> str:
    """One run's answer in words, for a table in the study's units, with its bed state
    (:data:`STATE_TAGS`); ``definition`` picks the tracer's rise-time rule ("surface",
    "fixed_height": the centre at the fixed height at the rest samples, or "study_rule": the
    centre at the fixed height in the lab frame, any phase, as the study read it)."""
    text = _answer_text(row, definition)
    state = state_of(row)
    if not state:
        return text
    cycle = row.get("state_cycle") if hasattr(row, "get") else None
    tag = (f"P{int(cycle)}" if state == "longer" and cycle is not None and np.isfinite(cycle)
           and cycle > 0 else STATE_TAGS.get(state, state))
    return f"{text} [{tag}]"


def _answer_text(row: Mapping, definition: str) -> str:
    periods = int(row["periods_run"])
    if is_tracer(row):
        rule = RULES_BY_NAME[definition]
        if bool(row[rule.answered]):
            stays = "" if rule.name != "surface" or bool(row["stays"]) else " (does not stay)"
            return f"{float(row[rule.measure]):.1f} T{stays}"
        if rule.name == "surface":
            gain = float(row["final_height"]) - float(row["start_height"])
            return f"not within {periods} T (rose {gain:.2f} d)"
        if rule.name == "study_rule":
            return f"not within {periods} T"
        return f"not within {periods} T (centre at {float(row['final_height']):.2f} d)"
    sep = float(row["final_separation_rel"])
    if bool(row[CROSSING_RULE.answered]):
        return f"{float(row[CROSSING_RULE.measure]):.1f} T ({sep:+.2f} h)"
    return f"no crossing in {periods} T ({sep:+.2f} h)"


def cell_summary(runs: pd.DataFrame, definition: str = "surface") -> str:
    """The runs of one setting (seeds) in one cell: each run's answer, led, where there are
    several, by the mean ± sd of those that arrived (or crossed) and how many did."""
    if not len(runs):
        return "-"
    each = "; ".join(cell_text(r, definition) for _, r in runs.iterrows())
    if len(runs) < 2:
        return each
    done_col, value = ((RULES_BY_NAME[definition].answered, RULES_BY_NAME[definition].measure)
                       if is_tracer(runs)
                       else (CROSSING_RULE.answered, CROSSING_RULE.measure))
    parts = []
    for state, group in _by_state(runs):
        done = group[group[done_col].astype(bool)][value].astype(float)
        lead = (f"**{done.mean():.1f} ± {done.std(ddof=1):.1f} T**" if len(done) > 1 else
                f"**{done.iloc[0]:.1f} T**" if len(done) else "**none**")
        tag = f" {STATE_TAGS.get(state, state)}" if state else ""
        parts.append(f"{lead} ({len(done)} of {len(group)}{tag})")
    return f"{', '.join(parts)}: {each}"


def _by_state(runs: pd.DataFrame) -> list[tuple[str | None, pd.DataFrame]]:
    """The runs of one setting split by the bed's state, the most frequent state first; one
    group (state None) when the rows carry no state or all share one."""
    if "state" not in runs or runs["state"].isna().all() or runs["state"].nunique() < 2:
        state = runs["state"].dropna().iloc[0] if "state" in runs and \
            runs["state"].notna().any() else None
        return [(state, runs)]
    order = runs["state"].value_counts(sort=True)
    return [(str(s), runs[runs["state"] == s]) for s in order.index]


def markdown_table(table: pd.DataFrame, x_key: str | None, group_key: str | None,
                   definition: str = "surface") -> str:
    """The runs of an experiment as a markdown table: a row per group value (tracer or large
    diameter), a column per swept value; runs of several seeds share a cell. A tracer
    experiment's table gives the rise time by ``definition`` ("surface", "fixed_height" or
    "study_rule")."""
    groups = sorted(table[group_key].unique()) if group_key else [None]
    xs = sorted(table[x_key].unique()) if x_key else [None]
    head = [group_key.split(".")[-1] if group_key else ""] + [
        f"{x_key.split('.')[-1]} {x:g}" if x_key else "result" for x in xs]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for gv in groups:
        sel = table if gv is None else table[table[group_key] == gv]
        cells = [f"{gv:g} d" if gv is not None else ""]
        for xv in xs:
            runs = sel if xv is None else sel[sel[x_key] == xv]
            cells.append(cell_summary(runs, definition))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


PARTIAL = "partial table:"
"""How a table.log starts whose table holds only some of its experiment's runs (a seed run in
part: ``bench/collect_study.py OUT --tables CONFIG --partial``)."""


def partial_note(experiment_folder: str | Path) -> str | None:
    """The count of a partial table in ``<folder>/<experiment>`` ("partial table: k of n runs
    collected"), or None when its table is whole or absent."""
    log = Path(experiment_folder) / "table.log"
    if not log.exists() or not log.read_text().startswith(PARTIAL):
        return None
    return log.read_text().splitlines()[0].split("; missing")[0]


def tables_over_folders(folders: Sequence[str | Path]) -> dict[str, tuple[pd.DataFrame, int]]:
    """Every experiment's table (``<experiment>/segregation.csv``) in one or more results
    folders (batches of a study, other seeds), read as one: experiment -> (its runs, how many
    folders held a table of it)."""
    tables: dict[str, list] = {}
    for folder in folders:
        for path in layout.experiment_tables(folder):
            tables.setdefault(path.parent.name, []).append(pd.read_csv(path))
    return {name: (pd.concat(parts, ignore_index=True), len(parts))
            for name, parts in sorted(tables.items())}


def table_keys(table: pd.DataFrame) -> tuple[str | None, str | None]:
    """(group key, x key) of an experiment's table: the tracer or large diameter it is grouped
    by, and the other swept value (the seed is neither)."""
    swept = [c for c in table.columns[2:] if "." in c or c == "seed"]
    group = next((k for k in swept if k in GROUP_KEYS), None)
    x = next((k for k in swept if k not in GROUP_KEYS and k != "seed"), None)
    return group, x


def stale_notes(table: pd.DataFrame, experiment: str,
                hashes: Mapping[str, Mapping[str, str]], config) -> list[str]:
    """Lines naming an experiment table's rows whose scene (``scene_hash``) is not the one
    ``config`` derives now for that run (``hashes``: experiment -> run -> hash; a run shaken as
    another, ``simulated_as``, is checked against that one), or that carry no hash."""
    if "scene_hash" not in table:
        return [f"these results carry no scene hash (made before it was recorded): "
                f"not checked against {config}"]
    same = table["simulated_as"] if "simulated_as" in table else [None] * len(table)
    stale, unknown = [], []
    for run, h, other in zip(table["run"], table["scene_hash"], same):
        exp, name = (other.split("/", 1) if isinstance(other, str) and "/" in other
                     else (experiment, run))
        want = hashes.get(exp, {}).get(name, "no such run")
        if not isinstance(h, str):
            unknown.append(run)
        elif h != want:
            stale.append(f"{run} (made from {h}, {config} derives {want})")
    notes = []
    if stale:
        notes.append("STALE, made from another scene than the config's: " + "; ".join(stale))
    if unknown:
        notes.append("no scene hash (made before it was recorded): " + ", ".join(unknown))
    return notes

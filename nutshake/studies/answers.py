"""The plan's answer time model fitted on measured full-size runs, and checked on others.

The model (``nutshake.studies.plan.ANSWER_MODEL``, stored in nutshake/studies/data/
calibration.yaml) gives the periods a shake needs before its answer starts to hold: for a tracer
of d, tau_d ((min(Gamma, Gs) - Gc) / (3 - Gc))^-b (A / 2)^-b, one tau per tracer size and one
exponent b; for a bidisperse bed, one tau per size ratio with the exponents kept. A table of
measured answers (one row per run: ``scene``, ``size``, ``gamma``, ``amplitude``,
``friction_grain_wall``, ``answer_periods``, and ``role`` "fit" or "check") is fitted on its
"fit" rows (:func:`fit`) and the model is checked on the "check" rows (:func:`check`): runs it
was not fitted on. ``nutshake plan CONFIG --calibrate-answers TABLE`` refits the model and
writes it to the machine's calibration file (results/calibration.json), which the plan then uses.
"""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

COLUMNS = ("run", "scene", "size", "gamma", "amplitude", "friction_grain_wall",
           "answer_periods", "role")


def read_table(paths) -> pd.DataFrame:
    """Measured answers from CSV files with at least COLUMNS; a clear error otherwise."""
    frames = []
    for path in ([paths] if isinstance(paths, (str, Path)) else paths):
        df = pd.read_csv(path)
        missing = [c for c in COLUMNS if c not in df]
        if missing:
            raise ValueError(f"{path}: the answer table lacks the columns {', '.join(missing)}")
        bad = sorted(set(df["role"]) - {"fit", "check"})
        if bad:
            raise ValueError(f"{path}: role must be 'fit' or 'check', "
                             f"not {', '.join(map(str, bad))}")
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def _reference_rows(table: pd.DataFrame, ref: Mapping) -> pd.DataFrame:
    """The rows the model speaks for: frictions at the reference's or above (where the plan
    takes the reference's time: the study finds higher friction speeds the answer), an answer
    measured."""
    mu = table.get("friction_grain_grain", pd.Series(ref["friction_grain_grain"],
                                                     index=table.index))
    return table[np.isfinite(table["answer_periods"].astype(float))
                 & (table["friction_grain_wall"] >= ref["friction_grain_wall"] - 1e-9)
                 & (mu.astype(float) >= ref["friction_grain_grain"] - 1e-9)]


def _shaking(law: Mapping, ref: Mapping, gamma, amplitude):
    """The model's factor ((G - Gc) / (3 - Gc)) and (A / 2), each to be raised to -b."""
    g = np.minimum(np.asarray(gamma, float), law.get("gamma_saturation", np.inf))
    gc = law.get("critical_gamma", 0.0)
    return (g - gc) / (ref["gamma"] - gc), np.asarray(amplitude, float) / ref["amplitude"]


def predict(model: Mapping, scene_kind: str, size: float, gamma: float,
            amplitude: float) -> float:
    """The model's answer time (periods) for one run at the reference frictions; NaN where it
    has no time for the size or no rise is expected (Gamma at or below critical)."""
    ref, law = model["reference"], model[scene_kind]
    times = {float(k): float(v) for k, v in law["times"].items()}
    tau = times.get(float(size))
    fg, fa = _shaking(law, ref, gamma, amplitude)
    if tau is None or fg <= 0:
        return float("nan")
    return float(tau * fg ** -law["gamma_exponent"] * fa ** -law["amplitude_exponent"])


def fit(table: pd.DataFrame, base: Mapping) -> dict:
    """The model fitted on the table's "fit" rows (least squares in log): per scene kind one
    tau per size, and for the tracer one exponent b for Gamma and amplitude alike (the bidisperse
    exponents stay the base model's). A kind or size without fit rows keeps the base's times."""
    model = copy.deepcopy(dict(base))
    ref = model["reference"]
    rows = _reference_rows(table[table["role"] == "fit"], ref)
    for kind in ("tracer", "bidisperse"):
        t = rows[rows["scene"] == kind]
        if not len(t):
            continue
        law = model[kind]
        sizes = sorted(float(s) for s in t["size"].unique())
        fg, fa = _shaking(law, ref, t["gamma"], t["amplitude"])
        y = np.log(t["answer_periods"].to_numpy(float))
        x = np.zeros((len(t), len(sizes)))
        for i, s in enumerate(t["size"].astype(float)):
            x[i, sizes.index(s)] = 1.0
        free = kind == "tracer" and len(t) > len(sizes)
        if free:            # one exponent for Gamma and amplitude
            x = np.column_stack([x, -(np.log(fg) + np.log(fa))])
        else:               # the exponents kept: they move y, the taus are means in log
            y = y + law["gamma_exponent"] * np.log(fg) + law["amplitude_exponent"] * np.log(fa)
        coef, *_ = np.linalg.lstsq(x, y, rcond=None)
        times = {float(k): float(v) for k, v in law["times"].items()}
        times.update({s: float(np.exp(c)) for s, c in zip(sizes, coef[:len(sizes)])})
        law["times"] = times
        if free:
            law["gamma_exponent"] = law["amplitude_exponent"] = float(coef[-1])
        law["fitted_on"] = sorted(t["run"].astype(str))
    for kind, frictions in fit_frictions(table[table["role"] == "fit"], model).items():
        model[kind]["frictions"] = frictions
    return model


FRICTIONS = ("friction_grain_wall", "friction_grain_grain")


def fit_frictions(table: pd.DataFrame, model: Mapping) -> dict:
    """Per scene kind, friction key and value below the reference's: the factor on the
    model's time at the reference frictions that the measured runs there needed (the mean of
    answer / prediction over their sizes; a run that ended without an answer, by the stall
    test or its lost grains, counts with the period it ended at, ``ended_periods``)."""
    ref = model["reference"]
    out: dict = {}
    for r in table.itertuples():
        row = r._asdict()
        below = [k for k in FRICTIONS
                 if k in row and np.isfinite(row[k]) and row[k] < ref[k] - 1e-9]
        if len(below) == 2 and np.isclose(row["friction_grain_wall"],
                                          row["friction_grain_grain"]):
            # The study's rule: a grain friction below the wall's lowers the grain-wall
            # contacts to it; the grain friction is what was swept.
            below = ["friction_grain_grain"]
        if len(below) != 1:
            continue
        length = row["answer_periods"]
        if not np.isfinite(length):
            length = row.get("ended_periods", float("nan"))
        at_ref = predict(model, r.scene, r.size, r.gamma, r.amplitude)
        if not (np.isfinite(length) and np.isfinite(at_ref)):
            continue
        key = below[0]
        entry = out.setdefault(r.scene, {}).setdefault(key, {}).setdefault(
            f"{float(row[key]):g}", {"factors": [], "runs": []})
        entry["factors"].append(float(length / at_ref))
        entry["runs"].append(str(r.run))
    for kind in out.values():
        for values in kind.values():
            for entry in values.values():
                entry["factor"] = float(np.mean(entry.pop("factors")))
    return out


def check(model: Mapping, table: pd.DataFrame, role: str | None = "check") -> pd.DataFrame:
    """Each run of ``role`` (all rows with None) at the reference frictions against the model:
    measured and predicted answer periods and the relative error."""
    rows = _reference_rows(table if role is None else table[table["role"] == role],
                           model["reference"])
    out = rows.copy()
    out["predicted_periods"] = [predict(model, r.scene, r.size, r.gamma, r.amplitude)
                                for r in rows.itertuples()]
    out["error"] = out["predicted_periods"] / out["answer_periods"] - 1.0
    return out


def total_error(checked: pd.DataFrame) -> float:
    """The error on the sum: predicted periods over measured, less one."""
    ok = checked[np.isfinite(checked["predicted_periods"])]
    return float(ok["predicted_periods"].sum() / ok["answer_periods"].sum() - 1.0)


def to_calibration(model: Mapping) -> dict:
    """The model as the calibration file stores it (JSON keys are strings)."""
    out = copy.deepcopy(dict(model))
    for kind in ("tracer", "bidisperse"):
        out[kind]["times"] = {f"{float(k):g}": v for k, v in out[kind]["times"].items()}
    return out


def from_calibration(stored: Mapping) -> dict:
    out = copy.deepcopy(dict(stored))
    for kind in ("tracer", "bidisperse"):
        out[kind]["times"] = {float(k): float(v) for k, v in out[kind]["times"].items()}
    return out

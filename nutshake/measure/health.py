"""Health of a run, judged on what the engine wrote: the bed at rest, the deck's report of the
shake, grains lost, and the series' checks (overlaps, energy, grains through the floor or the
wall). A check that fails raises :class:`PhysicsError` with the first output where it failed.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from nutshake.derive.vibration import inelastic_flight
from nutshake.io import markers
from nutshake.measure import sampling


class PhysicsError(RuntimeError):
    """A run finished but its physics is wrong (grains missing, bed not at rest, ...)."""


def at_rest(final: Mapping | None, threshold: float, after: str) -> None:
    """The bed is at rest once its last reported kinetic energy per unit mass (a relax or
    settle marker) is below the relaxation's threshold; else its snapshot is no bed at rest."""
    if final is None or not float(final["ke_per_mass"]) < threshold:
        raise PhysicsError(f"the bed is not at rest after {after} (kinetic energy per unit mass "
                           f"{final['ke_per_mass'] if final else '?'} >= {threshold:g}); raise "
                           f"run.relax_max_time")


def shake_report(log_text: str, scene: Mapping) -> dict:
    """What a shake deck reported in its log (nutshake.io.markers), checked: where the shake ended
    (at its last step, or stopped early at a period's end), whether the early stop's last
    verdict was a stall, and whether the bed settled afterwards as a relaxed bed must (below
    the relaxation's threshold, else its final snapshot is not a bed at rest)."""
    spp, steps = scene["shake"]["steps_per_period"], scene["shake"]["steps"]
    stopped = markers.SHAKE_STOPPED.last(log_text)
    end = int(stopped["step"]) if stopped else steps
    done = markers.SHAKE_DONE.last(log_text)
    if done is None or abs(float(done["periods"]) - end / spp) > 1e-6:
        raise PhysicsError(f"the shake reported {done['periods'] if done else 'no'} periods "
                           f"done, expected {end / spp:g}")
    verdicts = [v for v in markers.EARLY_STOP_CHECK.find(log_text) if v["stop"] == "1"]
    settle = markers.SETTLE_FINAL.last(log_text)
    at_rest(settle, scene["relax"]["ke_threshold"],
             f"the shake's {scene['shake']['settle_checks']} settling checks")
    return {"end_step": end, "stopped_early": stopped is not None,
            "stalled": bool(verdicts and verdicts[-1]["stalled"] == "1"),
            "failed_checks": len(markers.EARLY_STOP_FAILED.find(log_text)),
            "settle_ke_per_mass": float(settle["ke_per_mass"])}


def escape_stop(series, scene: Mapping) -> dict | None:
    """With checks.escapes 'remove': when more grains than checks.max_escapes had left, how
    many and from which period (None if they never did)."""
    chk = scene["checks"]
    if chk["escapes"] != "remove" or "n_atoms" not in series or not len(series):
        return None
    escaped = np.asarray(sampling.escaped_grains(series, scene))
    over = np.flatnonzero(escaped > chk["max_escapes"])
    if not len(over):
        return None
    return {"grains": int(escaped.max()),
            "period": float(series["time"].iloc[over[0]] / scene["vibration"]["period"])}


def check_series(series, scene: Mapping) -> None:
    """Fail a shaken run whose physics went wrong, with the first output where it did."""
    chk = scene["checks"]
    t_per = series["time"] / scene["vibration"]["period"]

    def first(mask):
        i = int(np.asarray(mask).argmax())
        return f"at t = {series['time'].iloc[i]:.4g} ({t_per.iloc[i]:.2f} periods)"

    # With escapes 'remove', more than max_escapes grains gone is not a failure but the end of
    # the run (the early stop ends it): a result, censored there (escape_stop).
    if chk["escapes"] != "remove" and "n_outside" in series and (series["n_outside"] > 0).any():
        bad = series["n_outside"] > 0
        raise PhysicsError(f"{int(series['n_outside'].max())} grains left the container "
                           f"through its wall {first(bad)} (centre beyond the wall's radius "
                           f"{chk['escape_radius']:g} d): thrown over the rim or through the mesh")
    if "z_lowest" in series:
        below = series["z_lowest"] < series["wall_z"] - 1e-9
        if below.any():
            raise PhysicsError(f"a grain fell through the floor {first(below)}: lowest centre "
                               f"{series['z_lowest'][below].iloc[0]:.4g}, floor "
                               f"{series['wall_z'][below].iloc[0]:.4g}")
    for col, what in (("pair_overlap", "grain-grain"), ("wall_overlap", "grain-wall")):
        if col in series and (series[col] > chk["max_overlap"]).any():
            bad = series[col] > chk["max_overlap"]
            raise PhysicsError(f"{what} overlap {series[col].max():.4g} d exceeds "
                               f"checks.max_overlap ({chk['max_overlap']:.4g} d) {first(bad)}: "
                               f"contacts too soft for this shaking, or the time step too large")
    if "ke_per_mass" in series:
        ke = series["ke_per_mass"]
        if (~np.isfinite(ke)).any() or (ke > chk["max_kinetic_energy"]).any():
            bad = (~np.isfinite(ke)) | (ke > chk["max_kinetic_energy"])
            raise PhysicsError(f"kinetic energy per unit mass {ke.max():.4g} exceeds the bound "
                               f"{chk['max_kinetic_energy']:.4g} {first(bad)}: the integration "
                               f"is unstable (time step too large?)")


FLIGHT_BOUND_FACTOR = 2.0
"""A bed flies high when its largest flight is above this many times a perfectly inelastic
bed's. Measured on the full-size bed at Gamma 3, A = 2 d: 1.2-1.35 times at grain-wall
friction 0.5, 2.4-2.5 times at 0.1, in LIGGGHTS and LAMMPS (docs/study/low-wall-friction)."""


def flight_report(series, scene: Mapping, bed: Mapping) -> dict:
    """How high the bed flew and whether grains reached the rim, for the run's result row.

    ``flight_max``: the largest height of the bed's centre of mass above its settled one (d);
    ``flight_bound``: FLIGHT_BOUND_FACTOR times the largest height above the floor a perfectly
    inelastic bed reaches on this floor (``inelastic_flight``,
    nutshake.derive.vibration.inelastic_flight); a bed that flies higher bounces off the floor
    like a weakly inelastic ball (``flies_high``). ``highest_above_floor``: the
    highest grain centre (series column z_highest, where the series has it), and
    ``reached_rim``: whether any grain's centre rose above the container's rim."""
    cm = np.asarray(series["bed_zcm"], float) - np.asarray(series["wall_z"], float)
    flight = float(cm.max() - bed["bed_zcm"]) if len(cm) else float("nan")
    inelastic = inelastic_flight(scene["vibration"])
    bound = FLIGHT_BOUND_FACTOR * inelastic
    out = {"flight_max": flight, "flight_bound": bound, "inelastic_flight": inelastic,
           "flies_high": bool(len(cm) and bound > 0 and flight > bound)}
    if "z_highest" in series and len(cm):
        high = float((np.asarray(series["z_highest"], float)
                      - np.asarray(series["wall_z"], float)).max())
        rim = scene["container"].get("height")
        out.update(highest_above_floor=high,
                   reached_rim=bool(rim is not None and not scene["container"].get("lid")
                                    and high > rim))
    return out


def flight_words(report: Mapping, scene: Mapping) -> str:
    """The flight report in the words of a result row ("" when the bed flew as expected)."""
    words = []
    if report["flies_high"]:
        words.append(f"the bed flew {report['flight_max']:.1f} d above rest, more than twice "
                     f"a perfectly inelastic bed's {report['inelastic_flight']:.1f} d")
    if report.get("reached_rim"):
        words.append(f"grains rose above the rim (highest centre "
                     f"{report['highest_above_floor']:.1f} d above the floor, rim at "
                     f"{scene['container']['height']:g} d)")
    return "; ".join(words)

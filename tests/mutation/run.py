"""Mutation check of the physics: each mutant below makes one change a reviewer might make by
mistake (a condition deleted, `<=` for `<`, a length off by one, a constant scaled) in the rest
test, the tracer's flight test, the at-surface test, the free surface, the study's rule, the
early stop's streak and stall test, the stay fraction, the rise-time units, the bed's state,
the inelastic ball, the contact law and friction rules, the time-step bound, the floor law, the
plan and the config's validation; the offline tests (no golden deck among them) must fail for
every one (a mutant that survives names a rule no test decides).

    .venv/bin/python tests/mutation/run.py [--tests TESTS]

Prints a table (mutant, what it breaks, killed or survived, the first failing test) and exits
1 if any mutant survived; `make test` (and so CI) runs it. The mutants are made in a private
copy of the checkout (its tests run there, with that copy first on the import path), so that
nothing else running from the checkout (a pipeline, another test run) ever imports a mutated
module.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parents[2]
SKIP = (".venv", ".git", "build", "results", ".snakemake", "*.egg-info", "__pycache__")
ROOT = Path(tempfile.mkdtemp(prefix="nutshake-mutation-")) / "checkout"
SAMPLING = Path("nutshake") / "measure" / "sampling.py"
ANALYSIS = Path("nutshake") / "measure" / "analysis.py"
STATE = Path("nutshake") / "measure" / "state.py"
CONTACT = Path("nutshake") / "derive" / "contact.py"
CONTACT = Path("nutshake") / "derive" / "contact.py"
GRAINS = Path("nutshake") / "derive" / "grains.py"
CONFIG = Path("nutshake") / "derive" / "config.py"
PLAN = Path("nutshake") / "studies" / "plan.py"
HEALTH = Path("nutshake") / "measure" / "health.py"
BALL = Path("nutshake") / "derive" / "vibration.py"
TESTS = ["tests/test_sampling.py", "tests/test_analysis.py", "tests/test_early_stop.py",
         "tests/test_state.py", "tests/test_known_answers.py", "tests/test_real_rest_samples.py"]

# (name, what it breaks, file, text, replacement)
MUTANTS = [
    ("flight_bound", "flight: flies high beyond twice the inelastic bed (constant)", HEALTH,
     "FLIGHT_BOUND_FACTOR = 2.0", "FLIGHT_BOUND_FACTOR = 2.1"),
    ("escape_limit", "escapes: the stop beyond max_escapes (boundary)", HEALTH,
     'over = np.flatnonzero(escaped > chk["max_escapes"])',
     'over = np.flatnonzero(escaped >= chk["max_escapes"])'),
    ("crossing_first", "crossing: the first rest sample above", ANALYSIS,
     'tp = float(samples["time_periods"].iloc[above[0]])',
     'tp = float(samples["time_periods"].iloc[above[-1]])'),
    ("separation_tail", "final separation: the last tenth", ANALYSIS,
     "tail = samples.iloc[-max(1, len(samples) // 10):]",
     "tail = samples.iloc[-max(1, len(samples) // 5):]"),
    ("streak_length", "early stop: the streak's length (off by one)", SAMPLING,
     "        if run >= length:", "        if run > length:"),
    ("stall_margin", "stall: the reach at its boundary (constant)", SAMPLING,
     '"stalled": bool(left > reach)', '"stalled": bool(left > 0.99 * reach)'),
    ("stall_sinking", "stall: a sinking tracer is no progress", SAMPLING,
     "max(rate, 0.0)", "abs(rate)"),
    ("stall_arrived", "stall: a run that arrived is never stalled", SAMPLING,
     "if not window or arrived or periods_seen < window:",
     "if not window or periods_seen < window:"),
    ("stall_window", "stall: decided from its window on (boundary)", SAMPLING,
     "if not window or arrived or periods_seen < window:",
     "if not window or arrived or periods_seen <= window:"),
    ("stay_boundary", "stay fraction: at least, not more than (boundary)", ANALYSIS,
     "stays=bool(frac >= stay_fraction)", "stays=bool(frac > stay_fraction)"),
    ("rise_units", "rise time in time units", ANALYSIS,
     "rise_time_surface=tp * period,", "rise_time_surface=tp,"),
    ("fixed_height_units", "fixed-height time in time units", ANALYSIS,
     "rise_time_fixed_height=th * period,", "rise_time_fixed_height=th,"),
    ("study_rule_units", "study's-rule time in time units", ANALYSIS,
     "rise_time_study_rule=ts * period,", "rise_time_study_rule=ts,"),
    ("touch_slack", "rest: the floor-touch slack (constant)", SAMPLING,
     "TOUCH_SLACK = 0.05 ", "TOUCH_SLACK = 0.06 "),
    ("reduced_mass", "contact: the reduced mass of a pair", CONTACT,
     "    return m1 * m2 / (m1 + m2)", "    return min(m1, m2) / 2.0"),
    ("wall_mass", "contact: a wall has infinite mass", CONTACT,
     "    if m2 is None:\n        return m1\n", "    if m2 is None:\n        return m1 / 2.0\n"),
    ("mass_scaled", "contact: mass-scaled damping times the reduced mass", CONTACT,
     "c = damping if absolute else damping * m_eff", "c = damping"),
    ("friction_rule", "contact: the smaller friction under materials_min", CONTACT,
     "        mu_gw = min(mu_gg, mu_gw)", "        mu_gw = mu_gw"),
    ("timestep_pair", "time step: bounded by the smallest grains", CONTACT,
     'pair("smallest grain-grain", (BED, BED), m_min, m_min),',
     'pair("smallest grain-grain", (BED, BED), m_mean, m_mean),'),
    ("plan_amplitude", "plan: a larger amplitude is no slower", PLAN,
     '** -law["amplitude_exponent"]', '** law["amplitude_exponent"]'),
    ("vibration_omega", "vibration: omega from Gamma and A", BALL,
     "omega = math.sqrt(gamma * GRAVITY / amp)", "omega = math.sqrt(gamma * GRAVITY / amp / 2.0)"),
    ("config_tolerance", "config: the surface tolerance's bound (constant)", GRAINS,
     'if ana["surface_tolerance"] > 2.0 * d_mean:', 'if ana["surface_tolerance"] > 2.1 * d_mean:'),
    ("config_finite", "config: a non-finite value refused", CONFIG,
     "    if isinstance(value, float) and not math.isfinite(value):",
     "    if False:"),
    ("state_bound", "state: a cycle within the bound (boundary)", STATE,
     "if diff <= bound or (p > 1", "if diff < bound - 0.02 or (p > 1"),
    ("state_relative", "state: the bound relative to the mean peak", STATE,
     "bound = max(tolerance, relative * float(", "bound = max(tolerance, 0.5 * relative * float("),
    ("state_contrast", "state: the contrast of a noisy cycle (constant)", STATE,
     "CONTRAST = 0.25 ", "CONTRAST = 0.3 "),
    ("state_contrast_lag1", "state: no contrast at lag 1", STATE,
     "(p > 1 and diff <= CONTRAST * smallest)", "(diff <= CONTRAST * smallest)"),
    ("state_smallest_p", "state: the smallest cycle of the windows", STATE,
     "            if key < old:", "            if key > old or old == max_cycle + 1:"),
    ("state_no_flight", "state: no flight where nothing leaves the floor", STATE,
     "cycle = 0 if not np.any(air[sl] > 0) else", "cycle = 0 if False else"),
    ("state_segment", "state: a blip is no switch (off by one)", STATE,
     "MIN_SEGMENT = 3 ", "MIN_SEGMENT = 4 "),
    ("state_transient", "state: the transient left out", STATE,
     'after = table[table["period"] > transient]', 'after = table[table["period"] >= transient]'),
    ("state_takeoff", "state: the take-off interpolated", STATE,
     "return t0 + (level - g0) * (t1 - t0) / (g1 - g0)", "return t1"),
    ("state_slack", "state: airborne above the touch slack", STATE,
     "trips = flights(t, gap, TOUCH_SLACK)", "trips = flights(t, gap, 0.0)"),
    ("ball_takeoff", "ball: it leaves where the floor decelerates at g", BALL,
     "base = 2.0 * math.pi - math.acos(1.0 / vibration[\"gamma\"])",
     "base = 2.0 * math.pi - math.acos(0.9 / vibration[\"gamma\"])"),
    ("ball_inelastic", "ball: it leaves again at once on a decelerating floor", BALL,
     "    if _floor_acceleration(vibration, t) < -GRAVITY:\n        return t\n", ""),
    ("rest_velocity", "rest: the bed moving with the floor", SAMPLING,
     "else ~(np.abs(rel) <= velocity_tolerance))", "else np.zeros(len(k), bool))"),
    ("rest_touch", "rest: a grain on the floor", SAMPLING,
     "off_floor = ~(lowest_height <= r_max + TOUCH_SLACK)", "off_floor = np.zeros(len(k), bool)"),
    ("rest_dilation", "rest: the bed not dilated", SAMPLING,
     "dilated = ~(cm_height <= cm_rest + dilation)", "dilated = np.zeros(len(k), bool)"),
    ("rest_candidate", "rest: the period's lowest centre of mass at rest", SAMPLING,
     "j = int((resting if len(resting) else block)[np.argmin(",
     "j = int((resting if len(resting) else block)[-1 + 0 * np.argmin("),
    ("rest_candidate_any", "rest: the lowest output that rests, not the lowest", SAMPLING,
     "resting = block[at_rest[block]]", "resting = block[:0]"),
    ("flight_velocity", "tracer: moving with the bed", SAMPLING,
     "moving_with = np.abs(np.asarray(tracer_vz, float) - np.asarray(bed_vz, float)) <= velocity_tol",
     "moving_with = np.zeros(len(np.asarray(tracer_vz)), bool)"),
    ("flight_bottom", "tracer: bottom not above the surface", SAMPLING,
     "not_above = np.isfinite(surface) & (np.asarray(tracer_bottom, float) <= surface + surface_tol)",
     "not_above = np.isfinite(surface) & True"),
    ("at_surface_known", "at the surface only when known", SAMPLING,
     '"at_surface": known & np.isfinite(surface)', '"at_surface": np.isfinite(surface)'),
    ("at_surface_tolerance", "at the surface within the tolerance", SAMPLING,
     '& (top >= surface - ana["surface_tolerance"]),', '& (top >= surface),'),
    ("streak_known", "unknown samples out of the streak", SAMPLING,
     "            out[key] = arr[known] if len(arr) == n else arr", "            out[key] = arr"),
    ("surface_half", "surface: half the bulk fraction", SAMPLING,
     "half = 0.5 * phi_ref", "half = 0.35 * phi_ref"),
    ("surface_crossing", "surface: the crossing interpolated", SAMPLING,
     "    z = z_lo + (z_hi - z_lo) * (p_lo - half) / (p_lo - p_hi) if p_lo != p_hi else z_lo",
     "    z = z_hi"),
    ("surface_from_top", "surface: the first dense layer from the top", SAMPLING,
     "j = int(dense[0])", "j = int(dense[-1])"),
    ("bulk_median", "bulk fraction: the median of the profile", SAMPLING,
     "phi_ref = float(np.median(solid_fraction_profile(", "phi_ref = float(np.max(solid_fraction_profile("),
    ("study_rule_reads", "study's rule: read every T/8", ANALYSIS,
     "on_read = np.abs(eighths - np.rint(eighths)) < 1e-6", "on_read = np.ones(len(eighths), bool)"),
    ("study_rule_frame", "study's rule: the lab frame", ANALYSIS,
     'z_lab = table["z_lab"].to_numpy(float) if "z_lab" in table else (',
     'z_lab = table["z"].to_numpy(float) if "z_lab" in table else ('),
    ("fixed_height_known", "fixed height at rest only when known", SAMPLING,
     '"above_rise_height": known & (z >= rise_height)', '"above_rise_height": (z >= rise_height)'),
]


def run_tests(tests: list[str]) -> tuple[bool, str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-m", "not engine",
                           "-p", "no:cacheprovider", *tests], cwd=ROOT, capture_output=True,
                          text=True, env=env)
    failed = next((line.split()[1] for line in proc.stdout.splitlines()
                   if line.startswith("FAILED")), "")
    return proc.returncode == 0, failed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tests", nargs="*", default=TESTS)
    args = ap.parse_args(argv)
    shutil.copytree(CHECKOUT, ROOT, ignore=shutil.ignore_patterns(*SKIP))
    try:
        return mutate(args.tests)
    finally:
        shutil.rmtree(ROOT.parent, ignore_errors=True)


def mutate(tests: list[str]) -> int:
    ok, _ = run_tests(tests)
    if not ok:
        print("the tests fail on the unmutated code: nothing to measure", file=sys.stderr)
        return 2
    rows, survived = [], 0
    for name, what, rel, old, new in MUTANTS:
        path = ROOT / rel
        source = path.read_text()
        if source.count(old) != 1:
            rows.append((name, what, f"not applied ({source.count(old)} matches)", ""))
            survived += 1
            continue
        try:
            path.write_text(source.replace(old, new))
            passed, failed = run_tests(tests)
        finally:
            path.write_text(source)
        survived += passed
        rows.append((name, what, "SURVIVED" if passed else "killed", failed))
    print("| mutant | breaks | verdict | first failing test |\n|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print(f"\n{len(rows) - survived} of {len(rows)} mutants killed")
    return 1 if survived else 0


if __name__ == "__main__":
    raise SystemExit(main())

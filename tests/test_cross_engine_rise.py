"""Cross-engine agreement of the tracer's rise, over seeds, as a statistical test with known
error rates.

The same small scene (a 3 d tracer under 400 grains in a 10 d cylinder closed by a lid, Gamma 3
at A = 2 d, the co-moving frame so that both engines have the same exact, analytic walls, at
t_c/10, the largest step allowed by default) is run for eight seeds by LIGGGHTS and by LAMMPS. The rise is the height the tracer gains from the
first rest sample to the mean of the last five (in d; 20 periods are too few for this bed's
tracer to reach the surface in every run, so heights, not arrival times, are compared). Each
engine places and settles its own bed (their restart files are their own, so the seeds cannot
be paired on one settled bed; and the rise is chaotic: the same bed shaken twice with
round-off-level differences rises differently), so the two samples are independent.

The test: an exact two-sided permutation test of the difference of the mean rises (all
C(16, 8) = 12 870 splits of the 16 rises), failing at p <= ALPHA = 0.01.
* False alarm: with identical engines the 16 rises are exchangeable, so the test fails with
  probability at most 1 % (0.9 % by Monte Carlo on normal rises), whatever their spread.
* Power: a bias of 2.0 sigma (sigma the seed-to-seed sd of one engine's rise) is detected with
  probability 0.8 (1.8 sigma: 0.7; Monte Carlo, 3000 draws). With the spread measured on these
  8 seeds at t_c/10 (0.45 d in LIGGGHTS, 0.35 d in LAMMPS; mean rises 1.38 and 1.30 d, p = 0.70;
  at t_c/25: 0.32 and 0.25 d, 1.36 and 1.23 d, p = 0.39) that is
  a bias of about 0.8 d, 60 % of the rise: the test catches an engine that rises half as much,
  not a 10 % one (that would take over 100 seeds a side).
The settled beds: their mean heights within 2 % of each other. Over 8 seeds the difference of
the means has a standard error of about 0.6 % of the height (seed sd 1 %), so
two engines that settle alike fail it by chance in a 3.5-sigma event (p about 5e-4), and a
true difference of 3 % fails it 96 % of the time.
"""
import functools
import itertools
import shutil
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest
import yaml

from nutshake.derive.config import resolve_config
from nutshake.derive.scene import derive_scene
from nutshake.run.local import run_scene

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SEEDS = tuple(range(1, 9))
PERIODS = 20
ALPHA = 0.01


@functools.lru_cache(maxsize=4)
def _splits(total: int, n: int) -> np.ndarray:
    """Every choice of n of ``total`` values, as rows of a 0/1 matrix."""
    combos = np.array(list(itertools.combinations(range(total), n)))
    mask = np.zeros((len(combos), total))
    mask[np.arange(len(combos))[:, None], combos] = 1.0
    return mask


def permutation_p(a, b) -> float:
    """Exact two-sided permutation p-value of the difference of the means of a and b."""
    x = np.concatenate([a, b]).astype(float)
    n, m = len(a), len(b)
    sums = _splits(n + m, n) @ x
    diffs = np.abs(sums / n - (x.sum() - sums) / m)
    return float(np.mean(diffs >= abs(np.mean(a) - np.mean(b)) - 1e-12))


def test_the_permutation_test_has_its_stated_error_rates():
    """Offline: the test's p-value on known samples (a clear bias, none)."""
    a = np.array([1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7])
    assert permutation_p(a, a + 2.0) == pytest.approx(2 / 12870)    # the two extreme splits
    assert permutation_p(a, a) == 1.0
    rng = np.random.default_rng(7)
    false = np.mean([permutation_p(rng.normal(size=8), rng.normal(size=8)) <= ALPHA
                     for _ in range(300)])
    assert false <= 0.03                                  # 1 % expected: 3 in 300
    found = np.mean([permutation_p(rng.normal(size=8) + 2.5, rng.normal(size=8)) <= ALPHA
                     for _ in range(100)])
    assert found >= 0.8


def scene(engine, seed):
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments")
    cfg.update(engine=engine, seed=seed, name=f"{engine}_seed{seed}")
    cfg["bed"]["grain_count"] = 400
    cfg["vibration"].update(gamma=3.0, amplitude=2.0, frame="comoving")
    cfg["run"].update(periods=PERIODS, early_stop_periods=None, checkpoint_interval=PERIODS)
    cfg["numerics"]["timestep_fraction"] = 0.1       # t_c/10, the largest step allowed by default
    return derive_scene(resolve_config(cfg), resolved=True)


def rise(root):
    table = pd.read_csv(root / "post" / "trajectory.csv")
    z = table["z"][table["rest_sample"].astype(bool)].to_numpy()     # from the floor
    return float(z[-5:].mean() - z[0])


@pytest.mark.engine
def test_tracer_rise_agrees_between_engines(tmp_path):
    for exe in ("liggghts", "lmp"):
        if shutil.which(exe) is None:
            pytest.fail(f"{exe} is not installed: run `bash scripts/setup.sh`")
    jobs = [(e, s) for e in ("liggghts", "lammps") for s in SEEDS]

    def one(job):
        engine, seed = job
        root = tmp_path / f"{engine}_{seed}"
        out = run_scene(scene(engine, seed), root)
        assert out["result"]["periods_run"] == PERIODS
        return engine, rise(root), out["bed"]["bed_height"]

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(one, jobs))
    gains = {e: np.array([g for en, g, _ in results if en == e]) for e in ("liggghts", "lammps")}
    heights = {e: np.array([h for en, _, h in results if en == e]) for e in gains}
    p = permutation_p(gains["liggghts"], gains["lammps"])
    print({e: (np.round(g, 3).tolist(), round(g.mean(), 3), round(g.std(ddof=1), 3),
               np.round(heights[e], 3).tolist()) for e, g in gains.items()}, "p =", p)
    assert gains["liggghts"].mean() > 0.5 and gains["lammps"].mean() > 0.5   # both rise
    assert p > ALPHA, (gains, p)
    # The beds: the mean bed heights within 2 % of each other.
    diff = heights["liggghts"].mean() - heights["lammps"].mean()
    assert abs(diff) < 0.02 * heights["lammps"].mean(), (heights, diff)

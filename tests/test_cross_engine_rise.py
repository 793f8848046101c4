"""Cross-engine agreement of the tracer's rise, over seeds.

The same small scene (a 3 d tracer under 400 grains in a 10 d cylinder closed by a lid, Gamma 3
at A = 2 d, the co-moving frame so that both engines have the same exact, analytic walls) is
run for three seeds by LIGGGHTS and by LAMMPS. The rise is the height the tracer gains from the
first rest sample to the mean of the last five (in d; 20 periods are too few for this
bed's tracer to reach the surface in every run, so heights, not arrival times, are compared).
Each engine places its own bed, so trajectories differ; the mean rise of the two engines must
agree within the seed-to-seed spread (the two spreads combined), and both tracers must rise.
"""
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
pytestmark = pytest.mark.engine
SEEDS = (1, 2, 3)
PERIODS = 20


def scene(engine, seed):
    cfg = yaml.safe_load((ROOT / "config" / "thesis-mini.yaml").read_text())
    cfg.pop("experiments")
    cfg.update(engine=engine, seed=seed, name=f"{engine}_seed{seed}")
    cfg["bed"]["grain_count"] = 400
    cfg["vibration"].update(gamma=3.0, amplitude=2.0, frame="comoving")
    cfg["run"].update(periods=PERIODS, early_stop_periods=None, checkpoint_interval=PERIODS)
    return derive_scene(resolve_config(cfg), resolved=True)


def rise(root):
    table = pd.read_csv(root / "post" / "trajectory.csv")
    z = table["z"][table["rest_sample"].astype(bool)].to_numpy()     # from the floor
    return float(z[-5:].mean() - z[0])


def test_tracer_rise_agrees_between_engines_within_the_seed_spread(tmp_path):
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
    mean = {e: g.mean() for e, g in gains.items()}
    spread = {e: g.std(ddof=1) for e, g in gains.items()}
    print({e: (np.round(g, 3).tolist(), round(mean[e], 3), round(spread[e], 3),
               np.round(heights[e], 3).tolist()) for e, g in gains.items()})
    assert mean["liggghts"] > 0.5 and mean["lammps"] > 0.5            # both tracers rise
    combined = np.hypot(spread["liggghts"], spread["lammps"])
    assert abs(mean["liggghts"] - mean["lammps"]) <= combined, (mean, spread)
    # The beds they rise through agree too (within 2 %, as the settled-bed test asks).
    assert abs(heights["liggghts"].mean() / heights["lammps"].mean() - 1) < 0.02

"""bench/central_channel.py on hand-made trajectories: a tracer rising up the axis, one
wandering over the section (uniform over the disc: 1/9 of its rise in the central third)."""

import numpy as np
import pandas as pd
import pytest
from numpy.testing import assert_allclose

import central_channel  # noqa: E402


def test_a_tracer_up_the_axis_and_one_wandering_over_the_section():
    t = np.linspace(0.0, 20.0, 2001)
    axis = pd.DataFrame({"time_periods": t, "x": 0.3 * np.cos(t), "y": 0.3 * np.sin(t)})
    c = central_channel.channel(axis, 10.0, reach=8.0)
    assert c["outputs"] == 1001                  # only the outputs up to the arrival
    assert_allclose([c["median_r"], c["p90_r"]], 0.3, rtol=1e-9)
    assert c["central_third"] == 1.0
    rng = np.random.default_rng(1)
    r, phi = 8.0 * np.sqrt(rng.uniform(size=20000)), rng.uniform(0, 2 * np.pi, 20000)
    wander = pd.DataFrame({"time_periods": np.linspace(0, 1, 20000), "x": r * np.cos(phi),
                           "y": r * np.sin(phi)})
    w = central_channel.channel(wander, 1.0, reach=8.0)
    assert w["central_third"] == pytest.approx(1 / 9, abs=0.01)
    assert w["median_fraction"] == pytest.approx(np.sqrt(0.5), abs=0.01)
    with pytest.raises(ValueError, match="no output before the arrival"):
        central_channel.channel(axis.assign(time_periods=t + 50), 10.0, reach=8.0)

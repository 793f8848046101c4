"""Fixtures shared by the test files: the repository's root, config loaders and the tiny scene."""
from __future__ import annotations

import copy
import os
from pathlib import Path

import pytest
import yaml

from nutshake.derive.config import deep_merge
from nutshake.derive.scene import derive_scene

ROOT = Path(__file__).resolve().parent.parent


def unavailable(reason: str):
    """Skip, with the reason, where a tool the test needs cannot run here; in CI (``CI`` set,
    as .ci/run sets it), where the set-up installs it, fail instead."""
    if os.environ.get("CI"):
        pytest.fail(f"CI: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def root() -> Path:
    """The repository's root (Snakefile, config/, templates/)."""
    return ROOT


@pytest.fixture(scope="session")
def _raw_configs() -> dict:
    return {}


@pytest.fixture
def raw_config(_raw_configs):
    """A config file as its raw mapping, a fresh copy each call: ``raw_config("tiny")`` reads
    tests/configs/tiny.yaml, ``raw_config("thesis-mini")`` config/thesis-mini.yaml."""
    def load(name: str) -> dict:
        if name not in _raw_configs:
            for folder in (ROOT / "tests" / "configs", ROOT / "config"):
                path = folder / f"{name}.yaml"
                if path.exists():
                    _raw_configs[name] = yaml.safe_load(path.read_text())
                    break
            else:
                raise FileNotFoundError(f"no config {name}.yaml in tests/configs or config")
        return copy.deepcopy(_raw_configs[name])
    return load


@pytest.fixture
def tiny_config(raw_config):
    """The tiny scene's raw config (250 grains, 3 d tracer, 10 d cylinder) with sections laid
    over it: ``tiny_config(engine="lammps", run={"periods": 4})``. Its mesh dump is off unless
    asked for (only LIGGGHTS's lab frame has a mesh)."""
    def make(**over) -> dict:
        cfg = raw_config("tiny")
        cfg["run"].pop("mesh_dump_interval")
        return deep_merge(cfg, over)
    return make


@pytest.fixture
def tiny_scene(tiny_config):
    """The derived tiny scene, with sections laid over its config (see ``tiny_config``)."""
    return lambda **over: derive_scene(tiny_config(**over))

"""The set-up path without root: LAMMPS from PyPI (lammps 2025.7.22.4.0 with the GRANULAR
package, and the MPICH wheel it links), in a virtual environment of its own, runs nutshake's
LAMMPS decks on the tiny scene: pack, relax and a shake of 4 periods, with the rest samples
and the rise measured. nutshake finds the engine beside the interpreter when none is on PATH."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from nutshake.derive.config import resolve_config
from nutshake.derive.scene import derive_scene
from nutshake.run import engine
from nutshake.run.local import run_scene

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.engine
PINNED = ("lammps==2025.7.22.4.0", "mpich==5.0.2")    # as scripts/setup.sh installs them


@pytest.fixture(scope="module")
def pypi_lammps(tmp_path_factory):
    venv = tmp_path_factory.mktemp("pypi-lammps") / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q",
                          "--disable-pip-version-check", *PINNED],
                         capture_output=True, text=True, timeout=900)
    if pip.returncode != 0:
        pytest.fail(f"pip could not install {' '.join(PINNED)}: {pip.stderr[-800:]}")
    return venv


def test_the_engine_beside_the_interpreter_is_found(pypi_lammps, monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))          # no engine on PATH
    monkeypatch.delenv("NUTSHAKE_LAMMPS", raising=False)
    monkeypatch.setattr(sys, "executable", str(pypi_lammps / "bin" / "python"))
    assert engine.engine_binary("lammps") == str(pypi_lammps / "bin" / "lmp")


def test_pypi_lammps_runs_the_tiny_scene(pypi_lammps, monkeypatch, tmp_path):
    monkeypatch.setenv("NUTSHAKE_LAMMPS", str(pypi_lammps / "bin" / "lmp"))
    cfg = yaml.safe_load((ROOT / "tests" / "configs" / "tiny.yaml").read_text())
    cfg["engine"] = "lammps"
    cfg["run"]["periods"] = 4
    cfg["run"].pop("mesh_dump_interval", None)
    out = run_scene(derive_scene(resolve_config(cfg), resolved=True), tmp_path / "run")
    log = (tmp_path / "run" / "shake" / "lammps.log").read_text()
    assert log.startswith("LAMMPS (22 Jul 2025")
    assert out["result"]["periods_run"] == 4 and out["result"]["rest_samples"] >= 3
    assert 0.4 < out["bed"]["packing_fraction"] < 0.7       # a settled bed (0.49 here)
    assert shutil.which("lmp") != str(pypi_lammps / "bin" / "lmp")   # not the Debian one

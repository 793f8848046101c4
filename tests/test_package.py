"""nutshake installs as a package: a wheel built from the checkout carries the schema and the
deck templates, and an installed nutshake renders the same decks away from the checkout."""
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "tests" / "configs" / "tiny.yaml"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("package")
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                            "--disable-pip-version-check", "-w", str(tmp / "wheel"), str(ROOT)],
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    wheel = next((tmp / "wheel").glob("nutshake-*.whl"))
    target = tmp / "site"
    inst = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--disable-pip-version-check", "--target", str(target), str(wheel)],
                          capture_output=True, text=True, timeout=600)
    assert inst.returncode == 0, inst.stderr[-3000:]
    return wheel, target, tmp


def test_wheel_carries_schema_and_templates(installed):
    wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = sorted(p.relative_to(ROOT / "templates").as_posix()
                       for p in (ROOT / "templates").rglob("*.j2"))
    assert templates and all(f"nutshake/templates/{t}" in names for t in templates)
    assert "nutshake/schema/params.schema.yaml" in names


def test_installed_package_renders_the_checkouts_decks(installed, tmp_path):
    _, target, _ = installed
    away = tmp_path / "elsewhere"
    away.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target)}
    where = subprocess.run([sys.executable, "-c", "import nutshake.render as r; "
                            "print(r.__file__); print(r.TEMPLATE_ROOT)"],
                           cwd=away, env=env, capture_output=True, text=True)
    module, root = where.stdout.split()
    assert module.startswith(str(target)) and root.startswith(str(target))
    for stage in ("pack", "relax", "shake"):
        args = ["-m", "nutshake", "render", stage, str(TINY)]
        there = subprocess.run([sys.executable, *args], cwd=away, env=env, capture_output=True,
                               text=True)
        here = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True)
        assert there.returncode == 0, there.stderr[-2000:]
        assert there.stdout == here.stdout and "nutshake" in there.stdout

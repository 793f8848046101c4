"""nutshake installs as a package: a wheel built from the checkout carries the schema and the
deck templates, and an installed nutshake renders the same decks away from the checkout."""
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "tests" / "configs" / "tiny.yaml"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """A scratch virtual environment with nutshake installed from the checkout, not editable
    (`pip install .`); its dependencies are this environment's packages (a .pth line), so the
    install resolves them without downloading them again."""
    import site
    import sysconfig
    tmp = tmp_path_factory.mktemp("package")
    venv = tmp / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)],
                          capture_output=True, text=True)
    assert made.returncode == 0, made.stderr
    python = venv / "bin" / "python"
    target = Path(subprocess.run([str(python), "-c", "import sysconfig; "
                                  "print(sysconfig.get_paths()['purelib'])"],
                                 capture_output=True, text=True).stdout.strip())
    ours = sysconfig.get_paths()["purelib"]
    (target / "deps.pth").write_text(ours + "\n")
    inst = subprocess.run([str(python), "-m", "pip", "install", "-q",
                           "--disable-pip-version-check", str(ROOT)],
                          capture_output=True, text=True, timeout=600)
    assert inst.returncode == 0, inst.stderr[-3000:]
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                            "--disable-pip-version-check", "-w", str(tmp / "wheel"), str(ROOT)],
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr[-3000:]
    wheel = next((tmp / "wheel").glob("nutshake-*.whl"))
    return wheel, python, target


def test_wheel_carries_schema_and_templates(installed):
    wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    templates = sorted(p.relative_to(ROOT / "templates").as_posix()
                       for p in (ROOT / "templates").rglob("*.j2"))
    assert templates and all(f"nutshake/templates/{t}" in names for t in templates)
    assert "nutshake/schema/params.schema.yaml" in names


def test_installed_package_renders_the_checkouts_decks(installed, tmp_path):
    _, python, target = installed
    away = tmp_path / "elsewhere"
    away.mkdir()
    where = subprocess.run([str(python), "-c", "import nutshake.run.render as r; "
                            "print(r.__file__); print(r.TEMPLATE_ROOT)"],
                           cwd=away, capture_output=True, text=True)
    assert where.returncode == 0, where.stderr
    module, root = where.stdout.split()
    assert module.startswith(str(target)) and root.startswith(str(target))   # not the checkout
    for stage in ("pack", "relax", "shake"):
        args = ["-m", "nutshake", "render", stage, str(TINY)]
        there = subprocess.run([str(python), *args], cwd=away, capture_output=True, text=True)
        here = subprocess.run([sys.executable, *args], cwd=ROOT, capture_output=True, text=True)
        assert there.returncode == 0, there.stderr[-2000:]
        assert there.stdout == here.stdout and "nutshake" in there.stdout
    version = subprocess.run([str(target.parent.parent.parent / "bin" / "nutshake"),
                              "--version"], cwd=away, capture_output=True, text=True)
    assert version.returncode == 0 and version.stdout.startswith("nutshake ")


def test_an_installed_nutshake_run_away_from_a_checkout_says_what_it_needs(installed, tmp_path):
    """`nutshake run` from an installed package in a folder with no workflow: one line saying
    it needs a clone of the repository, no Snakemake traceback."""
    _, python, target = installed
    away = tmp_path / "elsewhere"
    away.mkdir()
    proc = subprocess.run([str(python), "-m", "nutshake", "run", str(TINY)], cwd=away,
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "no Snakefile here nor beside the installed package" in proc.stderr
    assert "Traceback" not in proc.stderr

"""Every shell command shown in README.md and docs/*.md works as shown.

The commands are read from the ```sh code blocks. Each is classified: a Snakemake target is
dry-run (``-n``) with every shipped config it names; a ``nutshake`` subcommand is run with
``--help`` and, where it is cheap, for real on the tiny config (``CONFIG`` stands for it); the
benchmark with ``--dry``. A command that cannot run here is listed in ``NOT_RUN`` with the
reason, and a command in the docs that no rule below knows fails the test: a new command is
never skipped silently. A command fails on a non-zero exit or a traceback."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "tests" / "configs" / "tiny.yaml"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

NOT_RUN = {
    "make run": "the whole default pipeline (minutes): the quick start, run by a newcomer",
    "make test": "the test suite itself",
    ".venv/bin/python -m pytest -m \"not engine\"": "the test suite itself",
    "NUTSHAKE_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_golden.py":
        "rewrites the golden decks (tests/test_golden.py compares them)",
    ".venv/bin/python tests/mutation/run.py": "runs the offline tests 18 times in a copy of the checkout (minutes)",
    "NUTSHAKE_LIGGGHTS=/opt/liggghts/bin/lmp_auto bash scripts/setup.sh":
        "an example path: setup's rootless branch names an engine that is not here",
    ".venv/bin/snakemake all --report report.html":
        "the report of finished results: tests/test_pipeline.py::test_html_report",
}
ENGINE_SUBCOMMANDS = {"twobody": "runs one collision in the engine",
                      "extremes": "runs the stability matrix in the engine (minutes)",
                      "stop": "acts on a shake under way (tests/test_hand_stop.py stops one)",
                      "seeds": "runs the pipeline round by round (tests/test_seeds.py runs it "
                               "on the tiny scene)"}


def documented_commands() -> list[tuple[str, str]]:
    out = []
    for doc in DOCS:
        text = doc.read_text()
        for block in re.finditer(r"^```(?:sh|bash)\n(.*?)^```", text, re.S | re.M):
            for line in block.group(1).splitlines():
                command = re.split(r"\s{2,}#|\s+#\s", line)[0].strip()
                if command and not command.startswith("#"):
                    out.append((doc.relative_to(ROOT).as_posix(), command))
    return out


COMMANDS = documented_commands()


def run(argv, cwd=ROOT, timeout=300):
    proc = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Traceback" not in text, (argv, text[-3000:])
    return text


def snakemake_dry(words, workdir):
    words = [w for w in words if w not in ("-j2", "-j1")]
    return run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d",
                str(workdir), "-n", *words], cwd=ROOT)


def test_the_docs_show_commands():
    assert len(COMMANDS) >= 20
    assert any(c.startswith(".venv/bin/nutshake plan") for _, c in COMMANDS)


@pytest.mark.parametrize("doc, command", COMMANDS, ids=[c[:60] for _, c in COMMANDS])
def test_documented_command(doc, command, tmp_path):
    if command in NOT_RUN:
        pytest.skip(f"{doc}: {NOT_RUN[command]}")
    words = shlex.split(command)
    if words[0] == ".venv/bin/snakemake":
        for w in words:
            if w.endswith(".yaml"):
                assert (ROOT / w).exists(), f"{doc} names {w}, which does not exist"
        # The profile's and the configs' paths are the checkout's; results in a scratch folder.
        words = [str(ROOT / w) if w.startswith(("config/", "profiles/")) else w
                 for w in words[1:]]
        if "--configfile" not in words:       # run from the checkout: its default config
            words += ["--configfile", str(ROOT / "config" / "params.yaml")]
        out = snakemake_dry(words, tmp_path)
        assert "Nothing to be done" in out or "dry-run" in out.lower() or "Job stats" in out
        return
    if words[0] == ".venv/bin/nutshake" or words[:3] == [".venv/bin/python", "-m", "nutshake"]:
        args = words[1:] if words[0] == ".venv/bin/nutshake" else words[3:]
        sub = args[0]
        run([sys.executable, "-m", "nutshake", sub, "--help"])
        if sub in ENGINE_SUBCOMMANDS:
            pytest.skip(f"{doc}: `nutshake {sub}` {ENGINE_SUBCOMMANDS[sub]}; --help ran")
        real = [str(TINY) if a in ("CONFIG", "[CONFIG]") else a for a in args]
        real = [a for a in real if not a.startswith("[")]
        if sub in ("status", "tables"):
            real += ["--results", str(ROOT / "docs" / "study")] if sub == "tables" else [
                "--results", str(tmp_path)]
        if sub == "scene" and len(real) == 1:
            real.append(str(TINY))
        if sub == "plan":     # a refit or a calibration is written here, not into the checkout
            real += ["--calibration", str(tmp_path / "calibration.json")]
        run([sys.executable, "-m", "nutshake", *real])
        return
    if words[:2] == [".venv/bin/python", "bench/run.py"]:
        out = run([sys.executable, "bench/run.py", *words[2:], "--dry"])
        assert "| section | scene |" in out
        return
    if words[:2] == ["pvpython", "scripts/paraview_view.py"]:
        # ParaView's own Python: its --help here; tests/test_paraview.py renders for real.
        import shutil
        from conftest import unavailable
        if shutil.which("pvpython") is None:
            unavailable(f"{doc}: pvpython is not installed (scripts/setup.sh)")
        out = run(["pvpython", str(ROOT / "scripts" / "paraview_view.py"), "--help"])
        assert "--png" in out
        return
    pytest.fail(f"{doc}: no rule runs or lists `{command}`: add one to this test")

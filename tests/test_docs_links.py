"""Every relative link and every module path named in the tracked Markdown files resolves."""
from __future__ import annotations

import re
import subprocess

import pytest

from conftest import ROOT

LINK = re.compile(r"\]\(([^)\s]+)\)")
MODULE = re.compile(r"`((?:nutshake|bench|tests|scripts|rules|templates|config)/"
                    r"[A-Za-z0-9_./-]+\.(?:py|smk|yaml|j2))`")


def markdown_files() -> list[str]:
    out = subprocess.run(["git", "ls-files", "*.md"], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout.split()
    return [f for f in out if (ROOT / f).exists()]


@pytest.mark.parametrize("name", markdown_files())
def test_links_and_module_paths_resolve(name):
    path = ROOT / name
    text = path.read_text()
    broken = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            continue
        local = target.split("#")[0]
        if local and not (path.parent / local).exists():
            broken.append(target)
    broken += [m for m in MODULE.findall(text) if not (ROOT / m).exists()]
    assert not broken, f"{name}: {broken}"

"""The project speaks of itself alone: no code, config, template or data file dates its work by
numbered stints of work (an ordinal before the word for a stint), and no document speaks of
its stints of work at all; a measurement names its date, its commit and its command."""
from __future__ import annotations

import re
import subprocess

from conftest import ROOT

ORDINAL = ("first|second|third|fourth|fifth|sixth|seventh|eighth|ninth|tenth|eleventh|"
           "twelfth|thirteenth|fourteenth|fifteenth|sixteenth|seventeenth|eighteenth|"
           "nineteenth|twentieth|earlier|previous|this|next")
STINT = re.compile(rf"(?i)\b({ORDINAL})(\s+(to|and)\s+({ORDINAL}))?\s+sessions?\b")
FOLDERS = ("nutshake", "bench", "config", "rules", "scripts", "templates", "tests", "profiles",
           "Snakefile", "Makefile", "README.md", "docs")
ANY = re.compile(r"(?i)\bsessions?\b")
"""In the documents (docs/, the README, their committed study records) the word alone."""


def test_no_code_or_config_numbers_the_stints_of_work():
    files = subprocess.run(["git", "ls-files", *FOLDERS], cwd=ROOT, capture_output=True,
                           text=True, check=True).stdout.split()
    hits = []
    for name in files:
        path = ROOT / name
        if not path.is_file() or path.suffix in (".gz", ".png", ".restart", ".stl"):
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        hits += [f"{name}: {m.group(0)}" for m in STINT.finditer(text)]
        if name.startswith("docs/") or name == "README.md":
            hits += [f"{name}: {m.group(0)}" for m in ANY.finditer(text)]
    assert not hits, hits

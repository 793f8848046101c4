"""The project speaks of itself alone: no code, config, template or data file dates its work by
numbered stints of work (an ordinal before the word for a stint); a measurement names its
commit and command.
(docs/ is not yet covered: its narrative still numbers them.)"""
from __future__ import annotations

import re
import subprocess

from conftest import ROOT

ORDINAL = ("first|second|third|fourth|fifth|sixth|seventh|eighth|ninth|tenth|eleventh|"
           "twelfth|thirteenth|fourteenth|fifteenth|sixteenth|seventeenth|eighteenth|"
           "nineteenth|twentieth|earlier|previous|this|next")
STINT = re.compile(rf"(?i)\b({ORDINAL})(\s+(to|and)\s+({ORDINAL}))?\s+sessions?\b")
FOLDERS = ("nutshake", "bench", "config", "rules", "scripts", "templates", "tests", "profiles",
           "Snakefile", "Makefile", "README.md")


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
    assert not hits, hits

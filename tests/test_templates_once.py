"""Templates are written once: no run of SHARED or more lines (blank lines left out) stands
in two places of templates/ (the engines' decks share their blocks through macros)."""
from collections import defaultdict

from conftest import ROOT

SHARED = 6


def shared_runs(root=ROOT / "templates", length=SHARED):
    """Places (file, first line) of every run of ``length`` non-blank lines, stripped, found
    in more than one place, grouped by the run."""
    places = defaultdict(list)
    for path in sorted(root.rglob("*.j2")):
        lines = [(i + 1, t.strip()) for i, t in enumerate(path.read_text().splitlines())
                 if t.strip()]
        for k in range(len(lines) - length + 1):
            window = tuple(t for _, t in lines[k:k + length])
            places[window].append((path.relative_to(root).as_posix(), lines[k][0]))
    out = {}
    for window, where in places.items():
        if len(where) < 2:
            continue
        # Overlapping windows of one file are one place.
        distinct = []
        for f, line in where:
            if not any(f == g and abs(line - m) < length for g, m in distinct):
                distinct.append((f, line))
        if len(distinct) > 1:
            out[window] = distinct
    return out


def test_no_template_block_is_written_twice():
    runs = shared_runs()
    listing = "\n".join(f"{where}: {window[0]} ..." for window, where in runs.items())
    assert not runs, f"blocks of {SHARED}+ lines written twice in templates/:\n{listing}"


def test_the_check_finds_a_copied_block(tmp_path):
    block = "\n".join(f"line {i}" for i in range(SHARED)) + "\n"
    (tmp_path / "a.j2").write_text("head a\n" + block)
    (tmp_path / "b.j2").write_text(block + "tail b\n")
    (tmp_path / "c.j2").write_text("\n".join(f"line {i}" for i in range(SHARED - 1)) + "\n")
    runs = shared_runs(tmp_path)
    assert list(runs.values()) == [[("a.j2", 2), ("b.j2", 1)]]

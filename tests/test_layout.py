"""The results tree is one contract (nutshake.io.layout): no other module of the package, rule
file, rule script or benchmark spells a results file's name, and the rules chain through
``rules.X.output`` where the wildcards match."""
import ast
import io
import re
import tokenize
from pathlib import Path

import pytest

from nutshake.io import layout

ROOT = Path(__file__).resolve().parent.parent
# ParaView's Python runs scripts/paraview_view.py, which imports nothing of nutshake.
EXEMPT = {"nutshake/io/layout.py", "scripts/paraview_view.py"}


def results_names() -> set[str]:
    """Every file name the layout defines (without its stage folder)."""
    values = [v for k, v in vars(layout).items() if k.isupper() and isinstance(v, str)]
    values += [v for k, v in vars(layout).items() if k.isupper() and isinstance(v, dict)
               for v in v.values()]
    values += list(layout.SETTLED_FILES)
    names = {Path(v).name for v in values if "." in Path(v).name and "*" not in v
             and "\\" not in v}
    return names | {layout.HAND_STOP, layout.CHECKPOINT_GLOB}


def spelled(text: str, names: set[str]) -> list[str]:
    """The results file names a string spells as a file (after a start, a slash, a space, a
    parenthesis or a quote: ``yade_trajectory.csv`` is another file)."""
    return sorted(n for n in names
                  if re.search(rf"(^|[/\s(\"'`]){re.escape(n)}", text))


def python_strings(source: str) -> list[tuple[int, str]]:
    """The string constants of a Python module (f-strings' literal parts too), without the
    docstrings."""
    tree = ast.parse(source)
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docs.add(id(body[0].value))
    return [(n.lineno, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs]


def snakemake_strings(source: str) -> list[tuple[int, str]]:
    """The string tokens of a rule file, without its triple-quoted docstrings."""
    out = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.STRING and not re.match(r"^[rbfuRBFU]*(\"\"\"|''')", tok.string):
            out.append((tok.start[0], tok.string))
    return out


def sources() -> list[Path]:
    files = sorted((ROOT / "nutshake").rglob("*.py")) + sorted((ROOT / "scripts").glob("*.py"))
    files += sorted((ROOT / "bench").glob("*.py")) + sorted((ROOT / "rules").glob("*.smk"))
    return files + [ROOT / "Snakefile"]


def offences(path: Path, names: set[str]) -> list[str]:
    text = path.read_text()
    strings = python_strings(text) if path.suffix == ".py" else snakemake_strings(text)
    return [f"{path.relative_to(ROOT)}:{line}: {', '.join(found)}"
            for line, s in strings if (found := spelled(s, names))]


def test_the_layout_names_the_files_the_docs_list():
    names = results_names()
    for name in ("series.dat", "segregation.csv", "bed.json", "trajectory.csv", "flights.csv",
                 "pack.restart", "relax.restart", "shake.restart", "bed.dump", "final.dump",
                 "surface.dump.gz", "scene.json", "summary.csv", "container.stl",
                 "benchmark.tsv", "rule.log", "progress.json", "settled.json"):
        assert name in names, name
    outputs = (ROOT / "docs" / "outputs.md").read_text()
    for name in ("series.dat", "trajectory.csv", "flights.csv", "bed.json", "scene.json"):
        assert name in outputs


def test_no_module_but_the_layout_spells_a_results_file():
    names = results_names()
    found = [o for p in sources() if p.relative_to(ROOT).as_posix() not in EXEMPT
             for o in offences(p, names)]
    assert not found, ("results file names spelled outside nutshake/io/layout.py:\n"
                       + "\n".join(found))


def test_the_check_finds_a_spelled_name(tmp_path):
    names = results_names()
    bad = tmp_path / "bad.py"
    bad.write_text('"""A docstring may say post/segregation.csv."""\n'
                   'X = "yade_trajectory.csv"\n'
                   'def f(run):\n    return run / "shake" / "series.dat"\n'
                   'def g(run):\n    return f"{run}/post/trajectory.csv"\n')
    lines = [o.split(":")[1] for o in offences_at(bad, names)]
    assert lines == ["4", "6"]
    smk = tmp_path / "bad.smk"
    smk.write_text('rule x:\n    """writes bed.json"""\n    output:\n'
                   '        f"{BED_DIR}/relax/bed.json",\n')
    assert [o.split(":")[1] for o in offences_at(smk, names)] == ["4"]


def offences_at(path: Path, names: set[str]) -> list[str]:
    text = path.read_text()
    strings = python_strings(text) if path.suffix == ".py" else snakemake_strings(text)
    return [f"{path.name}:{line}: {', '.join(found)}"
            for line, s in strings if (found := spelled(s, names))]


@pytest.mark.parametrize("rule_file, chained", [
    ("relax.smk", ["rules.pack.output.restart"]),
    ("post.smk", ["rules.shake.output.series", "rules.shake.output.final_dump"]),
    ("plot.smk", ["rules.experiment_table.output.table", "rules.shake.output.series"]),
])
def test_the_rules_chain_through_their_outputs(rule_file, chained):
    text = (ROOT / "rules" / rule_file).read_text()
    for ref in chained:
        assert ref in text, f"{rule_file}: {ref}"


def test_paths_are_strings_for_patterns_and_paths_for_paths():
    assert layout.run_dir("{exp}", "{run}") == "results/{exp}/runs/{run}"
    assert layout.join(layout.run_dir("{exp}", "{run}"), layout.SERIES) == \
        "results/{exp}/runs/{run}/shake/series.dat"
    assert layout.bed_dir("e", "b", Path("/r")) == Path("/r/e/beds/b")
    assert layout.stage_log(Path("/r/x"), "shake") == Path("/r/x/shake/rule.log")
    assert layout.vtk_of(layout.FINAL_DUMP) == "shake/final.vtk"
    assert layout.checkpoint_name(120) == "checkpoint.120.restart"
    assert re.fullmatch(layout.CHECKPOINT_PATTERN, layout.checkpoint_name(7)).group(1) == "7"
    assert layout.FIRST_OUTPUT["post"] == layout.SEGREGATION

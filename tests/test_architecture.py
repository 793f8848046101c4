"""The package's wings follow the data: io, derive, measure, run, figures, studies, in that
order, each importing only the wings before it (and itself), with no cycle between modules.

``python tests/test_architecture.py`` prints the import graph, wing by wing."""
import ast
import sys
from collections import defaultdict
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "nutshake"
WINGS = ["io", "derive", "measure", "run", "figures", "studies"]
TOP = {"cli", "__main__", "__init__"}      # the command line sits above every wing


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path) -> set[str]:
    """The nutshake modules a module imports, at any depth of its code (lazy imports too)."""
    tree = ast.parse(path.read_text())
    found = set()
    here = module_name(path).split(".")
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - node.level] if path.name != "__init__.py" else here
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "nutshake":
                continue
            for alias in node.names:
                full = f"{mod}.{alias.name}"
                found.add(full if (PACKAGE.parent / (full.replace(".", "/") + ".py")).exists()
                          or (PACKAGE.parent / full.replace(".", "/")).is_dir() else mod)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "nutshake"}
    return {m for m in found if m != "nutshake"}


def graph() -> dict[str, set[str]]:
    return {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def wing(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def rank(module: str) -> int:
    w = wing(module)
    return WINGS.index(w) if w in WINGS else len(WINGS)


def test_every_module_sits_in_a_wing():
    loose = [m for m in graph() if wing(m) not in WINGS and m.split(".")[-1] not in TOP
             and m != "nutshake"]
    assert not loose, f"modules outside the wings: {loose}"


def test_no_wing_imports_a_later_one():
    upward = [(m, i) for m, deps in graph().items() for i in deps
              if wing(m) in WINGS and rank(i) > rank(m)]
    assert not upward, "upward imports (a wing importing a later one): " + ", ".join(
        f"{m} -> {i}" for m, i in upward)


def test_no_import_cycle():
    g = graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(g.get(m, ())):
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(d):] + [d]))
            if d in g and not state.get(d):
                visit(d)
        stack.pop()
        state[m] = 2

    for m in g:
        if not state.get(m):
            visit(m)


def test_the_checks_catch_an_upward_import_and_a_cycle(tmp_path, monkeypatch):
    """The checks above fail on a package that breaks the rules: a measure module importing
    a study, and two modules importing each other."""
    pkg = tmp_path / "nutshake"
    for w in ("measure", "studies"):
        (pkg / w).mkdir(parents=True)
        (pkg / w / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "measure" / "a.py").write_text("from nutshake.studies import b\n")
    (pkg / "studies" / "b.py").write_text("def f():\n    from nutshake.measure import a\n")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", pkg)
    for check in (test_no_wing_imports_a_later_one, test_no_import_cycle):
        try:
            check()
        except AssertionError:
            continue
        raise AssertionError(f"{check.__name__} passed a package that breaks it")


if __name__ == "__main__":
    by_wing = defaultdict(list)
    for m, deps in graph().items():
        by_wing[wing(m)].append((m, sorted(deps)))
    for w in WINGS + ["__init__", "cli", "__main__"]:
        for m, deps in sorted(by_wing.get(w, [])):
            print(f"{m:34s} <- {', '.join(d.replace('nutshake.', '') for d in deps) or '-'}")


LONGEST = 80


def long_functions(root=PACKAGE, longest=LONGEST):
    """(module, function, lines) of every function over ``longest`` lines."""
    import ast
    out = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > longest:
                    out.append((path.relative_to(root).as_posix(), node.name, n))
    return out


BENCH = PACKAGE.parent / "bench"


def test_no_function_is_over_80_lines(tmp_path):
    assert not long_functions(), f"functions over {LONGEST} lines: {long_functions()}"
    assert not long_functions(BENCH), f"bench/ functions over {LONGEST} lines"
    (tmp_path / "m.py").write_text("def f():\n" + "    x = 1\n" * LONGEST)
    assert long_functions(tmp_path) == [("m.py", "f", LONGEST + 1)]


def test_no_benchmark_patches_the_import_path():
    """The benchmarks import the installed package, and each other from their own folder (a
    script's folder is first on its path; pytest adds bench/ through pyproject's pythonpath)."""
    found = [f"{p.name}:{n}" for p in sorted(BENCH.glob("*.py"))
             for n, line in enumerate(p.read_text().splitlines(), 1) if "sys.path" in line]
    tests = [p.name for p in sorted((PACKAGE.parent / "tests").glob("*.py"))
             if p.name != Path(__file__).name and "sys.path.insert" in p.read_text()]
    assert not found and not tests, (found, tests)


# Imports inside a function, each with its reason; any other belongs at the module's top (none
# avoids a cycle: the wings import only earlier ones). The CLI imports each command's modules
# when the command runs, so that `nutshake status` starts without pandas or matplotlib.
LATE_IMPORTS = {("nutshake/io/readers.py", "pandas"): "the CLI's start skips pandas",
                ("nutshake/run/engine.py", "ctypes"): "Linux only, where a job dies with its parent"}


def late_imports(root=PACKAGE) -> list[tuple[str, str]]:
    out = []
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).as_posix()
        if rel == "nutshake/cli.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for sub in ast.walk(node):
                    if isinstance(sub, (ast.Import, ast.ImportFrom)):
                        mod = sub.module if isinstance(sub, ast.ImportFrom) else sub.names[0].name
                        if (rel, mod) not in LATE_IMPORTS:
                            out.append((rel, mod))
    return out


def test_no_import_inside_a_function_without_its_reason():
    assert not late_imports(), late_imports()


LINE_LIMIT = 100


def long_lines(paths) -> list[str]:
    return [f"{p.relative_to(PACKAGE.parent)}:{n}" for p in paths
            for n, line in enumerate(p.read_text().splitlines(), 1) if len(line) > LINE_LIMIT]


def test_no_line_is_over_100_columns():
    root = PACKAGE.parent
    paths = (sorted(PACKAGE.rglob("*.py")) + sorted((root / "rules").glob("*.smk"))
             + sorted((root / "scripts").glob("*.py")) + [root / "Snakefile"])
    assert not long_lines(paths), long_lines(paths)


# What runs an engine in a test: the engine runner, the stages, a whole scene or study, or the
# engines' binaries looked up on PATH.
ENGINE_CALLS = ("run_deck", "run_scene", "measure", "run_matrix")
ENGINE_STAGES = ("pack", "relax", "shake")
ENGINE_BINARIES = ("liggghts", "lmp", "yade")


def _marked_engine(decorators) -> bool:
    return any("mark.engine" in ast.unparse(d) for d in decorators)


def _runs_an_engine(node) -> bool:
    for sub in ast.walk(node):
        if isinstance(sub, ast.Call):
            f = sub.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            owner = ast.unparse(f.value) if isinstance(f, ast.Attribute) else ""
            if name in ENGINE_CALLS or (owner == "stages" and name in ENGINE_STAGES):
                return True
            if name == "which" and sub.args and isinstance(sub.args[0], ast.Constant) \
                    and sub.args[0].value in ENGINE_BINARIES:
                return True
    return False


def unmarked_engine_tests(path: Path) -> list[str]:
    """Tests of a file that run an engine (directly, or through a fixture of the same file)
    without the ``engine`` mark (on the test, or on the module's pytestmark)."""
    tree = ast.parse(path.read_text())
    module_marked = any(
        isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "pytestmark" for t in n.targets)
        and "mark.engine" in ast.unparse(n.value) for n in tree.body)
    if module_marked:
        return []
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    engine_fixtures = {name for name, f in functions.items() if not name.startswith("test")
                       and _runs_an_engine(f)}
    out = []
    for name, f in functions.items():
        if not name.startswith("test") or _marked_engine(f.decorator_list):
            continue
        uses = {a.arg for a in f.args.args} | {
            getattr(c.func, "id", "") for c in ast.walk(f) if isinstance(c, ast.Call)}
        if _runs_an_engine(f) or uses & engine_fixtures:
            out.append(f"{path.name}::{name}")
    return out


def test_every_test_that_runs_an_engine_is_marked_engine():
    """`-m "not engine"` must leave out every test that runs LIGGGHTS, LAMMPS or YADE."""
    found = [t for p in sorted((PACKAGE.parent / "tests").glob("test_*.py"))
             for t in unmarked_engine_tests(p)]
    assert not found, found


def test_the_engine_mark_check_finds_an_unmarked_engine_test(tmp_path):
    bad = tmp_path / "test_bad.py"
    bad.write_text("import shutil\nfrom nutshake.run import stages\n\n"
                   "def helper(tmp_path):\n    stages.pack({}, None, tmp_path)\n\n"
                   "def test_a(tmp_path):\n    helper(tmp_path)\n\n"
                   "def test_b():\n    assert shutil.which('lmp')\n\n"
                   "def test_c():\n    assert 1\n")
    assert unmarked_engine_tests(bad) == ["test_bad.py::test_a", "test_bad.py::test_b"]

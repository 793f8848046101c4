"""Rendering simulator decks from the Jinja templates in ``templates/<engine>/``."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import jinja2

from nutshake.io import markers

def _template_root() -> Path:
    """templates/ of the checkout, or nutshake/templates of an installed package."""
    package = Path(__file__).resolve().parent.parent
    installed = package / "templates"
    return installed if installed.is_dir() else package.parent / "templates"


TEMPLATE_ROOT = _template_root()
STAGES = ("pack", "relax", "shake")


def _num(value: float, digits: int = 10) -> str:
    """A number as the deck prints it: ``digits`` significant digits, no trailing noise."""
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number in a deck")
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}"


def _nums(values, digits: int = 10) -> str:
    return " ".join(_num(v, digits) for v in values)


def environment(template_root: str | Path = TEMPLATE_ROOT) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_root)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        trim_blocks=False,
        lstrip_blocks=False,
    )
    env.filters["num"] = _num
    env.filters["nums"] = _nums
    env.globals["markers"] = markers.ALL     # {{ markers.relax_final.print(...) }}
    return env


def template_name(engine: str, stage: str) -> str:
    """A stage's template: an input deck (``<stage>.in.j2``), a Python script for YADE."""
    return f"{engine}/{stage}.py.j2" if engine == "yade" else f"{engine}/{stage}.in.j2"


def template_files(engine: str, stage: str) -> list[Path]:
    """The template of a stage and every template it imports, directly or through another
    (what a rule lists as input, so that editing any of them re-runs the stage)."""
    env = environment()
    seen: list[str] = []
    todo = [template_name(engine, stage)]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.append(name)
        source = env.loader.get_source(env, name)[0]
        ast = env.parse(source)
        for node in ast.find_all((jinja2.nodes.Import, jinja2.nodes.FromImport,
                                  jinja2.nodes.Include)):
            if isinstance(node.template, jinja2.nodes.Const):
                todo.append(node.template.value)
    return [TEMPLATE_ROOT / n for n in seen]


def render_deck(engine: str, stage: str, scene: Mapping[str, Any], **files: str) -> str:
    """Render the ``stage`` deck of ``engine`` for a scene (or a stage view of one).

    ``files`` are the paths the deck reads and writes (mesh_file, restart_in, restart_out, ...),
    relative to the directory the engine runs in."""
    if stage not in STAGES:
        raise ValueError(f"unknown stage {stage!r}; stages are {', '.join(STAGES)}")
    template = environment().get_template(template_name(engine, stage))
    text = template.render(s=scene, **files)
    # One blank line at most between blocks, one newline at the end.
    lines, blank = [], False
    for line in text.splitlines():
        line = line.rstrip()
        if not line:
            if blank:
                continue
            blank = True
        else:
            blank = False
        lines.append(line)
    return "\n".join(lines).strip() + "\n"

"""Readable at every size: no library module over 400 lines, every public function with a numpydoc docstring.

A public function is a module-level ``def`` whose name does not start with ``_``.  When it takes arguments its
docstring has a ``Parameters`` section naming every one (``a, b : type`` groups are allowed), and unless it is
annotated ``-> None`` a ``Returns`` (or ``Yields``) section — the sections numpydoc defines, where the shapes,
frames and units are said.
"""

import ast
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "handeye"
MODULES = sorted(PACKAGE.rglob("*.py"))
MAX_LINES = 400
UNDERLINE = re.compile(r"\s*-{3,}\s*")


def sections(doc: str | None) -> dict[str, list[str]]:
    """The numpydoc sections of a docstring: heading → its lines."""
    out: dict[str, list[str]] = {}
    name, lines = None, (doc or "").splitlines()
    for i, line in enumerate(lines):
        if i + 1 < len(lines) and line.strip() and UNDERLINE.fullmatch(lines[i + 1]):
            name = line.strip()
            out[name] = []
        elif name is not None and not UNDERLINE.fullmatch(line):
            out[name].append(line)
    return out


def documented_names(lines: list[str]) -> set[str]:
    """The argument names a Parameters section lists at its base indentation."""
    body = [line for line in lines if line.strip()]
    if not body:
        return set()
    base = min(len(line) - len(line.lstrip()) for line in body)
    names = set()
    for line in body:
        if len(line) - len(line.lstrip()) == base:
            names |= {n.strip().lstrip("*") for n in line.split(" : ")[0].strip().rstrip(":").split(",")}
    return names


def docstring_problems(path: Path, label: str | None = None) -> list[str]:
    out = []
    label = label or str(path.relative_to(PACKAGE.parent))
    for node in ast.parse(path.read_text()).body:
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) or node.name.startswith("_"):
            continue
        a = node.args
        args = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs] + [x.arg for x in (a.vararg, a.kwarg) if x]
        sec = sections(ast.get_docstring(node))
        where = f"{label}:{node.lineno} {node.name}"
        if args and "Parameters" not in sec:
            out.append(f"{where}: no Parameters section")
        elif args:
            missing = [x for x in args if x not in documented_names(sec["Parameters"])]
            if missing:
                out.append(f"{where}: Parameters does not name {missing}")
        if not (isinstance(node.returns, ast.Constant) and node.returns.value is None) and not {"Returns", "Yields"} & set(sec):
            out.append(f"{where}: no Returns section")
    return out


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE.parent)))
def test_no_module_over_400_lines(path):
    assert path.read_text().count("\n") <= MAX_LINES


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE.parent)))
def test_every_public_function_has_a_numpydoc_docstring(path):
    assert docstring_problems(path) == []


def test_the_checker_finds_a_missing_section(tmp_path):
    bad = tmp_path / "probe.py"
    bad.write_text('def f(a, b):\n    """Sum.\n\n    Parameters\n    ----------\n    a : float\n        One.\n    """\n    return a + b\n')
    assert docstring_problems(bad, "probe.py") == ["probe.py:1 f: Parameters does not name ['b']", "probe.py:1 f: no Returns section"]
    good = tmp_path / "good.py"
    good.write_text('def f(a, b) -> None:\n    """Say.\n\n    Parameters\n    ----------\n    a, b : float\n        Two.\n    """\n')
    assert docstring_problems(good, "good.py") == []

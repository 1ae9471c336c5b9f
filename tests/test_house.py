"""The house rules of CONTRIBUTING.md, checked so that they stay true.

- What a chapter shows with ``teaching.show_source`` is public, at most 40
  code lines and 80 columns: the algorithm as the theory states it.
- A module holds one idea in at most 500 code lines; a function at most 60.
- No private name crosses modules, except from the package's own
  ``_``-prefixed helper modules; no function-local import of a sibling module
  unless it breaks an import cycle (and a comment on it says so).

Code lines leave out docstrings, comments and blank lines.
"""

import ast
import importlib
import inspect
import io
import json
import re
import textwrap
import tokenize
from pathlib import Path

import pytest

import surfrec_edu

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "surfrec_edu"
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
MODULE_FILES = sorted(p for p in PACKAGE.rglob("*.py") if "data" not in p.parts)

SHOWN_LINES, SHOWN_COLUMNS = 40, 80
MODULE_LINES, FUNCTION_LINES = 500, 60


def code_lines(source):
    """The lines of ``source`` that hold code: no docstring, comment or blank line."""
    source = textwrap.dedent(source)
    tree = ast.parse(source)
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                docstrings.update(range(body[0].lineno, body[0].end_lineno + 1))
    lines = set()
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT,
                          tokenize.DEDENT, tokenize.ENDMARKER):
            continue
        lines.update(range(token.start[0], token.end[0] + 1))
    return sorted(lines - docstrings)


def test_code_lines_leave_out_docstrings_comments_and_blanks():
    source = 'def f(x):\n    """Doc.\n\n    More."""\n    # a comment\n\n    y = (x +\n         1)\n    return y  # why\n'
    assert code_lines(source) == [1, 7, 8, 9]


# --------------------------------------------------------------- shown code

def _shown_objects():
    """(notebook, expression, object) for every ``show_source(...)`` in a chapter."""
    found = []
    for path in NOTEBOOKS:
        cells = [c for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
        namespace = {}
        for cell in cells:
            try:
                tree = ast.parse("".join(cell["source"]))
            except SyntaxError:
                continue
            imports = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
            exec(compile(ast.Module(body=imports, type_ignores=[]), path.name, "exec"), namespace)
        for cell in cells:
            for expr in re.findall(r"show_source\(\s*([A-Za-z_][\w.]*)", "".join(cell["source"])):
                try:
                    found.append((path.stem, expr, eval(expr, namespace)))
                except (NameError, AttributeError):
                    found.append((path.stem, expr, None))
    return found


SHOWN = _shown_objects()


@pytest.mark.parametrize("chapter, expr, obj", SHOWN, ids=[f"{c[:2]}:{e}" for c, e, _ in SHOWN])
def test_shown_code_is_public_and_book_sized(chapter, expr, obj):
    assert obj is not None, f"{chapter} shows {expr}, which its imports do not name"
    module = inspect.getmodule(obj)
    qualname = f"{module.__name__}.{getattr(obj, '__qualname__', '')}"
    assert not any(part.startswith("_") for part in qualname.split(".")), \
        f"{chapter} shows {qualname}, a private name: the book shows public functions only"
    source = inspect.getsource(obj)
    lines = code_lines(source)
    assert len(lines) <= SHOWN_LINES, \
        f"{chapter} shows {qualname}: {len(lines)} code lines (at most {SHOWN_LINES})"
    wide = [n for n, line in enumerate(source.splitlines(), 1) if len(line) > SHOWN_COLUMNS]
    assert not wide, f"{chapter} shows {qualname}: lines {wide} are wider than {SHOWN_COLUMNS} columns"


# ------------------------------------------------------ modules and functions

def _module_name(path):
    return ".".join(path.relative_to(REPO).with_suffix("").parts).removesuffix(".__init__")


@pytest.mark.parametrize("path", MODULE_FILES, ids=lambda p: _module_name(p))
def test_modules_and_functions_are_small(path):
    source = path.read_text()
    n = len(code_lines(source))
    assert n <= MODULE_LINES, f"{_module_name(path)}: {n} code lines (at most {MODULE_LINES})"
    long = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            segment = ast.get_source_segment(source, node, padded=True)
            k = len(code_lines(segment))
            if k > FUNCTION_LINES:
                long.append(f"{node.name} ({k})")
    assert not long, f"{_module_name(path)}: functions over {FUNCTION_LINES} code lines: {long}"


def _package_modules(path, node):
    """The surfrec_edu modules an ``ImportFrom`` node of ``path`` names, fully."""
    package = _module_name(path).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    if node.level:
        base = package[:len(package) - node.level + 1]
    else:
        base = []
    target = base + (node.module.split(".") if node.module else [])
    return target


def _is_module(dotted):
    """Whether ``dotted`` names a module (not a function or class inside one)."""
    try:
        return importlib.util.find_spec(".".join(dotted)) is not None
    except ModuleNotFoundError:                   # a name inside a plain module
        return False


@pytest.mark.parametrize("path", MODULE_FILES, ids=lambda p: _module_name(p))
def test_no_private_name_crosses_modules(path):
    source = path.read_text()
    tree = ast.parse(source)
    crossing = []
    imported_modules = {}
    for node in ast.walk(tree):
        if not isinstance(node, ast.ImportFrom):
            continue
        target = _package_modules(path, node)
        if not target or target[0] != "surfrec_edu":
            continue
        for alias in node.names:
            full = target + [alias.name]
            if _is_module(full):
                imported_modules[alias.asname or alias.name] = full
            elif alias.name.startswith("_") and not target[-1].startswith("_"):
                crossing.append(f"{'.'.join(target)}.{alias.name} (line {node.lineno})")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in imported_modules and node.attr.startswith("_") \
                and not node.attr.startswith("__") \
                and not imported_modules[node.value.id][-1].startswith("_"):
            crossing.append(f"{'.'.join(imported_modules[node.value.id])}.{node.attr} (line {node.lineno})")
    assert not crossing, f"{_module_name(path)} uses private names of other modules: {sorted(set(crossing))}"


@pytest.mark.parametrize("path", MODULE_FILES, ids=lambda p: _module_name(p))
def test_sibling_imports_sit_at_the_top_unless_they_break_a_cycle(path):
    source = path.read_text()
    lines = source.splitlines()
    local = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for inner in ast.walk(node):
                if isinstance(inner, ast.ImportFrom) and (inner.level or (inner.module or "").startswith("surfrec_edu")):
                    said = " ".join(lines[max(inner.lineno - 2, 0):inner.end_lineno]).lower()
                    if "cycle" not in said:
                        local.append(f"line {inner.lineno} in {node.name}")
    assert not local, f"{_module_name(path)} imports siblings inside functions: {sorted(set(local))}"

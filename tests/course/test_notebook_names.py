"""Every course-tooling name a chapter uses exists, and is public.

The notebooks call ``plotting.X``, ``exercises.X``, ``widgets.X`` and
``teaching.X`` and import names from those modules; when a module is split
or a helper renamed, a chapter would fail only when it is run. This test
reads the notebooks' code cells and looks each name up.
"""

import ast
import json
import re
from pathlib import Path

import pytest

from surfrec_edu.course import exercises, plotting, teaching, widgets

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))
MODULES = {"plotting": plotting, "exercises": exercises, "widgets": widgets,
           "teaching": teaching}


def _code(path):
    cells = json.loads(path.read_text())["cells"]
    return "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")


def _used_names(path):
    """(module, name) for every ``module.name`` and ``from ...module import name``."""
    code = _code(path)
    used = set(re.findall(r"\b(plotting|exercises|widgets|teaching)\.([A-Za-z_]\w*)", code))
    for line in code.splitlines():
        stripped = line.strip()
        if not stripped.startswith("from surfrec_edu"):
            continue
        try:
            node = ast.parse(stripped).body[0]
        except SyntaxError:                   # a line continued on the next one
            continue
        last = node.module.split(".")[-1]
        if last in MODULES:
            used.update((last, alias.name) for alias in node.names)
    return sorted(used)


USED = sorted({(path.stem, module, name) for path in NOTEBOOKS for module, name in _used_names(path)})


def test_the_notebooks_use_the_course_tooling():
    assert NOTEBOOKS
    assert {module for _, module, _ in USED} == set(MODULES)


@pytest.mark.parametrize("chapter, module, name", USED,
                         ids=[f"{c[:2]}:{m}.{n}" for c, m, n in USED])
def test_every_name_a_chapter_uses_exists(chapter, module, name):
    assert hasattr(MODULES[module], name), f"{chapter} uses {module}.{name}, which does not exist"
    assert not name.startswith("_"), f"{chapter} uses the private {module}.{name}"


@pytest.mark.parametrize("module", sorted(MODULES))
def test_the_packages_list_every_public_name_they_hold(module):
    namespace = MODULES[module]
    public = {name for name, value in vars(namespace).items()
              if not name.startswith("_") and getattr(value, "__module__", "").startswith(namespace.__name__)}
    assert public <= set(namespace.__all__)
    assert all(hasattr(namespace, name) for name in namespace.__all__)

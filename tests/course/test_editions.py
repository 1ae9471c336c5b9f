"""The student edition: no solution survives, every stub stays, nothing breaks."""

import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from surfrec_edu.course import editions

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def _nb(*cells):
    return {"cells": [{"cell_type": kind, "source": source, "metadata": {"tags": tags},
                       **({"outputs": [{"output_type": "stream", "name": "stdout", "text": "x"}],
                           "execution_count": 3} if kind == "code" else {})}
                      for kind, source, tags in cells],
            "metadata": {}, "nbformat": 4, "nbformat_minor": 5}


def _solution_lines(nb):
    """Distinctive lines of the solution cells (long enough not to occur by chance)."""
    lines = set()
    for cell in nb["cells"]:
        if editions.is_solution(cell):
            source = "".join(cell["source"])
            lines |= {line.strip() for line in source.splitlines() if len(line.strip()) >= 40}
    return lines


def _other_lines(nb):
    return {line.strip() for cell in nb["cells"] if not editions.is_solution(cell)
            for line in "".join(cell["source"]).splitlines()}


def test_student_notebook_drops_exactly_the_solution_cells():
    nb = _nb(("markdown", "# 1. T", []), ("code", "def f():\n    raise NotImplementedError", ["exercise-stub"]),
             ("markdown", ":::{solution-start} ex\n:::", ["solution"]),
             ("code", "def f():\n    return 1", ["solution"]), ("code", "check(f)", []))
    student = editions.student_notebook(nb)
    sources = [c["source"] for c in student["cells"]]
    assert sources == ["# 1. T", editions.STUDENT_NOTE, nb["cells"][1]["source"], "check(f)"]
    assert all(c["outputs"] == [] and c["execution_count"] is None
               for c in student["cells"] if c["cell_type"] == "code")
    assert len(nb["cells"]) == 5 and nb["cells"][1]["outputs"]           # input untouched
    kept = editions.student_notebook(nb, clear_outputs=False, note=False)
    assert [c["source"] for c in kept["cells"]] == ["# 1. T", nb["cells"][1]["source"], "check(f)"]
    assert kept["cells"][1]["outputs"]


def test_dependencies_on_solutions_are_found_and_scoped():
    broken = _nb(("code", "helper = 2", ["solution"]), ("code", "print(helper + 1)", []))
    assert editions.solution_dependencies(broken) == [("helper", 1)]
    # A stub defining the same name, function parameters and locals are not dependencies.
    fine = _nb(("code", "def f(x):\n    y = x\n    return y", ["exercise-stub"]),
               ("code", "def f(x):\n    helper = x\n    return helper", ["solution"]),
               ("code", "def g(helper):\n    return helper\nprint(f(1), g(2))", []))
    assert editions.solution_dependencies(fine) == []
    # A read inside a function body counts (it runs when called).
    late = _nb(("code", "table = {}", ["solution"]), ("code", "def g():\n    return table", []))
    assert editions.solution_dependencies(late) == [("table", 1)]
    with pytest.raises(TypeError, match="notebook"):
        editions.student_notebook([1, 2])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_solution_text_survives_and_stubs_remain(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    student = editions.student_notebook(nb)
    text = json.dumps(student)
    leaked = {line for line in _solution_lines(nb) - _other_lines(nb) if json.dumps(line)[1:-1] in text}
    assert not leaked, f"solution text in the student edition: {sorted(leaked)[:3]}"
    assert not any(editions.is_solution(c) for c in student["cells"])
    stubs = [c for c in student["cells"] if editions.is_stub(c)]
    assert stubs and len(stubs) == sum(editions.is_stub(c) for c in nb["cells"])
    assert editions.solution_dependencies(nb) == [], "a student cell needs a solution's name"
    for cell in nb["cells"]:                 # an exercise in a solution cell would vanish with it
        if editions.is_solution(cell):
            assert "{exercise}" not in "".join(cell["source"]), "an exercise inside a solution cell"


def test_a_student_notebook_runs_through(tmp_path):
    """Executed end to end: up to its stubs, through them, and the self-checks say 'not yet'."""
    path = ROOT / "notebooks" / "14_marching_cubes.ipynb"
    written = editions.write_student_notebooks(path.parent, tmp_path)
    student = nbformat.read(tmp_path / path.name, as_version=4)
    assert len(written) == len(NOTEBOOKS)
    NotebookClient(student, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    outputs = "".join(out.get("text", "") for cell in student.cells if cell.cell_type == "code"
                      for out in cell.get("outputs", []))
    assert "NotImplementedError" in outputs or "not implemented" in outputs.lower()


def test_student_book_source(tmp_path):
    executed = tmp_path / "executed"
    executed.mkdir()
    for path in NOTEBOOKS:
        nb = json.loads(path.read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            if cell["cell_type"] == "code":
                cell["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "ran"}]
        (executed / path.name).write_text(json.dumps(nb))
    out = editions.write_student_book_source(ROOT, executed, tmp_path / "src")
    assert "(student edition)" in (out / "_config.yml").read_text()
    assert 'execute_notebooks: "off"' in (out / "_config.yml").read_text()
    assert "instructor_guide" not in (out / "_toc.yml").read_text()
    assert not (out / "book" / "instructor_guide.md").exists()
    assert "instructor_guide" not in (out / "book" / "intro.md").read_text()     # links made plain
    assert "instructor guide" in (out / "book" / "intro.md").read_text()
    for path in NOTEBOOKS:
        nb = json.loads((out / "notebooks" / path.name).read_text())
        assert not any(editions.is_solution(c) for c in nb["cells"])
        start = next(i for i, c in enumerate(nb["cells"])
                     if c["cell_type"] == "markdown" and "".join(c["source"]).startswith("## Exercises"))
        before = [c for c in nb["cells"][:start] if c["cell_type"] == "code"]
        after = [c for c in nb["cells"][start:] if c["cell_type"] == "code"]
        assert all(c["outputs"] for c in before) and not any(c["outputs"] for c in after)
    (executed / NOTEBOOKS[0].name).unlink()
    with pytest.raises(FileNotFoundError, match="build the full book"):
        editions.write_student_book_source(ROOT, executed, tmp_path / "src2")


def test_slide_types():
    nb = _nb(("markdown", "# 7. Crust", []), ("code", "import numpy", ["hide-cell"]),
             ("markdown", "## Theory\ntext", []), ("markdown", "### Poles", []),
             ("code", "x = 1", []), ("markdown", ":::{solution} a", ["solution"]))
    assert editions.add_slide_metadata(nb)
    assert [c["metadata"]["slideshow"]["slide_type"] for c in nb["cells"]] == \
        ["slide", "skip", "slide", "subslide", "-", "skip"]
    assert not editions.add_slide_metadata(nb)                       # idempotent


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_chapter_can_be_presented_as_slides(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    assert not editions.add_slide_metadata(nb), \
        f"{path.name} lacks slide metadata: run `python -m surfrec_edu.course.editions slides notebooks/*.ipynb`"

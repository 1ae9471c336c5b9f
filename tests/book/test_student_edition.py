"""Checks of the student edition that `make student` built (after the full book).

No solution text may reach a student, the instructor guide stays out, and
every chapter and every exercise is still there.
"""

import json
import re
from pathlib import Path

import pytest

from surfrec_edu.course import editions

REPO = Path(__file__).resolve().parents[2]
HTML = REPO / "_build" / "student" / "html"
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))


def _visible_text(html):
    html = re.sub(r"<(script|style)\b.*?</\1>", " ", html, flags=re.S)
    text = re.sub(r"<[^>]+>", " ", html)
    for entity, char in [("&lt;", "<"), ("&gt;", ">"), ("&quot;", '"'), ("&#39;", "'"), ("&amp;", "&")]:
        text = text.replace(entity, char)
    return re.sub(r"\s+", " ", text)


def _distinctive_solution_lines(nb):
    """Lines of solution cells that occur nowhere else in the notebook (>= 40 characters)."""
    sol, other = set(), set()
    for cell in nb["cells"]:
        lines = {line.strip() for line in "".join(cell["source"]).splitlines()}
        (sol if editions.is_solution(cell) else other).update(lines)
    return {line for line in sol - other
            if len(line) >= 40 and not line.startswith(":::") and "$" not in line and "`" not in line}


def test_the_student_book_was_built():
    assert (HTML / "index.html").exists(), "no _build/student/html: run `make student`"
    assert not (HTML / "book" / "instructor_guide.html").exists()
    assert "instructor_guide" not in (HTML / "index.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_solution_reaches_the_student_page(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    page = HTML / "notebooks" / f"{path.stem}.html"
    assert page.exists(), f"{page} missing from the student book"
    html = page.read_text(encoding="utf-8")
    text = _visible_text(html)
    lines = _distinctive_solution_lines(nb)
    assert lines, "the chapter has solutions, so some of their text must be testable"
    leaked = [line for line in lines if re.sub(r"\s+", " ", line) in text]
    assert not leaked, f"solution text in the student page: {leaked[:2]}"
    assert 'class="solution' not in html and "solution-start" not in html
    assert "tag_solution" not in html
    n_exercises = sum("{exercise}" in "".join(c["source"]) for c in nb["cells"])
    assert html.count('class="exercise admonition"') >= n_exercises >= 3


def test_the_full_book_does_have_the_solutions():
    """The same checks on the full book find the solutions: the test above can fail."""
    path = NOTEBOOKS[0]
    nb = json.loads(path.read_text(encoding="utf-8"))
    html = (REPO / "_build" / "html" / "notebooks" / f"{path.stem}.html").read_text(encoding="utf-8")
    text = _visible_text(html)
    assert any(re.sub(r"\s+", " ", line) in text for line in _distinctive_solution_lines(nb))
    assert 'class="solution' in html and "tag_solution" in html


def test_student_notebooks_were_written():
    out = REPO / "_build" / "student" / "notebooks"
    assert sorted(p.name for p in out.glob("*.ipynb")) == [p.name for p in NOTEBOOKS]
    for path in out.glob("*.ipynb"):
        nb = json.loads(path.read_text(encoding="utf-8"))
        assert not any(editions.is_solution(c) for c in nb["cells"])
        assert any(editions.is_stub(c) for c in nb["cells"])

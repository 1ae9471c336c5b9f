import pytest

from surfrec_edu.course import teaching


def _documented(x):
    """A docstring
    on two lines."""
    return x + 1


def test_source_of_returns_the_function_text():
    text = teaching.source_of(_documented)
    assert text.startswith("def _documented(x):") and "return x + 1" in text


def test_show_source_renders_highlighted_html():
    code = teaching.show_source(_documented)
    html = code._repr_html_()
    assert "_documented" in html and "<span" in html


def test_show_source_can_drop_the_docstring():
    text = teaching.show_source(_documented, docstring=False).data
    assert "A docstring" not in text and "return x + 1" in text


def test_source_of_builtin_is_a_clear_error():
    with pytest.raises(TypeError, match="no Python source"):
        teaching.source_of(len)


def test_quiz_static_form_and_live_widget(monkeypatch):
    from surfrec_edu.course import teaching

    monkeypatch.delenv("SURFREC_HEADLESS", raising=False)
    q = teaching.quiz("Which <set> is empty?", ["the circumcircle's inside", "the hull"], 0,
                      ["Delaunay: no site inside.", "The hull holds every site."])
    static = q.to_html()
    assert static.count("<details") == 2 and "&lt;set&gt;" in static and "<script" not in static
    assert "Right. Delaunay" in static and "Not quite. The hull" in static
    bundle = q._repr_mimebundle_()
    assert bundle["text/html"] == static
    assert "application/vnd.jupyter.widget-view+json" in bundle          # live form too
    box = q.widget()
    choices, button, feedback = box.children[1:]
    button.click()
    assert "Choose" in feedback.value
    choices.value = 1
    button.click()
    assert feedback.value.startswith("Not quite.")
    choices.value = 0
    button.click()
    assert feedback.value.startswith("Right.")


@pytest.mark.parametrize("options, answer, explanations", [
    (["only one"], 0, None), (["a", "a"], 0, None), (["a", "b"], 2, None), (["a", "b"], 0, ["x"]),
])
def test_quiz_refuses_bad_definitions(options, answer, explanations):
    from surfrec_edu.course import teaching

    with pytest.raises(ValueError):
        teaching.quiz("?", options, answer, explanations)


def test_quiz_without_a_front_end_is_static_only(monkeypatch):
    from surfrec_edu.course import teaching

    monkeypatch.setenv("SURFREC_HEADLESS", "1")
    bundle = teaching.quiz("?", ["a", "b"], 1)._repr_mimebundle_()
    assert set(bundle) == {"text/plain", "text/html"}

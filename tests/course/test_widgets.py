import matplotlib

matplotlib.use("Agg")

import re

import pytest

from surfrec_edu.course import widgets


def test_animation_embeds_every_frame():
    calls = []

    def draw(ax, value, *, offset):
        calls.append(value)
        ax.plot([0, value + offset], [0, 1])

    html = widgets.animation(draw, [1, 2, 3], offset=1).data
    assert "<script" in html and html.count("data:image/png;base64") >= 3
    assert set(calls) == {1, 2, 3}


def test_animation_frames_carry_the_alt_text():
    html = widgets.animation(lambda ax, v: ax.plot([0, v]), [1, 2],
                             alt='A segment "growing" from 1 to 2').data
    images = re.findall(r"<img[^>]*>", html)
    assert len(images) == 1 and 'alt="A segment &quot;growing&quot; from 1 to 2"' in images[0]


def test_animation_needs_values():
    with pytest.raises(ValueError, match="at least one value"):
        widgets.animation(lambda ax, v: None, [])


def test_explorer_wraps_the_draw_function(monkeypatch):
    monkeypatch.delenv("SURFREC_HEADLESS", raising=False)
    assert not widgets.headless()
    seen = {}

    def draw(n=3, show=True):
        seen.update(n=n, show=show)

    box = widgets.explorer(draw, n=(1, 10), show=False)
    slider, checkbox = box.children[:2]
    slider.value = 7
    box.update()
    assert seen == {"n": 7, "show": False}


def test_animation_needs_no_network():
    """matplotlib's player loads Font Awesome from a CDN; ours draws its buttons itself."""
    from surfrec_edu.course import widgets

    html = widgets.animation(lambda ax, v: ax.plot([0, v]), [1, 2]).data
    assert "font-awesome" not in html and "http" not in html.replace("http://www.w3.org", "")
    assert 'class="fa' not in html and html.count("<button") >= 9


def test_headless_explorer_draws_once_with_the_initial_values(monkeypatch):
    """Without a front end no widget is made; draw runs once as ipywidgets would start it."""
    monkeypatch.setenv("SURFREC_HEADLESS", "1")
    calls = []

    def draw(n=3, r=0.5, kind="b", flag=True, level=0.0):
        calls.append(dict(n=n, r=r, kind=kind, flag=flag, level=level))

    assert widgets.explorer(draw, n=(1, 10), r=(0.0, 2.0, 0.25), kind=["a", "b", "c"],
                            flag=False, level=(-1.0, 1.0)) is None
    assert calls == [dict(n=3, r=0.5, kind="b", flag=False, level=0.0)]

    def no_defaults(n, r, kind):
        calls.append((n, r, kind))

    widgets.explorer(no_defaults, n=(0, 10, 2), r=(0.0, 1.0, 0.3), kind={"one": 1, "two": 2})
    assert calls[-1] == (4, 0.3, 1)                     # the middle tick, as ipywidgets
    # The same values as ipywidgets chooses.
    monkeypatch.delenv("SURFREC_HEADLESS")
    box = widgets.explorer(no_defaults, n=(0, 10, 2), r=(0.0, 1.0, 0.3), kind={"one": 1, "two": 2})
    assert tuple(c.value for c in box.children[:3]) == (4, 0.3, 1)

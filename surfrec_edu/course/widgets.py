"""Explorers for readers who run the notebooks, and their stand-ins in the book.

A slider in the HTML book, which has no kernel behind it, would do nothing.
Each chapter therefore shows an explorer twice: :func:`explorer` makes the
live ipywidgets version (its cell tagged ``remove-output``, so the book shows
its code but not a dead slider), and :func:`animation` the same drawing as a
precomputed animation with play controls, which works in any browser.

When a notebook is executed without a browser (``pytest --nbval-lax``, the
book build; ``SURFREC_HEADLESS=1``, which the Makefile and the test set-up
export), no widget is created: ipywidgets opens a comm to a front end that
is not there, and nbclient then waits, now and then, for a reply that never
comes (jupyter/nbclient#312). :func:`explorer` then calls ``draw`` once with
the controls' initial values instead, so the drawing code is still run.
"""

import html as _html
import inspect
import os
import re

__all__ = ["headless", "initial_values", "explorer", "animation"]


def headless():
    """True when notebooks run without a front end (``SURFREC_HEADLESS`` set, not 0)."""
    return os.environ.get("SURFREC_HEADLESS", "") not in ("", "0")


def _initial(control, default):
    if hasattr(control, "value"):                        # a widget made by the caller
        return control.value
    if isinstance(control, bool):
        return control
    if isinstance(control, tuple) and 2 <= len(control) <= 3 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in control):
        low, high = control[0], control[1]
        integers = all(isinstance(v, int) for v in control)
        if default is not inspect.Parameter.empty and low <= default <= high:
            return default
        # ipywidgets' rule: the middle tick of the slider
        step = control[2] if len(control) == 3 else (1 if integers else (high - low) / 100)
        value = low + (int((high - low) / step) // 2) * step
        return int(value) if integers else float(value)
    if isinstance(control, dict):
        values = list(control.values())
        return default if default in values else values[0]
    if isinstance(control, (list, tuple)):
        options = [o[1] if isinstance(o, tuple) and len(o) == 2 else o for o in control]
        return default if default in options else options[0]
    return control                                       # a fixed value or a string


def initial_values(draw, **controls):
    """The values an ipywidgets explorer of ``draw`` starts from.

    As :func:`ipywidgets.interactive` chooses them: the function's default
    when it has one within the control's range, else the middle of a
    ``(min, max[, step])`` range, the first of a list of options, the value
    of a widget or of a fixed argument.

    Returns
    -------
    dict
        One value per control.
    """
    parameters = inspect.signature(draw).parameters
    return {name: _initial(control, parameters[name].default if name in parameters
                           else inspect.Parameter.empty)
            for name, control in controls.items()}


def explorer(draw, **controls):
    """An interactive explorer: ``draw(**values)`` re-run whenever a control moves.

    Parameters
    ----------
    draw : callable
        Draws one state with matplotlib (it may create its own figure).
    **controls
        One ipywidgets control (or an abbreviation such as ``(10, 200, 10)``
        or ``True``) per keyword argument of ``draw``.

    Returns
    -------
    ipywidgets.interactive or None
        None when :func:`headless`: then ``draw`` has been called once with
        :func:`initial_values`.
    """
    if headless():
        draw(**initial_values(draw, **controls))
        return None
    import ipywidgets

    return ipywidgets.interactive(draw, **controls)


def animation(draw, values, *, alt=None, figsize=(5, 5), interval=600, **fixed):
    """A play-controlled animation of ``draw(ax, value, **fixed)`` over ``values``.

    Parameters
    ----------
    draw : callable
        ``draw(ax, value, **fixed)`` draws one frame on a cleared axes.
    values : sequence
        One frame per value.
    alt : str, optional
        What the animation shows, in a sentence or two: the frames' alt text
        for a reader who cannot see them (CONTRIBUTING.md, Figures).
    figsize : tuple, optional
    interval : int, optional
        Milliseconds between frames.
    **fixed
        Passed to every call of ``draw``.

    Returns
    -------
    IPython.display.HTML
        Self-contained HTML and JavaScript (matplotlib's ``to_jshtml``): the
        frames are embedded as images, so it plays offline.
    """
    import matplotlib.pyplot as plt
    from IPython.display import HTML
    from matplotlib.animation import FuncAnimation

    values = list(values)
    if not values:
        raise ValueError("animation needs at least one value")
    fig, ax = plt.subplots(figsize=figsize)

    def frame(i):
        ax.clear()
        draw(ax, values[i], **fixed)
        return ()

    anim = FuncAnimation(fig, frame, frames=len(values), interval=interval, blit=False)
    html = _offline_controls(anim.to_jshtml(default_mode="once"), alt=alt)
    plt.close(fig)
    return HTML(html)


# matplotlib's player draws its buttons with Font Awesome icons from a CDN;
# offline they would be blank. Plain Unicode symbols need no font download.
_BUTTON_SYMBOLS = {
    "fa fa-minus": "\u2212", "fa fa-fast-backward": "|\u25c0\u25c0", "fa fa-step-backward": "|\u25c0",
    "fa fa-play fa-flip-horizontal": "\u25c0", "fa fa-pause": "\u275a\u275a", "fa fa-play": "\u25b6",
    "fa fa-step-forward": "\u25b6|", "fa fa-fast-forward": "\u25b6\u25b6|", "fa fa-plus": "+",
}


def _offline_controls(html, alt=None):
    """``to_jshtml`` output without its CDN stylesheet, buttons as Unicode symbols.

    ``alt`` becomes the alt text of the player's frame image.
    """
    html = re.sub(r"<link[^>]*font-awesome[^>]*>", "", html)
    if alt:
        html = html.replace('<img id="', f'<img alt="{_html.escape(alt.strip(), quote=True)}" id="', 1)
    for icon, symbol in _BUTTON_SYMBOLS.items():
        html = html.replace(f'<i class="{icon}"></i>', f"<span>{symbol}</span>")
    return html

"""Teaching aids used by every chapter: the package's own source, and quizzes.

The course teaches the code the tests check: a chapter never re-types an
algorithm, it shows the function from the package with :func:`show_source`.
:func:`quiz` asks a short multiple-choice question: live (ipywidgets) in a
running notebook, and as a static, script-free version in the HTML book.
"""

import html
import inspect
import textwrap

from .._validation import as_integer
from .widgets import headless

__all__ = ["show_source", "source_of", "Quiz", "quiz"]


def source_of(obj):
    """Return the source text of a function, class or module.

    Parameters
    ----------
    obj : function, class or module

    Returns
    -------
    str
        The dedented source, as ``inspect.getsource`` finds it.

    Raises
    ------
    TypeError
        If ``obj`` has no Python source (a builtin or a C extension).
    """
    try:
        return textwrap.dedent(inspect.getsource(obj))
    except (TypeError, OSError) as error:
        raise TypeError(f"no Python source for {obj!r}: {error}") from None


def show_source(obj, *, docstring=True):
    """Display the source of a package function as highlighted code.

    Parameters
    ----------
    obj : function, class or module
    docstring : bool, optional
        Keep the docstring (default). With ``False`` it is left out, which
        keeps long numpydoc docstrings from crowding a short algorithm.

    Returns
    -------
    IPython.display.Code
        Rendered as highlighted code in a notebook and in the HTML book.

    Examples
    --------
    >>> from surfrec_edu import voronoi
    >>> show_source(voronoi.circumcenters)  # doctest: +SKIP
    """
    from IPython.display import Code

    text = source_of(obj)
    if not docstring:
        text = _strip_docstring(obj, text)
    return Code(text, language="python")


def _strip_docstring(obj, text):
    doc = inspect.getdoc(obj)
    if not doc:
        return text
    lines = text.splitlines(keepends=True)
    # Find the first line that opens a triple-quoted string after the signature.
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        for quote in ('"""', "'''"):
            if stripped.startswith(quote) or stripped.startswith("r" + quote):
                # Find the closing quote (may be on the same line).
                rest = stripped[stripped.index(quote) + 3:]
                if quote in rest:
                    return "".join(lines[:i] + lines[i + 1:])
                for j in range(i + 1, len(lines)):
                    if quote in lines[j]:
                        return "".join(lines[:i] + lines[j + 1:])
    return text


class Quiz:
    """A multiple-choice question that displays itself two ways.

    In a live notebook it is an ipywidgets form (choose, press *Check*, read
    the explanation). In the HTML book, which has no kernel, it is plain
    HTML: each option is a ``<details>`` element that opens to say whether
    it is right and why, so it works without any script. The book's
    configuration renders the HTML form (``nb_mime_priority_overrides``).

    Parameters
    ----------
    question : str
    options : sequence of str
        At least two, distinct.
    answer : int
        Index of the right option.
    explanations : sequence of str, optional
        One per option: why it is right or wrong.
    """

    def __init__(self, question, options, answer, explanations=None):
        options = [str(o) for o in options]
        if len(options) < 2 or len(set(options)) != len(options):
            raise ValueError("a quiz needs at least two distinct options")
        answer = as_integer(answer, "answer (the index of the right option)",
                            minimum=0, maximum=len(options) - 1)
        explanations = [""] * len(options) if explanations is None else [str(e) for e in explanations]
        if len(explanations) != len(options):
            raise ValueError(f"{len(options)} options but {len(explanations)} explanations")
        self.question, self.options, self.answer = str(question), options, answer
        self.explanations = explanations

    def verdict(self, choice):
        """The feedback for option ``choice``: 'Right.' or 'Not quite.' and the explanation."""
        head = "Right." if choice == self.answer else "Not quite."
        return f"{head} {self.explanations[choice]}".strip()

    def to_html(self):
        """The static form: the question and one ``<details>`` per option."""
        items = "".join(
            f"<details class='quiz-option'><summary>{html.escape(option)}</summary>"
            f"<p class='quiz-{'right' if i == self.answer else 'wrong'}'>"
            f"{html.escape(self.verdict(i))}</p></details>"
            for i, option in enumerate(self.options))
        return (f"<div class='quiz'><p><b>Quiz.</b> {html.escape(self.question)}</p>{items}"
                "<p class='quiz-note'><i>Open an answer to check it.</i></p></div>")

    def widget(self):
        """The live form: radio buttons, a Check button and the feedback."""
        import ipywidgets

        choices = ipywidgets.RadioButtons(options=[(text, i) for i, text in enumerate(self.options)],
                                          index=None, layout={"width": "max-content"})
        button = ipywidgets.Button(description="Check")
        feedback = ipywidgets.HTML()

        def check(_):
            if choices.value is None:
                feedback.value = "<i>Choose an answer first.</i>"
            else:
                feedback.value = html.escape(self.verdict(choices.value))

        button.on_click(check)
        return ipywidgets.VBox([ipywidgets.HTML(f"<b>Quiz.</b> {html.escape(self.question)}"),
                                choices, button, feedback])

    def _repr_mimebundle_(self, include=None, exclude=None):
        bundle = {"text/plain": f"Quiz: {self.question}", "text/html": self.to_html()}
        if headless():                           # no front end: no widget (see widgets)
            return bundle
        try:
            view = self.widget()._repr_mimebundle_()
        except ImportError:                      # no ipywidgets: the static form only
            return bundle
        if isinstance(view, tuple):
            view = view[0]
        bundle.update({k: v for k, v in view.items() if k != "text/plain"})
        return bundle


def quiz(question, options, answer, explanations=None):
    """A multiple-choice quiz: live in a notebook, static in the book.

    Parameters
    ----------
    question : str
    options : sequence of str
    answer : int
        Index of the right option.
    explanations : sequence of str, optional
        One per option.

    Returns
    -------
    Quiz
        Display it (make it the last expression of a cell).

    Raises
    ------
    ValueError
        If there are fewer than two distinct options, ``answer`` is not an
        index of one, or the explanations do not match the options.

    Examples
    --------
    >>> q = quiz("Which is a Delaunay property?", ["empty circumcircles", "shortest edges"], 0)
    >>> q.verdict(0)
    'Right.'
    """
    return Quiz(question, options, answer, explanations)

"""The course's own tooling, apart from the algorithms it teaches.

``teaching`` (``show_source``, quizzes), ``widgets`` (explorers and
animations), ``plotting`` (the figures), ``exercises`` (the self-checks of the
coding exercises) and ``editions`` (the student edition and slide decks).
"""

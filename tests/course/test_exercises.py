import numpy as np

from surfrec_edu.course.exercises import Case, allclose_up_to_order, run_checks


def _cases():
    return [Case("two numbers", (2, 3), 5, hint="add them"), Case("negatives", (-1, -1), -2)]


def test_right_function_passes():
    lines = []
    assert run_checks(lambda a, b: a + b, _cases(), name="add", out=lines.append)
    assert "all 2 checks passed" in lines[-1]


def test_stub_gets_a_reminder_not_a_traceback():
    def stub(a, b):
        raise NotImplementedError

    lines = []
    assert not run_checks(stub, _cases(), name="add", out=lines.append)
    assert "not written yet" in lines[0]


def test_wrong_answer_says_expected_and_got_and_hint():
    lines = []
    assert not run_checks(lambda a, b: a * b, _cases(), name="add", out=lines.append)
    text = "\n".join(lines)
    assert "expected: 5" in text and "got:      6" in text and "Hint: add them" in text


def test_exception_is_reported_gently():
    lines = []
    assert not run_checks(lambda a, b: 1 / 0, _cases(), name="add", out=lines.append)
    assert "ZeroDivisionError" in lines[0]


def test_allclose_up_to_order():
    a = np.array([[0, 1], [2, 3]])
    assert allclose_up_to_order(a, a[::-1, ::-1])
    assert not allclose_up_to_order(a, np.array([[0, 1], [2, 4]]))
    assert not allclose_up_to_order(a, a[:1])

"""Port: checking and parsing values, limits taken from the mission's fields, and the text a file writes."""

from __future__ import annotations

import pytest

from btnav.behaviours.ports import KEY_POINT, PortValueError, tunable


def test_a_tunable_takes_the_fields_limits_and_doc():
    """tunable() copies the behaviour field's limits and documentation, naming the field."""
    port = tunable("pwm", "forward_pwm")
    assert port.limits == {"exclusive_minimum": 0.0, "maximum": 1.0}
    assert port.doc.endswith("(behaviour.forward_pwm)") and port.field == "forward_pwm"


@pytest.mark.parametrize(("text", "value"), [("5", 5.0), (" 2.5 ", 2.5), ("1e1", 10.0)])
def test_numbers_parse_from_text(text, value):
    """A number port reads what XML attributes hold."""
    assert tunable("wait_s", "obstacle_wait_s").parse(text) == value


@pytest.mark.parametrize(("text", "wanted"), [("five", "expected a number"), ("inf", "finite"), ("-2", "out of range")])
def test_bad_text_is_refused(text, wanted):
    """Words, infinities and values outside the limits are refused, saying what is wrong."""
    with pytest.raises(PortValueError, match=wanted):
        tunable("wait_s", "obstacle_wait_s").parse(text)


def test_key_point_is_non_empty_text():
    """The kp port takes any non-empty text (the tree checks it names a key point)."""
    assert KEY_POINT.parse("desk 1") == "desk 1"
    with pytest.raises(PortValueError):
        KEY_POINT.parse("")


@pytest.mark.parametrize(("value", "text"), [(5.0, "5"), (0.6, "0.6"), (1 / 3, repr(1 / 3)), ("a", "a")])
def test_text_is_short_and_exact(value, text):
    """Values are written as briefly as they read back exactly."""
    port = KEY_POINT if isinstance(value, str) else tunable("wait_s", "obstacle_wait_s")
    assert port.text(value) == text and port.parse(text) == value

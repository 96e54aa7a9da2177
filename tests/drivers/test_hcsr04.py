"""UltrasonicRangefinder on gpiozero mock pins, with a MockTriggerPin that echoes like a wall.

gpiozero samples in its own thread (a ping every 60 ms), so these tests poll with short, bounded waits;
together they take about a second.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from types import SimpleNamespace

import pytest
from gpiozero import DistanceSensorNoEcho
from gpiozero.pins.mock import MockFactory

from btnav.drivers.pi import factories
from btnav.drivers.pi.factories import PinFactoryWarning
from btnav.drivers.pi.hcsr04 import UltrasonicRangefinder
from btnav.errors import DriverError
from tests.pins import factory_posing_as, wall_at


def poll(
    read: Callable[[], float | None], until: Callable[[float | None], bool], timeout_s: float = 1.5
) -> float | None:
    """Read every 20 ms until ``until(value)`` or the timeout; return the last value."""
    value = read()
    for _ in range(int(timeout_s / 0.02)):
        if until(value):
            break
        time.sleep(0.02)
        value = read()
    return value


def test_reads_the_distance_to_a_wall(plain_mock_factory: MockFactory) -> None:
    """A wall 50 cm away reads about 50 cm: the mock's sleeps only ever add (more on a busy machine), so
    the shortest of the readings is the one to compare (15 of them: with 5, a loaded shared machine
    delayed every one by half a millisecond once, 59 cm)."""
    wall_at(plain_mock_factory, 0.5)
    with UltrasonicRangefinder(23, 24, pin_factory=plain_mock_factory) as sensor:
        readings = []
        for _ in range(15):
            reading = poll(sensor.range_cm, lambda v: v is not None)
            if reading is not None:
                readings.append(reading)
            time.sleep(0.07)  # a new ping every 60 ms
    assert readings
    assert min(readings) == pytest.approx(50.0, rel=0.15)


def test_no_echo_is_none_never_an_obstacle_and_does_not_warn(plain_mock_factory: MockFactory) -> None:
    """With nothing echoing, range_cm() returns None at once and later, and no DistanceSensorNoEcho escapes."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with UltrasonicRangefinder(23, 24, pin_factory=plain_mock_factory) as sensor:
            started = time.monotonic()
            assert sensor.range_cm() is None
            assert time.monotonic() - started < 1.0  # it answers at once; blocking would hang for ever
            poll(lambda: float(sensor.missed_pings), lambda v: v is not None and v >= 1)
            assert sensor.range_cm() is None
            assert sensor.missed_pings >= 1
    assert not [w for w in caught if issubclass(w.category, DistanceSensorNoEcho)]


def test_lost_echo_forgets_the_last_distance(plain_mock_factory: MockFactory) -> None:
    """When echoes stop, the stale distance is dropped after queue_len missed pings and reads None."""
    trigger = wall_at(plain_mock_factory, 0.3)
    with UltrasonicRangefinder(23, 24, queue_len=2, pin_factory=plain_mock_factory) as sensor:
        assert poll(sensor.range_cm, lambda v: v is not None) is not None
        trigger.echo_pin = SimpleNamespace(drive_high=lambda: None, drive_low=lambda: None)
        assert poll(sensor.range_cm, lambda v: v is None, timeout_s=2.0) is None


def test_close_is_idempotent_and_reads_after_close_are_driver_errors(plain_mock_factory: MockFactory) -> None:
    """close() twice is fine; range_cm() afterwards is a DriverError naming the pins."""
    sensor = UltrasonicRangefinder(23, 24, pin_factory=plain_mock_factory)
    sensor.close()
    sensor.close()
    with pytest.raises(DriverError, match="trigger GPIO23, echo GPIO24"):
        sensor.range_cm()


@pytest.mark.parametrize(
    ("kwargs", "words"), [({"max_distance_m": 0}, "max_distance_m"), ({"queue_len": 0}, "queue_len")]
)
def test_bad_settings_are_refused(plain_mock_factory: MockFactory, kwargs: dict, words: str) -> None:
    """A non-positive range or an empty median queue is a ValueError before any pin is touched."""
    with pytest.raises(ValueError, match=words):
        UltrasonicRangefinder(23, 24, pin_factory=plain_mock_factory, **kwargs)


def test_rpigpio_timing_is_warned_once_in_btnav_words(monkeypatch: pytest.MonkeyPatch) -> None:
    """On RPi.GPIO the driver says once that echoes are timed in Python and how to get lgpio; gpiozero's own
    "use the pigpio pin factory" hint does not escape."""
    monkeypatch.setattr(factories, "_said", set())
    factory = factory_posing_as("rpigpio", pwm=False)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            UltrasonicRangefinder(23, 24, pin_factory=factory).close()
            UltrasonicRangefinder(23, 24, pin_factory=factory).close()
    finally:
        factory.reset()
    ours = [str(w.message) for w in caught if w.category is PinFactoryWarning]
    assert len(ours) == 1 and "times the HC-SR04's echo in Python" in ours[0] and "python3-lgpio" in ours[0]
    assert not [w for w in caught if "use the pigpio" in str(w.message)]


def test_mock_pins_get_no_timing_warning(monkeypatch: pytest.MonkeyPatch, plain_mock_factory: MockFactory) -> None:
    """Mock pins (like lgpio) draw no timing warning."""
    monkeypatch.setattr(factories, "_said", set())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        UltrasonicRangefinder(23, 24, pin_factory=plain_mock_factory).close()
    assert not [w for w in caught if w.category is PinFactoryWarning]


def test_a_short_max_distance_builds(plain_mock_factory: MockFactory) -> None:
    """max_distance_m at or below gpiozero's 0.3 m threshold default still builds (the threshold follows it)."""
    UltrasonicRangefinder(23, 24, max_distance_m=0.25, pin_factory=plain_mock_factory).close()

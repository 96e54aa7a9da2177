"""The simulated compass: bearings, bias and noise, its own sample rate, the motors' field and the floor's."""

from __future__ import annotations

import statistics

import pytest

from btnav.formats.mission import Bearings
from btnav.formats.scenario import SimRobotConfig
from btnav.motion import STOP, Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, quiet, run, world_of


def test_turning_right_raises_the_compass_and_left_lowers_it() -> None:
    """A right turn raises the heading reading, a left turn lowers it."""
    drivers = make_drivers(make_mission(facing="right"))
    before = drivers.compass.heading_deg()
    run(drivers, Motion("right", 0.3), 0.5)
    after_right = drivers.compass.heading_deg()
    run(drivers, Motion("left", 0.3), 1.5)
    after_left = drivers.compass.heading_deg()
    assert before == pytest.approx(90.0)
    assert after_right == pytest.approx(90.0 + 27.0)
    assert after_left == pytest.approx(90.0 + 27.0 - 54.0)


@pytest.mark.parametrize(
    ("facing", "turn_s", "expected"),
    [
        ("forward", 0.0, 10.0),
        ("forward", 0.5, 65.0),
        ("right", 0.5, 160.0),
        ("backward", 0.0, 200.0),
        ("backward", 0.5, 240.0),
        ("left", 0.5, 325.0),
        ("left", 1.0, 10.0),
    ],
)
def test_compass_maps_the_heading_through_uneven_bearings(facing: str, turn_s: float, expected: float) -> None:
    """Bearings 10/120/200/280 interpolate linearly along the clockwise gaps (45° true is half a gap)."""
    bearings = Bearings(forward=10, right=120, backward=200, left=280)
    drivers = make_drivers(make_mission(facing=facing, bearings=bearings))
    run(drivers, Motion("right", 0.5), turn_s)  # 90 deg/s
    assert drivers.compass.heading_deg() == pytest.approx(expected)


def test_compass_adds_bias_and_wraps() -> None:
    """A -5° bias at bearing 0 reads 355."""
    drivers = make_drivers(robot=SimRobotConfig(compass_noise_deg=0, compass_bias_deg=-5))
    assert drivers.compass.heading_deg() == pytest.approx(355.0)


def test_compass_noise_has_the_configured_spread() -> None:
    """Noise of 2° gives readings around bias with a standard deviation near 2°, all in [0, 360)."""
    drivers = make_drivers(make_mission(facing="right"), robot=SimRobotConfig(compass_noise_deg=2, compass_bias_deg=3))
    readings = [drivers.compass.heading_deg() for _ in range(3000)]
    assert statistics.fmean(readings) == pytest.approx(93.0, abs=0.2)
    assert statistics.stdev(readings) == pytest.approx(2.0, rel=0.08)
    around_zero = make_drivers(robot=SimRobotConfig(compass_noise_deg=2))
    assert all(0.0 <= around_zero.compass.heading_deg() < 360.0 for _ in range(500))


def test_a_compass_with_a_rate_holds_each_sample_until_the_next() -> None:
    """At 10 Hz, reads at 20 Hz while turning 36 deg/s repeat every other value and lag up to 0.1 s."""
    drivers = make_drivers(robot=quiet(compass_rate_hz=10))
    drivers.motors.apply(Motion("right", 0.2))  # 36 deg/s
    readings = []
    for k in range(1, 11):
        drivers.clock.wait_until(k * 0.05)
        readings.append(drivers.compass.heading_deg())
    assert readings == pytest.approx([0.0, 3.6, 3.6, 7.2, 7.2, 10.8, 10.8, 14.4, 14.4, 18.0])
    assert world_of(drivers).true_heading_bearing() == pytest.approx(18.0)


def test_the_raw_field_is_held_with_the_heading() -> None:
    """Between two samples the raw magnetometer reading does not change either."""
    drivers = make_drivers(robot=quiet(compass_rate_hz=5))
    run(drivers, Motion("right", 0.5), 0.1)
    first = drivers.compass.read_raw()  # type: ignore[attr-defined]
    run(drivers, Motion("right", 0.5), 0.15)
    assert drivers.compass.read_raw() == first  # type: ignore[attr-defined]
    run(drivers, Motion("right", 0.5), 0.25)
    assert drivers.compass.read_raw() != first  # type: ignore[attr-defined]


def test_the_motors_pull_the_heading_in_proportion_to_their_pwm() -> None:
    """compass_motor_deg 4 reads 0 standing, +2 at PWM 0.5 (even in the dead band), 0 again after a stop."""
    drivers = make_drivers(robot=quiet(compass_motor_deg=4, dead_band_pwm=0.6))
    assert drivers.compass.heading_deg() == pytest.approx(0.0)
    drivers.motors.apply(Motion("forward", 0.5))
    assert drivers.compass.heading_deg() == pytest.approx(2.0)
    drivers.motors.apply(STOP)
    assert drivers.compass.heading_deg() == pytest.approx(0.0)


def test_the_floors_field_bends_the_heading_by_place_not_by_time() -> None:
    """With a field the heading error is the same at one spot every time, and differs from spot to spot."""
    mission = make_mission(["." * 30] * 30, home=(29, 15))
    drivers = make_drivers(mission, robot=quiet(compass_field_sd_deg=4, compass_field_cells=2))
    here = [drivers.compass.heading_deg() for _ in range(3)]
    assert here[0] == here[1] == here[2] and here[0] != 0.0
    errors = []
    for _ in range(25):
        run(drivers, Motion("forward", 0.6), drivers.clock.now_s() + CELL / 60.0)
        heading = drivers.compass.heading_deg()
        assert heading is not None
        errors.append((heading - world_of(drivers).true_heading_bearing() + 180.0) % 360.0 - 180.0)
    assert len(set(errors)) == len(errors)
    assert 1.0 < statistics.pstdev(errors) < 8.0


def test_the_same_seed_lays_the_same_field() -> None:
    """The field is seeded: one seed, one field; another seed, another."""

    def start_error(seed: int) -> float:
        return make_drivers(seed=seed, robot=quiet(compass_field_sd_deg=3)).compass.heading_deg()  # type: ignore[return-value]

    assert start_error(5) == start_error(5)
    assert start_error(5) != start_error(6)

"""The simulated ultrasonic: the cone, noise, lost echoes, its own pings and median, grazing walls, people."""

from __future__ import annotations

import math
import statistics

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav.drivers.sim import RANGE_MAX_CM
from btnav.formats.scenario import Obstacle, SimRobotConfig
from btnav.motion import Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, quiet, run, world_of


def test_range_to_a_wall_ahead_is_centre_to_boundary() -> None:
    """A wall two cells ahead reads 2.5 cells from the robot's centre."""
    rows = ["......", "......", "..#...", "......", "......", "......"]
    drivers = make_drivers(make_mission(rows))
    assert drivers.rangefinder.range_cm() == pytest.approx(2.5 * CELL)


def test_the_cone_sees_an_obstacle_slightly_off_axis() -> None:
    """A cell one column over, 4.5 cells ahead, is inside the 15° cone."""
    rows = ["......"] * 10
    rows[4] = "...#.."
    drivers = make_drivers(make_mission(rows, home=(9, 2)))
    reading = drivers.rangefinder.range_cm()
    assert reading is not None and 4.5 * CELL <= reading < 4.6 * CELL


def test_the_cone_does_not_see_an_obstacle_far_off_axis() -> None:
    """A cell two columns over, 4.5 cells ahead, is outside the 15° cone; nothing else is within 400 cm."""
    rows = ["......"] * 10
    rows[4] = "....#."
    drivers = make_drivers(make_mission(rows, home=(9, 2)))
    assert drivers.rangefinder.range_cm() == RANGE_MAX_CM


def test_nothing_within_400_cm_reads_the_longest_distance() -> None:
    """The map edge 9.5 cells (579 cm) ahead is beyond the sensor: it reads 400 cm, as gpiozero's HC-SR04 does."""
    drivers = make_drivers(make_mission(["......"] * 10, home=(9, 2)))
    assert drivers.rangefinder.range_cm() == RANGE_MAX_CM


def test_range_noise_spreads_the_readings() -> None:
    """Noise of 2 cm spreads readings around the true distance."""
    drivers = make_drivers(robot=SimRobotConfig(range_noise_cm=2.0))
    readings = [drivers.rangefinder.range_cm() for _ in range(2000)]
    assert statistics.fmean(readings) == pytest.approx(5.5 * CELL, abs=0.2)  # type: ignore[arg-type]
    assert statistics.stdev(readings) == pytest.approx(2.0, rel=0.1)  # type: ignore[arg-type]


def test_a_lost_echo_reads_the_longest_distance() -> None:
    """Dropout 1 always reads 400 cm (a ping that hears nothing); dropout 0.5 about half the time."""
    always = make_drivers(robot=SimRobotConfig(range_dropout=1.0))
    assert all(always.rangefinder.range_cm() == RANGE_MAX_CM for _ in range(100))
    half = make_drivers(robot=SimRobotConfig(range_dropout=0.5))
    misses = sum(half.rangefinder.range_cm() == RANGE_MAX_CM for _ in range(2000))
    assert 850 < misses < 1150


def test_a_pinging_sensor_reads_the_median_of_its_last_three_pings() -> None:
    """Pings every 60 ms, median of 3: a person appearing at 1.0 s shows once two pings have seen them."""
    drivers = make_drivers(
        robot=quiet(range_ping_s=0.06, range_median_of=3), obstacles=(Obstacle(walk=((3, 2),), from_s=1.0),)
    )
    drivers.clock.wait_until(1.05)  # pings at 0.96 (clear) and 1.02 (the person)
    assert drivers.rangefinder.range_cm() == pytest.approx(5.5 * CELL)
    drivers.clock.wait_until(1.10)  # and 1.08
    assert drivers.rangefinder.range_cm() == pytest.approx(1.5 * CELL)


def test_between_pings_a_read_repeats_the_reading() -> None:
    """Reads between two pings give the same value, however often the loop reads."""
    drivers = make_drivers(robot=SimRobotConfig(range_ping_s=0.06, range_noise_cm=2.0))
    run(drivers, Motion("forward", 0.3), 0.5)
    drivers.clock.wait_until(0.505)
    readings = {drivers.rangefinder.range_cm() for _ in range(10)}
    assert len(readings) == 1


def test_nothing_reads_closer_than_the_minimum_range() -> None:
    """Against a wall the HC-SR04 reads its 2 cm minimum, not 0."""
    rows = ["......", "......", "......", "..#...", "......", "......"]
    drivers = make_drivers(make_mission(rows, home=(4, 2)), robot=quiet(range_min_cm=2.0))
    run(drivers, Motion("forward", 0.6), 2.0)
    assert world_of(drivers).collided
    assert drivers.rangefinder.range_cm() == 2.0


def test_noise_grows_beyond_100_cm() -> None:
    """With 10 cm per metre beyond 100 cm, a wall at 335 cm reads with an SD of 1 + 23.5 cm."""
    drivers = make_drivers(robot=SimRobotConfig(range_noise_cm=1.0, range_far_noise_cm_per_m=10.0))
    readings = [drivers.rangefinder.range_cm() for _ in range(3000)]
    assert statistics.fmean(readings) == pytest.approx(5.5 * CELL, abs=1.5)  # type: ignore[arg-type]
    assert statistics.stdev(readings) == pytest.approx(1.0 + 10.0 * (5.5 * CELL - 100.0) / 100.0, rel=0.08)  # type: ignore[arg-type]
    near = make_drivers(make_mission(["......", "..#...", "......"], home=(2, 2)), robot=drivers.world.robot)
    assert statistics.stdev(near.rangefinder.range_cm() for _ in range(2000)) == pytest.approx(1.0, rel=0.1)  # type: ignore[misc]


def test_a_wall_met_at_a_grazing_angle_gives_no_echo() -> None:
    """Facing 10° beside the right edge, the rays meet it at 2.5-17.5°: with a 45° limit it is not heard and
    the far wall ahead is; with no limit the near edge reads."""
    mission = make_mission(home=(5, 5))
    near_edge = 0.5 * CELL / math.sin(math.radians(17.5))  # the ray at 10 + 7.5 degrees
    far_wall = 5.5 * CELL / math.cos(math.radians(2.5))  # the ray at 10 - 7.5 degrees
    for grazing, expected in ((0.0, near_edge), (45.0, far_wall)):
        drivers = make_drivers(mission, robot=quiet(range_grazing_deg=grazing))
        world_of(drivers).turn_by_hand(10.0)
        assert drivers.rangefinder.range_cm() == pytest.approx(expected, rel=1e-3)


def test_when_every_echo_glances_off_the_reading_is_the_longest_distance() -> None:
    """Beside a wall and far from any other, at 5° every ray glances off: 400 cm, as if nothing were there."""
    mission = make_mission(["......"] * 12, home=(11, 5))
    drivers = make_drivers(mission, robot=quiet(range_grazing_deg=45.0))
    world_of(drivers).turn_by_hand(5.0)
    assert drivers.rangefinder.range_cm() == RANGE_MAX_CM


def test_people_echo_with_person_echo_p() -> None:
    """A person ahead is never heard at 0, always at 1, about half the time at 0.5 (then the wall behind is)."""
    person = (Obstacle(walk=((3, 2),)),)
    deaf = make_drivers(robot=quiet(person_echo_p=0.0), obstacles=person)
    assert deaf.rangefinder.range_cm() == pytest.approx(5.5 * CELL)
    solid = make_drivers(robot=quiet(person_echo_p=1.0), obstacles=person)
    assert solid.rangefinder.range_cm() == pytest.approx(1.5 * CELL)
    half = make_drivers(robot=quiet(person_echo_p=0.5), obstacles=person)
    heard = sum(half.rangefinder.range_cm() == pytest.approx(1.5 * CELL) for _ in range(2000))
    assert 850 < heard < 1150


def test_without_a_ping_rate_the_median_is_over_the_last_reads() -> None:
    """range_median_of alone: each read pings, and the reading is the median of the last reads' pings."""
    drivers = make_drivers(robot=quiet(range_median_of=3), obstacles=(Obstacle(walk=((3, 2),), from_s=1.0),))
    readings = []
    for t in (0.0, 0.5, 1.0, 1.5):
        drivers.clock.wait_until(t)
        readings.append(drivers.rangefinder.range_cm())
    assert readings == pytest.approx([5.5 * CELL, 5.5 * CELL, 5.5 * CELL, 1.5 * CELL])


@settings(max_examples=60, deadline=None)
@given(
    theta=st.floats(0.0, 359.9),
    home=st.tuples(st.integers(0, 5), st.integers(0, 5)),
    robot=st.fixed_dictionaries(
        {
            "range_noise_cm": st.floats(0.0, 100.0),
            "range_far_noise_cm_per_m": st.floats(0.0, 100.0),
            "range_dropout": st.floats(0.0, 1.0),
            "range_min_cm": st.floats(0.0, 50.0),
            "range_grazing_deg": st.floats(0.0, 89.0),
            "person_echo_p": st.floats(0.0, 1.0),
            "range_median_of": st.integers(1, 9),
        }
    ),
)
def test_without_a_fault_a_reading_is_always_a_distance_in_range(
    theta: float, home: tuple[int, int], robot: dict[str, float]
) -> None:
    """Whatever the noise, the angle and the people, a live sensor reads a number from its minimum to 400 cm."""
    person = (Obstacle(walk=((0, 0), (0, 1), (1, 1)), step_s=0.1),)
    drivers = make_drivers(make_mission(home=home), robot=SimRobotConfig(**robot), obstacles=person)  # type: ignore[arg-type]
    world_of(drivers).turn_by_hand(theta)
    for k in range(5):
        drivers.clock.wait_until(0.05 * k)
        reading = drivers.rangefinder.range_cm()
        assert reading is not None and robot["range_min_cm"] <= reading <= RANGE_MAX_CM

"""Faults of the simulated sensors (error, none, stuck, dead) and kidnaps of the simulated robot."""

from __future__ import annotations

import pytest

from btnav.drivers.base import DriverError
from btnav.drivers.sim import SimWorld
from btnav.formats.scenario import Fault, Kidnap, Obstacle, Scenario
from btnav.motion import STOP, Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, quiet, run, world_of


@pytest.mark.parametrize(
    ("sensor", "read", "part"),
    [("compass", "heading_deg", "compass"), ("range", "range_cm", "rangefinder"), ("encoders", "ticks", "encoders")],
)
def test_an_error_fault_raises_driver_error_in_its_window(sensor: str, read: str, part: str) -> None:
    """Inside an error window the driver raises DriverError naming the part; outside it reads."""
    drivers = make_drivers(faults=(Fault(sensor=sensor, kind="error", from_s=1.0, to_s=2.0),))  # type: ignore[arg-type]
    device = {"compass": drivers.compass, "range": drivers.rangefinder, "encoders": drivers.encoders}[sensor]
    getattr(device, read)()
    drivers.clock.wait_until(1.0)
    with pytest.raises(DriverError, match=f"simulated .*{part}"):
        getattr(device, read)()
    drivers.clock.wait_until(2.0)
    getattr(device, read)()


@pytest.mark.parametrize(("sensor", "read"), [("compass", "heading_deg"), ("range", "range_cm")])
def test_a_none_fault_reads_none(sensor: str, read: str) -> None:
    """Inside a none window the compass and the rangefinder return None."""
    drivers = make_drivers(faults=(Fault(sensor=sensor, kind="none", from_s=1.0, to_s=2.0),))  # type: ignore[arg-type]
    device = drivers.compass if sensor == "compass" else drivers.rangefinder
    assert getattr(device, read)() is not None
    drivers.clock.wait_until(1.5)
    assert getattr(device, read)() is None
    drivers.clock.wait_until(2.5)
    assert getattr(device, read)() is not None


def test_a_none_fault_of_the_encoders_loses_the_ticks_of_its_window() -> None:
    """The encoders get no pulses in a none window: the count stands still and resumes without them."""
    drivers = make_drivers(faults=(Fault(sensor="encoders", kind="none", from_s=1.0, to_s=2.0),))
    run(drivers, Motion("forward", 0.2), 1.0)  # 20 cm/s
    at_one = drivers.encoders.ticks()
    run(drivers, Motion("forward", 0.2), 1.9)
    assert drivers.encoders.ticks() == at_one
    run(drivers, Motion("forward", 0.2), 3.0)
    per_s = 20 / 20.4 * 20
    assert drivers.encoders.ticks()[0] == pytest.approx(2 * per_s, abs=1)
    assert world_of(drivers).pose()[1] == pytest.approx(5.5 * CELL - 60.0)


def test_a_stuck_compass_repeats_the_reading_before_the_fault() -> None:
    """A stuck compass repeats its last reading while the robot turns, then reads the truth again."""
    drivers = make_drivers(faults=(Fault(sensor="compass", kind="stuck", from_s=1.0, to_s=2.0),))
    run(drivers, Motion("right", 0.2), 0.95)  # the last read before the fault: 0.95 s x 36 deg/s
    run(drivers, Motion("right", 0.2), 1.8)
    assert drivers.compass.heading_deg() == pytest.approx(34.2)
    run(drivers, Motion("right", 0.2), 2.5)
    assert drivers.compass.heading_deg() == pytest.approx(90.0)


def test_a_stuck_rangefinder_repeats_the_reading_before_the_fault() -> None:
    """A stuck rangefinder repeats its last reading while the robot drives."""
    drivers = make_drivers(faults=(Fault(sensor="range", kind="stuck", from_s=1.0),))
    run(drivers, Motion("forward", 0.2), 0.95)  # the last read before the fault, 19 cm driven
    run(drivers, Motion("forward", 0.2), 3.0)
    assert drivers.rangefinder.range_cm() == pytest.approx(5.5 * CELL - 19.0)


def test_stuck_encoders_freeze_the_reading_and_jump_back_after() -> None:
    """Stuck encoders repeat the last count; the counter kept counting, so the reading catches up after."""
    drivers = make_drivers(faults=(Fault(sensor="encoders", kind="stuck", from_s=1.0, to_s=2.0),))
    run(drivers, Motion("forward", 0.2), 0.95)
    before = drivers.encoders.ticks()
    run(drivers, Motion("forward", 0.2), 1.9)
    assert drivers.encoders.ticks() == before == (18, 18)  # 19 cm driven at 0.98 ticks/cm
    run(drivers, Motion("forward", 0.2), 3.0)
    assert drivers.encoders.ticks()[0] == pytest.approx(3 * 20 / 20.4 * 20, abs=1)


def test_a_dead_ultrasonic_never_hears_an_echo() -> None:
    """From a dead fault's start the rangefinder reads None for good (an unplugged HC-SR04), not a distance."""
    drivers = make_drivers(faults=(Fault(sensor="range", kind="dead", from_s=1.0),))
    assert drivers.rangefinder.range_cm() == pytest.approx(5.5 * CELL)
    for t in (1.0, 5.0, 500.0):
        drivers.clock.wait_until(t)
        assert drivers.rangefinder.range_cm() is None


def test_a_dead_compass_does_not_answer() -> None:
    """A dead compass raises DriverError at every read, like an I2C device that is not there."""
    drivers = make_drivers(faults=(Fault(sensor="compass", kind="dead", from_s=0.5),))
    drivers.compass.heading_deg()
    drivers.clock.wait_until(0.5)
    with pytest.raises(DriverError, match="simulated compass: no answer"):
        drivers.compass.heading_deg()


def test_dead_encoders_give_no_pulses() -> None:
    """Dead encoders stop counting while the wheels turn on."""
    drivers = make_drivers(faults=(Fault(sensor="encoders", kind="dead", from_s=1.0),))
    run(drivers, Motion("forward", 0.2), 1.0)
    at_one = drivers.encoders.ticks()
    run(drivers, Motion("forward", 0.2), 3.0)
    assert drivers.encoders.ticks() == at_one and at_one[0] > 0


def test_the_simulator_refuses_a_dead_sensor_that_comes_back() -> None:
    """A dead fault with an end is refused (that is a none window)."""
    with pytest.raises(ValueError, match="stays dead"):
        SimWorld(make_mission(), Scenario(faults=(Fault(sensor="range", kind="dead", from_s=1.0, to_s=2.0),)))


def test_a_kidnap_carries_a_standing_robot_to_the_centre_of_its_cell() -> None:
    """At at_s a standing robot is put down in the kidnap's cell, facing as before, no ticks counted."""
    drivers = make_drivers(robot=quiet(), kidnaps=(Kidnap(kind="kidnap", at_s=2.0, cell=(1, 4)),))
    world = world_of(drivers)
    run(drivers, Motion("right", 0.5), 0.5)  # 45 deg
    run(drivers, STOP, 1.9)
    ticks = drivers.encoders.ticks()
    assert world.cell() == (5, 2)
    drivers.clock.wait_until(2.0)
    assert world.cell() == (1, 4) and world.pose() == pytest.approx((4.5 * CELL, 1.5 * CELL, 45.0))
    assert drivers.encoders.ticks() == ticks and world.kidnapped == 1


def test_a_moving_robot_is_kidnapped_once_it_stands() -> None:
    """A robot driving at at_s is carried off the moment it stands still, after its roll-on."""
    drivers = make_drivers(robot=quiet(accel_cm_s2=120), kidnaps=(Kidnap(kind="kidnap", at_s=0.5, cell=(0, 0)),))
    world = world_of(drivers)
    run(drivers, Motion("forward", 0.3), 1.0)
    assert world.cell() != (0, 0)
    run(drivers, STOP, 1.2)  # 30 cm/s rolls for 0.25 s
    assert world.cell() != (0, 0)
    run(drivers, STOP, 1.3)
    assert world.pose()[:2] == pytest.approx((0.5 * CELL, 0.5 * CELL))


def test_a_kidnap_waits_while_a_person_stands_on_its_cell() -> None:
    """Nobody puts the robot down on a person: it is carried once they have left the cell."""
    drivers = make_drivers(
        obstacles=(Obstacle(walk=((0, 0),), from_s=0.0, to_s=3.0),),
        kidnaps=(Kidnap(kind="kidnap", at_s=1.0, cell=(0, 0)),),
    )
    world = world_of(drivers)
    drivers.clock.wait_until(2.9)
    assert world.cell() == (5, 2)
    drivers.clock.wait_until(3.0)
    assert world.cell() == (0, 0)

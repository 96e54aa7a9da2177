"""The simulated wheel encoders: counts of wheel travel, edges missed and edges counted twice."""

from __future__ import annotations

import pytest

from btnav.formats.mission import RobotConfig
from btnav.motion import Motion
from tests.drivers.sim.common import CELL, make_drivers, make_mission, quiet, run


def test_both_edges_double_the_ticks() -> None:
    """With edges 'both' one cell counts twice the rising-edge ticks."""
    mission = make_mission(robot=RobotConfig(edges="both"))
    drivers = make_drivers(mission)
    run(drivers, Motion("forward", 0.6), CELL / 60.0)
    assert abs(drivers.encoders.ticks()[0] - mission.ticks_per_cell) <= 1
    assert mission.ticks_per_cell > 100


def edges_counted(seed: int, hz: float, **robot: float) -> tuple[int, int]:
    """Counts after 10 s forward at PWM 0.6 (600 cm, 588 edges a wheel), read at ``hz``."""
    drivers = make_drivers(make_mission(["."] * 12, home=(11, 0)), seed=seed, robot=quiet(**robot))
    drivers.motors.apply(Motion("forward", 0.6))
    for k in range(1, int(10 * hz) + 1):
        drivers.clock.wait_until(k / hz)
        drivers.encoders.ticks()
    return drivers.encoders.ticks()


def test_missed_edges_and_bounces_change_the_count_by_their_rates() -> None:
    """A 10 % miss rate counts about 90 % of the edges, a 10 % bounce rate about 110 %; none: all of them."""
    assert edges_counted(0, 20.0) == (588, 588)
    missed = [sum(edges_counted(s, 20.0, encoder_miss_rate=0.1)) for s in range(5)]
    bounced = [sum(edges_counted(s, 20.0, encoder_bounce_rate=0.1)) for s in range(5)]
    assert sum(missed) / (5 * 2 * 588) == pytest.approx(0.9, abs=0.01)
    assert sum(bounced) / (5 * 2 * 588) == pytest.approx(1.1, abs=0.01)


def test_how_often_the_encoders_are_read_does_not_change_the_odds() -> None:
    """Read at 50 Hz or at 2 Hz, missed edges come at the same rate."""
    fast = sum(sum(edges_counted(s, 50.0, encoder_miss_rate=0.2)) for s in range(5))
    slow = sum(sum(edges_counted(s, 2.0, encoder_miss_rate=0.2)) for s in range(5))
    assert fast / slow == pytest.approx(1.0, abs=0.02)


def test_miscounts_go_with_the_wheels_direction() -> None:
    """Turning left the left wheel counts down: its bounces make it more negative, not less."""
    drivers = make_drivers(robot=quiet(encoder_bounce_rate=0.5))
    run(drivers, Motion("left", 1.0), 2.0)
    left, right = drivers.encoders.ticks()
    assert left < -1.3 * 46 and right > 1.3 * 46  # a full turn: 46 edges a wheel without bounce

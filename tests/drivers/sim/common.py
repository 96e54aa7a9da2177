"""What the simulator's tests share: a small open mission, quiet drivers, and a tick loop that reads."""

from __future__ import annotations

import math

from btnav.drivers.base import DriverSet
from btnav.drivers.sim import SimWorld, build_sim_drivers
from btnav.formats.mission import Bearings, Mission, RobotConfig
from btnav.formats.scenario import Scenario, SimRobotConfig
from btnav.motion import Motion
from btnav.planning.grid import Grid

CELL = 60.96
OPEN = ["......"] * 6
QUIET = SimRobotConfig(compass_noise_deg=0.0, range_noise_cm=0.0)


def make_mission(
    rows: list[str] = OPEN,
    home: tuple[int, int] = (5, 2),
    facing: str = "forward",
    bearings: Bearings | None = None,
    robot: RobotConfig | None = None,
) -> Mission:
    """A mission on ``rows`` with one key point, home, where the robot starts."""
    return Mission(
        name="t",
        grid=Grid.from_rows(rows),
        cell_size_cm=CELL,
        keypoints={"home": home},
        start="home",
        start_facing=facing,
        bearings=bearings or Bearings(forward=0, right=90, backward=180, left=270),
        robot=robot or RobotConfig(),
    )


def make_drivers(mission: Mission | None = None, seed: int = 0, **scenario: object) -> DriverSet:
    """Simulated drivers for ``mission`` (default: the open 6 x 6 one) with a quiet robot unless given."""
    scenario.setdefault("robot", QUIET)
    return build_sim_drivers(mission or make_mission(), Scenario(**scenario), seed=seed)  # type: ignore[arg-type]


def quiet(**robot: object) -> SimRobotConfig:
    """A noiseless robot with ``robot``'s imperfections."""
    return SimRobotConfig(**{"compass_noise_deg": 0.0, "range_noise_cm": 0.0, **robot})  # type: ignore[arg-type]


def world_of(drivers: DriverSet) -> SimWorld:
    """The simulated world behind ``drivers``."""
    return drivers.world  # type: ignore[no-any-return]


def run(drivers: DriverSet, motion: Motion, until_s: float, hz: float = 20.0) -> None:
    """Apply ``motion`` and tick the clock at ``hz`` up to ``until_s``, reading every sensor each tick."""
    drivers.motors.apply(motion)
    clock = drivers.clock
    start = clock.now_s()
    steps = max(1, math.ceil((until_s - start) * hz - 1e-9))
    for k in range(1, steps + 1):
        clock.wait_until(until_s if k == steps else start + k / hz)
        drivers.compass.heading_deg()
        drivers.rangefinder.range_cm()
        drivers.encoders.ticks()

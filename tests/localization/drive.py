"""Scripted drives on the simulator: the frames a filter reads and the truth to judge it by."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from btnav.drivers.sim.world import SimWorld
from btnav.formats.mission import Bearings, Mission
from btnav.formats.scenario import Scenario, SimRobotConfig
from btnav.motion import STOP, Motion
from btnav.planning.grid import Grid

CELL = 60.96
ROOM = ["........", "........", "..##....", "..##....", "........", ".....#..", "........"]


@dataclass(frozen=True)
class Frame:
    """One tick: what the robot read, and where it truly was (row, col, theta in cell units)."""

    t: float
    ticks: tuple[int, int]
    heading: float | None
    range_cm: float | None
    truth: tuple[float, float, float]


def room_mission(
    rows: Sequence[str] = ROOM, start: tuple[int, int] = (6, 0), bearings: Bearings | None = None
) -> Mission:
    """A small room with two pillars, the robot at ``start`` facing map-forward."""
    return Mission(
        name="room",
        grid=Grid.from_rows(list(rows)),
        cell_size_cm=CELL,
        keypoints={"home": start},
        start="home",
        start_facing="forward",
        bearings=bearings or Bearings(forward=350.0, right=80.0, backward=170.0, left=260.0),
    )


def drive(
    mission: Mission, script: Sequence[tuple[Motion, float]], robot: SimRobotConfig | None = None, seed: int = 1
) -> Iterator[Frame]:
    """Run ``script`` ((command, seconds) pairs) at 20 Hz on the simulator and yield every tick's frame."""
    world = SimWorld(mission, Scenario(robot=robot or SimRobotConfig()), seed)
    t = 0.0
    cs = mission.cell_size_cm
    for motion, seconds in [*script, (STOP, 0.1)]:
        world.set_motion(motion)
        for _ in range(round(seconds * 20)):
            x, y, th = world.pose()
            yield Frame(
                t, world.read_ticks(), world.read_compass(), world.read_range_cm(), (y / cs - 0.5, x / cs - 0.5, th)
            )
            t += 0.05
            world.advance_to(t)


#: Around the room: up the left side, right along the top, down, back left (quarter turns in place).
LOOP = [
    (Motion("forward", 0.6), 5.0),
    (Motion("right", 0.3), 5.0 / 3.0),
    (Motion("forward", 0.6), 4.0),
    (Motion("right", 0.3), 5.0 / 3.0),
    (Motion("forward", 0.6), 4.0),
    (Motion("right", 0.3), 5.0 / 3.0),
    (Motion("forward", 0.6), 3.0),
]

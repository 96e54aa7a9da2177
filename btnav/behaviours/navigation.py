"""Getting from cell to cell: plan a leg, align to the next step's bearing, drive one cell, arrive."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.angles import signed_diff_deg
from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.geometry import active_blocked, distance_to_go_cm, next_step, steer_deg, wall_fix_cm
from btnav.behaviours.ports import KEY_POINT, tunable
from btnav.behaviours.turning import TURN_PORTS, Turner
from btnav.planning.astar import astar
from btnav.planning.grid import DIRECTIONS, Cell, turn

__all__ = ["AlignHeading", "DriveOneCell", "MarkVisited", "PlanPath"]


def mean_ticks(ticks: tuple[int, int]) -> float:
    return (ticks[0] + ticks[1]) / 2.0


class PlanPath(MissionBehaviour):
    """A* leg from ``/robot/cell`` to the target, avoiding static and unexpired run-time blocked cells.

    Runs once per visit. When only run-time blockages cut the target off, the leg ignores them (they
    are guesses that expire; the robot will meet what is really there); FAILURE only when the static
    map leaves no way.
    """

    READS = (bb.CELL, bb.BLOCKED, bb.NOW_S, bb.REMAINING)
    WRITES = (bb.LEG, bb.REMAINING)
    PORTS = (KEY_POINT,)
    NAME = "Plan path to {kp}"

    def update(self) -> Status:
        here, target = self.get(bb.CELL), self.port("kp")
        goal = self.mission.keypoints[target]
        avoid = [c for c in active_blocked(self.get(bb.BLOCKED), self.get(bb.NOW_S)) if c != here]
        path = astar(self.mission.grid, here, goal, blocked=avoid) if avoid else None
        path = path or astar(self.mission.grid, here, goal)
        if path is None:
            self.feedback_message = f"no way from {here} to {target} {goal}"
            return Status.FAILURE
        remaining = [n for n in self.get(bb.REMAINING) if n != target]
        self.put(bb.REMAINING, [target, *remaining])
        self.put(bb.LEG, path)
        self.feedback_message = f"leg to {target}: {len(path) - 1} cells"
        return Status.SUCCESS


class AlignHeading(MissionBehaviour):
    """Turn in place until the compass is within tolerance of the next step's measured bearing."""

    READS = (bb.HEADING_DEG, bb.RANGE_CM, bb.LEG, bb.CELL, bb.NOW_S, bb.OFFSET_CM, bb.OBSTACLE_SEEN)
    WRITES = (bb.MOTION, bb.FACING, bb.FAULT, bb.OBSTACLE_SEEN)
    PORTS = TURN_PORTS
    NAME = "Align heading"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.turner: Turner | None = None
        self.direction = ""

    def initialise(self) -> None:
        self.turner = None

    def update(self) -> Status:
        step = next_step(self.get(bb.LEG), self.get(bb.CELL))
        if step is None:
            self.command("stop")
            self.feedback_message = f"{self.get(bb.CELL)} is not on the leg, or the leg is done"
            return Status.FAILURE
        now = self.get(bb.NOW_S)
        if self.turner is None or self.direction != step[1]:
            self.direction = step[1]
            target = self.mission.bearings.of(self.direction) + steer_deg(
                self.mission, self.get(bb.OFFSET_CM), self.direction
            )
            self.turner = Turner(self.turn_params(), target % 360.0)
        turned = self.turner.step(self.get(bb.HEADING_DEG), now)
        self.put(bb.MOTION, turned.motion)
        error = turned.error_deg
        if error is not None and abs(error) <= self.mission.robot.ultrasonic_cone_deg / 2:
            self._look_ahead(step[1], now)  # nearly facing the step: what the sensor sees is in the way
        target = self.turner.target_deg
        status = self.follow_turn(turned, f"face {self.direction} ({target:g}°)", self.turner.pwm)
        if status is not None:
            return status
        self.put(bb.FACING, self.direction)
        self.feedback_message = f"facing {self.direction} ({target:g}°, error {error:+.1f}°)"
        return Status.SUCCESS

    def _look_ahead(self, direction: str, now: float) -> None:
        to_go = distance_to_go_cm(self.mission, self.get(bb.OFFSET_CM), direction)
        if self.way_blocked(self.get(bb.RANGE_CM), to_go, direction):
            self.note_obstacle(direction, now)


class DriveOneCell(MissionBehaviour):
    """Forward until the mean wheel ticks since the start reach one cell; FAILURE (stopped) when blocked.

    The distance is measured from where the robot really is: ``/robot/offset_cm`` carries the overshoot
    of the last cell and any distance driven before a stop, so errors do not pile up along a leg.
    """

    READS = (
        bb.TICKS,
        bb.RANGE_CM,
        bb.HEADING_DEG,
        bb.LEG,
        bb.CELL,
        bb.OFFSET_CM,
        bb.NOW_S,
        bb.OBSTACLE_SEEN,
        bb.FAILING,
    )
    WRITES = (bb.MOTION, bb.CELL, bb.OFFSET_CM, bb.FAULT, bb.OBSTACLE_SEEN)
    PORTS = (
        tunable("pwm", "forward_pwm"),
        tunable("encoder_timeout_s", "encoder_timeout_s"),
        tunable("range_timeout_s", "compass_timeout_s"),
    )
    NAME = "Drive one cell"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.last_ticks = 0.0
        self.last_motion_s = 0.0
        self.to_go_cm = 0.0
        self.along_cm = 0.0
        self.blind_since_s: float | None = None
        self.step: tuple[Cell, str] | None = None

    def initialise(self) -> None:
        self.last_ticks = mean_ticks(self.get(bb.TICKS))
        self.last_motion_s = self.get(bb.NOW_S)
        self.along_cm = 0.0
        self.blind_since_s = None
        self.step = next_step(self.get(bb.LEG), self.get(bb.CELL))
        if self.step is not None:
            direction = self.step[1]
            fix = wall_fix_cm(
                self.mission,
                self.get(bb.RANGE_CM),
                self.get(bb.CELL),
                self.get(bb.OFFSET_CM),
                direction,
                self.get(bb.HEADING_DEG),
            )
            if fix:  # standing still, a wall ahead says where the robot really is along this line
                self._moved(fix, direction)
            self.to_go_cm = distance_to_go_cm(self.mission, self.get(bb.OFFSET_CM), direction)

    def _odometry(self, ticks: float, direction: str) -> None:
        """Dead-reckon the ticks since the last update along the compass heading into the offset."""
        ds = (ticks - self.last_ticks) / self.mission.ticks_per_cell * self.mission.cell_size_cm
        heading = self.get(bb.HEADING_DEG)
        skew = 0.0 if heading is None else -signed_diff_deg(self.mission.bearings.of(direction), heading)
        along, lateral = ds * math.cos(math.radians(skew)), ds * math.sin(math.radians(skew))
        self.along_cm += along
        (f_row, f_col), (r_row, r_col) = DIRECTIONS[direction], DIRECTIONS[turn(direction, 1)]
        row, col = self.get(bb.OFFSET_CM)
        self.put(bb.OFFSET_CM, (row + f_row * along + r_row * lateral, col + f_col * along + r_col * lateral))

    def _off_map(self) -> str | None:
        """The fault when the believed position is half a cell or more beyond the map's edge: only bad
        sensors (a wild compass, racing encoders) put it there, and nothing read from there is true."""
        size = self.mission.cell_size_cm
        (r, c), (dr, dc) = self.get(bb.CELL), self.get(bb.OFFSET_CM)
        row, col = r + dr / size, c + dc / size  # cell (r, c) is centred at (r, c)
        grid = self.mission.grid
        if -1.0 < row < grid.rows and -1.0 < col < grid.cols:
            return None
        return (
            f"the believed position ({row:.2f}, {col:.2f}) is off the {grid.rows} x {grid.cols} map: "
            "the compass or the encoders are wrong"
        )

    def update(self) -> Status:
        if self.step is None:
            self.command("stop")
            self.feedback_message = f"{self.get(bb.CELL)} is not on the leg, or the leg is done"
            return Status.FAILURE
        cell, direction = self.step
        now = self.get(bb.NOW_S)
        ticks = mean_ticks(self.get(bb.TICKS))
        if ticks != self.last_ticks:
            self._odometry(ticks, direction)
            self.last_ticks, self.last_motion_s = ticks, now
            if (fault := self._off_map()) is not None:
                return self.fail_with_fault(fault)
        left = self.to_go_cm - self.along_cm
        if left <= 0:
            self.command("stop")
            self._moved(-self.mission.cell_size_cm, direction)  # measured from the new cell's centre
            self.put(bb.CELL, cell)
            self.feedback_message = f"reached {cell}"
            return Status.SUCCESS
        reading = self.get(bb.RANGE_CM)
        if self.way_blocked(reading, left, direction):
            self.command("stop")
            self.note_obstacle(direction, now)
            self.feedback_message = f"blocked ahead of {self.get(bb.CELL)} facing {direction}: {reading:.0f} cm"
            return Status.FAILURE
        if "range" in self.get(bb.FAILING):  # the sensor failed: the way ahead is unknown, not clear
            self.command("stop")
            self.last_motion_s = now
            self.blind_since_s = now if self.blind_since_s is None else self.blind_since_s
            blind = now - self.blind_since_s
            if blind >= self.port("range_timeout_s"):
                return self.fail_with_fault(f"ultrasonic failing for {blind:.1f} s at {self.get(bb.CELL)}")
            self.feedback_message = f"ultrasonic failing: waiting {blind:.1f} s"
            return Status.RUNNING
        self.blind_since_s = None
        if reading is None and self.recent_obstacle(direction, now) is not None:
            self.command("stop")
            self.last_motion_s = now  # holding still on purpose, not stuck wheels
            self.feedback_message = f"no echo just after an obstacle ahead of {self.get(bb.CELL)}: holding"
            return Status.RUNNING
        if now - self.last_motion_s >= self.port("encoder_timeout_s"):
            return self.fail_with_fault(
                f"encoders report no motion for {now - self.last_motion_s:.1f} s driving to {cell}"
            )
        self.command("forward", self.port("pwm"))
        self.feedback_message = f"driving {direction} to {cell}: {left:.0f} cm to go"
        return Status.RUNNING

    def _moved(self, along_cm: float, direction: str) -> None:
        """Add ``along_cm`` in ``direction`` to the robot's offset from its cell's centre."""
        d_row, d_col = DIRECTIONS[direction]
        row, col = self.get(bb.OFFSET_CM)
        self.put(bb.OFFSET_CM, (row + d_row * along_cm, col + d_col * along_cm))


class MarkVisited(MissionBehaviour):
    """Record the target as visited: append it to ``/mission/visited`` and drop it from the remaining."""

    READS = (bb.VISITED, bb.REMAINING, bb.NOW_S, bb.EVENTS)
    WRITES = (bb.VISITED, bb.REMAINING, bb.EVENTS)
    PORTS = (KEY_POINT,)
    NAME = "Mark {kp} visited"

    def update(self) -> Status:
        target = self.port("kp")
        self.put(bb.VISITED, [*self.get(bb.VISITED), target])
        self.put(bb.REMAINING, [n for n in self.get(bb.REMAINING) if n != target])
        self.put(bb.EVENTS, [*self.get(bb.EVENTS), (self.get(bb.NOW_S), "visited", target)])
        self.feedback_message = f"visited {target}"
        return Status.SUCCESS

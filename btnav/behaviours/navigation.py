"""Getting from cell to cell: plan a leg, align to the next straight run, drive it, arrive."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.angles import signed_diff_deg, theta_of
from btnav.behaviours.base import SURE_SDS, TURN_READS, TURN_WRITES, MissionBehaviour
from btnav.behaviours.geometry import (
    active_blocked,
    along_and_across_cm,
    distance_to_go_cm,
    next_step,
    steer_deg,
)
from btnav.behaviours.ports import KEY_POINT, tunable
from btnav.behaviours.turning import TURN_PORTS, Turner, adapt_gain
from btnav.localization.params import MotionNoise
from btnav.motion import Motion
from btnav.planning.astar import astar
from btnav.planning.grid import Cell, step

__all__ = ["AlignHeading", "Drive", "MarkVisited", "PlanPath", "approach_drives"]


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
    """Turn in place to face the leg's next straight run, aimed back at the run's centre line, on the
    believed heading; SUCCESS when aligned (the band judged on a fresh reading after the stop)."""

    READS = (
        bb.RANGE_CM,
        bb.RANGE_EXPLAINED,
        bb.LEG,
        bb.CELL,
        bb.OFFSET_CM,
        bb.OBSTACLE_SEEN,
        bb.POSE_SD_CM,
        *TURN_READS,
    )
    WRITES = (bb.FACING, bb.FAULT, bb.OBSTACLE_SEEN, bb.LEG, *TURN_WRITES)
    PORTS = TURN_PORTS
    NAME = "Align heading"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.turner: Turner | None = None
        self.direction = ""

    def initialise(self) -> None:
        self.turner = None

    def update(self) -> Status:
        run = self.run_from_here()
        if run is None:
            return self.nothing_to_drive()
        end, direction = run
        _, across = along_and_across_cm(self.mission, self.get(bb.POSE), end, direction)
        target = (theta_of(direction) + steer_deg(self.mission, across)) % 360.0
        if self.turner is None or self.direction != direction:
            self.direction = direction
            self.turner = self.turner_to(target)
        self.turner.target_deg = target  # the bias estimate moves as the turn sweeps the walls
        now = self.get(bb.NOW_S)
        turned = self.turn(self.turner)
        error = turned.error_deg
        if error is not None and abs(error) <= self.mission.robot.ultrasonic_cone_deg / 2:
            self._look_ahead(direction, now)  # nearly facing the run: what the sensor sees is in the way
        status = self.follow_turn(turned, f"face {direction} ({target:.0f}°)", self.turner.pwm)
        if status is not None:
            return status
        self.put(bb.FACING, direction)
        self.feedback_message = f"facing {direction} ({target:.0f}°, error {error:+.1f}°)"
        return Status.SUCCESS

    def _look_ahead(self, direction: str, now: float) -> None:
        to_go = distance_to_go_cm(self.mission, self.get(bb.OFFSET_CM), direction)
        if self.way_blocked(self.get(bb.RANGE_CM), to_go):
            self.note_obstacle(direction, now)


#: How much one drive from a stop may differ from the robot's usual distance per encoder count (the
#: filter's prior: the pessimistic end of what robots do), and the share of the along-track certainty a
#: key point needs that the approach may spend.
DRIVE_SD = MotionNoise().drive_sd
APPROACH_SHARE = 0.7


def approach_drives(cells: int, cell_cm: float, sd_along_cm: float) -> int:
    """How many drives from a stop the last ``cells`` of a leg take, the robot's position known to
    ``sd_along_cm`` along them now, for it to arrive surely in the last cell (SURE_SDS spreads inside it).

    Each drive slips its own way (``DRIVE_SD`` of its length), so ``n`` equal drives add ``1 / n`` of the
    variance one drive of the whole length would: a robot that cannot see along an aisle still knows
    where it stops in it.
    """
    budget = APPROACH_SHARE * (0.5 * cell_cm / SURE_SDS) ** 2 - sd_along_cm**2
    if budget <= 0.0:
        return cells
    return min(cells, max(1, math.ceil((cells * cell_cm * DRIVE_SD) ** 2 / budget)))


class Drive(MissionBehaviour):
    """Forward along the leg's straight run to the centre of its last cell, without stopping at the cells
    between, steered back onto the run's centre line; SUCCESS there, or stopped early when the heading is
    too far off to steer (the step then aligns again) or the robot must relocalise; FAILURE (stopped) when
    something the map does not have is in the way.

    Where the robot is comes from the filter (``/robot/pose``). The PWM holds ``drive_speed_cm_s``; the
    steering ``curve`` turns the heading toward the way back to the line, plus a trim that learns how much
    these wheels veer on their own (``/robot/curve_trim``); the drive stops by the learned roll-on early.
    """

    READS = (
        bb.POSE,
        bb.POSE_SD_RC_CM,
        bb.SWEPT_AT,
        bb.LOST_S,
        bb.CELL,
        bb.LEG,
        bb.OFFSET_CM,
        bb.RANGE_CM,
        bb.RANGE_EXPLAINED,
        bb.NOW_S,
        bb.FAILING,
        bb.TICKS,
        bb.SPEED_CM_S,
        bb.DRIVE_GAIN,
        bb.CURVE_TRIM,
        bb.ROLL_CM,
        bb.OBSTACLE_SEEN,
    )
    WRITES = (bb.MOTION, bb.FAULT, bb.OBSTACLE_SEEN, bb.DRIVE_GAIN, bb.CURVE_TRIM, bb.LEG)
    PORTS = (
        tunable("pwm", "forward_pwm"),
        tunable("encoder_timeout_s", "encoder_timeout_s"),
        tunable("relocalise_sd_cm", "relocalise_sd_cm"),
    )
    NAME = "Drive"

    #: Heading more than this off the way back to the run's line: stop and turn in place again.
    REALIGN_DEG = 25.0
    #: The speed is judged once the robot has been driving this long (it accelerates before).
    SPEED_AFTER_S = 0.3
    #: Steering: curve per degree of heading error (a time constant of about 0.4 s at STEER_SPEED_CM_S on a
    #: 15 cm track; less curve when faster), the trim's rate per degree-second, and the largest curve either gives.
    CURVE_PER_DEG = 0.011
    STEER_SPEED_CM_S = 60.0
    TRIM_PER_DEG_S = 0.006
    MAX_CURVE = 0.4
    MAX_TRIM = 0.25

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.run: tuple[Cell, str] | None = None
        self.started_s = 0.0
        self.last_s = 0.0
        self.last_ticks = (0, 0)
        self.last_motion_s = 0.0

    def initialise(self) -> None:
        self.run = self._approach(self.run_from_here())
        self.started_s = self.last_motion_s = self.last_s = self.get(bb.NOW_S)
        self.last_ticks = self.get(bb.TICKS)

    def update(self) -> Status:
        if self.run is None:
            return self.nothing_to_drive()
        end, direction = self.run
        now = self.get(bb.NOW_S)
        dt, self.last_s = now - self.last_s, now
        pose = self.get(bb.POSE)
        along, across = along_and_across_cm(self.mission, pose, end, direction)
        if along <= self.get(bb.ROLL_CM) + 0.5 * self.get(bb.SPEED_CM_S) * dt:  # nearer than the next tick lands
            return self._stop(f"reached {end}")
        if self.get(bb.LOST_S) > 0.0:
            return self._stop(f"the map stopped fitting at {self.get(bb.CELL)}: stopping to relocalise")
        if (wide := self.too_wide_across(direction)) is not None:
            return self._stop(f"± {wide:.0f} cm across the way at {self.get(bb.CELL)}: stopping to relocalise")
        off = signed_diff_deg(theta_of(direction) + steer_deg(self.mission, across), pose[2])
        if abs(off) > self.REALIGN_DEG:
            return self._stop(f"{across:+.0f} cm off the line, heading {off:+.1f}° off: aligning again")
        reading = self.get(bb.RANGE_CM)
        ahead = step(self.get(bb.CELL), direction)
        to_go, _ = along_and_across_cm(self.mission, pose, ahead, direction)
        if self.way_blocked(reading, to_go):
            self.command("stop")
            self.note_obstacle(direction, now)
            self.feedback_message = f"blocked ahead of {self.get(bb.CELL)} facing {direction}: {reading:.0f} cm"
            return Status.FAILURE
        if (  # one ping through a person's clothes, on a step the wait can wait for: still there
            next_step(self.get(bb.LEG), self.get(bb.CELL)) == (ahead, direction)
            and self.recent_obstacle(direction, now) is not None
        ):
            self.command("stop")
            self.feedback_message = f"blocked ahead of {self.get(bb.CELL)} facing {direction}: seen a moment ago"
            return Status.FAILURE
        if reading is None or "range" in self.get(bb.FAILING):  # the way ahead is unknown, not clear
            self.command("stop")
            self.last_motion_s = now  # holding still on purpose, not stuck wheels
            self.feedback_message = f"no ultrasonic reading at {self.get(bb.CELL)}: holding"
            return Status.RUNNING
        ticks = self.get(bb.TICKS)
        if ticks != self.last_ticks:
            self.last_ticks, self.last_motion_s = ticks, now
        elif now - self.last_motion_s >= self.port("encoder_timeout_s"):
            return self.fail_with_fault(
                f"encoders report no motion for {now - self.last_motion_s:.1f} s driving to {end}"
            )
        gain = self.get(bb.DRIVE_GAIN)
        trim = self.get(bb.CURVE_TRIM)
        if now - self.started_s >= self.SPEED_AFTER_S:
            speed = self.mission.behaviour.drive_speed_cm_s  # robot-wide, as the gain it teaches
            if speed is not None:
                gain = adapt_gain(gain, self.get(bb.SPEED_CM_S), speed)
                self.put(bb.DRIVE_GAIN, gain)
            trim = min(self.MAX_TRIM, max(-self.MAX_TRIM, trim + self.TRIM_PER_DEG_S * off * dt))
            self.put(bb.CURVE_TRIM, trim)
        # The heading turns at speed x curve / track: at any speed the same time constant needs a curve that
        # falls with the speed (never more than at STEER_SPEED_CM_S, where the steering gain was set).
        steer = self.CURVE_PER_DEG * off * min(1.0, self.STEER_SPEED_CM_S / max(self.get(bb.SPEED_CM_S), 1.0))
        curve = min(self.MAX_CURVE, max(-self.MAX_CURVE, steer + trim))
        self.put(bb.MOTION, Motion("forward", min(1.0, self.port("pwm") * gain), round(curve, 2)))
        self.feedback_message = f"driving {direction} to {end}: {along:.0f} cm to go, {across:+.0f} cm off the line"
        return Status.RUNNING

    def _approach(self, run: tuple[Cell, str] | None) -> tuple[Cell, str] | None:
        """The run to drive now: the whole of ``run``, or when it ends at the leg's end, its first part of
        :func:`approach_drives` equal drives (the robot must arrive sure of the cell to claim it)."""
        leg, here = self.get(bb.LEG), self.get(bb.CELL)
        if run is None or not leg or run[0] != leg[-1] or run[0] == here:
            return run
        end, direction = run
        cells = abs(end[0] - here[0]) + abs(end[1] - here[1])
        sd_row, sd_col = self.get(bb.POSE_SD_RC_CM)
        along = sd_row if direction in ("forward", "backward") else sd_col
        first = -(-cells // approach_drives(cells, self.mission.cell_size_cm, along))
        ahead = here
        for _ in range(first):
            ahead = step(ahead, direction)
        return ahead, direction

    def _stop(self, why: str) -> Status:
        self.command("stop")
        self.feedback_message = why
        return Status.SUCCESS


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

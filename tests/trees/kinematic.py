"""A tiny kinematic robot for whole-tree tests: it plays the runner's part, one tick at a time.

It turns 9° per tick at turn_pwm, drives 12 cm per tick at forward_pwm (or the steps given; a curve
steers it as it steers gpiozero's Robot), and its ultrasonic sees the
nearest wall or scripted obstacle in its cone (400 cm, its longest distance, when there is none).
Nothing here is clever; it only closes the loop.
"""

from __future__ import annotations

import math

from btnav import blackboard as bb
from btnav.behaviours.background import answer_ready
from btnav.formats.mission import Mission
from btnav.planning.grid import CLOCKWISE, Cell
from btnav.planning.raycast import cone_distance, cone_offsets

DT_S = 0.1
#: What it reads with nothing ahead (an HC-SR04's longest distance: no reading at all is a dead sensor).
NOTHING_CM = 400.0


class KinematicRobot:
    def __init__(
        self,
        mission: Mission,
        obstacles: dict[Cell, tuple[float, float]] | None = None,
        *,
        turn_step_deg: float = 9.0,
        step_cm: float = 12.0,
    ) -> None:
        """``turn_step_deg`` and ``step_cm``: how far one tick at turn_pwm turns it and at forward_pwm drives it."""
        self.m = mission
        self.turn_step_deg = turn_step_deg
        self.step_cm = step_cm
        self.obstacles = obstacles or {}  # cell -> (from_s, to_s)
        r, c = mission.start_cell
        self.y = (r + 0.5) * mission.cell_size_cm
        self.x = (c + 0.5) * mission.cell_size_cm
        self.theta = 90.0 * CLOCKWISE.index(mission.start_facing)
        self.ticks = 0.0
        self.spin = 0.0  # counts of a turn in place: the left wheel forward for a right turn
        self.t = 0.0
        self.collided = False

    def blocked(self, cell: Cell) -> bool:
        span = self.obstacles.get(cell)
        return not self.m.grid.is_free(cell) or (span is not None and span[0] <= self.t < span[1])

    def cell(self) -> Cell:
        return (int(self.y // self.m.cell_size_cm), int(self.x // self.m.cell_size_cm))

    def heading_deg(self) -> float:
        """True map heading mapped through the mission's bearings, piecewise linear."""
        i = int(self.theta // 90) % 4
        frac = (self.theta % 90) / 90
        a = self.m.bearings.of(CLOCKWISE[i])
        gap = (self.m.bearings.of(CLOCKWISE[(i + 1) % 4]) - a) % 360
        return (a + frac * gap) % 360

    def range_cm(self) -> float:
        """The nearest wall, map edge or scripted obstacle in the ultrasonic's cone (btnav's own cone model,
        every wall echoing), or NOTHING_CM when there is none within reach."""
        g = self.m.grid
        solid = [self.blocked((r, c)) for r in range(g.rows) for c in range(g.cols)]
        offsets = cone_offsets(self.m.robot.ultrasonic_cone_deg, self.m.cell_size_cm, NOTHING_CM)
        hit = cone_distance(solid, g.rows, g.cols, self.m.cell_size_cm, self.x, self.y, self.theta, offsets, NOTHING_CM)
        return min(hit, NOTHING_CM)

    def write_sensors(self) -> None:
        bb.put(bb.NOW_S, self.t)
        bb.put(bb.HEADING_DEG, self.heading_deg())
        bb.put(bb.RANGE_CM, self.range_cm())
        bb.put(bb.TICKS, (int(self.ticks + self.spin), int(self.ticks - self.spin)))
        bb.put(bb.ANSWERED, answer_ready(bb.get(bb.PLANNER_JOB), self.t, wall_clock=False))  # as the simulator

    def act(self) -> None:
        motion: bb.Motion = bb.get(bb.MOTION)
        b = self.m.behaviour
        if motion.action in ("left", "right"):
            turn = (1.0 if motion.action == "right" else -1.0) * self.turn_step_deg * motion.pwm / b.turn_pwm
            self.theta = (self.theta + turn) % 360
            arc_cm = math.radians(turn) * self.m.robot.track_width_cm / 2  # each wheel's roll
            self.spin += arc_cm / self.m.cell_size_cm * self.m.ticks_per_cell
        elif motion.action == "forward":
            step = self.step_cm * motion.pwm / b.forward_pwm
            c = motion.curve  # steering: one wheel slowed by |c| (gpiozero's Robot.forward curve)
            left, right = (step, step * (1.0 - c)) if c >= 0.0 else (step * (1.0 + c), step)
            step = 0.5 * (left + right)
            turn = math.degrees((left - right) / self.m.robot.track_width_cm)
            mid = math.radians(self.theta + 0.5 * turn)
            self.y -= step * math.cos(mid)
            self.x += step * math.sin(mid)
            self.theta = (self.theta + turn) % 360
            self.ticks += step / self.m.cell_size_cm * self.m.ticks_per_cell
            self.spin += 0.5 * (left - right) / self.m.cell_size_cm * self.m.ticks_per_cell
            if self.blocked(self.cell()):
                self.collided = True
        self.t += DT_S

    def run(self, root, max_ticks: int = 5000) -> int:
        """Tick until the root finishes; returns the ticks taken."""
        from py_trees.common import Status

        for i in range(max_ticks):
            self.write_sensors()
            root.tick_once()
            self.act()
            assert not self.collided, f"collision at {self.cell()}"
            if root.status in (Status.SUCCESS, Status.FAILURE):
                return i
        raise AssertionError(f"not finished in {max_ticks} ticks: {root.tip().feedback_message}")

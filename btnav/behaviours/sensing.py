"""Behaviours at the head of the tree that run every tick, before any step: py_trees' data-gathering idiom.

``WatchSensors`` turns a sensor that lies into a fault with a reason: an ultrasonic whose reading does not
change by a hair while the wheels carry the robot a cell's worth (driving, or turning in place) is stuck,
not measuring; left alone it would have the robot wait for a phantom obstacle until the mission timeout.
An ultrasonic that gives no reading at all (None, or its driver failing) is a dead sensor, not a clear
way (an HC-SR04 with nothing in range reads its longest distance): the drive holds still from the first
silent tick, and after ``range_timeout_s`` plus ``compass_timeout_s`` of silence the mission fails.
(A compass that does not move while turning is the turn controller's STALLED.)
"""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.ports import tunable

__all__ = ["WatchSensors"]


class WatchSensors(MissionBehaviour):
    """Always SUCCESS; writes ``/mission/fault`` when the ultrasonic is stuck while the robot moves."""

    READS = (bb.RANGE_CM, bb.TICKS, bb.CELL, bb.FAULT, bb.NOW_S, bb.FAILING)
    WRITES = (bb.FAULT,)
    PORTS = (tunable("range_timeout_s", "range_timeout_s"), tunable("compass_timeout_s", "compass_timeout_s"))
    NAME = "Watch sensors"

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.held: float | None = None  # the range reading that has not changed
        self.held_since: tuple[int, int] = (0, 0)  # the wheel ticks when it first read so
        self.silent_since: float | None = None

    def update(self) -> Status:
        reading, ticks, now = self.get(bb.RANGE_CM), self.get(bb.TICKS), self.get(bb.NOW_S)
        self.feedback_message = "sensors plausible"
        if reading is None or "range" in self.get(bb.FAILING):
            self.silent_since = now if self.silent_since is None else self.silent_since
            silent = now - self.silent_since
            limit = self.port("range_timeout_s")
            if silent >= limit + self.port("compass_timeout_s") and not self.get(bb.FAULT):
                fault = f"ultrasonic silent for {silent:.1f} s at {self.get(bb.CELL)} (unplugged, or no 5 V?)"
                self.put(bb.FAULT, fault)
                self.feedback_message = fault
            elif silent >= limit:
                self.feedback_message = f"ultrasonic silent for {silent:.1f} s: holding still"
            return Status.SUCCESS
        self.silent_since = None
        if reading is None or reading >= self.mission.behaviour.obstacle_range_cm or reading != self.held:
            self.held, self.held_since = reading, ticks
            return Status.SUCCESS
        travel = abs(ticks[0] - self.held_since[0]) + abs(ticks[1] - self.held_since[1])
        if travel >= 2 * self.mission.ticks_per_cell and not self.get(bb.FAULT):
            cm = travel / 2 / self.mission.ticks_per_cell * self.mission.cell_size_cm
            fault = f"ultrasonic stuck at {reading:.1f} cm at {self.get(bb.CELL)} while the wheels turned {cm:.0f} cm"
            self.put(bb.FAULT, fault)  # the steps' fault guard stops the robot and ends the mission
            self.feedback_message = fault
        return Status.SUCCESS

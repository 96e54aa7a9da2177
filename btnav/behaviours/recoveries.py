"""The recoveries the tree tries, in order, when an obstacle stays: look right, left and back.

Each is a behaviour that turns away from the blocked way and looks; SUCCESS when that way is free, so
the Replan after it plans from there. A new recovery is one class here (or in its own file) plus one
entry in :data:`DEFAULT_RECOVERIES`, or a ``recoveries=`` list passed to the tree builder.
"""

from __future__ import annotations

from typing import Any

from py_trees.common import Status

from btnav import blackboard as bb
from btnav.angles import theta_of
from btnav.behaviours.base import TURN_READS, TURN_WRITES, MissionBehaviour
from btnav.behaviours.geometry import distance_to_go_cm, mark_blocked, next_step
from btnav.behaviours.ports import tunable
from btnav.behaviours.turning import TURN_PORTS, Turner
from btnav.planning.grid import Cell, step, turn

__all__ = ["DEFAULT_RECOVERIES", "Recovery", "TryBack", "TryLeft", "TryRight", "TryTurn"]

#: A recovery: a behaviour class, which the tree names by its class name.
Recovery = type[MissionBehaviour]


class TryTurn(MissionBehaviour, register=False):
    """Turn ``QUARTER_TURNS`` (clockwise) from the blocked way and look: SUCCESS if that way is free.

    A way into a static obstacle or off the map fails at once, without turning. A way the sensor sees
    blocked is remembered in ``/mission/blocked`` for ``blocked_ttl_s``.
    """

    READS = (bb.RANGE_CM, bb.RANGE_EXPLAINED, bb.LEG, bb.CELL, bb.OFFSET_CM, bb.BLOCKED, *TURN_READS)
    WRITES = (bb.FACING, bb.BLOCKED, bb.FAULT, *TURN_WRITES)
    PORTS = (*TURN_PORTS, tunable("blocked_ttl_s", "blocked_ttl_s"))
    QUARTER_TURNS = 0

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.direction: str | None = None
        self.neighbour: Cell | None = None
        self.turner: Turner | None = None

    def initialise(self) -> None:
        self.direction = self.neighbour = self.turner = None
        ahead = next_step(self.get(bb.LEG), self.get(bb.CELL))
        if ahead is not None:
            self.direction = turn(ahead[1], self.QUARTER_TURNS)
            self.neighbour = step(self.get(bb.CELL), self.direction)
            self.turner = self.turner_to(theta_of(self.direction))

    def update(self) -> Status:
        if self.direction is None or self.neighbour is None or self.turner is None:
            self.command("stop")
            self.feedback_message = "no blocked step to turn away from"
            return Status.FAILURE
        if not self.mission.grid.is_free(self.neighbour):
            self.command("stop")
            self.feedback_message = f"{self.direction} of {self.get(bb.CELL)} is a wall or off the map"
            return Status.FAILURE
        turned = self.turn(self.turner)
        status = self.follow_turn(turned, f"look {self.direction}", self.turner.pwm)
        if status is not None:
            return status
        self.put(bb.FACING, self.direction)
        to_go = distance_to_go_cm(self.mission, self.get(bb.OFFSET_CM), self.direction)
        reading = self.get(bb.RANGE_CM)
        if self.way_blocked(reading, to_go):
            until = self.get(bb.NOW_S) + self.port("blocked_ttl_s")
            self.put(bb.BLOCKED, mark_blocked(self.get(bb.BLOCKED), [self.neighbour], until))
            self.feedback_message = f"{self.direction} to {self.neighbour} blocked too ({reading:.0f} cm)"
            return Status.FAILURE
        self.feedback_message = f"{self.direction} to {self.neighbour} is clear"
        return Status.SUCCESS


class TryRight(TryTurn):
    """Look right of the blocked way (+90°)."""

    QUARTER_TURNS = 1
    NAME = "Try right"


class TryLeft(TryTurn):
    """Look left of the blocked way (−90°)."""

    QUARTER_TURNS = -1
    NAME = "Try left"


class TryBack(TryTurn):
    """Look back (180°)."""

    QUARTER_TURNS = 2
    NAME = "Try back"


#: The paper's order: right, then left, then back.
DEFAULT_RECOVERIES: tuple[Recovery, ...] = (TryRight, TryLeft, TryBack)

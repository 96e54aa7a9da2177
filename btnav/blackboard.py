"""The blackboard contract: every key named once, the motion command type, and the initial state.

The runner writes the clock and the sensors; behaviours read them and write ``/cmd/motion``. A unit
test does the runner's part by hand: :func:`reset`, write sensor keys, tick, read the command.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import py_trees

if TYPE_CHECKING:
    from btnav.mission import Mission

NOW_S = "/clock/now_s"
HEADING_DEG = "/sensors/heading_deg"
RANGE_CM = "/sensors/range_cm"
TICKS = "/sensors/ticks"
CELL = "/robot/cell"
FACING = "/robot/facing"
REMAINING = "/mission/remaining"
VISITED = "/mission/visited"
LEG = "/mission/leg"
BLOCKED = "/mission/blocked"
MOTION = "/cmd/motion"

SENSOR_KEYS = (HEADING_DEG, RANGE_CM, TICKS)

Action = Literal["stop", "forward", "left", "right"]
ACTIONS: tuple[str, ...] = ("stop", "forward", "left", "right")


@dataclass(frozen=True)
class Motion:
    """One motor command: ``left``/``right`` rotate in place; ``pwm`` is the duty cycle in [0, 1]."""

    action: Action
    pwm: float = 0.0

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise ValueError(f"motion action {self.action!r} is not one of {', '.join(ACTIONS)}")
        if not 0.0 <= self.pwm <= 1.0:
            raise ValueError(f"motion pwm {self.pwm} is outside [0, 1]")

    def __str__(self) -> str:
        return "stop" if self.action == "stop" else f"{self.action} {self.pwm:g}"


STOP = Motion("stop", 0.0)


def reset(mission: Mission) -> None:
    """Clear the py_trees blackboard and write the state a mission starts from."""
    py_trees.blackboard.Blackboard.clear()
    initial = {
        NOW_S: 0.0,
        HEADING_DEG: None,
        RANGE_CM: None,
        TICKS: (0, 0),
        CELL: mission.start_cell,
        FACING: mission.start_facing,
        REMAINING: [],
        VISITED: [],
        LEG: [],
        BLOCKED: {},
        MOTION: STOP,
    }
    for key, value in initial.items():
        py_trees.blackboard.Blackboard.set(key, value)


def get(key: str) -> object:
    """The value stored at ``key`` (for runners and tests; behaviours use their clients)."""
    return py_trees.blackboard.Blackboard.get(key)


def put(key: str, value: object) -> None:
    """Store ``value`` at ``key`` (for runners and tests; behaviours use their clients)."""
    py_trees.blackboard.Blackboard.set(key, value)

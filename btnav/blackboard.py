"""The blackboard contract: every key named once with its type, the state a mission starts from, and
the state a resumed run starts from.

The runner writes the clock and the sensors (one :class:`~btnav.runner.frame.SensorFrame` a tick, through
its own client); behaviours read them and write ``/cmd/motion``. Keys are :class:`Key` objects, so a
behaviour's ``self.get(bb.CELL)`` is typed ``Cell`` for mypy. ``docs/architecture.md`` has the table of
who writes what.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Generic, TypeVar, cast

import py_trees

from btnav.angles import theta_of
from btnav.motion import STOP, Motion
from btnav.planning.grid import Cell

if TYPE_CHECKING:
    from btnav.behaviours.background import Job
    from btnav.formats.mission import Mission
    from btnav.formats.state import MissionState
    from btnav.planning.route import Route

__all__ = ["KEYS", "Key", "get", "put", "reset", "restore"]

T = TypeVar("T")
T_co = TypeVar("T_co", covariant=True)

#: ``(cell, direction, first_s, last_s)`` of the obstacle last seen ahead.
ObstacleSeen = tuple[Cell, str, float, float]
#: ``(row, col, theta_deg)``: cell (r, c) is centred at (r, c); theta 0 = map-forward, clockwise.
Pose = tuple[float, float, float]
#: ``(time_s, kind, detail)`` of a wait, blockage, replan, visit or fault.
Event = tuple[float, str, str]


@dataclass(frozen=True)
class Key(Generic[T_co]):
    """One blackboard key: its path and, for mypy, the type of its value."""

    path: str

    def __str__(self) -> str:
        return self.path


NOW_S: Key[float] = Key("/clock/now_s")
HEADING_DEG: Key[float | None] = Key("/sensors/heading_deg")
RANGE_CM: Key[float | None] = Key("/sensors/range_cm")
TICKS: Key[tuple[int, int]] = Key("/sensors/ticks")
FAILING: Key[frozenset[str]] = Key("/sensors/failing")
CELL: Key[Cell] = Key("/robot/cell")
FACING: Key[str] = Key("/robot/facing")
OFFSET_CM: Key[tuple[float, float]] = Key("/robot/offset_cm")
OBSTACLE_SEEN: Key[ObstacleSeen | None] = Key("/robot/obstacle_seen")
POSE: Key[Pose] = Key("/robot/pose")
POSE_SD_CM: Key[float] = Key("/robot/pose_sd_cm")
POSE_SD_RC_CM: Key[tuple[float, float]] = Key("/robot/pose_sd_rc_cm")
SWEPT_AT: Key[Cell | None] = Key("/robot/swept_at")
FIX_CM: Key[tuple[float, float]] = Key("/robot/fix_cm")
FIX_LEASH: Key[tuple[Cell, float] | None] = Key("/robot/fix_leash")
EDGE_NATS: Key[tuple[float, float] | None] = Key("/robot/edge_nats")
POSE_FIT: Key[float] = Key("/robot/pose_fit")
COMPASS_BIAS_DEG: Key[float] = Key("/robot/compass_bias_deg")
RANGE_EXPECTED_CM: Key[float] = Key("/robot/range_expected_cm")
RANGE_EXPLAINED: Key[float] = Key("/robot/range_explained")
SPREAD_CELLS: Key[float | None] = Key("/robot/spread_cells")
LOST_S: Key[float] = Key("/robot/lost_s")
RANGE_USED: Key[int] = Key("/robot/range_used")
SPEED_CM_S: Key[float] = Key("/robot/speed_cm_s")
TURN_RATE_DEG_S: Key[float] = Key("/robot/turn_rate_deg_s")
DRIVE_GAIN: Key[float] = Key("/robot/drive_gain")
CURVE_TRIM: Key[float] = Key("/robot/curve_trim")
ROLL_CM: Key[float] = Key("/robot/roll_cm")
TURN_GAIN: Key[float] = Key("/robot/turn_gain")
MIN_TURN_PWM: Key[float] = Key("/robot/min_turn_pwm")
REMAINING: Key[list[str]] = Key("/mission/remaining")
VISITED: Key[list[str]] = Key("/mission/visited")
LEG: Key[list[Cell]] = Key("/mission/leg")
BLOCKED: Key[dict[Cell, float]] = Key("/mission/blocked")
FAULT: Key[str | None] = Key("/mission/fault")
EVENTS: Key[list[Event]] = Key("/mission/events")
MOTION: Key[Motion] = Key("/cmd/motion")
PLANNER_JOB: Key[Job[Route] | None] = Key("/planner/job")
ANSWERED: Key[bool] = Key("/planner/answered")

#: The keys the runner writes each tick: the clock, the sensors, and whether the planner's answer is ready.
SENSOR_KEYS: tuple[Key[Any], ...] = (NOW_S, HEADING_DEG, RANGE_CM, TICKS, FAILING, ANSWERED)


def initial_state(mission: Mission) -> dict[Key[Any], Any]:
    """Every key's value when ``mission`` starts."""
    return {
        NOW_S: 0.0,
        HEADING_DEG: None,
        RANGE_CM: None,
        TICKS: (0, 0),
        FAILING: frozenset(),
        CELL: mission.start_cell,
        FACING: mission.start_facing,
        OFFSET_CM: (0.0, 0.0),
        OBSTACLE_SEEN: None,
        POSE: (float(mission.start_cell[0]), float(mission.start_cell[1]), theta_of(mission.start_facing)),
        POSE_SD_CM: 0.0,
        POSE_SD_RC_CM: (0.0, 0.0),
        SWEPT_AT: None,
        FIX_CM: (0.0, 0.0),
        FIX_LEASH: None,
        EDGE_NATS: None,
        POSE_FIT: 1.0,
        COMPASS_BIAS_DEG: 0.0,
        RANGE_EXPECTED_CM: math.inf,
        RANGE_EXPLAINED: 1.0,
        SPREAD_CELLS: None,
        LOST_S: 0.0,
        RANGE_USED: 0,
        SPEED_CM_S: 0.0,
        TURN_RATE_DEG_S: 0.0,
        DRIVE_GAIN: 1.0,
        CURVE_TRIM: 0.0,
        ROLL_CM: 0.0,
        TURN_GAIN: 1.0,
        MIN_TURN_PWM: mission.behaviour.min_turn_pwm,
        REMAINING: [],
        VISITED: [],
        LEG: [],
        BLOCKED: {},
        FAULT: None,
        EVENTS: [],
        MOTION: STOP,
        PLANNER_JOB: None,
        ANSWERED: False,
    }


#: Every key (the tests check that :func:`initial_state` gives each a value).
KEYS: tuple[Key[Any], ...] = (
    NOW_S,
    HEADING_DEG,
    RANGE_CM,
    TICKS,
    FAILING,
    CELL,
    FACING,
    OFFSET_CM,
    OBSTACLE_SEEN,
    POSE,
    POSE_SD_CM,
    POSE_SD_RC_CM,
    SWEPT_AT,
    FIX_CM,
    FIX_LEASH,
    EDGE_NATS,
    POSE_FIT,
    COMPASS_BIAS_DEG,
    RANGE_EXPECTED_CM,
    RANGE_EXPLAINED,
    SPREAD_CELLS,
    LOST_S,
    RANGE_USED,
    SPEED_CM_S,
    TURN_RATE_DEG_S,
    DRIVE_GAIN,
    CURVE_TRIM,
    ROLL_CM,
    TURN_GAIN,
    MIN_TURN_PWM,
    REMAINING,
    VISITED,
    LEG,
    BLOCKED,
    FAULT,
    EVENTS,
    MOTION,
    PLANNER_JOB,
    ANSWERED,
)


def reset(mission: Mission) -> None:
    """Clear the py_trees blackboard and write the state a mission starts from."""
    py_trees.blackboard.Blackboard.clear()
    for key, value in initial_state(mission).items():
        py_trees.blackboard.Blackboard.set(key.path, value)


def restore(mission: Mission, state: MissionState) -> None:
    """:func:`reset`, then the progress a checkpoint saved: what a resumed run (and its replay) starts from."""
    reset(mission)
    for key, value in (
        (VISITED, list(state.visited)),
        (REMAINING, list(state.remaining)),
        (CELL, state.cell),
        (FACING, state.facing),
        (POSE, (float(state.cell[0]), float(state.cell[1]), theta_of(state.facing))),
        (BLOCKED, dict(state.blocked)),
        (NOW_S, state.elapsed_s),
    ):
        put(key, value)


#: py_trees' store itself (``Blackboard.clear`` empties it in place). Keys are absolute paths with no
#: attributes, so a value is one dict lookup; py_trees' clients resolve names and check access first,
#: at several microseconds a call, which the tick cannot afford dozens of times.
STORAGE = py_trees.blackboard.Blackboard.storage


def get(key: Key[T]) -> T:
    """The value stored at ``key`` (for runners and tests; behaviours use their declared access)."""
    return cast(T, STORAGE[key.path])


def put(key: Key[T], value: T) -> None:
    """Store ``value`` at ``key`` (for runners and tests; behaviours use their declared access)."""
    STORAGE[key.path] = value


def watched() -> bool:
    """True when py_trees' activity stream records blackboard access: writes must then go through a client."""
    return py_trees.blackboard.Blackboard.activity_stream is not None

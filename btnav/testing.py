"""Helpers for tick-level tests of behaviours and mission trees, for your tests as for ours.

```python
from btnav import blackboard as bb
from btnav.testing import make_mission, set_leg, start_tree, tick

mission = make_mission(["......", ".####.", "......"], home=(0, 0), far=(0, 5))
root = start_tree(mission)
tick(root, heading_deg=0.0, range_cm=None, now_s=0.05)   # one SensorFrame, then one tick
assert bb.get(bb.MOTION).action in ("left", "right")
```

Sensor values reach the blackboard exactly as the runner writes them: as one
:class:`~btnav.runner.frame.SensorFrame` through a blackboard client. Readings not given keep their
value from the last frame (or the mission's start).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import py_trees

from btnav import blackboard as bb
from btnav.behaviours.background import answer_ready
from btnav.formats.mission import Bearings, Mission
from btnav.planning.grid import Cell, Grid
from btnav.runner.frame import FrameWriter, SensorFrame
from btnav.trees.mission import create_mission_tree

__all__ = [
    "fresh_blackboard",
    "make_mission",
    "set_pose",
    "set_leg",
    "set_sensors",
    "start_tree",
    "tick",
    "tick_until",
    "write_frame",
]

_UNSET: Any = object()
_writer: FrameWriter | None = None


def make_mission(
    rows: list[str] | None = None,
    *,
    cell_size_cm: float = 60.0,
    start: str = "home",
    start_facing: str = "forward",
    bearings: Bearings | None = None,
    **keypoints: Cell,
) -> Mission:
    """A mission in memory: ``rows`` of '.' and '#' (default a 3 x 6 corridor around a wall), key points
    by name (default ``home`` (0, 0) and ``far`` (0, 5)), bearings 80° apart clockwise from 350°."""
    return Mission(
        name="test",
        grid=Grid.from_rows(rows or ["......", ".####.", "......"]),
        cell_size_cm=cell_size_cm,
        keypoints=keypoints or {"home": (0, 0), "far": (0, 5)},
        start=start,
        start_facing=start_facing,  # type: ignore[arg-type]
        bearings=bearings or Bearings(forward=350.0, right=80.0, backward=170.0, left=260.0),
    )


@contextmanager
def fresh_blackboard(mission: Mission | None = None) -> Iterator[None]:
    """A clean py_trees blackboard (reset for ``mission`` when given), cleared again afterwards."""
    py_trees.blackboard.Blackboard.clear()
    if mission is not None:
        bb.reset(mission)
    try:
        yield
    finally:
        py_trees.blackboard.Blackboard.clear()


def write_frame(frame: SensorFrame) -> None:
    """Write one sensor frame to the blackboard, as the runner does each tick."""
    global _writer
    if _writer is None:
        _writer = FrameWriter("Test runner")
    _writer.write(frame)


def set_sensors(
    *,
    heading_deg: float | None = _UNSET,
    range_cm: float | None = _UNSET,
    ticks: tuple[int, int] = _UNSET,
    now_s: float = _UNSET,
    failing: frozenset[str] = _UNSET,
    answered: bool = _UNSET,
) -> SensorFrame:
    """Write a frame of fake readings; those not given keep the blackboard's current values, but
    ``answered`` (a replan's answer ready) is by default what a simulated run would say at ``now_s``."""

    def value(given: Any, key: bb.Key[Any]) -> Any:
        return bb.get(key) if given is _UNSET else given

    now = value(now_s, bb.NOW_S)
    frame = SensorFrame(
        now_s=now,
        heading_deg=value(heading_deg, bb.HEADING_DEG),
        range_cm=value(range_cm, bb.RANGE_CM),
        ticks=value(ticks, bb.TICKS),
        failing=value(failing, bb.FAILING),
        answered=answer_ready(bb.get(bb.PLANNER_JOB), now, wall_clock=False) if answered is _UNSET else answered,
    )
    write_frame(frame)
    return frame


def tick(behaviour: py_trees.behaviour.Behaviour, **sensors: Any) -> py_trees.common.Status:
    """Write the given readings (``heading_deg``, ``range_cm``, ``ticks``, ``now_s``, ``failing``) as one
    frame, tick ``behaviour`` once, and return its status."""
    set_sensors(**sensors)
    behaviour.tick_once()
    return behaviour.status


def set_leg(*cells: Cell) -> None:
    """Put the robot at the centre of the first of ``cells`` (keeping its heading) with ``cells`` as its leg."""
    bb.put(bb.LEG, list(cells))
    set_pose(float(cells[0][0]), float(cells[0][1]), bb.get(bb.POSE)[2])


def set_pose(
    row: float,
    col: float,
    theta_deg: float,
    sd_cm: float = 2.0,
    cell_cm: float = 60.0,
    sd_rc_cm: tuple[float, float] | None = None,
) -> None:
    """Write the belief as the ``Localise`` behaviour would: the pose (cell (r, c) centred at (r, c)), its
    spread (``sd_rc_cm`` along rows and columns, by default ``sd_cm`` both), and the cell and offset that
    follow; for behaviour tests that run without the filter."""
    cell = (int(round(row)), int(round(col)))
    size = cell_cm
    sd_rc = (sd_cm, sd_cm) if sd_rc_cm is None else sd_rc_cm
    bb.put(bb.POSE, (row, col, theta_deg % 360.0))
    bb.put(bb.POSE_SD_CM, max(sd_rc))
    bb.put(bb.POSE_SD_RC_CM, sd_rc)
    bb.put(bb.CELL, cell)
    bb.put(bb.OFFSET_CM, ((row - cell[0]) * size, (col - cell[1]) * size))


def start_tree(mission: Mission) -> py_trees.behaviour.Behaviour:
    """Reset the blackboard for ``mission`` and build and set up its tree, ready to tick."""
    bb.reset(mission)
    root = create_mission_tree(mission)
    root.setup_with_descendants()
    return root


def tick_until(
    root: py_trees.behaviour.Behaviour,
    predicate: Callable[[], bool],
    max_ticks: int,
    before_tick: Callable[[int], None] | None = None,
) -> int:
    """Tick ``root`` until ``predicate()`` holds; returns the ticks taken, raises AssertionError after max_ticks.

    ``before_tick(i)`` runs before each tick: the place to write this tick's fake sensor values.
    """
    for i in range(max_ticks):
        if predicate():
            return i
        if before_tick is not None:
            before_tick(i)
        root.tick_once()
    if predicate():
        return max_ticks
    raise AssertionError(f"condition not reached in {max_ticks} ticks; tip: {_tip(root)}")


def _tip(root: py_trees.behaviour.Behaviour) -> str:
    tip = root.tip()
    return f"{tip.name}: {tip.feedback_message}" if tip is not None else "none"

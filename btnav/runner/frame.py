"""What the runner feeds the tree each tick: one :class:`SensorFrame`, written through one blackboard client.

The same type is what the trace records, what replay reads back and what ``btnav.testing`` builds, so
the three can never disagree about what the tree saw. A frame is quantised where it is made (time to
1 µs, heading to 0.001°, range to 0.01 cm, far below what the sensors resolve), so that its JSON form
round-trips exactly and a replay rebuilds every command bit for bit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import py_trees
from py_trees.common import Access

from btnav import blackboard as bb

__all__ = ["SENSORS", "FrameWriter", "SensorFrame"]

#: The names a failing sensor goes by in ``failing`` (and in ``/sensors/failing``).
SENSORS = ("compass", "range", "encoders")


def _round(value: float | None, digits: int) -> float | None:
    return None if value is None else round(float(value), digits)


@dataclass(frozen=True)
class SensorFrame:
    """One tick's readings: mission time, compass heading, ultrasonic range, cumulative wheel ticks, the
    sensors whose driver raised (whose None is a fault, not "no echo"), and whether the answer of the work
    running off the tick (a replan) may be taken this tick (``behaviours/background.py``)."""

    now_s: float
    heading_deg: float | None = None
    range_cm: float | None = None
    ticks: tuple[int, int] = (0, 0)
    failing: frozenset[str] = frozenset()
    answered: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "now_s", round(float(self.now_s), 6))
        heading = _round(self.heading_deg, 3)
        object.__setattr__(self, "heading_deg", 0.0 if heading is not None and heading >= 360.0 else heading)
        object.__setattr__(self, "range_cm", _round(self.range_cm, 2))
        object.__setattr__(self, "ticks", (int(self.ticks[0]), int(self.ticks[1])))
        object.__setattr__(self, "failing", frozenset(self.failing))
        object.__setattr__(self, "answered", bool(self.answered))

    def to_json(self) -> dict[str, Any]:
        """The frame's fields of a trace tick record (``answered`` only on the ticks it is true)."""
        record: dict[str, Any] = {
            "t": self.now_s,
            "heading": self.heading_deg,
            "range": self.range_cm,
            "ticks": list(self.ticks),
            "failing": sorted(self.failing),
        }
        if self.answered:
            record["answered"] = True
        return record

    @classmethod
    def from_json(cls, record: Mapping[str, Any]) -> SensorFrame:
        """The frame of a trace tick record (already checked by the trace reader)."""
        ticks = record["ticks"]
        return cls(
            now_s=record["t"],
            heading_deg=record["heading"],
            range_cm=record["range"],
            ticks=(ticks[0], ticks[1]),
            failing=frozenset(record.get("failing", ())),
            answered=record.get("answered", False),
        )


class FrameWriter:
    """Writes frames to the blackboard through a py_trees client named ``name``, so renderings show it
    as the writer of ``/clock/now_s`` and ``/sensors/*``."""

    def __init__(self, name: str = "Runner") -> None:
        self.client = py_trees.blackboard.Client(name=name)
        for key in bb.SENSOR_KEYS:
            self.client.register_key(key.path, access=Access.WRITE)

    def write(self, frame: SensorFrame) -> None:
        values = (
            (bb.NOW_S, frame.now_s),
            (bb.HEADING_DEG, frame.heading_deg),
            (bb.RANGE_CM, frame.range_cm),
            (bb.TICKS, frame.ticks),
            (bb.FAILING, frame.failing),
            (bb.ANSWERED, frame.answered),
        )
        if bb.watched():  # an activity stream records who writes what: through the client
            for key, value in values:
                self.client.set(key.path, value)
        else:
            for key, value in values:
                bb.STORAGE[key.path] = value

"""``btnav view TRACE``: a recorded run stepped through once, kept compact, and any tick rebuilt at will.

The tree's statuses and feedback (hundreds of nodes) are kept as a full tuple every
:data:`KEY_EVERY` ticks (and where a resumed run starts a new tree) and as the few changed items in
between, so a 30-minute trace stays a few megabytes and any tick is rebuilt from at most
:data:`KEY_EVERY` small diffs.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from pathlib import Path
from typing import Any

from btnav import blackboard as bb
from btnav.errors import TraceError
from btnav.tools.replay import Replayer
from btnav.tools.view.capture import Capture, TreeShape, capture
from btnav.tools.view.hub import encode
from btnav.tools.view.snapshot import mission_json, snapshot
from btnav.tools.view.trail import Trail

KEY_EVERY = 128
#: The timeline's signal plots get at most this many points (every k-th tick).
SERIES_POINTS = 2000


class DiffColumn:
    """One tuple per tick: a full one every :data:`KEY_EVERY` ticks (or when asked), the changed items
    in between."""

    def __init__(self) -> None:
        self.key_at: list[int] = []
        self.keys: list[tuple[Any, ...]] = []
        self.diffs: list[tuple[tuple[int, Any], ...]] = []
        self._last: tuple[Any, ...] = ()

    def append(self, values: tuple[Any, ...], key: bool = False) -> None:
        k = len(self.diffs)
        if key or not self.key_at or k - self.key_at[-1] >= KEY_EVERY or len(values) != len(self._last):
            self.key_at.append(k)
            self.keys.append(values)
            self.diffs.append(())
        else:
            last = self._last
            self.diffs.append(tuple((i, v) for i, (a, v) in enumerate(zip(last, values)) if a is not v and a != v))
        self._last = values

    def at(self, k: int) -> tuple[Any, ...]:
        """The tuple of the ``k``-th append (from 0)."""
        j = bisect.bisect_right(self.key_at, k) - 1
        values = list(self.keys[j])
        for d in range(self.key_at[j] + 1, k + 1):
            for i, v in self.diffs[d]:
                values[i] = v
        return tuple(values)


class Recording:
    """Every tick of a trace, ready to be shown: :meth:`snapshot_bytes` for any tick index."""

    mode = "trace"

    def __init__(self, path: str | Path, mission_path: str | Path | None = None) -> None:
        replayer = Replayer(path, mission_path)
        self.mission = mission = replayer.mission
        self.hz = float(replayer.reader.header.get("hz", 20.0))
        self.trail = Trail()
        self._statuses = DiffColumn()
        self._feedback = DiffColumn()
        self._rest: list[Capture] = []
        self._shapes: list[tuple[int, TreeShape]] = []  # (first index, shape): a resumed run starts a new tree
        self.tick_numbers: list[int] = []
        self.events: list[dict[str, Any]] = []
        seen = 0
        for k, step in enumerate(replayer.ticks()):
            new_tree = not self._shapes or self._shapes[-1][1].nodes[0] is not step.root
            if new_tree:
                self._shapes.append((k, TreeShape.of(step.root)))
                seen = 0  # the events of a resumed part start afresh
            record = step.record
            true_pose = record.get("true_pose")
            self.trail.add(bb.get(bb.CELL), true_pose)
            cap = capture(
                self._shapes[-1][1], record["i"], record["t"], true_pose, len(self.trail.cells), len(self.trail.true)
            )
            self._statuses.append(cap.statuses, key=new_tree)
            self._feedback.append(cap.feedback, key=new_tree)
            self._rest.append(dataclasses.replace(cap, statuses=(), feedback=()))
            self.tick_numbers.append(cap.tick)
            for t, kind, detail in cap.events[seen:]:
                self.events.append({"tick": cap.tick, "time_s": t, "kind": kind, "detail": detail})
            seen = len(cap.events)
        self.ticks = len(self._rest)
        if not self.ticks:
            raise TraceError(f"{path}: error: the trace has no ticks")
        self.end = replayer.end["report"] if replayer.end is not None else None
        self.mission_bytes = encode(mission_json(mission, self.mode))
        self.timeline_bytes = encode(self._timeline())

    def shape_at(self, index: int) -> TreeShape:
        """The tree the ``index``-th tick was ticked on."""
        starts = [first for first, _ in self._shapes]
        return self._shapes[bisect.bisect_right(starts, index) - 1][1]

    def capture_at(self, index: int) -> Capture:
        """The capture of the ``index``-th tick (from 0), rebuilt whole."""
        cap = dataclasses.replace(
            self._rest[index], statuses=self._statuses.at(index), feedback=self._feedback.at(index)
        )
        if index == self.ticks - 1 and self.end is not None:
            cap = dataclasses.replace(cap, end=self.end)
        return cap

    def index_of(self, tick: int) -> int:
        """The index of tick number ``tick`` (or of the last tick before it)."""
        return max(0, min(self.ticks - 1, bisect.bisect_right(self.tick_numbers, tick) - 1))

    def snapshot_bytes(self, index: int) -> bytes:
        """The snapshot JSON of the ``index``-th tick (``seq`` is the index)."""
        cap = self.capture_at(index)
        return encode(snapshot(self.mission, self.shape_at(index), self.trail, cap, index))

    def _timeline(self) -> dict[str, Any]:
        """The scrubber's data: tick numbers and times, the events with their ticks, the signals."""
        rest = self._rest
        last = rest[-1]
        step = max(1, math.ceil(len(rest) / SERIES_POINTS))
        sample = rest[::step]
        return {
            "ticks": self.ticks,
            "first_tick": rest[0].tick,
            "last_tick": last.tick,
            "time_s": [rest[0].time_s, last.time_s],
            "events": self.events,
            "series": {
                "tick": [c.tick for c in sample],
                "time_s": [c.time_s for c in sample],
                "heading_deg": [c.heading_deg for c in sample],
                "target_deg": [c.target_deg for c in sample],
                "range_cm": [c.range_cm for c in sample],
                "command": [c.command for c in sample],
            },
            "report": self.end,
        }

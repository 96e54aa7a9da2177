"""``btnav replay``: rebuild a run tick by tick by feeding its recorded sensor frames to a fresh tree.

The tree is deterministic given its inputs, so the statuses it shows are those the robot had, for a
simulated run and a real one alike. A resumed run's trace starts each part from the checkpoint it
resumed (the header's ``resume``, or a ``resume`` record), as the runner did. ``--check`` replays every
tick and compares each rebuilt command with the recorded one.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import py_trees

from btnav import blackboard as bb
from btnav.errors import MissionError, StateError, TraceError
from btnav.formats.mission import Mission, load_mission
from btnav.formats.state import parse_state
from btnav.formats.trace import TraceReader
from btnav.formats.yamlspec import quoted
from btnav.runner.frame import FrameWriter, SensorFrame
from btnav.tools.mapview import text_map
from btnav.trees.mission import create_mission_tree

__all__ = ["ReplayTick", "Replayer", "check", "replay", "trace_mission"]


def trace_mission(reader: TraceReader, mission_path: str | Path | None = None) -> Mission:
    """The mission a trace was recorded on: ``mission_path`` (a moved or copied file) or the one its
    header names, refused unless it is the same mission (digest). A file that is not a mission is
    refused without echoing what it holds."""
    path = mission_path or reader.header.get("mission")
    label = reader.label
    if not path:
        raise TraceError(f"{label}:1: error: the trace names no mission file; pass --mission FILE")
    try:
        mission = load_mission(path)
    except MissionError as exc:
        if mission_path is not None:
            raise
        # why the file cannot be opened (a FIFO, missing...) says nothing of what it holds; a position would
        why = f" ({exc.message})" if exc.line is None and exc.file == str(path) else ""
        raise TraceError(
            f"{label}:1: error: the header names {quoted(str(path), 80)}, which is not a readable btnav mission"
            f"{why}; pass --mission FILE"
        ) from None
    if mission.digest != reader.header.get("digest"):
        raise TraceError(
            f"{label}:1: error: {quoted(str(path), 80)} is not the mission this trace was recorded on (or it "
            "changed since); replay needs the same mission file (pass --mission FILE for a moved copy)"
        )
    return mission


@dataclass(frozen=True)
class ReplayTick:
    """One replayed tick: the trace record, its line, the command the tree rebuilt, and the tree after it."""

    record: dict[str, Any]
    line: int
    rebuilt: str
    root: py_trees.behaviour.Behaviour

    @property
    def matches(self) -> bool:
        return self.rebuilt == self.record["cmd"]


class Replayer:
    """Steps a fresh tree through a trace: ``for tick in Replayer(path).ticks(): ...``."""

    def __init__(self, path: str | Path, mission_path: str | Path | None = None) -> None:
        self.reader = TraceReader(path)
        self.mission = trace_mission(self.reader, mission_path)
        self.frames = FrameWriter("Replay")
        self.end: dict[str, Any] | None = None  # the trace's end record, once ticks() has met it

    def _start(self, state_record: dict[str, Any] | None, line: int) -> py_trees.behaviour.Behaviour:
        mission = self.mission
        if state_record is None:
            bb.reset(mission)
            root = create_mission_tree(mission)
        else:
            where = f"{self.reader.label}:{line}: error: the checkpoint the run resumed from"
            try:
                state = parse_state(state_record, mission, where)
            except StateError as exc:
                raise TraceError(str(exc)) from None
            bb.restore(mission, state)
            root = create_mission_tree(mission, state.remaining)
        root.setup_with_descendants()
        return root

    def ticks(self) -> Iterator[ReplayTick]:
        """Every tick of the trace, replayed in order."""
        root = self._start(self.reader.header.get("resume"), 1)
        for line, record in self.reader.records(self.mission.grid.shape):
            if record["type"] == "resume":
                root = self._start(record["state"], line)
                bb.put(bb.NOW_S, float(record["t"]))
                continue
            if record["type"] == "end":
                self.end = record
            if record["type"] != "tick":
                continue
            self.frames.write(SensorFrame.from_json(record))
            root.tick_once()
            yield ReplayTick(record, line, str(bb.get(bb.MOTION)), root)


def check(path: str | Path, mission_path: str | Path | None = None) -> tuple[bool, str]:
    """Replay every tick: (True, a summary) when every rebuilt command equals the recorded one, else
    (False, the first tick that differs)."""
    count = 0
    for count, tick in enumerate(Replayer(path, mission_path).ticks(), 1):  # noqa: B007 - the count is used after
        if not tick.matches:
            r = tick.record
            return False, (
                f"{path}:{tick.line}: tick {r['i']} at {r['t']:.2f} s differs: the tree rebuilt "
                f"{tick.rebuilt!r}, the run sent {r['cmd']!r}"
            )
    return True, f"{path}: all {count} ticks replay to the recorded commands"


def replay(path: str, tick: int | None = None, time_s: float | None = None, mission_path: str | None = None) -> str:
    """The tree with statuses, the sensors and the map at tick ``tick`` (or time ``time_s``) of a trace."""
    replayer = Replayer(path, mission_path)
    shown: ReplayTick | None = None
    driven: list[tuple[int, int]] = []
    count = 0
    for count, step in enumerate(replayer.ticks(), 1):  # noqa: B007 - the count is used after
        cell = (step.record["cell"][0], step.record["cell"][1])
        if not driven or driven[-1] != cell:  # one entry per cell entered: memory grows with the path, not the ticks
            driven.append(cell)
        shown = step
        if (tick is not None and count == tick) or (time_s is not None and step.record["t"] >= time_s):
            break
    if shown is None:
        raise TraceError(f"{path}: error: the trace has no ticks")
    if tick is not None and count != tick:
        raise TraceError(f"{path}: error: tick {tick} is outside 1..{count}")
    record = shown.record
    check_text = "matches" if shown.matches else f"DIFFERS from the recorded {record['cmd']!r}"
    heading = "-" if record["heading"] is None else f"{record['heading']:.1f}°"
    range_cm = "no echo" if record["range"] is None else f"{record['range']:.1f} cm"
    lines = [
        f"tick {record['i']} at {record['t']:.2f} s: cell {tuple(record['cell'])}, command {shown.rebuilt} "
        f"({check_text})",
        f"sensors: heading {heading}, range {range_cm}, ticks {tuple(record['ticks'])}"
        + (f", failing {', '.join(record['failing'])}" if record.get("failing") else ""),
        f"visited: {', '.join(bb.get(bb.VISITED)) or '-'}; remaining: {', '.join(bb.get(bb.REMAINING)) or '-'}",
        "",
        py_trees.display.unicode_tree(shown.root, show_status=True),
        text_map(replayer.mission, driven=driven, robot=(record["cell"][0], record["cell"][1])),
    ]
    return "\n".join(lines)

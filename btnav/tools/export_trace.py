"""``btnav export-trace``: a run's trace as one MCAP file (JSON messages, JSON Schema schemas) for Foxglove.

Channels, all in the frame ``map`` of :mod:`btnav.formats.rosmap` (x along the columns, y up the map
towards row 0, the grid's bottom-left corner at the origin, metres):

- ``/map`` (``foxglove.Grid``): the mission grid once, one RGBA cell per btnav cell plus a ``blocked`` byte;
- ``/robot/pose`` and, on simulated traces, ``/robot/true_pose`` (``foxglove.PoseInFrame``): one message per
  tick, the believed and the true pose;
- ``/btnav/tick`` (``btnav.Tick``): one message per tick: sensors, command, running behaviour, feedback;
- ``/btnav/tree`` (``btnav.Tree``): the tree with every node's status whenever the running branch changes,
  rebuilt by replaying the trace through the tree as ``btnav replay`` does (subtrees that are INVALID are
  shown as their root only, with the count of nodes under it);
- ``/btnav/events`` (``foxglove.Log``): waits, replans, visits, a sensor starting or stopping to fail, a
  resume, and each part's end report (its status and reason, the whole report as JSON).

Log times are the trace's ``t`` (mission time) in nanoseconds. They never go back: where a resumed run
restarts from a checkpoint older than the last tick recorded (a run killed between checkpoints), its part
is shifted to start at that last tick; each message also keeps the trace's own ``t``. A damaged trace is
refused, line and all, as ``btnav replay`` refuses it, and no MCAP file is left behind.
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import py_trees

from btnav import __version__
from btnav.errors import UsageError
from btnav.formats.atomic import replacing
from btnav.formats.mission import Mission
from btnav.formats.rosmap import cell_centre_m, yaw_rad
from btnav.formats.trace import FORMAT, TraceReader
from btnav.motion import ACTIONS, parse_motion
from btnav.tools.replay import Replayer

__all__ = ["CHANNELS", "SCHEMAS", "export_trace"]

FRAME = "map"
FREE_RGBA, BLOCKED_RGBA = (235, 235, 235, 255), (40, 40, 40, 255)


# --- schemas ------------------------------------------------------------------------------------------

_TIME = {
    "type": "object",
    "title": "time",
    "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999},
    },
}
_VECTOR3 = {"title": "foxglove.Vector3", "type": "object", "properties": {k: {"type": "number"} for k in "xyz"}}
_QUATERNION = {"title": "foxglove.Quaternion", "type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}}
_POSE = {"title": "foxglove.Pose", "type": "object", "properties": {"position": _VECTOR3, "orientation": _QUATERNION}}
_NUMERIC_TYPES = ["UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"]
_LOG_LEVELS = ["UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"]
_STATUSES = [s.value for s in py_trees.common.Status]
_NULLABLE_NUMBER = {"type": ["number", "null"]}
_TRIPLE = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}

#: The schema of each channel's messages: Foxglove's own for the ones it draws, btnav's for the rest.
SCHEMAS: dict[str, dict[str, Any]] = {
    "foxglove.Grid": {
        "title": "foxglove.Grid",
        "description": "A 2D grid of data (Foxglove schema)",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "frame_id": {"type": "string"},
            "pose": _POSE,
            "column_count": {"type": "integer", "minimum": 0},
            "cell_size": {
                "title": "foxglove.Vector2",
                "type": "object",
                "properties": {k: {"type": "number"} for k in "xy"},
            },
            "row_stride": {"type": "integer", "minimum": 0},
            "cell_stride": {"type": "integer", "minimum": 0},
            "fields": {
                "type": "array",
                "items": {
                    "title": "foxglove.PackedElementField",
                    "type": "object",
                    "properties": {
                        "name": {"type": "string"},
                        "offset": {"type": "integer", "minimum": 0},
                        "type": {
                            "title": "foxglove.NumericType",
                            "oneOf": [{"title": t, "const": i} for i, t in enumerate(_NUMERIC_TYPES)],
                        },
                    },
                },
            },
            "data": {"type": "string", "contentEncoding": "base64"},
        },
    },
    "foxglove.PoseInFrame": {
        "title": "foxglove.PoseInFrame",
        "description": "A timestamped pose in a frame (Foxglove schema)",
        "type": "object",
        "properties": {"timestamp": _TIME, "frame_id": {"type": "string"}, "pose": _POSE},
    },
    "foxglove.Log": {
        "title": "foxglove.Log",
        "description": "A log message (Foxglove schema)",
        "type": "object",
        "properties": {
            "timestamp": _TIME,
            "level": {
                "title": "foxglove.LogLevel",
                "oneOf": [{"title": t, "const": i} for i, t in enumerate(_LOG_LEVELS)],
            },
            "message": {"type": "string"},
            "name": {"type": "string"},
            "file": {"type": "string"},
            "line": {"type": "integer", "minimum": 0},
        },
    },
    "btnav.Tick": {
        "title": "btnav.Tick",
        "description": "One tick of a btnav run: what the tree saw, what it commanded, what was running",
        "type": "object",
        "required": ["timestamp", "i", "t", "sensors", "cell", "command", "running", "feedback"],
        "additionalProperties": False,
        "properties": {
            "timestamp": _TIME,
            "i": {"type": "integer", "minimum": 1, "description": "the tick's number over the whole trace"},
            "t": {"type": "number", "minimum": 0, "description": "mission time as the trace has it (s)"},
            "sensors": {
                "type": "object",
                "required": ["heading_deg", "range_cm", "ticks", "failing"],
                "additionalProperties": False,
                "properties": {
                    "heading_deg": {**_NULLABLE_NUMBER, "description": "compass, null when unreadable"},
                    "range_cm": {**_NULLABLE_NUMBER, "description": "ultrasonic, null for no echo"},
                    "ticks": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2},
                    "failing": {"type": "array", "items": {"enum": ["compass", "range", "encoders"]}},
                },
            },
            "cell": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2},
            "pose": {"anyOf": [_TRIPLE, {"type": "null"}], "description": "believed [row, col, theta_deg]"},
            "pose_sd_cm": _NULLABLE_NUMBER,
            "true_pose": {"anyOf": [_TRIPLE, {"type": "null"}], "description": "simulator's [row, col, theta_deg]"},
            "command": {
                "type": "object",
                "required": ["action", "pwm", "text"],
                "additionalProperties": False,
                "properties": {
                    "action": {"enum": list(ACTIONS)},
                    "pwm": {"type": "number", "minimum": 0, "maximum": 1},
                    "curve": {"type": "number", "minimum": -1, "maximum": 1, "description": "steering while forward"},
                    "text": {"type": "string"},
                },
            },
            "running": {"type": ["string", "null"], "description": "the behaviour the tick ended in (the tip)"},
            "feedback": {"type": "string", "description": "its feedback message"},
        },
    },
    "btnav.Tree": {
        "title": "btnav.Tree",
        "description": "The behaviour tree with statuses, when the running branch changed",
        "type": "object",
        "required": ["timestamp", "i", "t", "branch", "tree"],
        "additionalProperties": False,
        "properties": {
            "timestamp": _TIME,
            "i": {"type": "integer", "minimum": 1},
            "t": {"type": "number", "minimum": 0},
            "branch": {"type": "array", "items": {"type": "string"}, "description": "root to tip"},
            "tree": {"$ref": "#/$defs/node"},
        },
        "$defs": {
            "node": {
                "type": "object",
                "required": ["name", "kind", "status", "feedback", "children"],
                "additionalProperties": False,
                "properties": {
                    "name": {"type": "string"},
                    "kind": {"type": "string", "description": "the behaviour's class"},
                    "status": {"enum": _STATUSES},
                    "feedback": {"type": "string"},
                    "children": {"type": "array", "items": {"$ref": "#/$defs/node"}},
                    "hidden": {"type": "integer", "minimum": 1, "description": "nodes under an INVALID one, not shown"},
                },
            }
        },
    },
}

#: Each channel and the name of its schema.
CHANNELS: dict[str, str] = {
    "/map": "foxglove.Grid",
    "/robot/pose": "foxglove.PoseInFrame",
    "/robot/true_pose": "foxglove.PoseInFrame",
    "/btnav/tick": "btnav.Tick",
    "/btnav/tree": "btnav.Tree",
    "/btnav/events": "foxglove.Log",
}

_EVENT_LEVELS = {"visited": "INFO", "wait": "INFO", "replan": "WARNING", "unreachable": "WARNING"}
_END_LEVELS = {"success": "INFO", "interrupted": "WARNING"}


# --- messages -----------------------------------------------------------------------------------------


def _stamp(ns: int) -> dict[str, int]:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def grid_message(mission: Mission, ns: int) -> dict[str, Any]:
    """The mission grid as a foxglove.Grid: bottom row first (y grows up the map), RGBA + blocked per cell."""
    size = mission.cell_size_cm / 100
    blocked = mission.grid.blocked[::-1]
    cells = np.where(blocked[..., None], BLOCKED_RGBA, FREE_RGBA).astype(np.uint8)
    data = np.concatenate([cells, blocked[..., None].astype(np.uint8)], axis=2)
    fields = [(name, i, "UINT8") for i, name in enumerate(("red", "green", "blue", "alpha", "blocked"))]
    return {
        "timestamp": _stamp(ns),
        "frame_id": FRAME,
        "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "column_count": mission.grid.cols,
        "cell_size": {"x": size, "y": size},
        "row_stride": 5 * mission.grid.cols,
        "cell_stride": 5,
        "fields": [{"name": n, "offset": o, "type": _NUMERIC_TYPES.index(t)} for n, o, t in fields],
        "data": base64.b64encode(data.tobytes()).decode("ascii"),
    }


def pose_message(mission: Mission, pose: list[float], ns: int) -> dict[str, Any]:
    """A [row, col, theta_deg] pose in cell units as a foxglove.PoseInFrame in the map frame."""
    x, y = cell_centre_m(mission.grid.rows, mission.cell_size_cm, pose[0], pose[1])
    half = yaw_rad(pose[2]) / 2
    return {
        "timestamp": _stamp(ns),
        "frame_id": FRAME,
        "pose": {
            "position": {"x": x, "y": y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)},
        },
    }


def tick_message(record: dict[str, Any], ns: int) -> dict[str, Any]:
    """A trace tick record as a btnav.Tick."""
    motion = parse_motion(record["cmd"])
    return {
        "timestamp": _stamp(ns),
        "i": record["i"],
        "t": record["t"],
        "sensors": {
            "heading_deg": record["heading"],
            "range_cm": record["range"],
            "ticks": list(record["ticks"]),
            "failing": list(record.get("failing", [])),
        },
        "cell": list(record["cell"]),
        "pose": record.get("pose"),
        "pose_sd_cm": record.get("pose_sd_cm"),
        "true_pose": record.get("true_pose"),
        "command": {"action": motion.action, "pwm": motion.pwm, "curve": motion.curve, "text": record["cmd"]},
        "running": record.get("tip"),
        "feedback": record["msg"],
    }


def tree_node(node: py_trees.behaviour.Behaviour) -> dict[str, Any]:
    """A behaviour and, unless it is INVALID, its children, with statuses and feedback."""
    out: dict[str, Any] = {
        "name": node.name,
        "kind": type(node).__name__,
        "status": node.status.value,
        "feedback": node.feedback_message,
        "children": [],
    }
    if node.status == py_trees.common.Status.INVALID:
        hidden = sum(1 for _ in node.iterate()) - 1
        if hidden:
            out["hidden"] = hidden
    else:
        out["children"] = [tree_node(child) for child in node.children]
    return out


def branch_of(root: py_trees.behaviour.Behaviour) -> list[str]:
    """The names from the root down to the tip (the deepest running behaviour, or where the tick ended)."""
    tip = root.tip()
    names = []
    while tip is not None:
        names.append(tip.name)
        tip = tip.parent
    return names[::-1]


def log_message(level: str, message: str, ns: int, line: int, trace: str) -> dict[str, Any]:
    return {
        "timestamp": _stamp(ns),
        "level": _LOG_LEVELS.index(level),
        "message": message,
        "name": "btnav",
        "file": trace,
        "line": line,
    }


# --- the file -----------------------------------------------------------------------------------------


class _Clock:
    """Trace times as log times in ns, shifted where a resumed part would go back (see the module doc)."""

    def __init__(self) -> None:
        self.offset = 0
        self.last = 0

    def at(self, t: float, restart: bool = False) -> int:
        ns = round(t * 1e9) + self.offset
        if restart and ns < self.last:
            self.offset += self.last - ns
            ns = self.last
        self.last = max(self.last, ns)
        return self.last


def export_trace(trace: str | Path, output: str | Path, mission_path: str | Path | None = None) -> dict[str, int]:
    """Write ``trace`` as the MCAP file ``output``; returns the messages written per channel."""
    try:
        from mcap.writer import Writer
    except ImportError:
        raise UsageError("export-trace needs the mcap library: pip install 'btnav[mcap]'") from None
    replayer = Replayer(trace, mission_path)
    others = TraceReader(trace).records()
    header = replayer.reader.header
    label = replayer.reader.label
    counts = dict.fromkeys(CHANNELS, 0)
    with replacing(output, durable=False, shared=True) as tmp, open(tmp, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="", library=f"btnav {__version__}")
        schema_ids = {
            name: writer.register_schema(name=name, encoding="jsonschema", data=json.dumps(schema).encode())
            for name, schema in SCHEMAS.items()
        }
        channel_ids = {
            topic: writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_ids[name])
            for topic, name in CHANNELS.items()
        }

        def put(topic: str, message: dict[str, Any], ns: int) -> None:
            writer.add_message(
                channel_ids[topic],
                log_time=ns,
                publish_time=ns,
                data=json.dumps(message, separators=(",", ":")).encode(),
                sequence=counts[topic],
            )
            counts[topic] += 1

        clock = _Clock()
        branch: list[str] | None = None
        failing: set[str] = set()
        pending = _Pending(others)
        for tick in replayer.ticks():
            for line, record in pending.before(tick.line):
                _other(put, record, line, clock, label)
            record = tick.record
            ns = clock.at(record["t"])
            if not counts["/map"]:
                put("/map", grid_message(replayer.mission, ns), ns)
            pose = record.get("pose") or [*record["cell"], 0.0]
            put("/robot/pose", pose_message(replayer.mission, pose, ns), ns)
            if record.get("true_pose") is not None:
                put("/robot/true_pose", pose_message(replayer.mission, record["true_pose"], ns), ns)
            put("/btnav/tick", tick_message(record, ns), ns)
            if set(record.get("failing", [])) != failing:
                failing = set(record.get("failing", []))
                text = f"sensor fault: {', '.join(sorted(failing))} failing" if failing else "sensors answer again"
                put("/btnav/events", log_message("WARNING" if failing else "INFO", text, ns, tick.line, label), ns)
            now = branch_of(tick.root)
            if now != branch:
                branch = now
                tree = {"timestamp": _stamp(ns), "i": record["i"], "t": record["t"], "branch": now}
                put("/btnav/tree", {**tree, "tree": tree_node(tick.root)}, ns)
        for line, record in pending.before(None):
            _other(put, record, line, clock, label)
        if not counts["/map"]:  # a trace without ticks still shows its map
            put("/map", grid_message(replayer.mission, clock.last), clock.last)
        writer.add_metadata(
            "btnav",
            {
                "mission": str(header.get("mission_name", replayer.mission.name)),
                "mission_file": str(header.get("mission", "")),
                "digest": str(header.get("digest", "")),
                "btnav_version": __version__,
                "recorded_by": str(header.get("version", "")),
                "trace": label,
                "trace_format": FORMAT,
                "driver": str(header.get("driver", "")),
                "scenario": str(header.get("scenario") or ""),
                "seed": str(header.get("seed", "")),
                "hz": str(header.get("hz", "")),
            },
        )
        writer.finish()
    return counts


class _Pending:
    """The trace's records other than ticks, handed out up to a line number."""

    def __init__(self, records: Iterator[tuple[int, dict[str, Any]]]) -> None:
        self.records = records
        self.next: tuple[int, dict[str, Any]] | None = next(records, None)

    def before(self, line: int | None) -> Iterator[tuple[int, dict[str, Any]]]:
        while self.next is not None and (line is None or self.next[0] < line):
            found = self.next
            self.next = next(self.records, None)
            if found[1]["type"] != "tick":
                yield found


def _other(put: Any, record: dict[str, Any], line: int, clock: _Clock, trace: str) -> None:
    """An event, resume or end record as a foxglove.Log on /btnav/events."""
    kind = record["type"]
    if kind == "event":
        ns = clock.at(record["t"])
        level = "ERROR" if "fault" in record["kind"] else _EVENT_LEVELS.get(record["kind"], "INFO")
        put("/btnav/events", log_message(level, f"{record['kind']}: {record.get('detail', '')}", ns, line, trace), ns)
    elif kind == "resume":
        ns = clock.at(record["t"], restart=True)
        put("/btnav/events", log_message("INFO", f"resumed at {record['t']:.2f} s", ns, line, trace), ns)
    elif kind == "end":
        report = record["report"]
        status = str(report.get("status", "?"))
        text = f"end: {status}: {report.get('reason', '')} ({json.dumps(report, separators=(',', ':'))})"
        ns = clock.last
        put("/btnav/events", log_message(_END_LEVELS.get(status, "ERROR"), text, ns, line, trace), ns)

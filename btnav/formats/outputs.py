"""What a command's ``-o FILE`` may replace: never one of its own inputs, never a device or a FIFO, and
never an existing file of another kind than the one it writes (a mission, a trace, a checkpoint), told by
the file's first bytes. ``btnav export-trace t.jsonl -o m.yaml`` must not turn the mission into MCAP.

:func:`~btnav.formats.trace.check_trace_target` applies it to ``--trace`` too.
"""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Collection, Mapping
from pathlib import Path

from btnav.errors import UsageError
from btnav.formats.files import describe_kind, same_file
from btnav.formats.state import is_btnav_state
from btnav.formats.trace import is_btnav_trace

__all__ = [
    "CHECKPOINT",
    "DOT",
    "GRID",
    "MCAP",
    "PGM",
    "PNG",
    "ROS_MAP",
    "TEXT",
    "TRACE",
    "XML",
    "check_output",
    "kind_of_file",
]

MCAP, PNG, PGM, XML, DOT = "an MCAP file", "a PNG image", "a PGM image", "an XML file", "a Graphviz DOT file"
GRID, ROS_MAP, TEXT = "a grid text file", "a ROS map YAML", "text"
TRACE, CHECKPOINT = "a btnav trace", "a btnav checkpoint"
MISSION, SCENARIO, BINARY = "a btnav mission", "a btnav scenario", "a binary file"

_HEAD_BYTES = 8192
_GRID_CHARS = frozenset(".#01 \t\r\n")
_TOP_KEY = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)[ \t]*:", re.M)
_MISSION_KEYS = {"keypoints", "bearings", "start"}
_SCENARIO_KEYS = {"world", "robot", "obstacles", "faults"}


def kind_of_file(path: str | Path) -> str:
    """What an existing regular file holds, from its first bytes: one of the module's kind names
    (``an MCAP file``, ``a btnav mission``, ``text``, ...), or ``empty``."""
    with open(path, "rb") as f:
        head = f.read(_HEAD_BYTES)
    if not head:
        return "empty"
    if head.startswith(b"\x89MCAP"):
        return MCAP
    if head.startswith(b"\x89PNG\r\n\x1a\n"):
        return PNG
    if re.match(rb"P[25]\s", head):
        return PGM
    if b"\x00" in head:
        return BINARY
    text = head.decode("utf-8", errors="replace").lstrip("\ufeff \t\r\n")
    if text.startswith("{"):
        return TRACE if is_btnav_trace(path) else CHECKPOINT if is_btnav_state(path) else TEXT
    if text.startswith("<"):
        return XML
    if re.match(r"(strict\s+)?(di)?graph\b", text):
        return DOT
    if set(text) <= _GRID_CHARS:
        return GRID
    keys = set(_TOP_KEY.findall(text))
    if keys & _MISSION_KEYS:
        return MISSION
    if {"image", "resolution"} <= keys:
        return ROS_MAP
    if keys and keys <= _SCENARIO_KEYS:
        return SCENARIO
    return TEXT


def check_output(
    path: str | Path,
    kinds: Collection[str],
    *,
    inputs: Mapping[str, str | Path | None] | None = None,
    option: str = "-o",
    what: str = "output",
) -> str:
    """Refuse ``-o path`` (one :class:`UsageError` line, ``option`` naming it) when it is one of ``inputs``
    (a role such as 'mission' to its path), sits in a folder that does not exist, is not a regular file,
    or holds something other than one of ``kinds``; returns what it holds (``new``, ``empty`` or the kind)."""
    label = f"{option} {path}"
    for role, other in (inputs or {}).items():
        if other is not None and same_file(path, other):
            raise UsageError(f"{label} is the {role} file; give the {what} its own file")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        folder = Path(path).parent
        if not folder.is_dir():
            raise UsageError(f"{label}: the folder {folder} does not exist") from None
        return "new"
    except OSError as exc:
        raise UsageError(f"{label}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise UsageError(f"{label} is {describe_kind(st.st_mode)}; give the path of a file")
    try:
        kind = kind_of_file(path)
    except OSError as exc:
        raise UsageError(f"{label}: cannot be read to check what it holds: {exc.strerror or exc}") from None
    if kind != "empty" and kind not in kinds:
        wanted = " or ".join(sorted(kinds))
        raise UsageError(f"{label} holds {kind}, not {wanted}; btnav never replaces it: give another file")
    return kind

"""Checkpoints (format ``btnav-state-2``): a mission's progress saved atomically, so that ``btnav run
--resume`` never visits a key point twice.

The file is small JSON, written to a temporary file beside it, fsynced and renamed over it, so a power
cut or ``kill -9`` leaves either the old checkpoint or the new one, never half of one. It carries the
mission's digest (a checkpoint of another mission, or of a mission file changed since, is refused) and
the outcome: ``null`` while the run goes on or after it was interrupted, ``success`` or ``failure`` once
it ended. Every field is checked on load, so a tampered file is refused in one line, not obeyed.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, TypeGuard

from btnav.errors import StateError
from btnav.formats.atomic import replacing
from btnav.formats.files import read_bounded
from btnav.formats.mission import Mission
from btnav.planning.grid import CLOCKWISE, Cell

__all__ = [
    "FORMAT",
    "MAX_STATE_BYTES",
    "OUTCOMES",
    "MissionState",
    "default_state_path",
    "is_btnav_state",
    "load_state",
    "parse_state",
    "safe_name",
    "save_state",
    "state_home",
]

FORMAT = "btnav-state-2"
#: A checkpoint is a few hundred bytes; the limit leaves room for many blocked cells.
MAX_STATE_BYTES = 1 << 20
OUTCOMES = ("success", "failure")
#: The counters a resumed run's report adds its own to.
TOTALS = ("ticks", "cells_travelled", "replans", "obstacle_waits", "sensor_faults", "collisions")
#: No mission lasts longer than this; a larger elapsed time is a damaged file.
MAX_ELAPSED_S = 1e7
#: No counter of a report reaches this (a tick a millisecond for MAX_ELAPSED_S is 1e10).
MAX_COUNT = 10**12


@dataclass
class MissionState:
    """What a resumed run needs: where the robot is, what is left to do, and how it went so far."""

    mission_digest: str
    mission_name: str
    visited: list[str]
    remaining: list[str]
    cell: Cell
    facing: str
    elapsed_s: float
    blocked: dict[Cell, float] = field(default_factory=dict)
    outcome: str | None = None
    totals: dict[str, int] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["cell"] = list(self.cell)
        data["blocked"] = [[r, c, until] for (r, c), until in self.blocked.items()]
        return {"format": FORMAT, **data}


def default_state_path(mission: Mission, trace: str | Path | None) -> Path:
    """Beside the trace when there is one, else in ``$XDG_STATE_HOME/btnav`` (``~/.local/state/btnav``),
    named by the mission's digest and its name cut down to letters, digits, ``-`` and ``_``: the
    mission file chooses nothing of the folder."""
    if trace:
        return Path(f"{trace}.state.json")
    return state_home() / f"{safe_name(mission.name)}-{mission.digest[:12]}.state.json"


def state_home() -> Path:
    """The folder of default checkpoints: ``$XDG_STATE_HOME/btnav``, else ``~/.local/state/btnav``."""
    return Path(os.environ.get("XDG_STATE_HOME") or Path.home() / ".local" / "state") / "btnav"


def safe_name(name: str) -> str:
    """``name`` cut down to letters, digits, ``-`` and ``_`` (at most 40), for a file name."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_")[:40] or "mission"


def save_state(path: str | Path, state: MissionState, durable: bool = True) -> None:
    """Write ``state`` to ``path`` atomically (temporary file, rename); ``durable`` also fsyncs it.

    A symlink at ``path`` keeps its link: the file it points to is replaced."""
    target = Path(os.path.realpath(path))
    with replacing(target, durable) as tmp:
        tmp.write_text(json.dumps(state.to_json(), allow_nan=False), encoding="utf-8")


def _read(path: str | Path) -> Any:
    label = str(path)
    data = read_bounded(path, "btnav state file", MAX_STATE_BYTES, lambda m: StateError(f"{label}: {m}"))
    try:
        return json.loads(data.decode("utf-8"), parse_int=_parse_int, parse_constant=_no_constant)
    except UnicodeDecodeError:
        raise StateError(f"{label}: not a readable btnav state file (not UTF-8 text)") from None
    except json.JSONDecodeError as exc:
        raise StateError(
            f"{label}: not a readable btnav state file (damaged JSON: {exc.msg} at line {exc.lineno}, "
            f"column {exc.colno})"
        ) from None
    except (ValueError, RecursionError) as exc:
        problem = "nested too deeply" if isinstance(exc, RecursionError) else str(exc)
        raise StateError(f"{label}: not a readable btnav state file (damaged JSON: {problem})") from None


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > 18:
        raise ValueError(f"a number of {len(text.lstrip('-'))} digits")
    return int(text)


def _no_constant(text: str) -> Any:
    raise ValueError(f"{text} is not a number a checkpoint holds")


def is_btnav_state(path: str | Path) -> bool:
    """True when ``path`` is a regular file holding a btnav checkpoint (of any mission)."""
    try:
        data = _read(path)
    except StateError:
        return False
    return isinstance(data, dict) and str(data.get("format", "")).startswith("btnav-state-")


def load_state(path: str | Path, mission: Mission) -> MissionState:
    """The saved progress of ``mission`` at ``path``; StateError (one line) when it cannot be used."""
    label = str(path)
    if not Path(path).exists():
        raise StateError(f"{label}: no saved progress to resume; run without --resume to start")
    return parse_state(_read(path), mission, label)


def parse_state(data: Any, mission: Mission, label: str) -> MissionState:
    """A checkpoint record (from a state file or a trace) checked field by field against ``mission``."""

    def bad(message: str) -> StateError:
        return StateError(f"{label}: {message}")

    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else None
        if isinstance(found, str) and found.startswith("btnav-state-"):
            raise bad(f"a checkpoint of format {found}; this btnav reads {FORMAT}; run without --resume")
        raise bad("not a btnav state file")
    unknown = [key for key in data if key not in _FIELDS]
    if unknown:
        raise bad(f"unknown field {_shown(unknown[0])}; a checkpoint holds {', '.join(_FIELDS)}")
    if data.get("mission_digest") != mission.digest:
        name = data.get("mission_name")
        shown = f"mission {name!r}" if isinstance(name, str) and name.isprintable() and len(name) < 80 else "a mission"
        raise bad(
            f"saved for {shown} from a different mission file (or {mission.path} changed since); refusing to resume"
        )
    if not isinstance(data.get("mission_name"), str):
        raise bad(f"mission_name is {_shown(data.get('mission_name'))}; expected the mission's name")
    known = list(mission.keypoints)
    visited = _names(data, "visited", known, bad)
    remaining = _names(data, "remaining", known, bad)
    _check_tour(visited, remaining, mission, bad)
    cell = _cell(data.get("cell"), "cell", bad)
    if not mission.grid.in_bounds(cell):
        raise bad(f"cell {list(cell)} is off this mission's {mission.grid.rows} x {mission.grid.cols} map")
    if not mission.grid.is_free(cell):
        raise bad(
            f"cell {list(cell)} is not a free cell of this mission's {mission.grid.rows} x {mission.grid.cols} map"
        )
    facing = data.get("facing")
    if facing not in CLOCKWISE:
        raise bad(f"facing is {_shown(facing)}; expected one of {', '.join(CLOCKWISE)}")
    elapsed = data.get("elapsed_s")
    if not _is_number(elapsed) or not 0 <= elapsed <= MAX_ELAPSED_S:
        raise bad(f"elapsed_s is {_shown(elapsed)}; expected seconds from 0 to {MAX_ELAPSED_S:g}")
    blocked = _blocked(data.get("blocked"), mission, bad)
    outcome = data.get("outcome")
    if outcome is not None and outcome not in OUTCOMES:
        raise bad(f"outcome is {_shown(outcome)}; expected null, success or failure")
    totals = _totals(data.get("totals", {}), bad)
    if outcome is None and not remaining:
        raise bad("nothing remains to visit, yet the run did not end; the file is damaged")
    if outcome == "success" and (remaining or cell != mission.start_cell):
        why = "key points remain" if remaining else f"the robot is not home at {list(mission.start_cell)}"
        raise bad(f"outcome is success, yet {why}; the file is damaged")
    return MissionState(
        mission_digest=mission.digest,
        mission_name=mission.name,
        visited=visited,
        remaining=remaining,
        cell=cell,
        facing=str(facing),
        elapsed_s=float(elapsed),
        blocked=blocked,
        outcome=outcome,
        totals=totals,
    )


def _shown(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _is_number(value: Any) -> TypeGuard[float]:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_whole(value: Any) -> TypeGuard[int]:
    return isinstance(value, int) and not isinstance(value, bool)


def _names(data: dict[str, Any], key: str, known: list[str], bad: Any) -> list[str]:
    value = data.get(key)
    if not isinstance(value, list) or not all(isinstance(n, str) for n in value):
        raise bad(f"{key} is {_shown(value)}; expected a list of key point names")
    unknown = [n for n in value if n not in known]
    if unknown:
        raise bad(f"{key} names {_shown(unknown[0])}, which is not a key point of this mission")
    if len(set(value)) != len(value):
        raise bad(f"{key} names a key point twice")
    return list(value)


def _check_tour(visited: list[str], remaining: list[str], mission: Mission, bad: Any) -> None:
    """Visited and remaining are disjoint, together every key point, and home is last."""
    home = mission.start
    both = set(visited) & set(remaining)
    if both:
        raise bad(f"{sorted(both)[0]!r} is both visited and remaining")
    missing = [n for n in mission.keypoints if n not in visited and n not in remaining]
    if missing:
        raise bad(f"{missing[0]!r} is neither visited nor remaining; every key point is one or the other")
    if remaining and remaining[-1] != home:
        raise bad(f"remaining must end with the start {home!r}, where the tour closes")
    if home in visited and (remaining or visited[-1] != home):
        raise bad(f"the start {home!r} is visited before the tour is done")


def _cell(value: Any, key: str, bad: Any) -> Cell:
    if not (isinstance(value, list) and len(value) == 2 and all(_is_whole(v) for v in value)):
        raise bad(f"{key} is {_shown(value)}; expected [row, col], two whole numbers")
    return (value[0], value[1])


def _blocked(value: Any, mission: Mission, bad: Any) -> dict[Cell, float]:
    if not isinstance(value, list):
        raise bad(f"blocked is {_shown(value)}; expected a list of [row, col, until_s]")
    out: dict[Cell, float] = {}
    for item in value:
        if not (isinstance(item, list) and len(item) == 3 and _is_number(item[2]) and item[2] >= 0):
            raise bad(f"blocked holds {_shown(item)}; expected [row, col, until_s], until_s a time >= 0")
        cell = _cell(item[:2], "a blocked cell", bad)
        if not mission.grid.in_bounds(cell):
            raise bad(f"blocked cell {list(cell)} is off this mission's map")
        out[cell] = float(item[2])
    return out


def _totals(value: Any, bad: Any) -> dict[str, int]:
    if not isinstance(value, dict) or not all(
        k in TOTALS and _is_whole(v) and 0 <= v <= MAX_COUNT for k, v in value.items()
    ):
        raise bad(f"totals is {_shown(value)}; expected counts of {', '.join(TOTALS)}")
    return dict(value)


#: The fields of a checkpoint record; any other means a damaged (or foreign) file.
_FIELDS = ("format", *(f.name for f in fields(MissionState)))

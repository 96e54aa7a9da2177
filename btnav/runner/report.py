"""What a run did: :class:`RunResult` (``btnav run --json``), its text form, and why a tree failed."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from btnav.formats.mission import Mission

__all__ = ["RunResult", "failure_reason", "plural", "report_text"]

EXIT_OK, EXIT_FAILED = 0, 1


@dataclass
class RunResult:
    """What a run did. On a resumed run every count is the total over all its parts; ``this_run`` has
    this part's own ticks, time and cells. On the simulator ``truth`` is what really happened
    (:meth:`btnav.runner.truth.Truth.as_json`) and ``status`` is judged by it."""

    status: str = "failure"  # success, failure, or interrupted (a signal or a viewer's Stop)
    reason: str = ""
    visited: list[str] = field(default_factory=list)
    ticks: int = 0
    time_s: float = 0.0
    cells_travelled: int = 0
    replans: int = 0
    obstacle_waits: int = 0
    collisions: int = 0
    final_cell: list[int] = field(default_factory=list)
    sensor_faults: int = 0
    resumed_visits: int = 0
    this_run: dict[str, Any] | None = None
    truth: dict[str, Any] | None = None
    exit_code: int = EXIT_FAILED

    def as_json(self) -> dict[str, Any]:
        data = asdict(self)
        data["time_s"] = round(self.time_s, 3)
        return data


def plural(n: int, word: str) -> str:
    """``1 replan``, ``2 replans``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def report_text(mission: Mission, result: RunResult) -> str:
    """The human summary of a run."""
    metres = result.cells_travelled * mission.cell_size_cm / 100
    time = f"{result.time_s:.1f} s mission time, {plural(result.ticks, 'tick')}"
    if result.this_run is not None:
        part = result.this_run
        time += f" (this run {part['time_s']:.1f} s, {plural(part['ticks'], 'tick')}; resumed)"
    lines = [
        f"{mission.name}: {result.status}: {result.reason}",
        f"  visited   {' -> '.join(result.visited) or '(none)'} ({len(result.visited)} of {len(mission.keypoints)})",
        f"  time      {time}",
        f"  travelled {plural(result.cells_travelled, 'cell')} ({metres:.1f} m)",
        f"  events    {plural(result.obstacle_waits, 'obstacle wait')}, {plural(result.replans, 'replan')}, "
        f"{plural(result.sensor_faults, 'sensor fault')}, {plural(result.collisions, 'collision')}",
        f"  final     cell {tuple(result.final_cell)}",
    ]
    if result.truth is not None:
        t = result.truth
        missed = f" (missed {', '.join(t['missed'])})" if t["missed"] else ""
        lines.append(
            f"  truth     {len(t['visited'])} of {len(mission.keypoints)} key points truly visited{missed}, truly "
            f"ends in {tuple(t['final_cell'])}; error mean {t['mean_error_cm']:.0f} cm, max {t['max_error_cm']:.0f} "
            f"cm; {plural(t['wrong_cell_arrivals'], 'wrong-cell arrival')}"
        )
    return "\n".join(lines)


def failure_reason(root: py_trees.behaviour.Behaviour) -> str:
    """Why a tree failed: the feedback of the deepest failed node on the failing branch.

    In a selector every child failed and the last one decided; in a sequence only one failed.
    """
    node, reason = root, root.feedback_message
    while (below := next((ch for ch in reversed(node.children) if ch.status == Status.FAILURE), None)) is not None:
        node, reason = below, below.feedback_message or reason
    return reason or f"{root.name} failed"

"""The live progress line of ``btnav run`` on a terminal (quiet when piped), and ``--show-tree``.

``--show-tree`` prints one line on standard output each time the running leaf changes: the mission time,
the active branch from the root's running child down to that leaf, and the leaf's feedback. (The whole
tree at every change was 104,449 lines for the warehouse; ``btnav replay`` shows the whole tree at a tick.)
"""

from __future__ import annotations

from typing import TextIO

import py_trees
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.runner.loop import TickView
from btnav.trees.mission import MissionSequence

__all__ = ["Progress", "active_branch"]


def active_branch(root: py_trees.behaviour.Behaviour, now_s: float) -> str:
    """``  12.35 s  Visit c > Follow leg to c > ... > Align heading: feedback``: the running nodes from the
    running visit down (what is above it is always there), or the root's status once it stopped running."""
    branch = []
    node: py_trees.behaviour.Behaviour | None = root
    while node is not None and node.status == Status.RUNNING:
        branch.append(node)
        node = next((c for c in node.children if c.status == Status.RUNNING), None)
    below = next((k + 1 for k, n in enumerate(branch) if isinstance(n, MissionSequence)), 1)
    if len(branch) <= below:
        return f"{now_s:8.2f} s  {root.name}: {root.status.value.lower()}"
    tip = branch[-1]
    feedback = f": {tip.feedback_message}" if tip.feedback_message else ""
    return f"{now_s:8.2f} s  {' > '.join(n.name for n in branch[below:])}{feedback}"


class Progress:
    """Redraws one status line at most twice a second of mission time; prints the active branch when the
    running leaf changes (``tree_out``)."""

    def __init__(self, out: TextIO, *, live: bool, tree_out: TextIO | None) -> None:
        self.out = out
        self.live = live
        self.tree_out = tree_out
        self.last_drawn_s = -1.0
        self.last_tip: py_trees.behaviour.Behaviour | None = None

    @classmethod
    def for_terminal(cls, out: TextIO, *, tree_out: TextIO | None = None) -> Progress | None:
        live = out.isatty()
        return cls(out, live=live, tree_out=tree_out) if (live or tree_out is not None) else None

    def update(self, view: TickView) -> None:
        if self.tree_out is not None:
            tip = view.root.tip()
            if tip is not self.last_tip:
                self.last_tip = tip
                self._clear_line()
                self.tree_out.write(active_branch(view.root, view.now_s) + "\n")
                self.tree_out.flush()
        if self.live and view.now_s - self.last_drawn_s >= 0.5:
            self.last_drawn_s = view.now_s
            visited = len(bb.get(bb.VISITED))
            events = [e[1] for e in bb.get(bb.EVENTS)]
            self.out.write(
                f"\r  key points {visited}/{view.total_visits}  t {view.now_s:7.1f} s  "
                f"replans {events.count('replan')}  waits {events.count('wait')}  "
            )
            self.out.flush()

    def _clear_line(self) -> None:
        """Clear the progress line so the branch line does not land after it."""
        if self.live:
            self.out.write("\r\x1b[K")
            self.last_drawn_s = -1.0

    def finish(self) -> None:
        if self.live:
            self.out.write("\n")

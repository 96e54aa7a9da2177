"""The visits of a mission, in tour order: the one composite of btnav's own (``MissionSequence``)."""

from __future__ import annotations

import uuid
from collections.abc import Iterator, Sequence
from typing import Any

import py_trees
from py_trees.common import Access, Status

from btnav import blackboard as bb
from btnav.trees.controls import NoPorts

__all__ = ["MissionSequence"]


class MissionSequence(NoPorts, py_trees.composites.Sequence):
    """The visits in order; when a replan rewrites ``/mission/remaining`` the pending visits follow it.

    A memory Sequence whose tick costs O(1) however many visits it holds (py_trees' eternal-guard
    idiom would check every visit each tick). Its invariants, tested in
    ``tests/trees/test_mission_sequence.py``:

    - visits that succeeded stay first, in the order they were done, and are never ticked again;
    - the pending visits follow ``/mission/remaining`` whenever that list is replaced (behaviours always
      write a new list, so an identity check finds a change in O(1));
    - a running visit that is no longer first is stopped (INVALID) before the new first one runs;
    - ``current_child`` is the first pending visit.

    Reordering assigns ``children[:]`` and ``current_child`` directly: Composite's ``remove_child`` sets
    ``current_child`` to None, and a memory Sequence would then start again from its first child.
    Its children are the Visit subtrees; :meth:`bind` tells it which key point each visits.
    """

    def __init__(self, name: str = "Visits", children: Any = None, *, behaviour_class_name: str | None = None) -> None:
        super().__init__(name=name, memory=True, children=children, behaviour_class_name=behaviour_class_name)
        self.order: list[str] = []
        self._targets: dict[uuid.UUID, str] = {}
        self._followed: list[str] | None = None  # the /mission/remaining list last followed

    def bind(self, targets: Sequence[str]) -> None:
        """The key point each child visits, in the children's order; the tree builder calls it once."""
        self.order = list(targets)
        self._targets = {child.id: target for child, target in zip(self.children, targets)}
        self.board = self.attach_blackboard_client(name=self.name)
        self.board.register_key(bb.REMAINING.path, access=Access.WRITE)
        self.board.register_key(bb.VISITED.path, access=Access.READ)

    def target(self, visit: py_trees.behaviour.Behaviour) -> str:
        """The key point the child ``visit`` visits."""
        return self._targets[visit.id]

    def initialise(self) -> None:
        if not self.board.get(bb.REMAINING.path):
            self.board.set(bb.REMAINING.path, list(self.order))

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        if self.status == Status.RUNNING:
            self._reorder_pending_visits()
        yield from super().tick()
        if self.current_child is not None:
            self.feedback_message = self.current_child.name

    def _reorder_pending_visits(self) -> None:
        remaining: list[str] = self.board.get(bb.REMAINING.path)
        if remaining is self._followed:
            return
        self._followed = remaining
        done = [c for c in self.children if c.status == Status.SUCCESS]
        pending = [c for c in self.children if c.status != Status.SUCCESS]
        rank = {name: i for i, name in enumerate(remaining)}
        wanted = sorted(pending, key=lambda c: rank.get(self.target(c), len(rank)))
        if wanted == pending or not wanted:
            return
        if self.current_child is not wanted[0] and self.current_child is not None:
            self.current_child.stop(Status.INVALID)
        self.children[:] = done + wanted
        self.current_child = wanted[0]

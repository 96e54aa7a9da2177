"""What the view takes from one tick: references to the tree's statuses and the blackboard, made on the
loop's thread in tens of microseconds and turned into JSON elsewhere.

Behaviours replace the lists they write (never mutate them), so keeping references is enough; the few
mutable values (the blocked cells) are copied.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from btnav import blackboard as bb
from btnav.trees.mission import MissionSequence
from btnav.trees.render import node_kind

Behaviour = py_trees.behaviour.Behaviour
#: The localiser's keys (issue 13), read when they are there: the believed pose and its spread.
POSE, POSE_SD_CM = "/robot/pose", "/robot/pose_sd_cm"
Pose = tuple[float, float, float]


@dataclass(frozen=True)
class TreeShape:
    """A tree's fixed structure: every node numbered once (pre-order), its name, kind and children.

    Only one node reorders its children (the ``MissionSequence`` follows ``/mission/remaining``), so a
    capture records that node's order (:attr:`reordering`); every other node keeps the order it was built
    with.
    """

    nodes: tuple[Behaviour, ...]
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    children: tuple[tuple[int, ...], ...]
    number: dict[int, int]  # id(node) -> its number
    reordering: int = 0  # the number of the node whose children's order a capture records

    @classmethod
    def of(cls, root: Behaviour) -> TreeShape:
        nodes: list[Behaviour] = []
        todo = [root]
        while todo:  # pre-order: a node before its children, children in order
            node = todo.pop()
            nodes.append(node)
            todo.extend(reversed(node.children))
        number = {id(n): i for i, n in enumerate(nodes)}
        visits = next((n for n in nodes if isinstance(n, MissionSequence)), root)
        return cls(
            nodes=tuple(nodes),
            names=tuple(n.name for n in nodes),
            kinds=tuple(node_kind(n) for n in nodes),
            children=tuple(tuple(number[id(c)] for c in n.children) for n in nodes),
            number=number,
            reordering=number[id(visits)],
        )

    def order(self) -> tuple[int, ...]:
        """The visits (the reordering node's children), as numbers, in their current order."""
        number = self.number
        return tuple(number[id(c)] for c in self.nodes[self.reordering].children)

    def children_of(self, number: int, order: tuple[int, ...]) -> tuple[int, ...]:
        """Node ``number``'s children as numbers, the visits in the captured ``order``."""
        return order if number == self.reordering else self.children[number]


@dataclass(frozen=True)
class Capture:
    """One tick as the view shows it (statuses and feedback per node number of a :class:`TreeShape`)."""

    tick: int
    time_s: float
    statuses: tuple[Status, ...]
    feedback: tuple[str, ...]
    order: tuple[int, ...]
    heading_deg: float | None
    range_cm: float | None
    ticks: tuple[int, int]
    failing: Sequence[str]
    command: str
    cell: tuple[int, int]
    facing: str
    offset_cm: tuple[float, float]
    pose: Pose | None
    pose_sd_cm: float | None
    true_pose: Pose | None
    target_deg: float | None
    visited: Sequence[str]
    remaining: Sequence[str]
    leg: Sequence[tuple[int, int]]
    blocked: Sequence[tuple[tuple[int, int], float]]
    events: Sequence[tuple[float, str, str]]
    fault: str | None
    path_len: int = 0
    true_path_len: int = 0
    obstacles: Sequence[tuple[int, int]] = ()
    end: dict[str, Any] | None = field(default=None)


def target_bearing(shape: TreeShape, statuses: Sequence[Status]) -> float | None:
    """The bearing the running step turns (or turned) to: its aligner's target, None outside a step."""
    best = None
    for i, node in enumerate(shape.nodes):
        if statuses[i] != Status.RUNNING:
            continue
        for child in node.children:
            turner = getattr(child, "turner", None)
            if turner is not None and child.status != Status.INVALID:
                best = float(turner.target_deg)
    return best


def capture(
    shape: TreeShape,
    tick: int,
    time_s: float,
    true_pose: Pose | None,
    path_len: int = 0,
    true_path_len: int = 0,
    obstacles: Sequence[tuple[int, int]] = (),
) -> Capture:
    """The tree and the blackboard now (call it on the thread that ticks the tree, between ticks)."""
    store = py_trees.blackboard.Blackboard.storage  # read directly: a capture costs tens of µs, not hundreds

    def get(key: bb.Key[Any]) -> Any:
        return store[key.path]

    nodes = shape.nodes
    statuses = tuple(n.status for n in nodes)
    return Capture(
        tick=tick,
        time_s=time_s,
        statuses=statuses,
        feedback=tuple(n.feedback_message for n in nodes),
        order=shape.order(),
        heading_deg=get(bb.HEADING_DEG),
        range_cm=get(bb.RANGE_CM),
        ticks=get(bb.TICKS),
        failing=sorted(get(bb.FAILING)),
        command=str(get(bb.MOTION)),
        cell=get(bb.CELL),
        facing=get(bb.FACING),
        offset_cm=get(bb.OFFSET_CM),
        pose=store.get(POSE),
        pose_sd_cm=store.get(POSE_SD_CM),
        true_pose=true_pose,
        target_deg=target_bearing(shape, statuses),
        visited=get(bb.VISITED),
        remaining=get(bb.REMAINING),
        leg=get(bb.LEG),
        blocked=sorted(get(bb.BLOCKED).items()),
        events=get(bb.EVENTS),
        fault=get(bb.FAULT),
        path_len=path_len,
        true_path_len=true_path_len,
        obstacles=obstacles,
    )

"""The node types a tree may use, by BehaviorTree.CPP tag: BT.CPP's own controls and decorators (the ones
btnav gives a meaning), and btnav's behaviours; what py_trees' XML parser builds each with; and the
``<TreeNodesModel>`` that tells an editor (Groot2) about btnav's own types and ports.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from btnav.behaviours import (
    AlignHeading,
    AtKeyPoint,
    Drive,
    Localise,
    MarkVisited,
    NoFault,
    ObstacleWait,
    PlanPath,
    Relocalise,
    Replan,
    RetryUntilTimeout,
    TryBack,
    TryLeft,
    TryRight,
    WatchSensors,
)
from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.ports import Port
from btnav.formats.btxml import Element
from btnav.formats.mission import Mission
from btnav.trees.controls import ForceFailure, ForceSuccess, KeepRunningUntilFailure, ReactiveFallback, ReactiveSequence
from btnav.trees.visits import MissionSequence

__all__ = ["BEHAVIOURS", "NodeType", "node_registry", "node_types", "tag_of", "tree_nodes_model"]

Kind = Literal["Action", "Condition", "Control", "Decorator"]

#: btnav's behaviours as tree nodes; a new behaviour is one entry here (a condition only tests).
BEHAVIOURS: tuple[tuple[type[MissionBehaviour], Kind], ...] = (
    (Localise, "Action"),
    (WatchSensors, "Action"),
    (NoFault, "Condition"),
    (AtKeyPoint, "Condition"),
    (PlanPath, "Action"),
    (Relocalise, "Action"),
    (AlignHeading, "Action"),
    (Drive, "Action"),
    (ObstacleWait, "Action"),
    (TryRight, "Action"),
    (TryLeft, "Action"),
    (TryBack, "Action"),
    (Replan, "Action"),
    (RetryUntilTimeout, "Action"),
    (MarkVisited, "Action"),
)

#: Tags that are not the class's name. Drive keeps 0.1.0's and the paper's name, DriveOneCell: a step
#: drives cell after cell, those in a straight line as one run without stopping between them.
TAGS: dict[type, str] = {Drive: "DriveOneCell"}


def tag_of(cls: type) -> str:
    """The tag of ``cls`` in a tree file."""
    return TAGS.get(cls, cls.__name__)


#: BT.CPP's nodes btnav gives a meaning, and the class; None where py_trees' parser builds its own.
BUILTINS: dict[str, tuple[type | None, Kind]] = {
    "Sequence": (None, "Control"),
    "Fallback": (None, "Control"),
    "ReactiveSequence": (ReactiveSequence, "Control"),
    "ReactiveFallback": (ReactiveFallback, "Control"),
    "Inverter": (None, "Decorator"),
    "ForceSuccess": (ForceSuccess, "Decorator"),
    "ForceFailure": (ForceFailure, "Decorator"),
    "KeepRunningUntilFailure": (KeepRunningUntilFailure, "Decorator"),
}

#: How ports' types are spelled in a TreeNodesModel (the C++ type names BT.CPP and Groot2 show).
CPP_TYPES = {float: "double", str: "std::string"}


@dataclass(frozen=True)
class NodeType:
    """One node type: its tag, BT.CPP category, the py_trees class (None: the parser's own) and ports."""

    tag: str
    kind: Kind
    cls: type | None
    builtin: bool  #: BT.CPP knows it: not declared in a TreeNodesModel

    @property
    def ports(self) -> tuple[Port, ...]:
        return tuple(getattr(self.cls, "PORTS", ()))

    def port(self, name: str) -> Port | None:
        return next((p for p in self.ports if p.name == name), None)

    @property
    def children(self) -> tuple[int, int | None]:
        """How many children the node takes: (least, most); None: no limit."""
        return {"Action": (0, 0), "Condition": (0, 0), "Decorator": (1, 1), "Control": (1, None)}[self.kind]


def node_types(extra: Iterable[type[MissionBehaviour]] = ()) -> dict[str, NodeType]:
    """Every node type by tag; ``extra`` behaviours (a caller's own recoveries) are actions too."""
    types = {tag: NodeType(tag, kind, cls, True) for tag, (cls, kind) in BUILTINS.items()}
    types["MissionSequence"] = NodeType("MissionSequence", "Control", MissionSequence, False)
    for cls, kind in [*BEHAVIOURS, *((c, "Action") for c in extra)]:
        types.setdefault(tag_of(cls), NodeType(tag_of(cls), kind, cls, False))
    return types


def node_registry(mission: Mission, types: Mapping[str, NodeType] | None = None) -> dict[str, Any]:
    """What py_trees' XML parser builds each tag with (``types``: :func:`node_types`), btnav's behaviours
    bound to the mission: ``parse_behaviour_tree_xml(file, node_registry=node_registry(mission))``.

    The parser reads the constructor's signature for every node it builds (1 ms each, most of a tree's
    build time); each entry carries its class's, computed once.
    """
    registry: dict[str, Any] = {}
    for tag, t in (types if types is not None else node_types()).items():
        if t.cls is not None:
            ctor: Any = (
                functools.partial(t.cls, mission=mission)
                if issubclass(t.cls, MissionBehaviour)
                else functools.partial(t.cls)
            )
            ctor.__signature__ = _signature(t.cls)
            registry[tag] = ctor
    return registry


@functools.cache
def _signature(cls: type) -> inspect.Signature:
    return inspect.signature(cls)


def tree_nodes_model(mission: Mission, types: Mapping[str, NodeType], subtrees: Mapping[str, list[Port]]) -> Element:
    """The ``<TreeNodesModel>`` of btnav's own node types (the ports' defaults are the mission's values) and
    of the ``subtrees`` (ID -> the ports their instances are given)."""
    model = Element("TreeNodesModel")
    for t in types.values():
        if not t.builtin:
            model.children.append(Element(t.kind, {"ID": t.tag}, [_port(p, p.default(mission)) for p in t.ports]))
    for tree_id, ports in subtrees.items():
        model.children.append(Element("SubTree", {"ID": tree_id}, [_port(p, None) for p in ports]))
    return model


def _port(port: Port, default: Any) -> Element:
    attrib = {"name": port.name, "type": CPP_TYPES[port.type]}
    if default is not None:
        attrib["default"] = port.text(default)
    return Element("input_port", attrib, text=port.doc)

"""The mission tree: the sensing head, then one visit subtree per key point in tour order, home last.

```
Mission <name> (ReactiveSequence)
  Sense                           every tick: WatchSensors (and Localise, issue 13)
  Visits (MissionSequence)        SubTree Visit kp=<kp> ... kp=<home>, reordered by replans
```

Every tree is a BehaviorTree.CPP document built by py_trees' XML parser: the default one (from
``subtrees.py``), or the mission's own ``tree:`` file, whose shape replaces it.
"""

from __future__ import annotations

from collections.abc import Sequence

import py_trees

from btnav.behaviours import DEFAULT_RECOVERIES, Recovery
from btnav.formats.btxml import Document, Element
from btnav.formats.mission import Mission
from btnav.planning.route import plan_route
from btnav.trees.build import build_tree
from btnav.trees.nodes import node_types
from btnav.trees.subtrees import control, sense, visit
from btnav.trees.visits import MissionSequence

__all__ = ["MissionSequence", "check_mission_tree", "create_mission_tree", "mission_document", "mission_visits"]

#: The IDs of the default document's trees.
MAIN_ID, VISIT_ID = "Mission", "Visit"


def mission_document(
    mission: Mission, order: Sequence[str], recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES
) -> Document:
    """The default tree as a document: the mission's visits in ``order``, as instances of one Visit template."""
    visits = Element(
        "MissionSequence",
        {"name": "Visits"},
        [Element("SubTree", {"ID": VISIT_ID, "name": f"Visit {kp}", "kp": kp}) for kp in order],
    )
    main = control("ReactiveSequence", f"Mission {mission.name}", sense(mission), visits)
    root = Element(
        "root",
        {"BTCPP_format": "4", "main_tree_to_execute": MAIN_ID},
        [
            Element("BehaviorTree", {"ID": MAIN_ID}, [main]),
            Element("BehaviorTree", {"ID": VISIT_ID}, [visit(mission, recoveries)]),
        ],
    )
    return Document(root, "")


def create_mission_tree(
    mission: Mission, remaining: Sequence[str] | None = None, *, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES
) -> py_trees.behaviour.Behaviour:
    """The mission's tree: visits in the planned tour order (or ``remaining``, on a resume), home last.

    The mission's ``tree:`` file gives the shape when it has one (``recoveries`` then do not apply);
    a mistake in it is a MissionError at its line.
    """
    order = list(plan_route(mission).order[1:]) if remaining is None else list(remaining)
    types = node_types(recoveries)
    if mission.tree is not None:
        document = Document.read(mission.tree.data, mission.tree.path)
    else:
        document = mission_document(mission, list(mission.keypoints), recoveries)
    return build_tree(document, mission, types, order)


def check_mission_tree(mission: Mission) -> None:
    """Build the mission's own tree once (its visits as the file lists them), so that a mistake in the
    file shows before a run: a MissionError at its line. Nothing to do without a ``tree:``."""
    if mission.tree is not None:
        document = Document.read(mission.tree.data, mission.tree.path)
        build_tree(document, mission, node_types())


def mission_visits(root: py_trees.behaviour.Behaviour) -> MissionSequence:
    """The MissionSequence of a tree made by :func:`create_mission_tree`."""
    visits = next((n for n in root.iterate() if isinstance(n, MissionSequence)), None)
    if visits is None:
        raise ValueError(f"{root.name} is not a mission tree")
    return visits

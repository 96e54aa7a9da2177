"""A tree as BehaviorTree.CPP v4 XML: the document it was built from, with a ``<TreeNodesModel>`` of btnav's
node types and ports (their defaults the mission's values), so that Groot2 opens it and a mission's
``tree:`` can load it back."""

from __future__ import annotations

import py_trees

from btnav.formats.btxml import Element, format_xml
from btnav.trees.build import source_of
from btnav.trees.nodes import tree_nodes_model

__all__ = ["tree_xml"]


def tree_xml(root: py_trees.behaviour.Behaviour) -> str:
    """The XML text of a tree made by ``create_mission_tree`` (a file's own TreeNodesModel is replaced)."""
    source = source_of(root)
    doc = source.document.root
    model = tree_nodes_model(
        source.mission, source.types, {tree_id: list(ports.values()) for tree_id, ports in source.subtree_ports.items()}
    )
    trees = [child for child in doc.children if child.tag != "TreeNodesModel"]
    return format_xml(Element(doc.tag, dict(doc.attrib), [*trees, model]))

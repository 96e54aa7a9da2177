"""A py_trees tree from a BehaviorTree.CPP document, built by py_trees' own XML parser for one mission.

py_trees' parser reports neither lines nor ports, so every node is checked first, with the line it is on:
an unknown node or port, a value of the wrong type or out of range, a subtree port nobody gives (a Visit
without its key point), the visits against the mission's key points. Then the parser builds the tree
(btnav's behaviours are PortsMixin nodes in its registry), and each node gets its name back: the parser
prefixes names with their parents', and ``{kp}`` in a name inside a subtree is the port its SubTree gives.
"""

from __future__ import annotations

import copy
import io
import os
import re
import weakref
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import py_trees
from py_trees.parsers.behaviour_tree_xml import parse_behaviour_tree_xml

from btnav.behaviours.base import MissionBehaviour
from btnav.behaviours.ports import KEY_POINT, Port, PortValueError
from btnav.errors import MissionError
from btnav.formats.btxml import RESERVED_IN_VALUES, Document, Element, format_xml
from btnav.formats.mission import Mission
from btnav.formats.yamlspec import did_you_mean
from btnav.trees.nodes import NodeType, node_registry
from btnav.trees.visits import MissionSequence

__all__ = ["TreeSource", "build_tree", "source_of", "visit_targets"]

_REFERENCE = re.compile(r"\{([A-Za-z_][A-Za-z0-9_]*)\}")


@dataclass(frozen=True)
class TreeSource:
    """What a tree was built from: its document (visits in the built order), the mission, the node types,
    and the ports each subtree template takes (ID -> port name -> the port it feeds)."""

    document: Document
    mission: Mission
    types: Mapping[str, NodeType]
    subtree_ports: Mapping[str, Mapping[str, Port]]


_SOURCES: weakref.WeakKeyDictionary[py_trees.behaviour.Behaviour, TreeSource] = weakref.WeakKeyDictionary()


def source_of(root: py_trees.behaviour.Behaviour) -> TreeSource:
    """The document a tree made by :func:`build_tree` was built from."""
    return _SOURCES[root]


def build_tree(
    document: Document, mission: Mission, types: Mapping[str, NodeType], order: Sequence[str] | None = None
) -> py_trees.behaviour.Behaviour:
    """The tree of ``document`` for ``mission``, its visits in ``order`` (a resume leaves the visited out;
    default: as the file lists them). Every mistake in the file is a MissionError at its line."""
    visit_targets(document, mission)
    if order is not None:
        document = _in_order(document, order)
    walk = _Walk(document, mission, types)
    walk.node(document.trees[document.main_id].children[0], {}, (document.main_id,))
    root = _parse(document, walk, node_registry(mission, types))
    for planned, node in zip(walk.planned, root.iterate(), strict=True):
        if isinstance(node, MissionBehaviour):
            node.rename(planned.name)
        else:
            node.name = planned.name
        if isinstance(node, MissionSequence):
            node.bind(walk.targets)
    _SOURCES[root] = TreeSource(document, mission, types, walk.subtree_ports)
    return root


def visit_targets(document: Document, mission: Mission) -> list[str]:
    """The key points of the visits, in the file's order: the children of the one MissionSequence in the
    main tree, each ``<SubTree ID=... kp="...">`` of a different key point, every key point visited."""
    main = document.trees[document.main_id]
    found = [e for e in _elements(main.children[0]) if e.tag == "MissionSequence"]
    if len(found) != 1:
        raise document.error(main, f"the main tree needs one MissionSequence holding the visits (it has {len(found)})")
    visits, seen = found[0], dict[str, Element]()
    for child in visits.children:
        if child.tag != "SubTree":
            raise document.error(child, "a MissionSequence holds only visits: <SubTree ID=... kp=...>", child.tag)
        kp = child.attrib.get("kp")
        where = f"SubTree {child.attrib.get('ID', '')}"
        if kp is None:
            raise document.error(child, "no kp: a visit names the key point it visits", where)
        if kp not in mission.keypoints:
            hint = did_you_mean(kp, list(mission.keypoints))
            raise document.error(child, f"kp {kp!r} is not a key point of the mission{hint}", where)
        if kp in seen:
            raise document.error(child, f"a second visit of {kp!r} (the first is on line {seen[kp].line})", where)
        seen[kp] = child
    if missing := [k for k in mission.keypoints if k not in seen]:
        raise document.error(visits, f"no visit of {', '.join(map(repr, missing))}: every key point needs one")
    return list(seen)


def _in_order(document: Document, order: Sequence[str]) -> Document:
    """A copy of ``document`` whose visits are those of ``order``, in that order."""
    root = copy.deepcopy(document.root)
    checked = Document(root, document.label)
    main = checked.trees[checked.main_id].children[0]
    visits = next(e for e in _elements(main) if e.tag == "MissionSequence")
    by_kp = {child.attrib["kp"]: child for child in visits.children}
    visits.children[:] = [by_kp[kp] for kp in order]
    return checked


def _elements(element: Element) -> Iterator[Element]:
    yield element
    for child in element.children:
        yield from _elements(child)


@dataclass(frozen=True)
class _Planned:
    """A node as py_trees will build it, in the order ``Behaviour.iterate()`` yields them (children first)."""

    element: Element
    name: str


@dataclass
class _Walk:
    """Checks every node of a document as py_trees' parser will expand it (subtrees instantiated)."""

    document: Document
    mission: Mission
    types: Mapping[str, NodeType]
    planned: list[_Planned] = field(default_factory=list)
    targets: list[str] = field(default_factory=list)
    subtree_ports: dict[str, dict[str, Port]] = field(default_factory=dict)

    def error(self, element: Element, message: str, where: str | None = None) -> MissionError:
        return self.document.error(element, message, where)

    def node(self, element: Element, given: dict[str, str], trees: tuple[str, ...]) -> None:
        """Check ``element`` and what is below it; ``given`` are the ports of the subtree it is in (name ->
        value), ``trees`` the subtrees it is inside (a subtree inside itself would never end)."""
        if element.tag == "SubTree":
            self.subtree(element, given, trees)
            return
        kind = self.types.get(element.tag)
        if kind is None:
            known = [t for t in self.types if t != "MissionSequence"]
            hint = did_you_mean(element.tag, known)
            raise self.error(element, f"unknown node{hint}; btnav knows {', '.join(known)}, SubTree", element.tag)
        least, most = kind.children
        count = len(element.children)
        if count < least or (most is not None and count > most):
            wanted = "no children" if most == 0 else "exactly one child" if most == 1 else "at least one child"
            raise self.error(element, f"takes {wanted}, has {count}", element.tag)
        values = self.ports(element, kind, given, trees[-1])
        for child in element.children:
            self.node(child, given, trees)
        if element.tag == "MissionSequence":
            self.targets = [child.attrib["kp"] for child in element.children]
        name = element.attrib.get("name")
        if name is None:
            default = getattr(kind.cls, "NAME", "") or element.tag
            name = _substitute(default, {k: str(v) for k, v in values.items()})
        self.planned.append(_Planned(element, _substitute(name, given)))

    def ports(self, element: Element, kind: NodeType, given: dict[str, str], tree_id: str) -> dict[str, Any]:
        """The values of ``element``'s ports, checked; every attribute but ``name`` must be one."""
        values: dict[str, Any] = {}
        for attr, text in element.attrib.items():
            if attr == "name":
                continue
            port = kind.port(attr)
            where = f"{element.tag} port {attr}"
            if port is None:
                ports = ", ".join(p.name for p in kind.ports) or "none"
                hint = did_you_mean(attr, [p.name for p in kind.ports])
                if attr == "memory" and kind.kind == "Control":
                    hint = f"{hint} (BT.CPP's Sequence and Fallback resume a running child; ReactiveSequence and "
                    hint += "ReactiveFallback tick every child each time)"
                raise self.error(element, f"unknown port{hint}; {element.tag}'s ports: {ports}", where)
            value = self.resolve(element, text, given, where)
            if text != value:  # a {reference}: the subtree's port feeds this one
                self.subtree_ports.setdefault(tree_id, {}).setdefault(text[1:-1], port)
            try:
                values[attr] = port.parse(value)
            except PortValueError as exc:
                raise self.error(element, str(exc), where) from None
            if port is KEY_POINT and value not in self.mission.keypoints:
                hint = did_you_mean(value, list(self.mission.keypoints))
                raise self.error(element, f"{value!r} is not a key point of the mission{hint}", where)
        for port in kind.ports:
            if port.field is None and port.name not in element.attrib:
                raise self.error(element, f"missing: {port.doc}", f"{element.tag} port {port.name}")
        return values

    def resolve(self, element: Element, text: str, given: dict[str, str], where: str) -> str:
        """``text``, or the value its ``{name}`` refers to among the subtree's ports."""
        match = _REFERENCE.fullmatch(text)
        if match is None:
            if "{" in text or "}" in text:
                raise self.error(element, f"{text!r}: write a value, or {{name}} for a port of the subtree", where)
            if reserved := [r for r in RESERVED_IN_VALUES if r in text]:
                raise self.error(
                    element, f"{' or '.join(reserved)} cannot be part of a value (py_trees' parser reserves it)", where
                )
            return text
        ref = match.group(1)
        if ref not in given:
            ports = ", ".join(given) or "none: this is the main tree"
            raise self.error(element, f"{{{ref}}} is not given to this subtree (its ports: {ports})", where)
        return given[ref]

    def subtree(self, element: Element, given: dict[str, str], trees: tuple[str, ...]) -> None:
        tree_id = element.attrib.get("ID", "")
        if tree_id not in self.document.trees:
            hint = did_you_mean(tree_id, list(self.document.trees))
            raise self.error(element, f"no <BehaviorTree ID={tree_id!r}> in this file{hint}", "SubTree")
        if tree_id in trees:
            raise self.error(element, f"{tree_id!r} would contain itself", "SubTree")
        if element.children:
            raise self.error(element, "takes no children (its tree is the BehaviorTree it names)", "SubTree")
        inner: dict[str, str] = {}
        for attr, text in element.attrib.items():
            if attr in ("ID", "name"):
                continue
            if attr.startswith("_"):
                raise self.error(element, f"{attr} is not supported; give each port its value", f"SubTree {tree_id}")
            inner[attr] = self.resolve(element, text, given, f"SubTree {tree_id} port {attr}")
        self.node(self.document.trees[tree_id].children[0], inner, (*trees, tree_id))


def _substitute(text: str, values: Mapping[str, str]) -> str:
    """``text`` with each ``{name}`` of ``values`` replaced (other braces left as they are)."""
    return _REFERENCE.sub(lambda m: values.get(m.group(1), m.group(0)), text)


class _Source(io.BytesIO):
    """The XML text py_trees' parser reads, named by the tree file's path (it asks for one)."""

    def __init__(self, text: str, path: str) -> None:
        super().__init__(text.encode())
        self.path = path

    def __fspath__(self) -> str:
        return self.path


def _parse(document: Document, walk: _Walk, registry: dict[str, Any]) -> py_trees.behaviour.Behaviour:
    source = _Source(format_xml(document.root), str(Path(document.label).resolve()) if document.label else os.getcwd())
    try:
        return parse_behaviour_tree_xml(cast(str, source), node_registry=registry)
    except ValueError as exc:  # the one mistake the checks above leave to the parser
        if not str(exc).startswith("Duplicate node name found: "):
            raise
        full = str(exc).removeprefix("Duplicate node name found: ").split(". Mitigate")[0]
        named = [
            p.element for p in walk.planned if "name" in p.element.attrib and full.endswith(p.element.attrib["name"])
        ]
        element = named[-1] if named else document.root
        name = element.attrib.get("name", full)
        raise walk.error(element, f"two nodes named {name!r} in the same place: give one another name") from None

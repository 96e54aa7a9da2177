"""BehaviorTree.CPP v4 XML files (what Groot2 and Nav2 read and write): elements with their lines, read and
written, and the document's own rules. Which nodes and ports exist is the tree's business (``trees/``).

A document is ``<root BTCPP_format="4" main_tree_to_execute="ID">`` holding ``<BehaviorTree ID="...">``
elements (one child each: the tree's root node) and at most one ``<TreeNodesModel>`` (what an editor
needs to know about custom node types; btnav writes it and never trusts it on reading). Everything is
in the one file: an ``<include>`` would put bytes outside the mission's digest.
"""

from __future__ import annotations

import xml.parsers.expat
from collections.abc import Iterator
from dataclasses import dataclass, field
from xml.sax.saxutils import escape

from btnav.errors import MissionError

__all__ = ["MAX_TREE_BYTES", "RESERVED_IN_VALUES", "Document", "Element", "TreeFile", "format_xml", "parse_xml"]

#: The only format version btnav reads and writes.
BTCPP_FORMAT = "4"
#: Text a value in a tree file cannot hold: braces mark a {reference}, and py_trees' XML parser keeps
#: values under keys made with the other two (so a key point's name cannot hold them either).
RESERVED_IN_VALUES = ("{", "}", "__DOT__", "__const_")
#: The largest tree file btnav reads (a mission of 300 key points exports about 40 KiB).
MAX_TREE_BYTES = 4 * 1024 * 1024


@dataclass(frozen=True)
class TreeFile:
    """A mission's own tree file: its path and its bytes, read once (the digest and the tree see the same)."""

    path: str
    data: bytes


@dataclass
class Element:
    """One XML element: its tag, attributes in file order, children, text, and the line it starts on."""

    tag: str
    attrib: dict[str, str] = field(default_factory=dict)
    children: list[Element] = field(default_factory=list)
    text: str = ""
    line: int | None = None  #: 1-based; None for an element made in code

    def find_all(self, tag: str) -> Iterator[Element]:
        """The direct children with ``tag``."""
        return (c for c in self.children if c.tag == tag)


def parse_xml(data: bytes, label: str) -> Element:
    """The root element of the XML ``data`` (from the file ``label``); a syntax error is a one-line
    MissionError with its line and column. DOCTYPEs (and so entities) are refused."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Element] = []
    roots: list[Element] = []

    def start(tag: str, attrs: dict[str, str]) -> None:
        element = Element(tag, dict(attrs), line=parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def end(tag: str) -> None:
        element = stack.pop()
        element.text = element.text.strip()

    def text(data: str) -> None:
        if stack:
            stack[-1].text += data

    def doctype(*_: object) -> None:
        raise MissionError(
            "a DOCTYPE is not allowed in a tree file", file=label, line=parser.CurrentLineNumber, field="XML"
        )

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = text
    parser.StartDoctypeDeclHandler = doctype
    try:
        parser.Parse(data, True)
    except xml.parsers.expat.ExpatError as exc:
        reason = xml.parsers.expat.errors.messages[exc.code]
        raise MissionError(
            f"not well-formed XML: {reason}", file=label, line=exc.lineno, column=exc.offset + 1
        ) from None
    return roots[0]


#: What an attribute value escapes besides & < > (its whitespace too, which XML would turn into spaces).
_IN_ATTRIBUTES = {'"': "&quot;", "\n": "&#10;", "\r": "&#13;", "\t": "&#9;"}


def format_xml(root: Element) -> str:
    """``root`` as an XML text, two spaces per level, attributes in their order."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']

    def emit(element: Element, depth: int) -> None:
        pad = "  " * depth
        attrs = "".join(f' {k}="{escape(v, _IN_ATTRIBUTES)}"' for k, v in element.attrib.items())
        if element.children:
            lines.append(f"{pad}<{element.tag}{attrs}>")
            for child in element.children:
                emit(child, depth + 1)
            lines.append(f"{pad}</{element.tag}>")
        elif element.text:
            lines.append(f"{pad}<{element.tag}{attrs}>{escape(element.text)}</{element.tag}>")
        else:
            lines.append(f"{pad}<{element.tag}{attrs}/>")

    emit(root, 0)
    return "\n".join(lines) + "\n"


class Document:
    """A BehaviorTree.CPP v4 document, checked: its trees by ID and the main one.

    ``label`` names the file in errors; every error is a MissionError pointing at an element's line.
    """

    def __init__(self, root: Element, label: str) -> None:
        self.root = root
        self.label = label
        if root.tag != "root":
            raise self.error(root, f'the document element is <{root.tag}>; a tree file starts <root BTCPP_format="4">')
        version = root.attrib.get("BTCPP_format")
        if version != BTCPP_FORMAT:
            shown = "is missing" if version is None else f"is {version!r}"
            raise self.error(root, f'BTCPP_format {shown}; btnav reads BehaviorTree.CPP v4 files (BTCPP_format="4")')
        self.trees: dict[str, Element] = {}
        for child in root.children:
            if child.tag == "BehaviorTree":
                tree_id = child.attrib.get("ID", "")
                if not tree_id:
                    raise self.error(child, "a <BehaviorTree> needs an ID")
                if tree_id in self.trees:
                    raise self.error(child, f"a second <BehaviorTree ID={tree_id!r}>; IDs must be unique")
                if len(child.children) != 1:
                    raise self.error(child, f"<BehaviorTree ID={tree_id!r}> must hold exactly one node (its root)")
                self.trees[tree_id] = child
            elif child.tag.lower() == "include":
                raise self.error(child, "<include> is not supported: keep every tree in this one file")
            elif child.tag != "TreeNodesModel":
                raise self.error(
                    child, f"<{child.tag}> does not belong in <root>: only <BehaviorTree> and <TreeNodesModel>"
                )
        main = root.attrib.get("main_tree_to_execute")
        if main is None and len(self.trees) != 1:
            raise self.error(root, "main_tree_to_execute is missing: name the tree to run")
        self.main_id = main if main is not None else next(iter(self.trees))
        if self.main_id not in self.trees:
            known = ", ".join(self.trees) or "none"
            raise self.error(
                root, f"main_tree_to_execute {self.main_id!r} is not a <BehaviorTree> ID (there are: {known})"
            )

    @classmethod
    def read(cls, data: bytes, label: str) -> Document:
        """The checked document in the XML ``data`` of the file ``label``."""
        return cls(parse_xml(data, label), label)

    def error(self, element: Element, message: str, field: str | None = None) -> MissionError:
        """A MissionError at ``element``'s line of this file."""
        return MissionError(message, file=self.label, line=element.line, field=field)

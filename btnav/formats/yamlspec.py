"""Typed YAML: annotated frozen dataclasses -> validation with file:line errors, and JSON Schema.

Mission and scenario files are both described by dataclasses whose fields carry documentation and
constraints (:func:`spec`). :class:`Document` walks the composed YAML nodes, so every value keeps its
position in the file; :func:`build` turns a mapping node into a dataclass, and :func:`json_schema`
turns the same dataclass into a schema. One definition, two uses, no drift.

Files come from other people, so a Document is safe to open on anything: only regular files (or
standard input), at most :data:`MAX_FILE_BYTES`, at most :data:`MAX_VALUES` values counted before any
node is built, no alias expanding past that, no tags but the plain ones, and no line break that an
editor would not show. Every refusal is one :class:`MissionError` at the line and column an editor shows.
"""

from __future__ import annotations

import bisect
import dataclasses
import difflib
import math
import os
import re
import sys
import types
import typing
from collections.abc import Callable
from dataclasses import field
from pathlib import Path
from typing import Any, Literal, Union

import yaml

from btnav.errors import MissionError
from btnav.formats.files import is_stdin, read_bounded

MAX_FILE_BYTES = 32 * 1024 * 1024
#: The most values (texts, numbers, lists, mappings, aliases) a file may hold, counted while parsing and
#: again with aliases expanded. A composed node costs about 400 bytes, so a file stays under ~100 MB.
MAX_VALUES = 250_000
#: Line breaks to YAML 1.1 that editors, ``grep`` and ``head`` do not show: outside quotes they could hide
#: a live setting at the end of what looks like a comment.
HIDDEN_BREAKS = {"\x85": "NEXT LINE", "\u2028": "LINE SEPARATOR", "\u2029": "PARAGRAPH SEPARATOR"}
#: Set to 1 (by the user, never by a file) to let a mission or scenario name map files outside its folder.
MAP_ANYWHERE = "BTNAV_MAP_ANYWHERE"
#: libyaml's longest simple key (``key: value`` on one line).
MAX_KEY_CHARS = 1024

_PLAIN_TAGS = {"tag:yaml.org,2002:" + t for t in ("str", "int", "float", "bool", "null", "seq", "map")}
_EXAMPLES = {"mission": "name: ..., map: ...", "scenario": "world: ..., obstacles: ..."}
_VALUE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent, yaml.AliasEvent)
_HIDDEN = re.compile("[" + "".join(HIDDEN_BREAKS) + "]")
#: Parser problems that mostly mean a line is indented wrongly.
_INDENTATION_PROBLEMS = (
    "did not find expected key",
    "expected <block end>",
    "did not find expected '-' indicator",
    "mapping values are not allowed",
    "could not find expected ':'",
    "violates indentation",
)


def spec(default: object = None, *, doc: str, required: bool = False, **constraints: object) -> Any:
    """A dataclass field with its documentation and constraints (minimum, exclusive_minimum, ...)."""
    meta = {"doc": doc, "required": required, **constraints}
    return field(metadata=meta) if required else field(default=default, metadata=meta)


class Document:
    """One YAML file, composed into nodes; raises :class:`MissionError` pointing into it.

    ``folder`` is where the files it names are looked up (the current folder for standard input).
    """

    def __init__(self, path: str | Path, what: str = "mission", allow_empty: bool = False) -> None:
        self.file = str(path)
        self.what = what
        self.allow_empty = allow_empty
        self.folder = Path.cwd() if is_stdin(path) else Path(path).parent
        self.text = read_text(Path(path), self.file, f"{what} YAML file")
        self._constructor = yaml.constructor.SafeConstructor()
        self.root = self._compose(self.text)

    def _compose(self, text: str) -> yaml.Node:
        try:
            self._scan(text)
            nodes = list(yaml.compose_all(text, Loader=_LOADER))
        except RecursionError:
            raise self.error("the YAML is nested too deeply to be a " + self.what, line=1) from None
        except yaml.MarkedYAMLError as exc:
            raise self._syntax_error(exc) from None
        except yaml.reader.ReaderError as exc:
            index = text.find(chr(exc.character)) if isinstance(exc.character, int) else -1
            code = f"U+{exc.character:04X}" if isinstance(exc.character, int) else "a character"
            raise self.error(
                f"the control character {code} is not allowed in YAML; delete it", index=max(index, 0)
            ) from None
        except yaml.YAMLError as exc:
            problem = getattr(exc, "problem", None) or "the text cannot be read as YAML"
            raise self.error(f"YAML syntax: {problem}", line=1) from None
        if self.allow_empty and (not nodes or (len(nodes) == 1 and is_null(nodes[0]))):
            return yaml.MappingNode("tag:yaml.org,2002:map", [], yaml.Mark(self.file, 0, 0, 0, "", 0))
        if not nodes:
            raise self.error(f"the file is empty; a {self.what} is a YAML mapping of fields", line=1)
        if len(nodes) > 1:
            raise self.error(
                f"the file holds {len(nodes)} YAML documents; a {self.what} is one", mark=nodes[1].start_mark
            )
        root = nodes[0]
        self._check_nodes(root)
        if not isinstance(root, yaml.MappingNode):
            raise self.error(
                f"a {self.what} is a mapping of fields ({_EXAMPLES.get(self.what, 'key: value')}), not {kind_of(root)}",
                node=root,
            )
        return root

    def _scan(self, text: str) -> None:
        """Before any node is built: count the values (a 16 MB list would take gigabytes as nodes), and
        refuse a hidden line break (:data:`HIDDEN_BREAKS`) outside a quoted scalar."""
        hidden = _HIDDEN.search(text) is not None
        quoted: list[tuple[int, int]] = []  # (start, end) of each quoted scalar, in file order
        count = 0
        try:
            for event in yaml.parse(text, Loader=_LOADER):
                if not isinstance(event, _VALUE_EVENTS):
                    continue
                count += 1
                start, end = _index(event.start_mark), _index(event.end_mark)
                if count > MAX_VALUES:
                    raise self.error(
                        f"the file holds more than {MAX_VALUES} values, more than a {self.what} needs; "
                        "write a big grid as a block of text (grid: |) or a map file (file: ...)",
                        index=start,
                    )
                if hidden and isinstance(event, yaml.ScalarEvent) and event.style in ("'", '"'):
                    quoted.append((start, end))
        except yaml.MarkedYAMLError as exc:  # a hidden break before the mistake likely caused it
            mark = exc.problem_mark or exc.context_mark
            if hidden:
                self._check_breaks(text, quoted, mark.index if mark else len(text))
            raise
        if hidden:
            self._check_breaks(text, quoted, len(text))

    def _check_breaks(self, text: str, quoted: list[tuple[int, int]], end: int) -> None:
        starts = [start for start, _ in quoted]
        for found in _HIDDEN.finditer(text, 0, end):
            i = bisect.bisect_right(starts, found.start()) - 1
            if i >= 0 and quoted[i][0] < found.start() < quoted[i][1]:
                continue
            ch = found.group()
            raise self.error(
                f"U+{ord(ch):04X} ({HIDDEN_BREAKS[ch]}) is a line break to YAML but editors do not show one, "
                "so what follows it could be read as a setting; delete it (inside quotes it is allowed)",
                index=found.start(),
            )

    def _syntax_error(self, exc: yaml.MarkedYAMLError) -> MissionError:
        """The parser's complaint in one line, with a hint for the usual causes: tabs, indentation, long keys."""
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or "the text cannot be read as YAML"
        if exc.context and "while" not in exc.context:
            problem = f"{exc.context}: {problem}"
        if mark is None:
            return self.error(f"YAML syntax: {problem}", line=1)
        line_start, line_end = self._line_span(mark.index)
        line_text = self.text[line_start:line_end]
        indent = line_text[: len(line_text) - len(line_text.lstrip(" \t"))]
        if "\t" in indent or "tab" in problem or self.text[mark.index : mark.index + 1] == "\t":
            tab = line_text.find("\t")
            where = line_start + tab if tab >= 0 else mark.index
            return self.error("tabs are not allowed for indentation in YAML; indent with spaces", index=where)
        for index in (mark.index, exc.context_mark.index if exc.context_mark else mark.index):
            start, end = self._line_span(index)
            if end - start > MAX_KEY_CHARS and problem.startswith(("could not find", "mapping values")):
                return self.error(
                    f"a key longer than {MAX_KEY_CHARS} characters (YAML's limit for a key on one line); "
                    "use a shorter key",
                    index=start,
                )
        if problem.startswith(_INDENTATION_PROBLEMS):
            line, _ = self.position(mark.index)
            problem += f"; check the indentation of line {line}"
        return self.error(f"YAML syntax: {problem}", mark=mark)

    def _check_nodes(self, root: yaml.Node) -> None:
        """Refuse every non-plain tag (``!!python/object`` and friends: files are data, never code), an
        alias inside what it names, and aliases that expand the file past :data:`MAX_VALUES` values.

        Each node is visited once: an alias shares its anchor's node, so a "billion laughs" file costs
        its size here, not its expansion, while the expanded size of every node is added up.
        """
        size: dict[int, int] = {}  # id(node) -> values in it with its aliases expanded
        open_: set[int] = set()  # nodes whose children are being visited
        stack: list[tuple[yaml.Node, bool]] = [(root, False)]
        while stack:
            node, done = stack.pop()
            key = id(node)
            children = _children(node)
            if done:
                open_.discard(key)
                size[key] = 1 + sum(size[id(c)] for c in children)
                if size[key] > MAX_VALUES:
                    raise self.error(
                        f"aliases (*name) expand this to more than {MAX_VALUES} values; write it out without them",
                        node=node,
                    )
                continue
            if key in size:
                continue
            if key in open_:
                raise self.error("an alias (*name) refers to the list or mapping that holds it", node=node)
            if node.tag not in _PLAIN_TAGS:
                raise self.error(self._tag_problem(node), node=node)
            open_.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in children)

    def _tag_problem(self, node: yaml.Node) -> str:
        short = node.tag.replace("tag:yaml.org,2002:", "!!", 1)
        if node.tag == "tag:yaml.org,2002:merge":
            return "merge keys (<<) are not supported; write each field out"
        explicit = self.text[node.start_mark.index : node.start_mark.index + 1] == "!"
        if isinstance(node, yaml.ScalarNode) and not explicit:
            return f"{quoted(node.value)} reads as a special YAML value ({short}); put it in quotes if you mean text"
        return f"the tag {short} is not allowed; write plain YAML values"

    def error(
        self,
        message: str,
        *,
        node: yaml.Node | None = None,
        mark: yaml.Mark | None = None,
        index: int | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> MissionError:
        """A MissionError at ``node`` (or ``mark``, a character ``index``, or a 1-based ``line``) of this file."""
        mark = mark or (node.start_mark if node is not None else None)
        if mark is not None:
            index = mark.index
        column = None
        if index is not None:
            line, column = self.position(index)
        return MissionError(message, file=self.file, line=line, column=column, field=field)

    def position(self, index: int) -> tuple[int, int]:
        """The 1-based line and column of character ``index``, as editors count them (CRLF, CR or LF)."""
        index = min(index, len(self.text))
        text = self.text
        line = text.count("\n", 0, index) + text.count("\r", 0, index) - text.count("\r\n", 0, index) + 1
        start = max(text.rfind("\n", 0, index), text.rfind("\r", 0, index)) + 1
        return line, index - start + 1

    def _line_span(self, index: int) -> tuple[int, int]:
        """The start and end of the editor line holding character ``index``."""
        text = self.text
        start = max(text.rfind("\n", 0, index), text.rfind("\r", 0, index)) + 1
        ends = [i for i in (text.find("\n", index), text.find("\r", index)) if i >= 0]
        return start, min(ends) if ends else len(text)

    # --- reading nodes --------------------------------------------------------------------------

    def mapping(
        self, node: yaml.Node, path: str, numbers_as_names: bool = False
    ) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """The entries of a mapping node by key, refusing duplicate and non-text keys; null is empty.

        With ``numbers_as_names`` a key written as a whole number (``3: [0, 1]``) is the name "3".
        """
        if is_null(node):
            return {}
        if not isinstance(node, yaml.MappingNode):
            raise self.error(f"expected a mapping of fields, got {kind_of(node)}", node=node, field=path or None)
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key_node, value_node in node.value:
            named = key_node.tag == "tag:yaml.org,2002:str" or (
                numbers_as_names and key_node.tag == "tag:yaml.org,2002:int"
            )
            if not isinstance(key_node, yaml.ScalarNode) or not named:
                raise self.error(f"keys are names, got {kind_of(key_node)}", node=key_node, field=path or None)
            key = key_node.value
            if key in out:
                first, _ = self.position(out[key][0].start_mark.index)
                raise self.error(
                    f"duplicate key {quoted(key)} (first given on line {first}); give each key once",
                    node=key_node,
                    field=join(path, key),
                )
            out[key] = (key_node, value_node)
        return out

    def sequence(self, node: yaml.Node, path: str) -> list[yaml.Node]:
        if not isinstance(node, yaml.SequenceNode):
            raise self.error(f"expected a list, got {kind_of(node)}", node=node, field=path)
        return list(node.value)

    def scalar(self, node: yaml.Node, path: str) -> Any:
        """The Python value of a scalar node (str, int, float, bool or None)."""
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(f"expected a single value, got {kind_of(node)}", node=node, field=path)
        try:
            value = self._constructor.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, ArithmeticError, LookupError, TypeError):
            # PyYAML's constructors raise all of these: !!int "" (IndexError), !!bool maybe (KeyError)...
            raise self.error(_unreadable(node), node=node, field=path) from None
        if isinstance(value, str) and not node.style and _FLOAT_TEXT.match(value):
            return float(value)  # YAML 1.1 reads 1e-3 as text; a user means the number (libyaml's style is '')
        return value

    def unknown_keys(self, entries: dict[str, tuple[yaml.Node, yaml.Node]], known: list[str], path: str) -> None:
        for key, (key_node, _) in entries.items():
            if key not in known:
                raise self.error(
                    f"unknown key {quoted(key)}{did_you_mean(key, known)}; known keys: {', '.join(known)}",
                    node=key_node,
                    field=join(path, key),
                )

    def include(self, node: yaml.Node, path: str, what: str) -> Path:
        """The file a scalar names (``file: maps/x.txt``): relative to :attr:`folder` and, after links are
        resolved, inside it (a file from someone else must not read the rest of the machine), unless the
        user sets :data:`MAP_ANYWHERE` to 1. Nothing of a file outside is read, so nothing of it is shown."""
        rel = self.scalar(node, path)
        if not isinstance(rel, str) or not rel.strip() or not rel.isprintable():
            raise self.error(f"expected the path of a {what}", node=node, field=path)
        target = self.folder / rel
        if os.environ.get(MAP_ANYWHERE) != "1":
            folder = os.path.realpath(self.folder)
            if os.path.commonpath([folder, os.path.realpath(target)]) != folder:
                raise self.error(
                    f"{quoted(rel)} is outside the {self.what}'s folder {folder}; keep the {what} there "
                    f"(or in a folder under it), or set {MAP_ANYWHERE}=1 to allow any path",
                    node=node,
                    field=path,
                )
        return target


def _index(mark: Any) -> int:
    """The character index of a parser mark (0 when the parser gave none)."""
    return int(mark.index) if mark is not None else 0


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def _unreadable(node: yaml.ScalarNode) -> str:
    """What went wrong when a tagged scalar cannot be built, in a user's words."""
    tag = node.tag.rsplit(":", 1)[-1]
    digits = node.value.strip().lstrip("+-").replace("_", "")
    if tag == "int" and digits.isdigit() and len(digits) > sys.get_int_max_str_digits():
        return f"a whole number of {len(digits)} digits is too long to read"
    wanted = {"int": " as a whole number", "float": " as a number", "bool": " as true or false"}.get(tag, "")
    return f"cannot read {quoted(node.value)}{wanted}"


def quoted(text: str, limit: int = 40) -> str:
    """``text`` quoted as Python does, cut to ``limit`` characters: safe to show on one line."""
    return repr(text) if len(text) <= limit else repr(text[: limit - 3]) + "..."


#: libyaml's parser when PyYAML has it (much faster on big files), else the pure-Python one.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_FLOAT_TEXT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+\Z")


def read_text(path: Path, label: str, what: str) -> str:
    """The UTF-8 text of a regular file (or standard input), with one clear MissionError for each way
    reading it can fail; never blocks on a FIFO or reads more than :data:`MAX_FILE_BYTES`."""
    data = read_bounded(path, what, MAX_FILE_BYTES, lambda m: MissionError(m, file=label))
    if b"\x00" in data:
        raise MissionError(f"is a binary file, not a {what}", file=label, line=1)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        head = data[: exc.start]
        line = head.count(b"\n") + head.count(b"\r") - head.count(b"\r\n") + 1
        raise MissionError(f"is not UTF-8 text (byte {exc.start}); save it as UTF-8", file=label, line=line) from None


def editor_lines(text: str) -> list[str]:
    """``text`` split into lines as editors split it: at CRLF, CR and LF only (not U+2028, form feed...)."""
    lines = re.split(r"\r\n|\r|\n", text)
    return lines[:-1] if lines and lines[-1] == "" else lines


def kind_of(node: yaml.Node) -> str:
    """A user's word for what a node is: 'a list', 'a mapping', "the text 'abc'", 'the number 3'."""
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    tag = node.tag.rsplit(":", 1)[-1]
    value = node.value if len(node.value) <= 40 else node.value[:37] + "..."
    if tag == "null":
        return "nothing (null)"
    if tag == "str":
        return f"the text {quoted(node.value)}"
    if tag == "bool":
        return f"the boolean {value}"
    if tag in ("int", "float"):
        return f"the number {value}"
    return f"a {tag} value"


def join(path: str, key: str | int) -> str:
    """The field path of ``key`` under ``path``: ``behaviour.forward_pwm``, ``map.grid[3]``."""
    if isinstance(key, int) or not key.isprintable() or not key or " " in key or "." in key or len(key) > 40:
        return f"{path}[{key if isinstance(key, int) else quoted(key)}]"
    return f"{path}.{key}" if path else key


def did_you_mean(word: str, choices: list[str]) -> str:
    close = difflib.get_close_matches(word[:100], choices, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


# --- dataclasses from nodes ---------------------------------------------------------------------

Custom = Callable[[Document, yaml.Node, str], Any]


def build(doc: Document, cls: type, node: yaml.Node, path: str, custom: dict[str, Custom] | None = None) -> Any:
    """A ``cls`` instance from a mapping node: unknown keys, missing fields, types and ranges checked.

    ``custom`` maps field names to builders for fields whose shape the generic rules don't cover.
    """
    custom = custom or {}
    entries = doc.mapping(node, path)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init and (f.metadata or f.name in custom)}
    doc.unknown_keys(entries, list(fields), path)
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    for name, f in fields.items():
        fpath = join(path, name)
        if name not in entries:
            if f.metadata.get("required"):
                raise doc.error(f"missing required field {name!r} ({f.metadata['doc']})", node=node, field=fpath)
            continue
        value_node = entries[name][1]
        if name in custom:
            values[name] = custom[name](doc, value_node, fpath)
        else:
            values[name] = convert(doc, hints[name], value_node, fpath, f.metadata)
    return cls(**values)


def convert(doc: Document, tp: Any, node: yaml.Node, path: str, meta: typing.Mapping[str, Any]) -> Any:
    """A value of type ``tp`` from ``node``, with the field's range constraints applied."""
    optional, tp = _strip_optional(tp)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return build(doc, tp, node, path)
    origin = typing.get_origin(tp)
    if origin is tuple:
        items = doc.sequence(node, path) if not (optional and is_null(node)) else None
        if items is None:
            return None
        args = typing.get_args(tp)
        if len(items) != len(args):
            raise doc.error(f"expected a list of {len(args)} values, got {len(items)}", node=node, field=path)
        return tuple(convert(doc, a, n, join(path, i), meta) for i, (a, n) in enumerate(zip(args, items)))
    value = doc.scalar(node, path)
    if value is None:
        if optional:
            return None
        raise doc.error(f"expected {_describe(tp)}, got nothing (null)", node=node, field=path)
    if origin is Literal:
        choices = [str(c) for c in typing.get_args(tp)]
        if not isinstance(value, str) or value not in choices:
            shown = repr(value) if isinstance(value, str) else kind_of(node)
            hint = did_you_mean(value, choices) if isinstance(value, str) else ""
            raise doc.error(f"{shown} is not one of {', '.join(choices)}{hint}", node=node, field=path)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise doc.error(f"expected true or false, got {kind_of(node)}", node=node, field=path)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise doc.error(f"expected text, got {kind_of(node)}", node=node, field=path)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise doc.error(f"expected a whole number, got {kind_of(node)}", node=node, field=path)
    elif tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise doc.error(f"expected a number, got {kind_of(node)}", node=node, field=path)
        if not math.isfinite(value):
            raise doc.error(f"expected a finite number, got {node.value}", node=node, field=path)
        value = float(value)
    else:  # pragma: no cover - a programming error in a spec, not a user error
        raise TypeError(f"no YAML conversion for {tp!r} at {path}")
    check_range(doc, value, node, path, meta)
    return value


def range_problem(value: float, meta: typing.Mapping[str, Any]) -> str | None:
    """Why ``value`` breaks a field's minimum / maximum constraints, or None when it keeps them (shared
    with the tree's ports, whose limits are the mission fields')."""
    bounds = [
        ("minimum", lambda v, b: v >= b, ">="),
        ("exclusive_minimum", lambda v, b: v > b, ">"),
        ("maximum", lambda v, b: v <= b, "<="),
        ("exclusive_maximum", lambda v, b: v < b, "<"),
    ]
    for key, ok, _ in bounds:
        if key in meta and not ok(value, meta[key]):
            wanted = " and ".join(f"{s} {meta[k]:g}" for k, _, s in bounds if k in meta)
            return f"{value:g} is out of range; it must be {wanted}"
    return None


def check_range(doc: Document, value: float, node: yaml.Node, path: str, meta: typing.Mapping[str, Any]) -> None:
    """Refuse ``value`` when it breaks the field's minimum / maximum constraints."""
    if (problem := range_problem(value, meta)) is not None:
        raise doc.error(problem, node=node, field=path)


def is_null(node: yaml.Node) -> bool:
    """True for a YAML null (``~``, ``null`` or nothing)."""
    return isinstance(node, yaml.ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def _strip_optional(tp: Any) -> tuple[bool, Any]:
    if typing.get_origin(tp) in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return True, args[0]
    return False, tp


def _describe(tp: Any) -> str:
    return {int: "a whole number", float: "a number", str: "text", bool: "true or false"}.get(tp, "a value")


# --- JSON Schema from the same dataclasses ------------------------------------------------------

_CONSTRAINT_KEYS = {
    "minimum": "minimum",
    "maximum": "maximum",
    "exclusive_minimum": "exclusiveMinimum",
    "exclusive_maximum": "exclusiveMaximum",
}


def json_schema(cls: type, custom: dict[str, dict[str, Any]] | None = None) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12 vocabulary) of the mapping that :func:`build` accepts for ``cls``."""
    custom = custom or {}
    hints = typing.get_type_hints(cls)
    props: dict[str, Any] = {}
    required: list[str] = []
    for f in dataclasses.fields(cls):
        if not f.init or not (f.metadata or f.name in custom):
            continue
        if f.name in custom:
            props[f.name] = custom[f.name]
        else:
            props[f.name] = _type_schema(hints[f.name], f.metadata)
            props[f.name]["description"] = f.metadata["doc"]
            if not f.metadata.get("required") and f.default is not dataclasses.MISSING:
                default = f.default
                if not dataclasses.is_dataclass(default):
                    props[f.name]["default"] = list(default) if isinstance(default, tuple) else default
        if f.metadata.get("required"):
            required.append(f.name)
    schema: dict[str, Any] = {"type": "object", "properties": props, "additionalProperties": False}
    if cls.__doc__:
        schema["description"] = cls.__doc__.strip().splitlines()[0]
    if required:
        schema["required"] = required
    return schema


def _type_schema(tp: Any, meta: typing.Mapping[str, Any]) -> dict[str, Any]:
    optional, tp = _strip_optional(tp)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        out = json_schema(tp)
    elif typing.get_origin(tp) is tuple:
        args = typing.get_args(tp)
        out = {
            "type": "array",
            "prefixItems": [_type_schema(a, meta) for a in args],
            "minItems": len(args),
            "maxItems": len(args),
        }
    elif typing.get_origin(tp) is Literal:
        out = {"enum": list(typing.get_args(tp))}
    else:
        out = {"type": {int: "integer", float: "number", str: "string", bool: "boolean"}[tp]}
        out.update({_CONSTRAINT_KEYS[k]: v for k, v in meta.items() if k in _CONSTRAINT_KEYS})
    if optional:
        out = {"anyOf": [out, {"type": "null"}]}
    return out

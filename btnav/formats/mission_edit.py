"""Rewriting one mapping of a mission file in place (``btnav calibrate --write``), keeping every comment.

The file is composed into YAML nodes, whose marks say where each value's text starts and ends; only
that text is replaced (or, for a missing key or section, added with the block's indentation), and the
result must load as a mission before it replaces the file.
"""

from __future__ import annotations

import codecs
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from btnav.errors import MissionError
from btnav.formats.atomic import replacing
from btnav.formats.mission import load_mission
from btnav.formats.yamlspec import is_null as _is_null

__all__ = ["update_yaml_mapping", "write_mission_sections", "write_mission_values"]


_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_./-]*\Z")
_RESERVED = {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "~"}


def _scalar_text(value: Any) -> str:
    """``value`` as YAML flow text that reads back as the same value."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"cannot write the non-finite number {value} to a mission file")
        return repr(value)
    if isinstance(value, str):
        if _PLAIN.match(value) and value.lower() not in _RESERVED:
            return value
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_scalar_text(v) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{_scalar_text(str(k))}: {_scalar_text(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"cannot write a {type(value).__name__} to a mission file")


def _span_end(node: yaml.Node) -> int:
    """Where ``node``'s own text ends. Block collections' end marks run on over trailing comments and
    blank lines, so theirs is the end of their last item."""
    if isinstance(node, yaml.CollectionNode) and not node.flow_style and node.value:
        last = node.value[-1]
        return _span_end(last[1] if isinstance(node, yaml.MappingNode) else last)
    return node.end_mark.index


def _find(mapping: yaml.MappingNode, key: str) -> tuple[yaml.Node, yaml.Node] | None:
    for k, v in mapping.value:
        if isinstance(k, yaml.ScalarNode) and k.value == key:
            return k, v
    return None


class _Splicer:
    """Text edits against the original string, applied back to front."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.newline = "\r\n" if "\r\n" in text else "\n"
        self.unit = self._indent_unit()
        self.edits: list[tuple[int, int, str]] = []

    def _indent_unit(self) -> int:
        """The file's indentation step: how far the first nested block mapping is indented (2 if none)."""
        try:
            root = yaml.compose(self.text, Loader=yaml.SafeLoader)
        except yaml.YAMLError:
            return 2
        stack = [root] if isinstance(root, yaml.MappingNode) else []
        while stack:
            node = stack.pop(0)
            for k, v in node.value:
                if isinstance(v, yaml.MappingNode):
                    if not v.flow_style and v.value and v.start_mark.column > k.start_mark.column:
                        return v.start_mark.column - k.start_mark.column
                    stack.append(v)
        return 2

    def replace(self, start: int, end: int, new: str) -> None:
        self.edits.append((start, end, new))

    def line_end(self, index: int) -> int:
        """The start of the line after the one holding ``index - 1`` (the end of the text at the end)."""
        if index > 0 and self.text[index - 1] == "\n":
            return index
        nl = self.text.find("\n", index)
        return len(self.text) if nl < 0 else nl + 1

    def colon_after(self, key: yaml.Node) -> int:
        """The index just past the ``:`` that follows a key."""
        i = self.text.index(":", key.end_mark.index)
        return i + 1

    def block_lines(self, key: str, value: Any, indent: int) -> str:
        pad = " " * indent
        if isinstance(value, Mapping) and value:
            out = f"{pad}{_scalar_text(key)}:{self.newline}"
            for k, v in value.items():
                out += self.block_lines(str(k), v, indent + self.unit)
            return out
        return f"{pad}{_scalar_text(key)}: {_scalar_text(value)}{self.newline}"

    def insert_lines(self, index: int, lines: str) -> None:
        """Insert whole lines at ``index`` (a line start or the end of the text)."""
        if index == len(self.text) and self.text and not self.text.endswith("\n"):
            lines = self.newline + lines
        self.replace(index, index, lines)

    def result(self) -> str:
        text = self.text
        for start, end, new in sorted(self.edits, key=lambda e: (e[0], e[1]), reverse=True):
            text = text[:start] + new + text[end:]
        return text


def _set_value(sp: _Splicer, key: yaml.Node, node: yaml.Node, value: Any, parent_flow: bool) -> None:
    """Replace the value ``node`` (of mapping key ``key``) with ``value``, touching as little as possible."""
    if isinstance(value, Mapping):
        if isinstance(node, yaml.MappingNode):
            _update_mapping(sp, node, value)
            return
        if _is_null(node) and node.start_mark.index == node.end_mark.index:
            if parent_flow or not value:
                sp.replace(sp.colon_after(key), sp.colon_after(key), " " + _scalar_text(value))
            else:
                lines = "".join(sp.block_lines(str(k), v, key.start_mark.column + sp.unit) for k, v in value.items())
                sp.insert_lines(sp.line_end(sp.colon_after(key)), lines)
            return
    if (
        isinstance(node, yaml.SequenceNode)
        and isinstance(value, (list, tuple))
        and len(node.value) == len(value)
        and all(isinstance(item, yaml.ScalarNode) for item in node.value)
        and not any(isinstance(v, (list, tuple, Mapping)) for v in value)
    ):
        for item, v in zip(node.value, value):
            sp.replace(item.start_mark.index, item.end_mark.index, _scalar_text(v))
        return
    if isinstance(node, yaml.CollectionNode) and not node.flow_style:
        # A block list or mapping becomes a flow value on the key's line.
        sp.replace(sp.colon_after(key), _span_end(node), " " + _scalar_text(value))
        return
    if isinstance(node, yaml.ScalarNode) and node.start_mark.index == node.end_mark.index:
        sp.replace(sp.colon_after(key), sp.colon_after(key), " " + _scalar_text(value))
        return
    if isinstance(node, yaml.ScalarNode) and node.style in ("|", ">"):
        # A block scalar's text runs over the following lines: the new value goes on the key's line.
        end = sp.line_end(node.end_mark.index)
        sp.replace(sp.colon_after(key), end, " " + _scalar_text(value) + sp.newline)
        return
    sp.replace(node.start_mark.index, node.end_mark.index, _scalar_text(value))


def _update_mapping(sp: _Splicer, mapping: yaml.MappingNode, values: Mapping[str, Any], *, root: bool = False) -> None:
    """Set ``values`` in ``mapping``: existing keys get their value replaced, missing ones are appended
    (after the last entry with the mapping's indentation, at the end of the file for the top level, or,
    for a flow mapping, before its ``}``)."""
    missing: dict[str, Any] = {}
    for k, v in values.items():
        entry = _find(mapping, str(k))
        if entry is None:
            missing[str(k)] = v
        else:
            _set_value(sp, entry[0], entry[1], v, mapping.flow_style)
    if not missing:
        return
    if mapping.flow_style:
        text = ", ".join(f"{_scalar_text(k)}: {_scalar_text(v)}" for k, v in missing.items())
        if mapping.value:
            sp.replace(_span_end(mapping.value[-1][1]), _span_end(mapping.value[-1][1]), ", " + text)
        else:
            sp.replace(mapping.start_mark.index + 1, mapping.start_mark.index + 1, text)
        return
    indent = mapping.value[0][0].start_mark.column if mapping.value else 0
    lines = "".join(sp.block_lines(k, v, indent) for k, v in missing.items())
    at = len(sp.text) if root or not mapping.value else sp.line_end(_span_end(mapping.value[-1][1]))
    sp.insert_lines(at, lines)


def _nest(path: Sequence[str], values: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = dict(values)
    for key in reversed(path):
        out = {key: out}
    return out


def update_yaml_mapping(text: str, section: str, values: Mapping[str, Any]) -> str:
    """``text`` with the mapping at ``section`` (a dotted path, e.g. ``bearings`` or ``drivers.compass``)
    holding ``values``; comments, layout and every other value are left as they were.

    Existing keys keep their place and only their value text changes (a flow mapping stays a flow
    mapping, a list keeps its style); missing keys are appended with the mapping's indentation; a
    missing section is appended with its parents. Raises :class:`~btnav.errors.MissionError` when the
    text is not YAML or a part of the path is not a mapping.
    """
    if not section or any(not part for part in section.split(".")):
        raise ValueError(f"section {section!r} must be a dotted path of keys like 'drivers.compass'")
    path = section.split(".")
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        raise MissionError(
            f"YAML syntax: {exc.problem}", line=None if mark is None else mark.line + 1, field=section
        ) from None
    sp = _Splicer(text)
    if root is None:
        sp.insert_lines(len(text), "".join(sp.block_lines(k, v, 0) for k, v in _nest(path, values).items()))
        return sp.result()
    if not isinstance(root, yaml.MappingNode):
        raise MissionError("the file is not a mapping of fields", line=root.start_mark.line + 1, field=section)
    node: yaml.MappingNode = root
    for i, part in enumerate(path):
        entry = _find(node, part)
        rest = _nest(path[i + 1 :], values)
        if entry is None:
            _update_mapping(sp, node, {part: rest}, root=i == 0)
            return sp.result()
        key_node, value_node = entry
        if _is_null(value_node):
            _set_value(sp, key_node, value_node, rest, node.flow_style)
            return sp.result()
        if not isinstance(value_node, yaml.MappingNode):
            raise MissionError(
                "expected a mapping of fields here, cannot set values in it",
                line=value_node.start_mark.line + 1,
                column=value_node.start_mark.column + 1,
                field=".".join(path[: i + 1]),
            )
        node = value_node
    _update_mapping(sp, node, values)
    return sp.result()


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def write_mission_values(path: str | Path, section: str, values: Mapping[str, Any]) -> None:
    """Set ``values`` in the mapping ``section`` of the mission file at ``path`` (see
    :func:`update_yaml_mapping`), check that the result still loads as a mission and reads back those
    values, and replace the file atomically (a temporary file beside it, then ``os.replace``; the
    file's permissions, BOM and line endings are kept). Raises MissionError and leaves the file as it
    was when the result would not load.
    """
    write_mission_sections(path, {section: values})


def write_mission_sections(path: str | Path, sections: Mapping[str, Mapping[str, Any]]) -> None:
    """:func:`write_mission_values` for several sections at once (``{"robot": {...}, "behaviour": {...}}``),
    in one replacement of the file: either every value is written or none."""
    target = Path(path).resolve()
    label = str(path)
    try:
        data = target.read_bytes()
    except FileNotFoundError:
        raise MissionError("no such file; give the path of a mission YAML file", file=label) from None
    except OSError as exc:
        raise MissionError(f"cannot be read: {exc.strerror or exc}", file=label) from None
    bom = data.startswith(codecs.BOM_UTF8)
    try:
        new_text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MissionError("is not UTF-8 text; save it as UTF-8", file=label) from None
    for section, values in sections.items():
        try:
            new_text = update_yaml_mapping(new_text, section, values)
        except MissionError as exc:
            exc.file = label
            raise
    named = ", ".join(sections)
    try:
        loaded: Any = yaml.safe_load(new_text)
    except yaml.YAMLError as exc:
        raise MissionError(f"cannot read the file back: {exc}", file=label, field=named) from None
    for section, values in sections.items():
        read_back = loaded
        for part in section.split("."):
            read_back = read_back.get(part) if isinstance(read_back, dict) else None
        wanted = _plain(values)
        if not isinstance(read_back, dict) or any(read_back.get(k) != v for k, v in wanted.items()):
            raise MissionError(  # pragma: no cover - a bug in the splicer, never the user's doing
                f"rewriting {section} did not give the values back ({read_back!r}); the file was not changed",
                file=label,
                field=section,
            )

    with replacing(target) as tmp:
        tmp.write_bytes((codecs.BOM_UTF8 if bom else b"") + new_text.encode("utf-8"))
        try:
            load_mission(tmp)
        except MissionError as exc:
            raise MissionError(
                f"after setting {named} the mission would not load ({exc.message}); the file was not changed",
                file=label,
                line=exc.line,
                column=exc.column,
                field=exc.field,
            ) from None

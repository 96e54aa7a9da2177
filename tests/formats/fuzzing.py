"""What the loader fuzz tests share: the one error oracle, the one mutation, and the hostile strategies.

The oracle says what every refusal must be (one line by ``splitlines``, no control characters, a file
named, a line inside that file). The mutation edits a good file the ways people and attackers do. The
strategies draw the classes of hostile input the loaders refuse: hidden line breaks, tagged scalars,
grid rows repeated by alias, numbers with an exponent, hostile key point names, damaged JSON values.
"""

from __future__ import annotations

import json
import re
import unicodedata
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from btnav.errors import MissionError
from btnav.formats.yamlspec import HIDDEN_BREAKS

# --- the oracle --------------------------------------------------------------------------------------

_LOCATED = re.compile(r"(?P<file>.+?):(?P<line>\d+)(?::\d+)?: error: ")


def editor_line_count(raw: bytes) -> int:
    """The lines an editor shows for ``raw`` (CRLF, CR and LF each end one)."""
    return len(re.findall(r"\r\n|\r|\n", raw.decode("utf-8", "replace"))) + 1


def assert_refusal(exc: BaseException, path: str | Path, raw: bytes, *, located: bool = True) -> None:
    """``exc`` is a refusal a user can act on: one line, no control characters, naming a file and (when
    ``located``) a line; a line of ``path`` itself is inside its ``raw`` bytes."""
    text = str(exc)
    assert len(text.splitlines()) == 1, text
    bad = {hex(ord(c)) for c in text if unicodedata.category(c) in ("Cc", "Zl", "Zp")}
    assert not bad, f"control characters {sorted(bad)} in {text!r}"
    if isinstance(exc, MissionError):
        assert exc.file is not None, text
        file, line = exc.file, exc.line
        assert exc.column is None or exc.column >= 1, text
    else:  # TraceError, StateError: "FILE:LINE: error: ..." or "FILE: ..."
        match = _LOCATED.match(text)
        file, line = (match["file"], int(match["line"])) if match else (text.split(": ", 1)[0], None)
        assert file, text
    if located:
        assert line is not None, text
    if line is not None and file == str(path):
        assert 1 <= line <= editor_line_count(raw) + 1, f"line {line} is outside the file: {text}"


# --- the mutation ------------------------------------------------------------------------------------

#: Characters people (and attackers) drop into a file.
CHARS = [*":-[]{},#&*!|>'\"%@`?.10 \t\n\r\\", "\x00", "\x1b", "\ufeff", "\u200b", "é", *HIDDEN_BREAKS]
#: Values dropped in for another: wrong types, huge or odd numbers, tags, anchors, structure.
VALUES = [
    "[]",
    "{}",
    "null",
    "~",
    "",
    "true",
    "no",
    "-1",
    "0",
    "-0.0",
    "1e999",
    ".nan",
    "-.inf",
    "6.096e1",
    "5E0",
    "99999999999999999999999999",
    "9" * 5000,
    "0x1F",
    "0b101",
    "1_000",
    "1:20",
    "2001-12-14",
    "=",
    "'text'",
    '"\\u0000"',
    '"a\\u2028b"',
    '"a\\nb"',
    "!!python/object/apply:os.system ['true']",
    "!!binary aGVsbG8=",
    "!!set {a, b}",
    '!!int ""',
    '!!float ""',
    '!!int "-"',
    "!!bool maybe",
    "!!float 3",
    "!custom x",
    "&anchor 3",
    "*anchor",
    "*undefined",
    "<<: {a: 1}",
    "[1, 2]",
    "[-1, 0]",
    "[1e3, 2]",
    "[[0, 0], [0, 1]]",
    "{cell: [0, 0]}",
    "{file: maps/x.txt}",
    "|\n  ..\n  .#",
    "'１２'",
    "\U0001f916",
    "?",
    "-",
    "k" * 2000,
]
_NUMBERS = ["-1", "0", "1", "7", "63", "64", str(10**30), "1e308", "4e6", "-0", "360", "2.5", "00", "1.5E1"]
_JUNK = ["\ufeff", *HIDDEN_BREAKS, "\u202e", "\u200b", "１", "\ud800", "é" * 50, "\x7f", "\x0c", "\x1b[2J"]


def mutate(text: str, data: Any) -> str:
    """``text`` with one to four edits drawn from a hypothesis ``data`` object: characters deleted,
    replaced or inserted, lines cut, doubled, swapped, dropped or re-indented, a value or a number
    swapped for a hostile one, an anchor and its alias, deep nesting, odd unicode, a long run."""
    for _ in range(data.draw(st.integers(1, 4), label="edits")):
        op = data.draw(st.sampled_from(sorted(_EDITS)), label="edit")
        text = _EDITS[op](text, data)
    return text


def _at(text: str, data: Any) -> int:
    return int(data.draw(st.integers(0, len(text)), label="at"))


def _line(lines: list[str], data: Any) -> int:
    return int(data.draw(st.integers(0, len(lines) - 1), label="line"))


def _char(data: Any) -> str:
    return str(data.draw(st.sampled_from(CHARS), label="char"))


def _edit_lines(text: str, data: Any, how: str) -> str:
    lines = text.split("\n")
    i, j = _line(lines, data), _line(lines, data)
    if how == "dup":
        lines.insert(i, lines[i])  # a `key: value` line doubled is a duplicate key
    elif how == "swap":
        lines[i], lines[j] = lines[j], lines[i]
    elif how == "drop":
        del lines[i]
    else:
        indent = data.draw(st.sampled_from(["", " ", "  ", "\t", "    "]), label="indent")
        lines[i] = indent + lines[i].lstrip()
    return "\n".join(lines)


def _value(text: str, data: Any) -> str:
    spots = [m.end() for m in re.finditer(r": |\[|, ", text)] or [len(text)]
    i = data.draw(st.sampled_from(spots), label="spot")
    end = i
    while end < len(text) and text[end] not in ",]}\n":
        end += 1
    return text[:i] + data.draw(st.sampled_from(VALUES), label="value") + text[end:]


def _number(text: str, data: Any) -> str:
    found = list(re.finditer(r"-?\d+(\.\d+)?", text))
    if not found:
        return text
    m = data.draw(st.sampled_from(found), label="number")
    return text[: m.start()] + data.draw(st.sampled_from(_NUMBERS), label="new") + text[m.end() :]


def _anchor(text: str, data: Any) -> str:
    lines = text.split("\n")
    i = _line(lines, data)
    if ": " in lines[i]:
        key, _, value = lines[i].partition(": ")
        lines[i] = f"{key}: &x {value}"
    pick = data.draw(st.sampled_from(["x: *x", "name: *x", "*y", "<<: *x", "<<: {a: 1}"]), label="alias")
    lines.insert(data.draw(st.integers(0, len(lines)), label="where"), pick)
    return "\n".join(lines)


def _nest(text: str, data: Any) -> str:
    depth = data.draw(st.sampled_from([5, 50, 400, 1200]), label="depth")
    opener, closer = data.draw(st.sampled_from([("[", "]"), ("{a: ", "}")]), label="brackets")
    i = _at(text, data)
    return text[:i] + opener * depth + "1" + closer * depth + text[i:]


def _delete(text: str, data: Any) -> str:
    i = _at(text, data)
    return text[:i] + text[i + 1 :]


def _insert(text: str, data: Any) -> str:
    i = _at(text, data)
    return text[:i] + _char(data) + text[i:]


def _replace(text: str, data: Any) -> str:
    i = _at(text, data)
    return text[:i] + _char(data) + text[i + 1 :]


def _unicode(text: str, data: Any) -> str:
    i = _at(text, data)
    return text[:i] + data.draw(st.sampled_from(_JUNK), label="junk") + text[i:]


def _long(text: str, data: Any) -> str:
    i = _at(text, data)
    return text[:i] + data.draw(st.sampled_from("a.# 9"), label="run") * 5000 + text[i:]


_EDITS = {
    "delete": _delete,
    "insert": _insert,
    "replace": _replace,
    "cut": lambda text, data: text[: _at(text, data)],
    "dup-line": lambda text, data: _edit_lines(text, data, "dup"),
    "swap-lines": lambda text, data: _edit_lines(text, data, "swap"),
    "drop-line": lambda text, data: _edit_lines(text, data, "drop"),
    "indent": lambda text, data: _edit_lines(text, data, "indent"),
    "value": _value,
    "number": _number,
    "anchor": _anchor,
    "nest": _nest,
    "unicode": _unicode,
    "long": _long,
}


# --- hostile strategies ------------------------------------------------------------------------------

hidden_breaks = st.sampled_from(sorted(HIDDEN_BREAKS))
#: A tagged scalar as YAML text: every tag, with texts its constructor may choke on.
tagged_scalars = st.builds(
    lambda tag, text: f"!!{tag} {json.dumps(text)}",
    st.sampled_from(["int", "float", "bool", "str", "null", "binary", "timestamp", "python/none", "merge"]),
    st.one_of(st.sampled_from(["", "-", "+", "maybe", "1e3", "0x", "0x1F", "0b2", "1:99", "9" * 5000, "."]), st.text()),
)


@st.composite
def exponent_numbers(draw: Any) -> tuple[str, float]:
    """A positive number written with an exponent the ways people write one (``6.096e1``, ``5E0``...)."""
    mantissa = draw(st.one_of(st.integers(1, 999).map(str), st.decimals("0.001", "999", places=3).map(str)))
    exponent = draw(st.integers(-3, 3))
    sign = draw(st.sampled_from(["", "+", "-"])) if exponent >= 0 else "-"
    text = f"{mantissa}{draw(st.sampled_from('eE'))}{sign}{abs(exponent)}"
    return text, float(text)


#: Key point names: mostly hostile (control characters, line breaks, ' -> ', spaces, backslashes).
key_point_names = st.one_of(
    st.text(max_size=12),
    st.builds(
        lambda a, bad, b: a + bad + b,
        st.text("abc ", max_size=3),
        st.sampled_from(["\x1b[31m", "\n", "\r", "\t", " -> ", "\\", " ", "\x00", "\x7f", *HIDDEN_BREAKS, ""]),
        st.text("xyz ", max_size=3),
    ),
)
#: Any JSON value, to put where a trace or checkpoint holds another.
json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)

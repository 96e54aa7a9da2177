"""Whatever the text, load_mission gives a Mission or one MissionError a user can act on, never another exception."""

from __future__ import annotations

import json
import re
from pathlib import Path
from unittest import mock

import pytest
import yaml
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from btnav.errors import MissionError
from btnav.formats import yamlspec
from btnav.formats.mission import MAX_GRID_CELLS, Mission, load_mission
from btnav.formats.yamlspec import HIDDEN_BREAKS
from tests.formats.fuzzing import (
    assert_refusal,
    exponent_numbers,
    hidden_breaks,
    key_point_names,
    mutate,
    tagged_scalars,
)
from tests.helpers import MISSIONS, fuzz_examples

EXAMPLES = [p.read_text() for p in sorted(MISSIONS.glob("*.yaml")) if "file:" not in p.read_text()]
PAPER = (MISSIONS / "paper.yaml").read_text()

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-(10**6), 10**6), st.floats(allow_nan=True), st.text(max_size=12)
)
documents = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=10), inner, max_size=5),
    max_leaves=20,
)


def load(folder: Path, raw: bytes) -> Mission | None:
    """Load ``raw`` as a mission: the Mission, or None after checking the refusal with the shared oracle."""
    path = folder / "m.yaml"
    path.write_bytes(raw)
    try:
        return load_mission(path)
    except MissionError as exc:
        assert_refusal(exc, path, raw)
        return None


def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@settings(max_examples=fuzz_examples(150))
@given(doc=documents)
def test_arbitrary_yaml_documents(tmp_path_factory, doc):
    """Arbitrary YAML data never escapes as anything but a MissionError."""
    load(folder(tmp_path_factory), yaml.safe_dump(doc).encode())


@settings(max_examples=fuzz_examples(300))
@given(base=st.sampled_from(EXAMPLES), data=st.data())
def test_mutated_example_missions(tmp_path_factory, base, data):
    """Example missions edited the ways people and attackers edit files never crash the loader."""
    load(folder(tmp_path_factory), mutate(base, data).encode("utf-8", "surrogatepass"))


@settings(max_examples=fuzz_examples(100))
@given(raw=st.binary(max_size=200))
def test_random_bytes(tmp_path_factory, raw):
    """Random bytes are refused with a MissionError a user can act on (or, rarely, are a mission)."""
    load(folder(tmp_path_factory), raw)


def _quoted_spans(text: str) -> list[tuple[int, int]]:
    events = yaml.parse(text, Loader=yaml.SafeLoader)
    return [(e.start_mark.index, e.end_mark.index) for e in events if getattr(e, "style", None) in ("'", '"')]


@settings(max_examples=fuzz_examples(150))
@given(data=st.data(), brk=hidden_breaks)
def test_a_hidden_line_break_outside_quotes_is_always_refused(tmp_path_factory, data, brk):
    """U+2028, U+2029 or U+0085 anywhere outside a quoted scalar (in a comment, before a setting) is refused
    at its own line and column, so what looks like a comment is never read as a setting."""
    spans = _quoted_spans(PAPER)
    i = data.draw(st.integers(0, len(PAPER)))
    assume(not any(start < i < end for start, end in spans))
    tail = data.draw(st.sampled_from(["", "behaviour: {obstacle_range_cm: 0.01}", "x"]))
    text = PAPER[:i] + brk + tail + PAPER[i:]
    path = folder(tmp_path_factory) / "m.yaml"
    path.write_text(text)
    with pytest.raises(MissionError) as info:
        load_mission(path)
    assert f"U+{ord(brk):04X}" in info.value.message, str(info.value)
    head = PAPER[:i]
    assert info.value.line == len(re.findall(r"\r\n|\r|\n", head)) + 1
    assert info.value.column == len(head) - max(head.rfind("\n"), head.rfind("\r"))


@pytest.mark.parametrize("brk", sorted(HIDDEN_BREAKS), ids=lambda c: f"U+{ord(c):04X}")
def test_a_hidden_line_break_inside_quotes_is_text(write_mission, brk):
    """Inside a quoted scalar a line separator is a character of the text (YAML folds NEL to a space), so
    the file is not refused for it: the name rule (one printable line) speaks instead."""
    path = write_mission(PAPER.replace("name: paper-figure", f'name: "paper{brk}figure"'))
    try:
        assert load_mission(path).name == "paper figure"
    except MissionError as exc:
        assert exc.field == "name" and "one line" in exc.message, str(exc)


@settings(max_examples=fuzz_examples(200))
@given(
    value=tagged_scalars,
    field=st.sampled_from(["map.cell_size_cm", "behaviour.forward_pwm", "planner.seed", "name", "start", "version"]),
)
def test_tagged_scalars_in_any_field(tmp_path_factory, value, field):
    """A tagged scalar (!!int "", !!bool maybe, !!float "-"...) loads or is refused in one line, never a crash."""
    text = _set_field(PAPER, field, value)
    load(folder(tmp_path_factory), text.encode("utf-8", "surrogatepass"))


def _set_field(text: str, field: str, value: str) -> str:
    """``text`` with ``field`` (``section.key`` or a top-level key) set to the YAML text ``value``."""
    section, _, key = field.rpartition(".")
    if not section:
        return re.sub(rf"^{key}: .*$", lambda _: f"{key}: {value}", text, count=1, flags=re.M)
    if section == "map":
        return re.sub(rf"^  {key}: .*$", lambda _: f"  {key}: {value}", text, count=1, flags=re.M)
    return text + f"{section}:\n  {key}: {value}\n"


@pytest.mark.parametrize("loader", [yaml.SafeLoader, getattr(yaml, "CSafeLoader", yaml.SafeLoader)], ids=["py", "c"])
@settings(max_examples=fuzz_examples(60))
@given(number=exponent_numbers())
def test_numbers_with_an_exponent_are_numbers(tmp_path_factory, loader, number):
    """``6.096e1``, ``5E0``, ``1.5e-3`` are numbers under libyaml and the pure-Python parser alike."""
    text, value = number
    with mock.patch.object(yamlspec, "_LOADER", loader):
        m = load(folder(tmp_path_factory), _set_field(PAPER, "map.cell_size_cm", text).encode())
    assert m is not None and m.cell_size_cm == value


@settings(max_examples=fuzz_examples(60))
@given(width=st.integers(1, 300), copies=st.integers(0, 3000))
def test_grid_rows_given_as_aliases(tmp_path_factory, width, copies):
    """A grid row repeated by alias (``[&r [...], *r, *r]``) is bounded by the values it expands to: it
    loads with the right shape when small, and is refused before any row is built when not."""
    row = "[" + ", ".join(["0"] * width) + "]"
    grid = f"[&r {row}" + ", *r" * copies + "]"
    text = re.sub(r"  grid: \|\n(    .*\n)+", lambda _: f"  grid: {grid}\n", PAPER)
    text = text.replace(
        "keypoints:\n  home: [9, 0]\n  a: [0, 7]\n  b: [4, 4]\n  c: [7, 7]\n", "keypoints:\n  home: [0, 0]\n"
    )
    m = load(folder(tmp_path_factory), text.encode())
    expanded = (copies + 1) * (width + 1)  # the grid's values with the aliases expanded; the file adds ~60
    if expanded + 100 <= yamlspec.MAX_VALUES and (copies + 1) * width <= MAX_GRID_CELLS:
        assert m is not None and m.grid.shape == (copies + 1, width)
    elif expanded > yamlspec.MAX_VALUES:
        assert m is None


@settings(max_examples=fuzz_examples(200))
@given(name=key_point_names)
def test_hostile_key_point_names(tmp_path_factory, name):
    """A key point name loads only as printable text on one line, trimmed, without ' -> ' or a backslash."""
    text = PAPER.replace("  b: [4, 4]", f"  {json.dumps(name)}: [4, 4]")
    m = load(folder(tmp_path_factory), text.encode("utf-8", "surrogatepass"))
    if m is not None:
        assert all(n and n.isprintable() and n == n.strip() and " -> " not in n and "\\" not in n for n in m.keypoints)

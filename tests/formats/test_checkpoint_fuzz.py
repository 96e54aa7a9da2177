"""Whatever a checkpoint or a trace holds, it is refused in one line or read into something the run can use.

A checkpoint with any field swapped for any JSON value either loads into a consistent state (the tour's
invariants hold) or is one StateError; a trace with any field of any record damaged, or any line
replaced, either replays or is one TraceError at a line of the file.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from btnav import api
from btnav.errors import StateError, TraceError
from btnav.formats.state import MAX_ELAPSED_S, parse_state
from btnav.tools.replay import Replayer
from tests.formats.fuzzing import assert_refusal, json_values, mutate
from tests.formats.test_state import GOOD, PAPER
from tests.helpers import MISSIONS, fuzz_examples

FIELDS = sorted(GOOD)


@settings(max_examples=fuzz_examples(300))
@given(
    changes=st.dictionaries(
        st.sampled_from([*FIELDS, "extra"]),
        json_values | st.sampled_from([["a", "b", "home"], ["home"], [], [0, 7], [9, 0], "success", 1e300, -1]),
        min_size=1,
        max_size=3,
    )
)
def test_a_checkpoint_with_any_field_changed_is_consistent_or_refused(changes):
    """Loaded checkpoints keep the tour's invariants; every other is one StateError naming the file."""
    data = {**GOOD, **changes}
    try:
        state = parse_state(data, PAPER, "s.json")
    except StateError as exc:
        assert_refusal(exc, "s.json", b"", located=False)
        assert str(exc).startswith("s.json: ")
        return
    assert not set(state.visited) & set(state.remaining)
    assert set(state.visited) | set(state.remaining) == set(PAPER.keypoints)
    assert not state.remaining or state.remaining[-1] == PAPER.start
    assert state.outcome is not None or state.remaining
    assert state.outcome != "success" or (not state.remaining and state.cell == PAPER.start_cell)
    assert PAPER.grid.is_free(state.cell) and 0 <= state.elapsed_s <= MAX_ELAPSED_S


@pytest.fixture(scope="module")
def trace_lines(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    folder = tmp_path_factory.mktemp("trace")
    api.run_mission(MISSIONS / "paper.yaml", trace=folder / "t.jsonl", state=folder / "s.json", max_time_s=3.0)
    return (folder / "t.jsonl").read_text().splitlines()


def replay_all(path: Path, raw: bytes) -> None:
    """Replay every tick of ``path``: fine, or one TraceError at a line of it."""
    try:
        for _ in Replayer(path).ticks():
            pass
    except TraceError as exc:
        assert_refusal(exc, path, raw)


@settings(max_examples=fuzz_examples(150))
@given(data=st.data(), value=json_values)
def test_a_trace_with_any_field_damaged(tmp_path_factory, trace_lines, data, value):
    """One field of one record (header, tick, event or end) set to any JSON value, or removed."""
    n = data.draw(st.integers(0, len(trace_lines) - 1))
    record = json.loads(trace_lines[n])
    key = data.draw(st.sampled_from(sorted(record)))
    if data.draw(st.booleans()):
        del record[key]
    else:
        record[key] = value
    lines = [*trace_lines[:n], json.dumps(record), *trace_lines[n + 1 :]]
    path = tmp_path_factory.mktemp("fuzz") / "t.jsonl"
    raw = ("\n".join(lines) + "\n").encode()
    path.write_bytes(raw)
    replay_all(path, raw)


@settings(max_examples=fuzz_examples(100))
@given(data=st.data())
def test_a_trace_with_any_line_edited(tmp_path_factory, trace_lines, data):
    """One line edited as the loader fuzz edits files (characters, nesting, long runs, odd unicode)."""
    n = data.draw(st.integers(0, len(trace_lines) - 1))
    lines = [*trace_lines[:n], mutate(trace_lines[n], data), *trace_lines[n + 1 :]]
    path = tmp_path_factory.mktemp("fuzz") / "t.jsonl"
    raw = "\n".join(lines).encode("utf-8", "surrogatepass") + b"\n"
    path.write_bytes(raw)
    replay_all(path, raw)

"""A trace stepped through once: any tick rebuilt exactly as the live view captured it, compactly."""

from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from btnav import api
from btnav.runner.loop import TickView
from btnav.tools.view import recording as recording_module
from btnav.tools.view.capture import Capture, TreeShape, capture
from btnav.tools.view.recording import DiffColumn, Recording
from tests.helpers import MISSIONS


@given(
    st.lists(st.lists(st.sampled_from(["a", "b", "c", 1, 2, None]), min_size=5, max_size=5), min_size=1, max_size=300)
)
def test_diff_column_gives_back_every_tuple(rows):
    """Whatever the tuples, the column gives back each one exactly, keyframes or not."""
    column = DiffColumn()
    for row in rows:
        column.append(tuple(row))
    assert [column.at(k) for k in range(len(rows))] == [tuple(r) for r in rows]


@pytest.fixture(scope="module")
def live_run(tmp_path_factory) -> tuple[str, list[Capture]]:
    """A mall run with obstacles, traced, and the view's capture of every tick."""
    tmp_path = tmp_path_factory.mktemp("recording")
    path = str(tmp_path / "mall.jsonl")
    caps: list[Capture] = []
    shapes: list[TreeShape] = []

    def on_tick(view: TickView) -> None:
        if not shapes:
            shapes.append(TreeShape.of(view.root))
        caps.append(capture(shapes[0], view.tick, view.now_s, None))

    api.run_mission(
        MISSIONS / "mall.yaml",
        scenario=MISSIONS / "scenarios" / "mall-crowd.yaml",
        trace=path,
        state=tmp_path / "mall.state.json",
        max_time_s=100,  # past the first wait for a person (81 s)
        on_tick=on_tick,
    )
    return path, caps


def test_every_tick_is_rebuilt_as_it_was_live(live_run, monkeypatch):
    """Statuses, feedback, command, cell and events at every tick match the live capture."""
    monkeypatch.setattr(recording_module, "KEY_EVERY", 16)  # many keyframes and diffs in a short run
    path, live = live_run
    rec = Recording(path)
    assert rec.ticks == len(live)
    for k, want in enumerate(live):
        got = rec.capture_at(k)
        for name in ("tick", "statuses", "feedback", "order", "command", "cell", "visited", "remaining", "events"):
            assert getattr(got, name) == getattr(want, name), f"tick {want.tick}: {name}"


def test_timeline_places_events_at_their_ticks(live_run):
    """The timeline lists each event with the tick it happened at, and the signals for the plot."""
    path, live = live_run
    rec = Recording(path)
    doc = json.loads(rec.timeline_bytes)
    assert doc["ticks"] == len(live) and doc["first_tick"] == 1 and doc["last_tick"] == len(live)
    assert any(e["kind"] == "wait" for e in doc["events"])
    for event in doc["events"]:
        seen = (event["time_s"], event["kind"], event["detail"])
        tick = event["tick"]
        assert seen in live[tick - 1].events and (tick == 1 or seen not in live[tick - 2].events)
    assert len(doc["series"]["tick"]) == len(doc["series"]["heading_deg"]) <= recording_module.SERIES_POINTS


def test_the_last_tick_carries_the_report(live_run):
    """The end line's report comes with the last tick only."""
    path, _ = live_run
    rec = Recording(path)
    assert rec.capture_at(rec.ticks - 1).end is not None
    assert rec.capture_at(rec.ticks - 2).end is None
    assert json.loads(rec.snapshot_bytes(rec.ticks - 1))["status"] == rec.end["status"]


def test_index_of_a_tick_number(live_run):
    """Tick numbers map to indices; numbers past either end go to the first or the last tick."""
    path, _ = live_run
    rec = Recording(path)
    assert rec.index_of(1) == 0 and rec.index_of(10) == 9
    assert rec.index_of(-5) == 0 and rec.index_of(10**9) == rec.ticks - 1


def test_a_recording_is_compact(live_run):
    """Per tick it keeps a handful of changed statuses and feedback, not the whole tree."""
    path, _ = live_run
    rec = Recording(path)
    changed = sum(len(d) for d in rec._feedback.diffs) + sum(len(d) for d in rec._statuses.diffs)
    assert changed / rec.ticks < 0.05 * len(rec.shape_at(0).nodes)


def test_a_resumed_trace_starts_a_new_tree(tmp_path):
    """A run stopped and resumed into the same trace: each part shows its own tree, the events of both."""
    path, state = tmp_path / "r.jsonl", tmp_path / "r.state.json"
    first = api.run_mission(MISSIONS / "paper.yaml", trace=path, state=state, max_time_s=20)
    assert first.status == "failure" and first.reason.startswith("out of time")  # --max-time: resumable
    api.run_mission(MISSIONS / "paper.yaml", trace=path, state=state, resume=True)
    rec = Recording(str(path))
    assert len(rec._shapes) == 2
    starts = rec._shapes[1][0]
    assert rec.shape_at(starts - 1) is not rec.shape_at(starts)
    assert [e["kind"] for e in rec.events].count("visited") == 4
    assert json.loads(rec.snapshot_bytes(rec.ticks - 1))["status"] == "success"

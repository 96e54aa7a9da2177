"""Reading traces back: a damaged trace that is still JSON (a missing field, a wrong type, a cell off the map,
deep nesting, huge numbers, a header naming a non-file) is one line ``FILE:LINE: error: ...``, exit 2, from
the reader, ``btnav replay`` and ``btnav map --trace``; a trace can come through a pipe."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from btnav import api
from btnav.errors import TraceError
from btnav.formats.trace import TraceReader
from btnav.tools.replay import Replayer
from tests.formats.hostile import Hostile, no_hang, probe
from tests.helpers import MISSIONS, REPO

PAPER = MISSIONS / "paper.yaml"
TICK = 10  # the line the damage goes on: a tick record


@pytest.fixture(scope="module")
def good_trace(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The lines of a real trace of the paper mission (5 s of it)."""
    folder = tmp_path_factory.mktemp("trace")
    api.run_mission(PAPER, trace=folder / "t.jsonl", state=folder / "s.json", max_time_s=5.0)
    lines = (folder / "t.jsonl").read_text().splitlines()
    assert json.loads(lines[TICK - 1])["type"] == "tick"
    return lines


def tick(change: Callable[[dict[str, Any]], object]) -> Callable[[list[str]], list[str]]:
    """A damage: the tick record on line TICK changed by ``change``."""

    def damage(lines: list[str]) -> list[str]:
        record = json.loads(lines[TICK - 1])
        change(record)
        return [*lines[: TICK - 1], json.dumps(record), *lines[TICK:]]

    return damage


def line(text: str) -> Callable[[list[str]], list[str]]:
    """A damage: line TICK replaced by ``text``."""
    return lambda lines: [*lines[: TICK - 1], text, *lines[TICK:]]


def header(**fields: object) -> Callable[[list[str]], list[str]]:
    """A damage: the header with ``fields`` replaced."""

    def damage(lines: list[str]) -> list[str]:
        return [json.dumps({**json.loads(lines[0]), **fields}), *lines[1:]]

    return damage


DAMAGED = [
    # red-team finding 14
    ("heading missing", tick(lambda r: r.pop("heading")), TICK, "tick record: 'heading' missing"),
    ("t missing", tick(lambda r: r.pop("t")), TICK, "tick record: 't' missing"),
    ("ticks a number", tick(lambda r: r.update(ticks=5)), TICK, "'ticks' is 5; expected a list of 2 whole numbers"),
    ("heading a word", tick(lambda r: r.update(heading="north")), TICK, "'heading' is \"north\""),
    ("cell a word", tick(lambda r: r.update(cell="x")), TICK, "'cell' is \"x\""),
    (
        "cell off the map",
        tick(lambda r: r.update(cell=[99, 99])),
        TICK,
        "cell [99, 99] is off the mission's 10 x 8 map",
    ),
    ("t a word", tick(lambda r: r.update(t="x")), TICK, "'t' is \"x\""),
    ("100 000 brackets", line("[" * 100_000), TICK, "not a trace record: nested too deeply"),
    ("5000-digit number", line('{"type": "tick", "i": ' + "9" * 5000 + "}"), TICK, "a number of 5000 digits"),
    ("mission a number", header(mission=5), 1, "header record: 'mission' is 5; expected text or null"),
    ("mission a list", header(mission=["a"]), 1, "header record: 'mission' is [\"a\"]"),
    # and more
    ("cell negative", tick(lambda r: r.update(cell=[-1, 0])), TICK, "cell [-1, 0] is off the mission's"),
    ("failing not names", tick(lambda r: r.update(failing=[[1]])), TICK, "'failing' is [[1]]"),
    ("failing unknown", tick(lambda r: r.update(failing=["wheels"])), TICK, "expected a list of compass, range"),
    ("cmd unknown", tick(lambda r: r.update(cmd="jump 0.5")), TICK, "'cmd' is \"jump 0.5\""),
    ("pwm over 1", tick(lambda r: r.update(cmd="forward 7")), TICK, "a motor command"),
    ("i zero", tick(lambda r: r.update(i=0)), TICK, "'i' is 0; expected a whole number >= 1"),
    ("t huge", tick(lambda r: r.update(t=1e300)), TICK, "'t' is 1e+300"),
    ("pose short", tick(lambda r: r.update(pose=[1, 2])), TICK, "'pose' is [1, 2]"),
    ("NaN", line('{"type": "tick", "t": NaN}'), TICK, "NaN is not a number a trace holds"),
    ("not an object", line("[1, 2]"), TICK, "each trace line is a JSON object"),
    ("unknown type", line('{"type": "boom"}'), TICK, 'unknown record type "boom"'),
    ("broken JSON", line('{"type": "tick", '), TICK, "not a trace record: Expecting property name"),
    ("resume bad state", line('{"type": "resume", "t": 1, "state": {"format": "x"}}'), TICK, "not a btnav state"),
    ("header hz huge", header(hz=1e300), 1, "'hz' is 1e+300"),
    ("header format", header(format="btnav-trace-1"), 1, 'a trace of format "btnav-trace-1"'),
    ("header resume bad", header(resume={"format": "btnav-state-2"}), 1, "the checkpoint the run resumed from"),
    ("no header", lambda lines: lines[1:], 1, "not a btnav trace (no header line)"),
    ("mission a FIFO", header(mission="f.yaml"), 1, "not a readable btnav mission (is a FIFO"),
    ("mission /dev/zero", header(mission="/dev/zero"), 1, "not a readable btnav mission (is a device"),
    ("mission a directory", header(mission="/tmp"), 1, "not a readable btnav mission (is a directory"),
    ("mission /etc/passwd", header(mission="/etc/passwd"), 1, "not a readable btnav mission; pass --mission"),
]


def damaged(folder: Path, lines: list[str], damage: Callable[[list[str]], list[str]]) -> Path:
    if not (folder / "f.yaml").exists():
        os.mkfifo(folder / "f.yaml")
    path = folder / "t.jsonl"
    path.write_text("\n".join(damage(lines)) + "\n")
    return path


@pytest.mark.parametrize(("name", "damage", "at", "words"), DAMAGED, ids=[d[0] for d in DAMAGED])
def test_a_damaged_trace_is_one_line_at_its_line(tmp_path, monkeypatch, good_trace, name, damage, at, words):
    """Replaying a damaged trace raises one TraceError ``FILE:LINE: error: ...`` at the damaged line."""
    monkeypatch.chdir(tmp_path)  # where a relative mission path in a header is looked up
    path = damaged(tmp_path, good_trace, damage)
    with pytest.raises(TraceError) as info, no_hang():
        for _ in Replayer(path).ticks():
            pass
    text = str(info.value)
    assert text.startswith(f"{path}:{at}: error: ") and words in text and len(text.splitlines()) == 1, text
    assert "root:" not in text  # nothing of a file that is not a mission is shown


CLI_CASES = ["heading missing", "cell off the map", "100 000 brackets", "5000-digit number", "mission a FIFO"]
#: ``map`` draws on the mission it is given, so a header naming another file does not matter to it.
CLI_RUNS = [(c, n) for n in CLI_CASES for c in ("replay", "map") if not (c == "map" and n.startswith("mission"))]


@pytest.mark.parametrize(("command", "name"), CLI_RUNS)
def test_replay_and_map_refuse_a_damaged_trace_under_a_memory_cap(tmp_path, good_trace, command, name):
    """``btnav replay`` and ``btnav map --trace``, in a fresh process with 768 MB: exit 2, one line."""
    _, damage, at, words = next(d for d in DAMAGED if d[0] == name)
    damaged(tmp_path, good_trace, damage)
    args = ("replay", "t.jsonl", "--tick", "30") if command == "replay" else ("map", str(PAPER), "--trace", "t.jsonl")
    result = probe(Hostile(name, lambda _: None, args, words), tmp_path)
    assert not result.timed_out and result.rc == 2, result.stderr
    assert result.stderr.startswith(f"t.jsonl:{at}: error: ") and words in result.stderr, result.stderr
    assert len(result.stderr.splitlines()) == 1


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_device_as_the_trace_is_refused_under_a_memory_cap(tmp_path, device):
    """``btnav replay /dev/zero`` read 2.7 GB then crashed: it is refused before reading."""
    result = probe(Hostile("device", lambda _: None, ("replay", device), "is a device"), tmp_path, memory_mb=512)
    assert (
        result.rc == 2
        and result.stderr
        == f"{device}: error: is a device, not a file; give the path of a trace written by btnav run --trace"
    )


def test_a_half_written_last_line_is_ignored(tmp_path, good_trace):
    """A run killed mid-write leaves half a line: the reader stops before it, without an error."""
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join(good_trace) + "\n" + good_trace[TICK - 1][:30])
    assert sum(1 for _ in TraceReader(path).records()) == len(good_trace) - 1


def test_a_trace_through_a_pipe(good_trace):
    """``btnav replay -`` reads the trace from a pipe, once, from the header to the last tick."""
    done = subprocess.run(
        [sys.executable, "-m", "btnav", "replay", "-", "--tick", "20"],
        input="\n".join(good_trace) + "\n",
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "tick 20 at" in done.stdout and "(matches)" in done.stdout


def test_the_records_can_be_read_again_from_a_file(tmp_path, good_trace):
    """A file (not a pipe) can be read twice: the second pass starts after the header again."""
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join(good_trace) + "\n")
    reader = TraceReader(path)
    assert list(reader.records()) == list(reader.records())

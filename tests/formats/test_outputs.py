"""What ``-o FILE`` may replace: never an input, a device, a FIFO or a file of another kind, on every command."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from btnav.cli import main
from btnav.errors import UsageError
from btnav.formats import outputs
from btnav.formats.outputs import check_output, kind_of_file
from tests.helpers import MISSIONS


@pytest.mark.parametrize(
    ("data", "kind"),
    [
        (b"", "empty"),
        (b"\x89MCAP0\r\n...", outputs.MCAP),
        (b"\x89PNG\r\n\x1a\n\x00\x00", outputs.PNG),
        (b"P5\n2 1\n255\n\x00\xfe", outputs.PGM),
        (b'<?xml version="1.0"?>\n<svg/>', outputs.XML),
        (b'digraph "t" {\n}\n', outputs.DOT),
        (b"..#\n#..\n", outputs.GRID),
        (b"image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", outputs.ROS_MAP),
        (b"robot:\n  dead_band_pwm: 0.2\nfaults: []\n", outputs.SCENARIO),
        (b"\xef\xbb\xbfname: x\nkeypoints: {home: [0, 0]}\n", outputs.MISSION),
        (b"[-] Mission paper\n    --> Watch sensors\n", outputs.TEXT),
        (b'{"format": "btnav-state-2", "visited": []}\n', outputs.CHECKPOINT),
        (b"\x00\x01\x02", outputs.BINARY),
    ],
)
def test_a_file_is_known_by_its_first_bytes(tmp_path: Path, data: bytes, kind: str) -> None:
    """Each kind an output may meet is told from the file's first bytes."""
    path = tmp_path / "f"
    path.write_bytes(data)
    assert kind_of_file(path) == kind


def test_a_trace_is_known_by_its_header(tmp_path: Path) -> None:
    """A btnav trace's header line makes it a trace; other JSON is text."""
    trace = tmp_path / "t.jsonl"
    trace.write_text('{"type": "header", "format": "btnav-trace-2", "digest": "ab"}\n')
    assert kind_of_file(trace) == outputs.TRACE
    trace.write_text('{"type": "something"}\n')
    assert kind_of_file(trace) == outputs.TEXT


def test_new_empty_and_same_kind_outputs_pass(tmp_path: Path) -> None:
    """A new path, an empty file and a file of the kind written may all be replaced."""
    check_output(tmp_path / "new.mcap", {outputs.MCAP})
    (tmp_path / "empty.mcap").write_bytes(b"")
    check_output(tmp_path / "empty.mcap", {outputs.MCAP})
    (tmp_path / "old.mcap").write_bytes(b"\x89MCAP0\r\n")
    check_output(tmp_path / "old.mcap", {outputs.MCAP})


def test_refusals_are_one_line_each(tmp_path: Path) -> None:
    """An input, a missing folder, a FIFO, a device and a file of another kind are each refused in one line."""
    mission = tmp_path / "m.yaml"
    mission.write_text("name: x\nkeypoints: {home: [0, 0]}\n")
    os.mkfifo(tmp_path / "fifo")
    cases = [
        (mission, {"mission": mission}, "is the mission file"),
        (tmp_path / "no" / "x.mcap", {}, "the folder"),
        (tmp_path / "fifo", {}, "is a FIFO"),
        (Path("/dev/null"), {}, "is a device"),
        (mission, {}, "holds a btnav mission, not an MCAP file; btnav never replaces it"),
    ]
    for path, inputs, words in cases:
        with pytest.raises(UsageError, match=words) as exc:
            check_output(path, {outputs.MCAP}, inputs=inputs)
        assert "\n" not in str(exc.value)


@pytest.fixture
def workspace(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    """A copy of the paper mission, a trace of it and an exported ROS map, in tmp_path."""
    mission = tmp_path / "m.yaml"
    mission.write_text((MISSIONS / "paper.yaml").read_text())
    assert main(["run", str(mission), "--trace", str(tmp_path / "t.jsonl"), "--speed", "1000"]) == 0
    assert main(["export-map", str(mission), "-o", str(tmp_path / "ros.yaml")]) == 0
    capsys.readouterr()
    return tmp_path


@pytest.mark.parametrize(
    ("args", "victim", "words"),
    [
        (["tree", "{m}", "--format", "xml", "-o", "{m}"], "m.yaml", "is the mission file"),
        (["map", "{m}", "--format", "text", "-o", "{m}"], "m.yaml", "is the mission file"),
        (["map", "{m}", "--format", "png", "-o", "{t}"], "t.jsonl", "holds a btnav trace, not a PNG image"),
        (["tree", "{m}", "--format", "dot", "-o", "{t}"], "t.jsonl", "holds a btnav trace"),
        (["import-map", "{ros}", "-o", "{m}"], "m.yaml", "holds a btnav mission, not a grid text file"),
        (["import-map", "{ros}", "-o", "{pgm}"], "ros.pgm", "holds a PGM image"),
        (["import-map", "{ros}", "-o", "{ros}"], "ros.yaml", "is the ROS map file"),
        (["export-map", "{m}", "-o", "{m}"], "m.yaml", "is the mission file"),
        (["export-map", "{m}", "-o", "{t}"], "t.jsonl", "holds a btnav trace, not a ROS map YAML"),
        (["export-trace", "{t}", "-o", "{m}"], "m.yaml", "holds a btnav mission, not an MCAP file"),
        (["export-trace", "{t}", "-o", "{t}"], "t.jsonl", "is the trace file"),
    ],
)
def test_no_command_replaces_its_input_or_a_foreign_file(
    workspace: Path, capsys: pytest.CaptureFixture[str], args: list[str], victim: str, words: str
) -> None:
    """`-o` naming the mission, the trace, the ROS map or its image is one line and exit 2, the file intact."""
    names = {"m": "m.yaml", "t": "t.jsonl", "ros": "ros.yaml", "pgm": "ros.pgm"}
    argv = [str(workspace / names[a[1:-1]]) if a.startswith("{") else a for a in args]
    before = (workspace / victim).read_bytes()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and "Traceback" not in err
    assert (workspace / victim).read_bytes() == before


def test_outputs_of_the_same_kind_are_replaced(workspace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Writing the same output twice replaces it: a picture, a tree, a grid, a ROS map."""
    m, ros = str(workspace / "m.yaml"), str(workspace / "ros.yaml")
    for argv in (
        ["map", m, "-o", str(workspace / "map.svg")],
        ["tree", m, "-o", str(workspace / "tree.txt")],
        ["import-map", ros, "--cell-size-cm", "60.96", "-o", str(workspace / "g.txt")],
        ["export-map", m, "-o", ros],
    ):
        assert main(argv) == 0 and main(argv) == 0, capsys.readouterr().err

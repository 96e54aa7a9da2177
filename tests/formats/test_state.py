"""Checkpoints: a tampered or damaged state file is refused in one line, never obeyed (every field's type and
range, visited and remaining disjoint and together the whole tour, home last, success only at home)."""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path
from typing import Any

import pytest

from btnav.errors import StateError
from btnav.formats.mission import load_mission
from btnav.formats.state import MAX_STATE_BYTES, MissionState, is_btnav_state, load_state, parse_state, save_state
from tests.formats.hostile import no_hang
from tests.helpers import MISSIONS, btnav

PAPER = load_mission(MISSIONS / "paper.yaml")  # home (9, 0); a (0, 7); b (4, 4); c (7, 7); a wall at (1, 2)
#: A real checkpoint's record: c and a visited, the robot at a facing forward, 20 s in.
GOOD = MissionState(
    mission_digest=PAPER.digest,
    mission_name=PAPER.name,
    visited=["c", "a"],
    remaining=["b", "home"],
    cell=(0, 7),
    facing="forward",
    elapsed_s=20.35,
    blocked={(3, 3): 70.0},
    totals={"ticks": 407, "cells_travelled": 16},
).to_json()
DROP = object()


def edited(**fields: Any) -> dict[str, Any]:
    """GOOD with ``fields`` replaced (``DROP`` removes one)."""
    data = copy.deepcopy(GOOD)
    for key, value in fields.items():
        if value is DROP:
            del data[key]
        else:
            data[key] = value
    return data


TAMPERED = [
    # red-team finding 17
    ("overlap", edited(remaining=["a", "b", "home"]), "'a' is both visited and remaining"),
    ("nothing remaining", edited(remaining=[]), "'home' is neither visited nor remaining"),
    ("only home", edited(visited=[], remaining=["home"]), "'a' is neither visited nor remaining"),
    ("home dropped", edited(remaining=["b"]), "'home' is neither visited nor remaining"),
    ("home first", edited(remaining=["home", "b"]), "remaining must end with the start 'home'"),
    ("twice", edited(remaining=["b", "b", "home"]), "remaining names a key point twice"),
    ("elapsed NaN", edited(elapsed_s=float("nan")), "elapsed_s is NaN; expected seconds from 0 to 1e+07"),
    ("elapsed negative", edited(elapsed_s=-1e9), "elapsed_s is -1000000000.0; expected seconds from 0"),
    ("elapsed huge", edited(elapsed_s=1e300), "elapsed_s is 1e+300"),
    ("elapsed text", edited(elapsed_s="20"), 'elapsed_s is "20"'),
    ("cell of three", edited(cell=[0, 7, 1]), "cell is [0, 7, 1]; expected [row, col], two whole numbers"),
    ("cell of booleans", edited(cell=[True, False]), "cell is [true, false]"),
    ("cell of texts", edited(cell=["0", "7"]), 'cell is ["0", "7"]'),
    ("cell of fractions", edited(cell=[0.9, 7.9]), "cell is [0.9, 7.9]"),
    ("visited a text", edited(visited="ca"), 'visited is "ca"; expected a list of key point names'),
    ("unknown field", edited(done=None), 'unknown field "done"'),
    # and more: each field's type and range
    ("not an object", [], "not a btnav state file"),
    ("no format", edited(format=DROP), "not a btnav state file"),
    ("old format", edited(format="btnav-state-1"), "a checkpoint of format btnav-state-1"),
    ("other mission", edited(mission_digest="0" * 64), "saved for mission 'paper-figure' from a different mission"),
    ("no digest", edited(mission_digest=DROP), "from a different mission file"),
    ("name not text", edited(mission_name=5), "mission_name is 5"),
    ("visited unknown", edited(visited=["c", "z"]), 'visited names "z", which is not a key point'),
    ("visited numbers", edited(visited=[1, 2]), "visited is [1, 2]"),
    ("remaining missing", edited(remaining=DROP), "remaining is null"),
    ("home visited early", edited(visited=["c", "home"], remaining=["a", "b", "home"]), "'home' is both"),
    ("cell off the map", edited(cell=[50, 2]), "cell [50, 2] is off this mission's 10 x 8 map"),
    ("cell negative", edited(cell=[-1, 0]), "cell [-1, 0] is off"),
    ("cell on a wall", edited(cell=[1, 2]), "cell [1, 2] is not a free cell"),
    ("facing unknown", edited(facing="up"), 'facing is "up"; expected one of forward, right, backward, left'),
    ("facing missing", edited(facing=DROP), "facing is null"),
    ("blocked not a list", edited(blocked={}), "blocked is {}"),
    ("blocked short", edited(blocked=[[1, 2]]), "blocked holds [1, 2]; expected [row, col, until_s]"),
    ("blocked off the map", edited(blocked=[[100, 2, 3.0]]), "blocked cell [100, 2] is off this mission's map"),
    ("blocked forever", edited(blocked=[[1, 2, float("inf")]]), "blocked holds [1, 2, Infinity]"),
    ("blocked in the past", edited(blocked=[[1, 2, -5.0]]), "until_s a time >= 0"),
    ("outcome unknown", edited(outcome="won"), 'outcome is "won"; expected null, success or failure'),
    ("success away from home", edited(visited=["c", "a", "b", "home"], remaining=[], outcome="success"), "not home"),
    ("success with work left", edited(outcome="success"), "outcome is success, yet key points remain"),
    ("done yet going on", edited(visited=["c", "a", "b", "home"], remaining=[], cell=[9, 0]), "nothing remains"),
    ("totals negative", edited(totals={"ticks": -1}), 'totals is {"ticks": -1}'),
    ("totals unknown", edited(totals={"x": 1}), "expected counts of ticks"),
    ("totals a list", edited(totals=[]), "totals is []"),
    ("totals boolean", edited(totals={"ticks": True}), "totals is"),
    ("totals huge", edited(totals={"ticks": 10**30}), "totals is"),
]


@pytest.mark.parametrize(("name", "data", "words"), TAMPERED, ids=[t[0] for t in TAMPERED])
def test_a_tampered_checkpoint_is_refused_in_one_line(name, data, words):
    """Each tampered field is refused, naming the file and what is wrong, in one line."""
    with pytest.raises(StateError) as info:
        parse_state(data, PAPER, "s.json")
    text = str(info.value)
    assert text.startswith("s.json: ") and words in text and len(text.splitlines()) == 1, text


def test_the_real_checkpoint_and_a_finished_one_load():
    """The untouched checkpoint loads as it was saved; so does a finished run's."""
    state = parse_state(GOOD, PAPER, "s.json")
    assert (state.visited, state.remaining, state.cell, state.blocked) == (
        ["c", "a"],
        ["b", "home"],
        (0, 7),
        {(3, 3): 70.0},
    )
    done = edited(visited=["c", "a", "b", "home"], remaining=[], cell=[9, 0], outcome="success")
    assert parse_state(done, PAPER, "s.json").outcome == "success"
    failed = edited(outcome="failure")
    assert parse_state(failed, PAPER, "s.json").outcome == "failure"


def write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize(
    ("raw", "words"),
    [
        (b"", "damaged JSON"),
        (b'{"format": "btnav-state-2", ', "damaged JSON: Expecting property name"),
        (b"[" * 100_000, "damaged JSON"),
        (b'{"x": ' + b"9" * 5000 + b"}", "a number of 5000 digits"),
        (b'{"x": NaN}', "NaN is not a number a checkpoint holds"),
        (b"\xff\xfe{}", "not UTF-8 text"),
        (b" " * (MAX_STATE_BYTES + 1), "is over the 1 MiB limit"),
    ],
    ids=["empty", "truncated", "deep", "digits", "nan", "binary", "too-big"],
)
def test_a_damaged_state_file_is_one_line(tmp_path, raw, words):
    """Files that are not checkpoints at all: one line each, never a Python repr or a traceback."""
    (tmp_path / "s.json").write_bytes(raw)
    with pytest.raises(StateError) as info:
        load_state(tmp_path / "s.json", PAPER)
    assert words in str(info.value) and len(str(info.value).splitlines()) == 1 and "Error(" not in str(info.value)


def test_a_state_file_that_is_not_a_file_is_refused(tmp_path):
    """A FIFO, a device or a directory is refused without reading (or blocking)."""
    os.mkfifo(tmp_path / "f.json")
    for path, words in [
        (tmp_path / "f.json", "is a FIFO"),
        (Path("/dev/zero"), "is a device"),
        (tmp_path, "directory"),
    ]:
        with pytest.raises(StateError, match=words), no_hang():
            load_state(path, PAPER)
        with no_hang():
            assert not is_btnav_state(path)


def test_a_saved_checkpoint_reads_back(tmp_path):
    """What save_state writes, load_state reads back field for field."""
    state = parse_state(GOOD, PAPER, "s.json")
    save_state(tmp_path / "s.json", state, durable=False)
    assert load_state(tmp_path / "s.json", PAPER) == state and is_btnav_state(tmp_path / "s.json")


@pytest.mark.parametrize(
    "name", ["overlap", "nothing remaining", "elapsed negative", "cell of fractions", "success away from home"]
)
def test_resume_refuses_a_tampered_checkpoint(tmp_path, name):
    """``btnav run --resume`` with a tampered checkpoint: one line on stderr, exit 2, the robot never moves."""
    data = next(t[1] for t in TAMPERED if t[0] == name)
    out = btnav("run", str(MISSIONS / "paper.yaml"), "--state", str(write(tmp_path, data)), "--resume")
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1 and out.stderr.startswith("btnav run: error: "), out.stderr
    assert out.stdout == ""

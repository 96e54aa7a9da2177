"""Checkpoints and resume, end to end: killed at random moments (the first seconds included), a resumed run
never visits twice, continues its own trace, replays tick for tick, and reports totals."""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from btnav.formats.mission import load_mission
from tests.helpers import MISSIONS, REPO, btnav, trace_records

MISSION = str(MISSIONS / "paper.yaml")


def start(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "btnav", "run", MISSION, *args],
        cwd=REPO,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def wait_for(path: Path, timeout_s: float = 20.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.01)


def kill_9(proc: subprocess.Popen[str], after_s: float) -> None:
    time.sleep(after_s)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()


@pytest.mark.parametrize("moment", range(8))
def test_kill_9_then_resume_visits_each_keypoint_once(tmp_path, moment):
    """SIGKILL at a random moment (from the very start), then --resume: home at the end, every key point once."""
    state = tmp_path / "state.json"
    proc = start("--state", str(state), "--speed", "20")
    wait_for(state)  # the first checkpoint is written when the run starts
    kill_9(proc, random.Random(moment).uniform(0.0, 1.5))
    saved = json.loads(state.read_text())
    resumed = btnav("run", MISSION, "--state", str(state), "--resume", "--json")
    if saved["outcome"] == "success":  # the first half got home before the kill
        assert resumed.returncode == 2 and "already finished" in resumed.stderr
        visited = saved["visited"]
    else:
        assert resumed.returncode == 0, resumed.stderr
        visited = json.loads(resumed.stdout)["visited"]
    mission = load_mission(MISSION)
    assert sorted(visited) == sorted(mission.keypoints) and visited[-1] == "home"
    assert visited[: len(saved["visited"])] == saved["visited"]


def test_a_kill_in_the_first_second_resumes(tmp_path):
    """Killed before the first key point, --resume finds a checkpoint at the start, not 'no saved progress'."""
    state = tmp_path / "state.json"
    proc = start("--state", str(state), "--realtime")
    wait_for(state)
    kill_9(proc, 0.2)
    assert json.loads(state.read_text())["visited"] == []
    resumed = btnav("run", MISSION, "--state", str(state), "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads(resumed.stdout)["visited"][-1] == "home"


def interrupted_run(tmp_path: Path, *extra: str) -> Path:
    """A run of the paper mission stopped after 20 s of mission time, with a trace."""
    trace = tmp_path / "t.jsonl"
    first = btnav("run", MISSION, "--trace", str(trace), "--max-time", "20", *extra)
    assert first.returncode == 1 and "out of time" in first.stdout
    return trace


def test_resume_with_the_same_trace_appends_and_replays(tmp_path):
    """--resume --trace T continues T after a resume line; replay --check passes on the whole file."""
    trace = interrupted_run(tmp_path)
    before = trace_records(trace, "tick")
    resumed = btnav("run", MISSION, "--trace", str(trace), "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    records = trace_records(trace)
    kinds = [r["type"] for r in records]
    assert kinds.count("resume") == 1 and kinds.count("end") == 2
    ticks = [r for r in records if r["type"] == "tick"]
    assert ticks[: len(before)] == before
    assert [r["i"] for r in ticks] == list(range(1, len(ticks) + 1))
    assert all(b["t"] <= a["t"] for b, a in zip(ticks, ticks[1:]))
    check = btnav("replay", str(trace), "--check")
    assert check.returncode == 0, check.stdout + check.stderr


def test_resumed_report_is_cumulative(tmp_path):
    """A resumed run's ticks, time and cells count both parts, with this part's own shown beside them."""
    trace = interrupted_run(tmp_path)
    first = trace_records(trace, "end")[0]["report"]
    resumed = json.loads(btnav("run", MISSION, "--trace", str(trace), "--resume", "--json").stdout)
    part = resumed["this_run"]
    assert resumed["ticks"] == first["ticks"] + part["ticks"]
    assert resumed["cells_travelled"] == first["cells_travelled"] + part["cells_travelled"]
    assert resumed["time_s"] >= first["time_s"] + part["time_s"] - 0.1
    text = btnav("run", MISSION, "--trace", str(tmp_path / "u.jsonl"), "--max-time", "20")
    assert "this run" not in text.stdout


def test_plain_resume_finds_the_checkpoint_beside_a_trace(tmp_path):
    """After a run with --trace, a plain --resume finds its checkpoint (and goes on with its trace)."""
    trace = interrupted_run(tmp_path)
    resumed = btnav("run", MISSION, "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    assert [r["type"] for r in trace_records(trace)].count("resume") == 1


def test_plain_resume_with_nothing_saved_says_where_it_looked(tmp_path):
    """No checkpoint anywhere: one line naming where it looked and what to pass."""
    out = btnav("run", MISSION, "--resume")
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "looked for" in out.stderr and "--state" in out.stderr


def test_resume_without_state_is_one_line(tmp_path):
    """--resume with an explicit checkpoint that is not there exits 2 with one line."""
    out = btnav("run", MISSION, "--state", str(tmp_path / "none.json"), "--resume")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "no saved progress" in out.stderr


def test_a_fresh_run_over_an_interrupted_checkpoint_is_refused(tmp_path):
    """A fresh run over an interrupted run's checkpoint needs --resume or --restart; after an end it needs neither."""
    state = tmp_path / "s.json"
    assert btnav("run", MISSION, "--state", str(state), "--max-time", "20").returncode == 1
    refused = btnav("run", MISSION, "--state", str(state))
    assert refused.returncode == 2 and "--resume" in refused.stderr and "--restart" in refused.stderr
    assert btnav("run", MISSION, "--state", str(state), "--restart").returncode == 0
    assert btnav("run", MISSION, "--state", str(state)).returncode == 0  # the last run ended: nothing to refuse


def test_a_checkpoint_in_use_is_refused(tmp_path):
    """Two runs of one checkpoint: the second is refused at once while the first holds it."""
    state = tmp_path / "s.json"
    first = start("--state", str(state), "--realtime")
    try:
        wait_for(state)
        second = btnav("run", MISSION, "--state", str(state), "--resume")
        assert second.returncode == 2 and "in use by another btnav run" in second.stderr
    finally:
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=20)


@pytest.mark.parametrize("where", ["folder", "missing", "proc", "mission", "device"])
def test_an_unusable_state_path_is_refused_before_the_robot_moves(tmp_path, where):
    """A folder, a missing folder, /proc, the mission or a device as --state: exit 2, one line, no ticks."""
    paths = {
        "folder": tmp_path,
        "missing": tmp_path / "no" / "s.json",
        "proc": Path("/proc/btnav-test.json"),
        "mission": Path(MISSION),
        "device": Path("/dev/null"),
    }
    trace = tmp_path / "t.jsonl"
    out = btnav("run", MISSION, "--state", str(paths[where]), "--trace", str(trace))
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert not trace.exists() or trace_records(trace, "tick") == []
    assert Path(MISSION).read_text().startswith("# yaml-language-server")


def test_a_trace_is_never_written_over_something_else(tmp_path):
    """--trace over the mission or a file that is not a trace is refused; an older trace needs --force."""
    other = tmp_path / "notes.txt"
    other.write_text("my notes\n")
    before = sorted(MISSIONS.iterdir())
    for target in (MISSION, str(other)):
        out = btnav("run", MISSION, "--trace", target)
        assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert other.read_text() == "my notes\n"
    assert sorted(MISSIONS.iterdir()) == before  # nothing left beside the mission (no checkpoint, no lock)
    trace = tmp_path / "t.jsonl"
    assert btnav("run", MISSION, "--trace", str(trace)).returncode == 0
    again = btnav("run", MISSION, "--trace", str(trace), "--restart")
    assert again.returncode == 2 and "--force" in again.stderr
    assert btnav("run", MISSION, "--trace", str(trace), "--force").returncode == 0


def test_a_symlinked_checkpoint_keeps_its_link(tmp_path):
    """A checkpoint reached through a symlink is written through it: the link stays a link."""
    real, link = tmp_path / "real.json", tmp_path / "link.json"
    real.write_text("")
    link.symlink_to(real)
    assert btnav("run", MISSION, "--state", str(link)).returncode == 0
    assert link.is_symlink() and json.loads(real.read_text())["outcome"] == "success"

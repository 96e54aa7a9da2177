"""Opening what people hand btnav: regular files only, never blocking, bounded; standard input as a stream."""

from __future__ import annotations

import os
import pty
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from btnav.errors import BtnavError, InputFileError
from btnav.formats.files import is_stdin, open_regular, read_bounded
from tests.formats.hostile import no_hang
from tests.helpers import MISSIONS, REPO


def refused(path: str | Path) -> str:
    """The message open_regular refuses ``path`` with."""
    with pytest.raises(InputFileError) as info, no_hang():
        open_regular(path, "mission YAML file", InputFileError).close()
    return str(info.value)


def test_a_fifo_is_refused_without_blocking(tmp_path: Path):
    """A FIFO with no writer would block an open() forever: it is refused at once, as a FIFO."""
    fifo = tmp_path / "f.yaml"
    os.mkfifo(fifo)
    assert refused(fifo) == "is a FIFO (named pipe), not a file; give the path of a mission YAML file"


def test_a_socket_a_device_and_a_directory_are_refused(tmp_path: Path):
    """Sockets, devices and directories are each named for what they are."""
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(tmp_path / "s"))
        assert refused(tmp_path / "s").startswith("is a socket")
    assert refused("/dev/null").startswith("is a device")
    assert refused("/dev/zero").startswith("is a device")
    assert refused(tmp_path).startswith("is a directory")
    assert refused(tmp_path / "missing.yaml").startswith("no such file")


def test_a_regular_file_through_a_link_opens(tmp_path: Path):
    """A symlink to a regular file is that file."""
    (tmp_path / "real.yaml").write_text("x: 1\n")
    (tmp_path / "link.yaml").symlink_to(tmp_path / "real.yaml")
    with open_regular(tmp_path / "link.yaml", "file", InputFileError) as f:
        assert f.read() == b"x: 1\n"


def test_read_bounded_refuses_a_file_over_the_limit(tmp_path: Path):
    """A file over the limit is refused, saying the limit in the units people use."""
    (tmp_path / "big").write_bytes(b"x" * 2049)
    with pytest.raises(BtnavError, match="is over the 2 KiB limit for a checkpoint"):
        read_bounded(tmp_path / "big", "checkpoint", 2048, InputFileError)
    assert read_bounded(tmp_path / "big", "checkpoint", 4096, InputFileError) == b"x" * 2049


def test_dash_and_dev_stdin_are_standard_input():
    """``-`` and ``/dev/stdin`` name standard input; nothing else does."""
    assert is_stdin("-") and is_stdin("/dev/stdin") and is_stdin(Path("/dev/stdin"))
    assert not is_stdin("./-") and not is_stdin("stdin")


def check(stdin: bytes | int, *args: str) -> subprocess.CompletedProcess[bytes]:
    """``btnav check ARGS`` with ``stdin`` (bytes through a pipe, or a file descriptor)."""
    return subprocess.run(
        [sys.executable, "-m", "btnav", "check", *args],
        input=stdin if isinstance(stdin, bytes) else None,
        stdin=stdin if isinstance(stdin, int) else None,
        capture_output=True,
        cwd=REPO,
        timeout=60,
    )


def test_a_mission_through_a_pipe():
    """``btnav check -`` reads the mission from a pipe (which a FIFO check would refuse)."""
    done = check((MISSIONS / "paper.yaml").read_bytes(), "-")
    assert done.returncode == 0, done.stderr


def test_a_mission_redirected_from_a_file():
    """``btnav check - < FILE`` reads the file."""
    with open(MISSIONS / "paper.yaml", "rb") as f:
        done = check(f.fileno(), "-")
    assert done.returncode == 0, done.stderr


def test_a_pipe_is_bounded_like_a_file():
    """Standard input is read up to the 32 MiB limit, never to the end of an endless stream."""
    done = check(b"#" * (33 << 20), "-")
    assert done.returncode == 2 and done.stderr.count(b"\n") == 1
    assert b"is over the 32 MiB limit" in done.stderr


def test_a_terminal_as_standard_input_is_refused():
    """``btnav check -`` on a terminal would wait for keys: it says to pipe a file in instead."""
    leader, follower = pty.openpty()
    try:
        done = check(follower, "-")
    finally:
        os.close(leader)
        os.close(follower)
    assert done.returncode == 2 and b"standard input is a terminal" in done.stderr


def test_a_mission_from_standard_input_finds_its_map_in_the_current_folder(tmp_path: Path):
    """A mission read from standard input finds its map file in the current folder (not in /dev)."""
    (tmp_path / "m.txt").write_text("....\n....\n")
    text = "map: {file: m.txt}\nkeypoints: {home: [0, 0]}\nstart: home\n"
    text += "bearings: {forward: 0, right: 90, backward: 180, left: 270}\n"
    done = subprocess.run(
        [sys.executable, "-m", "btnav", "check", "-"],
        input=text.encode(),
        capture_output=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        timeout=60,
    )
    assert done.returncode == 0, done.stderr

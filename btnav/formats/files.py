"""Opening the files people give btnav without being hung, exhausted or fooled by them.

Every file btnav reads is opened without blocking and must be a regular file (a FIFO, a device or a
socket would block or never end); its size is bounded before it is read. Every file btnav writes over
must be a regular file too: a checkpoint or a trace never replaces a device node. Standard input
(``-``, which the command line passes as ``/dev/stdin``) is the one stream allowed: a pipe or a
redirected file, read once and bounded like any file, never a terminal waiting for keys.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from btnav.errors import BtnavError

__all__ = ["STDIN", "describe_kind", "is_stdin", "open_regular", "read_bounded", "same_file"]

ErrorFactory = Callable[[str], BtnavError]
#: The path the command line gives for ``-``.
STDIN = "/dev/stdin"


def is_stdin(path: str | Path) -> bool:
    """True for ``-`` and ``/dev/stdin``: standard input, read as a stream."""
    return str(path) in ("-", STDIN)


def describe_kind(mode: int) -> str:
    """A user's word for a file that is not a regular file: 'a FIFO', 'a directory', 'a device'..."""
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def open_regular(path: str | Path, what: str, error: ErrorFactory) -> BinaryIO:
    """``path`` opened for reading in binary, refusing anything but a regular file without blocking on it.

    ``error(message)`` builds the exception for each way it can fail (missing, unreadable, a FIFO...).
    Standard input (:func:`is_stdin`) is opened as it is (a pipe too), unless it is a terminal.
    """
    if is_stdin(path):
        return _open_stdin(what, error)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except FileNotFoundError:
        raise error(f"no such file; give the path of a {what}") from None
    except IsADirectoryError:
        raise error(f"is a directory; give the path of a {what}") from None
    except PermissionError:
        raise error("cannot be read (permission denied)") from None
    except ValueError:  # a NUL byte or a lone surrogate: no file has that name
        raise error("no such file (the name holds characters no file name can)") from None
    except OSError as exc:  # a socket cannot be opened at all (ENXIO): say what it is
        mode = _mode(path)
        if mode is not None and not stat.S_ISREG(mode):
            raise error(f"is {describe_kind(mode)}, not a file; give the path of a {what}") from None
        raise error(f"cannot be read: {exc.strerror or exc}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise error(f"is {describe_kind(mode)}, not a file; give the path of a {what}")
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _open_stdin(what: str, error: ErrorFactory) -> BinaryIO:
    try:
        fd = os.dup(0)
    except OSError:
        raise error("standard input is closed") from None
    if os.isatty(fd):
        os.close(fd)
        raise error(f"standard input is a terminal; pipe a {what} in (btnav ... - < FILE)")
    os.set_blocking(fd, True)
    return os.fdopen(fd, "rb")


def read_bounded(path: str | Path, what: str, max_bytes: int, error: ErrorFactory) -> bytes:
    """The bytes of the regular file ``path``, refused when it holds more than ``max_bytes``."""
    with open_regular(path, what, error) as f:
        try:
            data = f.read(max_bytes + 1)
        except OSError as exc:
            raise error(f"cannot be read: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise error(f"is over the {_size(max_bytes)} limit for a {what}")
    return data


def same_file(a: str | Path, b: str | Path) -> bool:
    """True when ``a`` and ``b`` name the same existing file (through links too)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _mode(path: str | Path) -> int | None:
    try:
        return os.stat(path).st_mode
    except (OSError, ValueError):
        return None


def _size(n: int) -> str:
    for unit, size in (("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size and n % size == 0:
            return f"{n // size} {unit}"
    return f"{n}-byte"

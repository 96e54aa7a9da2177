"""Replacing a file whole or not at all: write a temporary file beside it, fsync, rename over it."""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def replacing(path: str | Path, durable: bool = True, shared: bool = False) -> Iterator[Path]:
    """A temporary path beside ``path``: write it in the block; on success it is renamed over ``path``
    (keeping ``path``'s permissions); on any error it is removed and ``path`` is untouched. A ``kill -9``
    leaves the old file or the new one, never half; with ``durable`` the file and its folder are also
    fsynced, so a power cut does too. The folder must exist. A new file is private (0600), or with
    ``shared`` gets what ``open()`` would give it (0666 less the umask), for maps and exports.
    """
    target = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    if shared:
        umask = os.umask(0o022)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        if durable:
            with open(tmp, "rb+") as f:
                os.fsync(f.fileno())
        with contextlib.suppress(OSError):
            os.chmod(tmp, stat.S_IMODE(target.stat().st_mode))
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    if not durable:
        return
    dir_fd = os.open(target.parent, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)

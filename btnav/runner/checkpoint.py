"""The run's checkpoint file: chosen, checked and locked before the robot moves, then written as it goes.

Before anything moves: a ``--state`` path that is a folder, a device, a file that is not a btnav
checkpoint, or one of the run's other files (mission, scenario, trace) is refused; so is a checkpoint
another btnav run holds (an exclusive ``flock`` for the whole run, on a lock file in the state folder),
and a fresh run over the checkpoint of an interrupted run, unless ``--resume`` or ``--restart`` says
what to do with it. A checkpoint away from the default folder leaves a note there, so that a plain
``--resume`` finds it.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import stat
from collections.abc import Mapping
from pathlib import Path

from btnav.errors import CheckpointError, StateError, UsageError
from btnav.formats.files import describe_kind, same_file
from btnav.formats.mission import Mission
from btnav.formats.state import (
    MissionState,
    default_state_path,
    is_btnav_state,
    load_state,
    safe_name,
    save_state,
    state_home,
)

__all__ = ["Checkpointer", "find_checkpoint"]


def _note_path(mission: Mission) -> Path:
    return state_home() / f"{safe_name(mission.name)}-{mission.digest[:12]}.where.json"


def find_checkpoint(mission: Mission) -> tuple[Path, str | None]:
    """Where a plain ``--resume`` looks: the default checkpoint, else the one a note in the default folder
    names (a run with ``--trace`` or ``--state``); returns the path and the trace it belongs to. A
    StateError says where it looked and what to pass when there is none."""
    default = default_state_path(mission, None)
    if default.exists():
        return default, None
    note = _note_path(mission)
    with contextlib.suppress(OSError, ValueError, TypeError):
        where = json.loads(note.read_text(encoding="utf-8"))
        state, trace = Path(where["state"]), where.get("trace")
        if state.exists():
            return state, trace if isinstance(trace, str) else None
    raise StateError(
        f"{mission.name}: no saved progress to resume: looked for {default} and for a note of another "
        f"checkpoint in {default.parent}; pass --state FILE (or --trace FILE) of the interrupted run, or run "
        "without --resume to start"
    )


class Checkpointer:
    """The checkpoint file of one run, locked for the run's duration; :meth:`close` releases it."""

    def __init__(self, path: Path, lock: int) -> None:
        self.path = path
        self._lock: int | None = lock

    @classmethod
    def open(
        cls,
        path: str | Path,
        mission: Mission,
        *,
        resume: bool,
        restart: bool,
        others: Mapping[str, str | Path | None],
        trace: str | Path | None = None,
    ) -> tuple[Checkpointer, MissionState | None]:
        """Check ``path``, lock it, and return the checkpointer with the state to resume from (or None)."""
        target = Path(path)
        label = f"--state {path}"
        for role, other in others.items():
            if other is not None and same_file(target, other):
                raise UsageError(f"{label} is the {role} file; give the checkpoint its own file")
        if target.exists():
            st = os.stat(target)
            if not stat.S_ISREG(st.st_mode):
                raise UsageError(f"{label} is {describe_kind(st.st_mode)}; give the path of a checkpoint file")
            if st.st_size and not is_btnav_state(target):
                raise UsageError(f"{label} exists and is not a btnav checkpoint; btnav never replaces it")
        folder = target.parent
        if target == default_state_path(mission, None):
            _make_folder(folder, label)
        elif not folder.is_dir():
            raise UsageError(f"{label}: the folder {folder} does not exist")
        lock = _lock(target, label)
        try:
            state = cls._prior(target, mission, resume=resume, restart=restart)
            if target != default_state_path(mission, None):
                _leave_note(mission, target, trace)
        except BaseException:
            os.close(lock)
            raise
        return cls(target, lock), state

    @staticmethod
    def _prior(target: Path, mission: Mission, *, resume: bool, restart: bool) -> MissionState | None:
        exists = target.exists() and target.stat().st_size > 0
        if resume:
            state = load_state(target, mission)
            if state.outcome == "success":
                raise StateError(f"{target}: the mission already finished; run without --resume to start again")
            return state
        if exists and not restart:
            try:
                state = load_state(target, mission)
            except StateError:
                return None  # another mission's or an old checkpoint: a fresh run may replace it
            if state.outcome is None:
                raise UsageError(
                    f"--state {target} holds an interrupted run of {mission.name} "
                    f"({len(state.visited)} of {len(mission.keypoints)} key points visited); "
                    "pass --resume to continue it or --restart to start again"
                )
        return None

    def save(self, state: MissionState, durable: bool = True) -> None:
        """Write ``state``; a failure is a CheckpointError (the runner stops the robot and says why)."""
        try:
            save_state(self.path, state, durable)
        except OSError as exc:
            raise CheckpointError(f"{self.path}: writing the checkpoint failed: {exc.strerror or exc}") from None

    def close(self) -> None:
        """Release the lock (idempotent)."""
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None


def _make_folder(folder: Path, label: str) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{label}: cannot create the folder {folder}: {exc.strerror or exc}") from None


def _lock_path(target: Path) -> Path:
    """Where the lock of a checkpoint lives: in the state folder's ``locks/``, named by the checkpoint's
    real path (so nothing is left beside the user's files), else beside the checkpoint."""
    name = hashlib.sha256(os.path.realpath(target).encode()).hexdigest()[:20] + ".lock"
    folder = state_home() / "locks"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return folder / name
    except OSError:
        return target.with_name(target.name + ".lock")


def _lock(target: Path, label: str) -> int:
    """An exclusive lock held for the run: a second run of the same checkpoint is refused at once."""
    try:
        fd = os.open(_lock_path(target), os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise UsageError(f"{label}: cannot write checkpoints here: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.read(fd, 32).decode(errors="replace").strip() or "?"
        os.close(fd)
        raise UsageError(f"{label} is in use by another btnav run (pid {holder}); wait for it or stop it") from None
    os.ftruncate(fd, 0)
    os.write(fd, str(os.getpid()).encode())
    return fd


def _leave_note(mission: Mission, state: Path, trace: str | Path | None) -> None:
    """Tell a later plain ``--resume`` where this run keeps its checkpoint (best effort)."""
    note = _note_path(mission)
    with contextlib.suppress(OSError):
        note.parent.mkdir(parents=True, exist_ok=True)
        where = {"state": str(state.resolve()), "trace": str(Path(trace).resolve()) if trace else None}
        note.write_text(json.dumps(where), encoding="utf-8")

"""The flight record of a run (format ``btnav-trace-2``): JSON Lines, written as the run goes and read
back as a stream, every record checked.

Lines: a ``header`` (what ran: the mission and its digest, scenario, seed, tick rate, driver, and the
checkpoint a resumed run started from), one ``tick`` per tick (the sensor frame, the believed cell and
pose, the simulator's true pose, the command, the running behaviour and its feedback), an ``event`` for
each wait, replan, visit or fault, a ``resume`` line where a resumed run continues its own trace, and an
``end`` line with the report (``cmd`` is ``stop``: the motors were stopped). ``docs/architecture.md``
shows each record. The writer flushes at least once a second of mission time and at every key point
(on a robot also fsyncing), so a power cut loses at most a second of it.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from btnav.errors import TraceError, TraceWriteError, UsageError
from btnav.formats.files import is_stdin, open_regular
from btnav.motion import parse_motion

__all__ = [
    "FORMAT",
    "TraceReader",
    "TraceWriter",
    "check_trace_target",
    "is_btnav_trace",
]

FORMAT = "btnav-trace-2"
#: The longest line a trace may hold (a tick line is a few hundred bytes; a replan's feedback a few KiB).
MAX_LINE_BYTES = 1 << 20
#: Mission times and tick rates beyond these are damage, not a run (no mission lasts 1e8 s or ticks at 1 MHz).
MAX_TIME_S = 1e8
MAX_HZ = 1e6
#: Flush the buffered lines at least this often, in mission time.
FLUSH_EVERY_S = 1.0
_SENSORS = frozenset({"compass", "range", "encoders"})


# --- writing ------------------------------------------------------------------------------------------


def is_btnav_trace(path: str | Path) -> bool:
    """True when ``path`` is a regular file whose first line is a btnav trace header (of any version)."""
    try:
        with open_regular(path, "trace", lambda m: TraceError(m)) as f:
            first = f.readline(MAX_LINE_BYTES)
        header = json.loads(first)
    except (OSError, ValueError, RecursionError, TraceError):
        return False
    return isinstance(header, dict) and header.get("type") == "header" and "digest" in header


def check_trace_target(path: str | Path, *, force: bool, not_one_of: Mapping[str, str | Path | None]) -> None:
    """Refuse a ``--trace`` path that would destroy something: one of the run's other files
    (``not_one_of`` maps a role such as 'mission' to its path), anything but a regular file, a file that
    is not a btnav trace, and an older trace unless ``force``. A new path or an empty file is fine."""
    from btnav.formats.outputs import TRACE, check_output  # outputs tells a trace by is_btnav_trace

    held = check_output(path, {TRACE}, inputs=not_one_of, option="--trace", what="trace")
    if held == TRACE and not force:
        raise UsageError(f"--trace {path} holds an older trace; pass --force to replace it")


class TraceWriter:
    """Writes trace records, buffered and flushed at least every ``FLUSH_EVERY_S`` of mission time, at
    key points (:meth:`flush`) and at the end; ``durable`` also fsyncs each flush (a robot's power cut).

    A write error raises :class:`TraceWriteError`; the runner then stops the robot and says why.
    ``next_i`` is the number the next tick gets (ticks are counted over the whole file, across resumes).
    """

    def __init__(self, path: str | Path, file: IO[str], *, durable: bool = False, next_i: int = 1) -> None:
        self.path = str(path)
        self._file = file
        self.durable = durable
        self.next_i = next_i
        self._lines: list[str] = []
        self._flushed_t = -math.inf

    @classmethod
    def create(cls, path: str | Path, header: Mapping[str, Any], *, durable: bool = False) -> TraceWriter:
        """A new trace at ``path`` (check it first with :func:`check_trace_target`), its header written."""
        writer = cls(path, _open(path, "w"), durable=durable)
        writer.write({"type": "header", "format": FORMAT, **header})
        writer.flush()
        return writer

    @classmethod
    def append(
        cls, path: str | Path, digest: str, resume: Mapping[str, Any], *, durable: bool = False
    ) -> tuple[TraceWriter, float]:
        """Continue the trace of an interrupted run of the mission with ``digest``: a half-written last line
        (a kill mid-write) is cut off, then a ``resume`` record is written. Returns the writer and the
        mission time of the trace's last tick (a resumed run's clock goes on from there)."""
        reader = TraceReader(path)
        if reader.header.get("digest") != digest:
            raise UsageError(f"--trace {path} is the trace of another mission (or of the mission before it changed)")
        last_i, last_t = 0, 0.0
        for _, record in reader.records():
            if record["type"] == "tick":
                last_i, last_t = record["i"], record["t"]
        try:
            os.truncate(path, reader.complete_bytes)
        except OSError as exc:
            raise TraceWriteError(f"{path}: cannot continue the trace: {exc.strerror or exc}") from None
        writer = cls(path, _open(path, "a"), durable=durable, next_i=last_i + 1)
        writer.write({"type": "resume", "t": max(last_t, float(resume["elapsed_s"])), "state": dict(resume)})
        writer.flush()
        return writer, last_t

    def write(self, record: Mapping[str, Any]) -> None:
        self._lines.append(json.dumps(record, separators=(",", ":"), allow_nan=False))

    def tick(self, record: dict[str, Any]) -> None:
        """Write one tick record, numbering it; flushes when a second of mission time has passed."""
        record["i"] = self.next_i
        self.next_i += 1
        self.write(record)
        if record["t"] - self._flushed_t >= FLUSH_EVERY_S:
            self.flush()
            self._flushed_t = record["t"]

    def flush(self) -> None:
        if self._lines:
            try:
                self._file.write("\n".join(self._lines) + "\n")
                self._file.flush()
                if self.durable:
                    os.fsync(self._file.fileno())
            except OSError as exc:
                raise TraceWriteError(f"{self.path}: writing the trace failed: {exc.strerror or exc}") from None
            self._lines.clear()

    def close(self) -> None:
        """Flush and close (idempotent)."""
        if self._file.closed:
            return
        try:
            self.flush()
        finally:
            self._file.close()


def _open(path: str | Path, mode: str) -> IO[str]:
    try:
        return open(path, mode, encoding="utf-8")  # noqa: SIM115 - closed by TraceWriter.close
    except OSError as exc:
        raise TraceWriteError(f"{path}: cannot write the trace: {exc.strerror or exc}") from None


# --- reading ------------------------------------------------------------------------------------------


@dataclass
class TraceReader:
    """A trace read back as a stream: :attr:`header` at once, then :meth:`records` one by one, each checked.

    A damaged record is a :class:`~btnav.errors.TraceError` ``FILE:LINE: error: ...``; a half-written last
    line (a run killed mid-write) is ignored. After :meth:`records` is exhausted, :attr:`complete_bytes`
    is the length of the file's whole lines. The file is read once, from the header to the last record,
    so a trace can come through a pipe (standard input).
    """

    path: str | Path

    def __post_init__(self) -> None:
        self.label = str(self.path)
        self.complete_bytes = 0
        self._stream: Iterator[tuple[int, dict[str, Any]]] | None = self._lines()
        first = next(self._stream, None)
        if first is None or first[1].get("type") != "header":
            raise self._error(1, "not a btnav trace (no header line); give a trace written by btnav run --trace")
        self.header = _check_header(first[1], lambda m: self._error(1, m))

    def _error(self, line: int, message: str) -> TraceError:
        return TraceError(f"{self.label}:{line}: error: {message}")

    def _lines(self) -> Iterator[tuple[int, dict[str, Any]]]:
        with open_regular(
            self.path, "trace written by btnav run --trace", lambda m: TraceError(f"{self.label}: error: {m}")
        ) as f:
            n = 0
            offset = 0
            while True:
                raw = f.readline(MAX_LINE_BYTES + 1)
                if not raw:
                    return
                n += 1
                whole = raw.endswith(b"\n")
                if len(raw) > MAX_LINE_BYTES:
                    raise self._error(n, f"a line longer than {MAX_LINE_BYTES >> 20} MiB; this is not a btnav trace")
                if not raw.strip():
                    offset += len(raw)
                    continue
                try:
                    record = json.loads(raw, parse_int=_parse_int, parse_float=_parse_float, parse_constant=_refuse)
                except (ValueError, RecursionError) as exc:
                    if not whole:  # the last line of a run that was killed mid-write
                        return
                    raise self._error(n, f"not a trace record: {_json_problem(exc)}") from None
                if not isinstance(record, dict):
                    raise self._error(n, "each trace line is a JSON object")
                if whole:
                    offset += len(raw)
                    self.complete_bytes = offset
                yield n, record
                if not whole:
                    return

    def records(self, shape: tuple[int, int] | None = None) -> Iterator[tuple[int, dict[str, Any]]]:
        """Every record after the header, with its line number, checked (with ``shape``, the rows and
        columns of the mission's map, each tick's cell is on it). The first call goes on from the header;
        a later one reads the file again (standard input can only be read once)."""
        lines, self._stream = self._stream, None
        if lines is None:
            if is_stdin(self.path):
                raise self._error(1, "standard input can be read once; save the trace to a file")
            lines = self._lines()
            next(lines, None)
        for n, record in lines:
            kind = record.get("type")
            check = _CHECKS.get(kind) if isinstance(kind, str) else None
            if check is None:
                raise self._error(n, f"unknown record type {_shown(kind)}; expected tick, event, resume or end")
            checked = check(record, lambda m, n=n: self._error(n, m))
            if (
                shape is not None
                and kind == "tick"
                and not all(0 <= v < size for v, size in zip(record["cell"], shape))
            ):
                raise self._error(
                    n, f"tick record: cell {record['cell']} is off the mission's {shape[0]} x {shape[1]} map"
                )
            yield n, checked


# --- checking records ---------------------------------------------------------------------------------


def _parse_int(text: str) -> int:
    if len(text.lstrip("-")) > 18:
        raise ValueError(f"a number of {len(text)} digits")
    return int(text)


def _parse_float(text: str) -> float:
    if len(text) > 40:
        raise ValueError(f"a number of {len(text)} characters")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text} is not a finite number")
    return value


def _refuse(text: str) -> Any:
    raise ValueError(f"{text} is not a number a trace holds")


def _json_problem(exc: BaseException) -> str:
    if isinstance(exc, RecursionError):
        return "nested too deeply"
    if isinstance(exc, json.JSONDecodeError):
        return f"{exc.msg} at column {exc.colno}"
    return str(exc)


def _shown(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


class _Fields:
    """Checks the fields of one record; each failure is one line naming the record and the field."""

    def __init__(self, record: dict[str, Any], what: str, error: Any) -> None:
        self.record, self.what, self.error = record, what, error

    def fail(self, name: str, expected: str) -> TraceError:
        value = self.record.get(name, None)
        got = "missing" if name not in self.record else f"is {_shown(value)}"
        error: TraceError = self.error(f"{self.what} record: {name!r} {got}; expected {expected}")
        return error

    def number(self, name: str, *, minimum: float | None = None, below: float | None = None, null: bool = False) -> Any:
        value = self.record.get(name)
        if value is None and null and name in self.record:
            return None
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if ok and minimum is not None:
            ok = float(value) >= minimum  # type: ignore[arg-type]
        if ok and below is not None:
            ok = float(value) < below  # type: ignore[arg-type]
        if not ok:
            bounds = [f">= {minimum:g}" if minimum is not None else "", f"< {below:g}" if below is not None else ""]
            shown = " and ".join(b for b in bounds if b)
            raise self.fail(name, f"a number {shown}".rstrip() + (" or null" if null else ""))
        return value

    def integer(self, name: str, minimum: int = 0) -> int:
        value = self.record.get(name)
        if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
            raise self.fail(name, f"a whole number >= {minimum}")
        return value

    def text(self, name: str, *, null: bool = False) -> Any:
        value = self.record.get(name)
        if not (isinstance(value, str) or (null and value is None and name in self.record)):
            raise self.fail(name, "text" + (" or null" if null else ""))
        return value

    def numbers(self, name: str, count: int, *, integers: bool = False, null: bool = False) -> Any:
        value = self.record.get(name)
        if value is None and null and name in self.record:
            return None
        kinds = (int,) if integers else (int, float)
        if not (
            isinstance(value, list)
            and len(value) == count
            and all(isinstance(v, kinds) and not isinstance(v, bool) for v in value)
        ):
            kind = "whole numbers" if integers else "numbers"
            raise self.fail(name, f"a list of {count} {kind}" + (" or null" if null else ""))
        return value


def _check_header(record: dict[str, Any], error: Any) -> dict[str, Any]:
    f = _Fields(record, "header", error)
    if record.get("format") != FORMAT:
        found = record.get("format", "btnav-trace-1 (btnav 0.1)")
        raise error(f"a trace of format {_shown(found)}; this btnav reads {FORMAT}")
    f.text("mission", null=True)
    f.text("digest")
    f.integer("seed")
    f.number("hz", minimum=1e-9, below=MAX_HZ)
    f.text("driver")
    if record.get("scenario") is not None:
        f.text("scenario")
    if record.get("resume") is not None and not isinstance(record["resume"], dict):
        raise f.fail("resume", "a checkpoint record or null")
    return record


def _check_tick(record: dict[str, Any], error: Any) -> dict[str, Any]:
    f = _Fields(record, "tick", error)
    f.integer("i", minimum=1)
    f.number("t", minimum=0, below=MAX_TIME_S)
    f.number("heading", minimum=0, below=360, null=True)
    f.number("range", minimum=0, null=True)
    f.numbers("ticks", 2, integers=True)
    failing = record.get("failing", [])
    if not isinstance(failing, list) or not all(isinstance(s, str) and s in _SENSORS for s in failing):
        raise f.fail("failing", "a list of compass, range, encoders")
    if not isinstance(record.get("answered", False), bool):
        raise f.fail("answered", "true or false (the planner's answer taken this tick)")
    f.numbers("cell", 2, integers=True)
    f.numbers("pose", 3, null=True)
    if "pose_sd_cm" in record:
        f.number("pose_sd_cm", minimum=0, null=True)
    f.numbers("true_pose", 3, null=True)
    try:
        parse_motion(f.text("cmd"))
    except ValueError:
        raise f.fail("cmd", "a motor command such as 'forward 0.6', 'forward 0.6 curve +0.10' or 'stop'") from None
    f.text("tip", null=True)
    f.text("msg")
    return record


def _check_event(record: dict[str, Any], error: Any) -> dict[str, Any]:
    f = _Fields(record, "event", error)
    f.number("t", minimum=0, below=MAX_TIME_S)
    f.text("kind")
    f.text("detail")
    return record


def _check_resume(record: dict[str, Any], error: Any) -> dict[str, Any]:
    f = _Fields(record, "resume", error)
    f.number("t", minimum=0, below=MAX_TIME_S)
    if not isinstance(record.get("state"), dict):
        raise f.fail("state", "the checkpoint the run resumed from")
    return record


def _check_end(record: dict[str, Any], error: Any) -> dict[str, Any]:
    f = _Fields(record, "end", error)
    f.text("cmd")
    if not isinstance(record.get("report"), dict):
        raise f.fail("report", "the run's report")
    return record


_CHECKS = {"tick": _check_tick, "event": _check_event, "resume": _check_resume, "end": _check_end}

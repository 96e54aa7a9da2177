"""Every error btnav raises on purpose; each also inherits the builtin it resembles."""

from __future__ import annotations


class BtnavError(Exception):
    """Base class of btnav's own errors."""


class MissionError(BtnavError, ValueError):
    """A mission or scenario file is wrong: carries where (file, line, column), which field, and why."""

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.field = field

    def __str__(self) -> str:
        """``PATH:LINE:COL: error: FIELD: message``, leaving out the parts that are unknown."""
        where = ":".join(str(p) for p in (self.file, self.line, self.column) if p is not None)
        what = f"{self.field}: {self.message}" if self.field else self.message
        line = f"{where}: error: {what}" if where else f"error: {what}"
        return line.replace("\r", "\\r").replace("\n", "\\n")  # always one line


class DriverError(BtnavError, IOError):
    """A sensor or actuator failed: the message names the part, its bus or pin, and the errno."""


class PlanningError(BtnavError, ValueError):
    """No route exists (a key point is unreachable) or a solver was asked for more than it can do."""

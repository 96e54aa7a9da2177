"""The motor command the tree writes to ``/cmd/motion`` and the motors carry out (no py_trees here)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Action = Literal["stop", "forward", "left", "right"]
ACTIONS: tuple[str, ...] = ("stop", "forward", "left", "right")


@dataclass(frozen=True)
class Motion:
    """One motor command: ``left``/``right`` rotate in place; ``pwm`` is the duty cycle in [0, 1]."""

    action: Action
    pwm: float = 0.0

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise ValueError(f"motion action {self.action!r} is not one of {', '.join(ACTIONS)}")
        if not 0.0 <= self.pwm <= 1.0:
            raise ValueError(f"motion pwm {self.pwm} is outside [0, 1]")

    def __str__(self) -> str:
        return "stop" if self.action == "stop" else f"{self.action} {self.pwm:g}"


STOP = Motion("stop", 0.0)

"""The motor command the tree writes to ``/cmd/motion`` and the motors carry out (no py_trees here)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Action = Literal["stop", "forward", "left", "right"]
ACTIONS: tuple[str, ...] = ("stop", "forward", "left", "right")


@dataclass(frozen=True)
class Motion:
    """One motor command: ``left``/``right`` rotate in place; ``pwm`` is the duty cycle in [0, 1].

    ``curve`` steers a forward drive as gpiozero's ``Robot.forward(curve_left=, curve_right=)`` does:
    above 0 the right wheel runs at ``pwm * (1 - curve)`` (the robot bears right), below 0 the left one at
    ``pwm * (1 + curve)`` (it bears left); 0 is straight, and the only value other actions take.
    """

    action: Action
    pwm: float = 0.0
    curve: float = 0.0

    def __post_init__(self) -> None:
        if self.action not in ACTIONS:
            raise ValueError(f"motion action {self.action!r} is not one of {', '.join(ACTIONS)}")
        if not 0.0 <= self.pwm <= 1.0:
            raise ValueError(f"motion pwm {self.pwm} is outside [0, 1]")
        if not -1.0 <= self.curve <= 1.0:
            raise ValueError(f"motion curve {self.curve} is outside [-1, 1]")
        if self.curve and self.action != "forward":
            raise ValueError(f"only a forward motion steers, not {self.action!r} (curve {self.curve})")

    def __str__(self) -> str:
        if self.action == "stop":
            return "stop"
        text = f"{self.action} {self.pwm:g}"
        return f"{text} curve {self.curve:+.2f}" if self.curve else text

    @property
    def mean_pwm(self) -> float:
        """The wheels' mean duty cycle (a steered drive slows one wheel): what draws the motors' current."""
        return 0.0 if self.action == "stop" else self.pwm * (1.0 - 0.5 * abs(self.curve))


def parse_motion(text: str) -> Motion:
    """The motion ``str(motion)`` wrote ("stop", "left 0.3", "forward 0.6 curve +0.10"); ValueError else."""
    words = text.split(" ")
    if words == ["stop"]:
        return STOP
    if len(words) == 2 or (len(words) == 4 and words[2] == "curve"):
        try:
            pwm = float(words[1])
            curve = float(words[3]) if len(words) == 4 else 0.0
        except ValueError:
            pass
        else:
            if words[0] in ACTIONS and words[0] != "stop":
                return Motion(words[0], pwm, curve)  # type: ignore[arg-type]
    raise ValueError(f"{text!r} is not a motor command such as 'forward 0.6', 'forward 0.6 curve +0.10' or 'stop'")


STOP = Motion("stop", 0.0)

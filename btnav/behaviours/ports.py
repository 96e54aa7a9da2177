"""A behaviour's parameters as ports: declared once per class, the mission's values as their defaults,
and an override per node (a keyword argument in Python, an attribute in a tree file).

A port is a value fixed when the tree is built, never a blackboard key read each tick: the behaviour
reads it with ``self.port(name)``, the tree stays deterministic, and replay has nothing more to record.
A tunable port takes its default, its documentation and its limits from a field of the mission's
``behaviour:`` section, so the mission file, ``btnav schema`` and the tree file check it the same way.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from btnav.formats.mission import BehaviourConfig, Mission
from btnav.formats.yamlspec import range_problem

__all__ = ["KEY_POINT", "Port", "PortValueError", "tunable"]

_LIMITS = ("minimum", "exclusive_minimum", "maximum", "exclusive_maximum")


class PortValueError(ValueError):
    """A port value of the wrong type or out of range; the message says what would be right."""


@dataclass(frozen=True)
class Port:
    """One input port: its name, its type (float or str), what it means, and where its default comes from."""

    name: str
    type: type
    doc: str
    field: str | None = None  #: the mission's ``behaviour:`` field giving the default; None: no default
    limits: Mapping[str, float] = dataclasses.field(default_factory=dict)

    def default(self, mission: Mission) -> Any:
        """The mission's value for this port, or None when it has none (the tree must give one)."""
        return getattr(mission.behaviour, self.field) if self.field is not None else None

    def check(self, value: object) -> Any:
        """``value`` as this port's type, or PortValueError."""
        if self.type is str:
            if not isinstance(value, str) or not value:
                raise PortValueError(f"expected a non-empty text, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise PortValueError(f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise PortValueError(f"expected a finite number, got {value!r}")
        if (problem := range_problem(float(value), self.limits)) is not None:
            raise PortValueError(problem)
        return float(value)

    def parse(self, text: str) -> Any:
        """The value written ``text`` in a tree file, checked."""
        if self.type is str:
            return self.check(text)
        try:
            number = float(text)
        except ValueError:
            raise PortValueError(f"expected a number, got {text!r}") from None
        return self.check(number)

    def text(self, value: Any) -> str:
        """``value`` as a tree file writes it (``repr`` keeps every digit of a float)."""
        if isinstance(value, str):
            return value
        short = f"{value:g}"
        return short if float(short) == value else repr(value)


_FIELDS = {f.name: f for f in dataclasses.fields(BehaviourConfig)}
_HINTS = typing.get_type_hints(BehaviourConfig)


def tunable(name: str, field_name: str) -> Port:
    """A number port whose default, documentation and limits are those of ``behaviour.<field_name>``."""
    spec = _FIELDS[field_name]
    if _HINTS[field_name] is not float:  # pragma: no cover - a programming error in a declaration
        raise TypeError(f"behaviour.{field_name} is not a number")
    limits = {k: float(spec.metadata[k]) for k in _LIMITS if k in spec.metadata}
    return Port(name, float, f"{spec.metadata['doc']} (behaviour.{field_name})", field_name, limits)


#: The key point a behaviour works toward; in the Visit subtree template it is ``{kp}``.
KEY_POINT = Port("kp", str, "the key point, a name from the mission's keypoints")

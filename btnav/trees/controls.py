"""BehaviorTree.CPP's control and decorator nodes that py_trees' XML parser does not know, as the py_trees
nodes that behave the same (its own ``Sequence``, ``Fallback`` and ``Inverter`` it builds itself).

BT.CPP's ``Sequence`` and ``Fallback`` resume a running child on the next tick, as py_trees' memory
composites do; the *reactive* ones tick every child from the first each time, as composites without
memory do. ``KeepRunningUntilFailure`` is py_trees' ``SuccessIsRunning``.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.ports import PortInformation, PortsMixin

__all__ = ["ForceFailure", "ForceSuccess", "KeepRunningUntilFailure", "NoPorts", "ReactiveFallback", "ReactiveSequence"]


class NoPorts(PortsMixin, register=False):
    """A node without ports that py_trees' XML parser can build (and so a blackboard client less)."""

    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def setup_ports(self, port_remappings: Any = None, subtree_namespace: str = "/", logger: Any = None) -> None:
        """Nothing to wire."""


class ReactiveSequence(NoPorts, py_trees.composites.Sequence):
    """Every child from the first on each tick; FAILURE at the first that fails."""

    def __init__(self, name: str, children: Any = None, *, behaviour_class_name: str | None = None) -> None:
        super().__init__(name=name, memory=False, children=children, behaviour_class_name=behaviour_class_name)


class ReactiveFallback(NoPorts, py_trees.composites.Selector):
    """Every child from the first on each tick; SUCCESS at the first that succeeds."""

    def __init__(self, name: str, children: Any = None, *, behaviour_class_name: str | None = None) -> None:
        super().__init__(name=name, memory=False, children=children, behaviour_class_name=behaviour_class_name)


class KeepRunningUntilFailure(NoPorts, py_trees.decorators.SuccessIsRunning):
    """RUNNING while the child succeeds or runs; FAILURE when it fails."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, *, behaviour_class_name: str | None = None):
        super().__init__(name=name, child=child, behaviour_class_name=behaviour_class_name)


class ForceSuccess(NoPorts, py_trees.decorators.FailureIsSuccess):
    """SUCCESS when the child ends, whichever way."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, *, behaviour_class_name: str | None = None):
        super().__init__(name=name, child=child, behaviour_class_name=behaviour_class_name)


class ForceFailure(NoPorts, py_trees.decorators.SuccessIsFailure):
    """FAILURE when the child ends, whichever way."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, *, behaviour_class_name: str | None = None):
        super().__init__(name=name, child=child, behaviour_class_name=behaviour_class_name)

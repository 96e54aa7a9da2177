"""The default mission tree's parts, as BehaviorTree.CPP XML elements: functions returning subtrees (py_trees'
idiom), each level readable on its own and each replaceable. A tree file (``tree:`` in a mission) is the
same document written by hand; :func:`btnav.trees.mission.mission_document` puts these parts together.

```
Visit {kp}                       visit(): the Visit subtree template, {kp} its key point
  Plan path to {kp}
  Follow leg to {kp}             follow_leg(): until the robot is at the key point, or a fault ends it
    At {kp}?                     in its cell, near the centre, and sure of it
    Step while no fault
      No fault?
      Step until arrived
        Step                     step()
          Relocalise             a full sweep when unsure, else nothing
          Align heading
          Drive or avoid         drive_or_avoid()
            Drive                the straight run, to its last cell's centre
            Wait for obstacle
            Recover              recover(recoveries)
              Find a way           Try right, Try left, Try back
              Replan
            Retry until timeout
  Mark {kp} visited
```

Every tunable port is written with the mission's value, so the file shows what the robot will do.
"""

from __future__ import annotations

from collections.abc import Sequence

from btnav.behaviours import (
    DEFAULT_RECOVERIES,
    AlignHeading,
    AtKeyPoint,
    Drive,
    Localise,
    MarkVisited,
    NoFault,
    ObstacleWait,
    PlanPath,
    Recovery,
    Relocalise,
    Replan,
    RetryUntilTimeout,
    WatchSensors,
)
from btnav.behaviours.base import MissionBehaviour
from btnav.formats.btxml import Element
from btnav.formats.mission import Mission
from btnav.trees.nodes import tag_of

__all__ = ["KP", "behaviour", "drive_or_avoid", "follow_leg", "recover", "sense", "step", "visit"]

#: The Visit template's key point, as its nodes refer to it.
KP = "{kp}"


def behaviour(cls: type[MissionBehaviour], mission: Mission, **ports: str) -> Element:
    """``cls``'s element: every tunable port with the mission's value, and ``ports`` as given."""
    tunables = {p.name: p.text(p.default(mission)) for p in cls.PORTS if p.field is not None}
    return Element(tag_of(cls), {**tunables, **ports})


def control(tag: str, name: str, *children: Element) -> Element:
    return Element(tag, {"name": name}, list(children))


def sense(mission: Mission) -> Element:
    """What runs every tick before any step, and always succeeds: where the robot is, and sensor checks."""
    return control("ReactiveSequence", "Sense", behaviour(Localise, mission), behaviour(WatchSensors, mission))


def recover(mission: Mission, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES) -> Element:
    """Find a free way with the first recovery that succeeds, then replan the rest of the tour from here."""
    find = control("Fallback", "Find a way", *(behaviour(r, mission) for r in recoveries))
    return control("Sequence", "Recover", find, behaviour(Replan, mission))


def drive_or_avoid(mission: Mission, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES) -> Element:
    """Drive the straight run; if blocked, wait; if it stays, recover; if every way is blocked, retry later."""
    return control(
        "Fallback",
        "Drive or avoid",
        behaviour(Drive, mission),
        behaviour(ObstacleWait, mission),
        recover(mission, recoveries),
        behaviour(RetryUntilTimeout, mission),
    )


def step(mission: Mission, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES) -> Element:
    """One straight run of the leg: find itself again if unsure, align to the run, then drive or avoid."""
    return control(
        "Sequence",
        "Step",
        behaviour(Relocalise, mission),
        behaviour(AlignHeading, mission),
        drive_or_avoid(mission, recoveries),
    )


def follow_leg(mission: Mission, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES) -> Element:
    """Step after step until the robot is at the key point; FAILURE when a step fails or a fault ends the mission."""
    go_on = control(
        "ReactiveSequence",
        "Step while no fault",
        behaviour(NoFault, mission),
        control("KeepRunningUntilFailure", "Step until arrived", step(mission, recoveries)),
    )
    return control("ReactiveFallback", f"Follow leg to {KP}", behaviour(AtKeyPoint, mission, kp=KP), go_on)


def visit(mission: Mission, recoveries: Sequence[Recovery] = DEFAULT_RECOVERIES) -> Element:
    """The Visit subtree template: plan a leg to the key point ``{kp}``, follow it, and record the visit."""
    return control(
        "Sequence",
        f"Visit {KP}",
        behaviour(PlanPath, mission, kp=KP),
        follow_leg(mission, recoveries),
        behaviour(MarkVisited, mission, kp=KP),
    )

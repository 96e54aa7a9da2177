"""The mission's behaviours: py_trees leaves that read and write the blackboard, nothing else."""

from btnav.behaviours.guards import AtKeyPoint, NoFault
from btnav.behaviours.localise import Localise, Relocalise
from btnav.behaviours.navigation import AlignHeading, Drive, MarkVisited, PlanPath
from btnav.behaviours.obstacles import ObstacleWait, Replan, RetryUntilTimeout
from btnav.behaviours.recoveries import DEFAULT_RECOVERIES, Recovery, TryBack, TryLeft, TryRight, TryTurn
from btnav.behaviours.sensing import WatchSensors

__all__ = [
    "DEFAULT_RECOVERIES",
    "AlignHeading",
    "AtKeyPoint",
    "Drive",
    "Localise",
    "MarkVisited",
    "NoFault",
    "ObstacleWait",
    "PlanPath",
    "Recovery",
    "Relocalise",
    "Replan",
    "RetryUntilTimeout",
    "TryBack",
    "TryLeft",
    "TryRight",
    "TryTurn",
    "WatchSensors",
]

"""The mission's behaviours: py_trees leaves that read and write the blackboard, nothing else."""

from btnav.behaviours.navigation import AlignHeading, DriveOneCell, FollowLeg, MarkVisited, PlanPath
from btnav.behaviours.obstacles import ObstacleWait, Replan, RetryUntilTimeout, TryBack, TryLeft, TryRight, TryTurn

__all__ = [
    "AlignHeading",
    "DriveOneCell",
    "FollowLeg",
    "MarkVisited",
    "ObstacleWait",
    "PlanPath",
    "Replan",
    "RetryUntilTimeout",
    "TryBack",
    "TryLeft",
    "TryRight",
    "TryTurn",
]

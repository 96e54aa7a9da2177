"""What every mission behaviour shares: declared, typed blackboard access, its parameters as ports, the
motor command, the blocked rule against the static map, and failing with a fault that ends the mission."""

from __future__ import annotations

import math
from typing import Any, TypeVar, cast

import py_trees
from py_trees.common import Access, Status
from py_trees.ports import CONST_PREFIX, PortInformation, PortsMixin, decode_const_value

from btnav import blackboard as bb
from btnav.behaviours.geometry import is_blocked, straight_run, toward_centre
from btnav.behaviours.ports import Port, PortValueError
from btnav.behaviours.turning import TURN_PORTS, Turner, TurnParams, TurnState, TurnStep, adapt_gain
from btnav.blackboard import Key, ObstacleSeen
from btnav.formats.mission import Mission
from btnav.motion import STOP, Action, Motion
from btnav.planning.astar import astar
from btnav.planning.grid import Cell, step, turn

__all__ = [
    "CENTRE_SHARE",
    "CLAIM_FLOOR_CM",
    "CLAIM_NATS",
    "EDGE_MARGIN_CELLS",
    "ECHO_HOLD_S",
    "EXPLAINED_MIN",
    "FIX_CELLS",
    "LEASH_SDS",
    "SURE_SDS",
    "TURN_READS",
    "TURN_WRITES",
    "MissionBehaviour",
    "claim_gaps",
    "leash_at",
    "spread_gaps",
    "confirmed",
    "surely_in_cell",
]

T = TypeVar("T")

#: A missed echo this soon after an obstacle was seen on the same step is a dropout, not a clear way.
ECHO_HOLD_S = 0.5
#: The turn rate is judged only this far from the target (nearer, the turn slows down on purpose), and
#: only once the turn has gone on this long (the measured rate, smoothed over a quarter second, lags it).
SPEED_JUDGED_DEG = 30.0
RATE_SETTLED_S = 0.5
#: A reading the static map explains with at least this probability (given the belief) is a wall where
#: the map has one, a position fix; below it, something the map does not have is in the way.
EXPLAINED_MIN = 0.5


#: What :meth:`MissionBehaviour.turn` reads and writes: a behaviour that turns lists these among its own.
TURN_READS: tuple[Key[Any], ...] = (
    bb.HEADING_DEG,
    bb.POSE,
    bb.NOW_S,
    bb.TICKS,
    bb.TURN_GAIN,
    bb.TURN_RATE_DEG_S,
    bb.MIN_TURN_PWM,
)
TURN_WRITES: tuple[Key[Any], ...] = (bb.MOTION, bb.TURN_GAIN, bb.MIN_TURN_PWM)


#: The robot is surely in a cell when its belief lies this many spreads inside it on both axes (2: the
#: truth is outside with a chance of 2 % per axis, if the spread is honest).
SURE_SDS = 2.0
#: ... the spread taken as at least this: what the filter's own spread leaves out (a model that is not
#: quite the robot), so that a belief sure of itself still keeps off the cell's edge before it claims it.
CLAIM_FLOOR_CM = 5.0
#: ... and a reading the map explained (a position fix) within this many cells of driving ...
FIX_CELLS = 1.5
#: ... or, on the way back from a trip to fetch one (``/robot/fix_leash``), this many spreads inside the
#: cell along an axis whose fix is older than that: the wheels alone carried the belief there, and what the
#: filter's spread leaves out of a slipping robot's wheels grows with the driving (three of five false
#: successes of the budget robot's soak were trip returns claimed 2.1-3.3 spreads off the truth; 3 spreads
#: cost the paper robot 12 of its 163 true successes on the soak's 200 cases, 2.5 with the carried leash none).
LEASH_SDS = 2.5
#: ... and the readings of that driving fitting the belief better by this many nats (20 : 1) on each axis
#: than the same belief moved this share of a cell past the cell's nearer edge (``/robot/edge_nats``): a
#: belief sure of itself, a third of a cell off, claimed key points from beside them (every false success
#: of the soak was one), and the readings it had said as much.
CLAIM_NATS = 3.0
EDGE_MARGIN_CELLS = 0.05
#: A belief spread across the way is judged against walls up to this many cells to either side (as far as
#: SURE_SDS spreads reach): the robot may truly be there.
BESIDE_MAX_CELLS = 4
#: At a leg's end the robot drives on toward the cell's centre while it is further than this share of a
#: cell from it on either axis.
CENTRE_SHARE = 0.1


def surely_in_cell(
    mission: Mission,
    offset_cm: tuple[float, float],
    sd_rc_cm: tuple[float, float],
    lost_s: float,
    fix_cm: tuple[float, float],
    leash_cm: float = 0.0,
    edge_nats: tuple[float, float] | None = None,
) -> bool:
    """Whether a belief ``offset_cm`` from a cell's centre, spread ``sd_rc_cm`` along rows and columns (at
    least ``CLAIM_FLOOR_CM``), puts the robot surely inside that cell: what a visit needs before it is claimed.
    The map must fit the readings (``lost_s`` 0) and have confirmed the belief on both axes with a position
    fix within ``FIX_CELLS`` of driving (``fix_cm``, along rows and columns; ``leash_cm`` more on the way
    back from a trip to fetch one): a robot carried off while it stood, and driven on where nothing is
    within reach, is as sure of itself as ever, and wrong. The readings of that driving must also rule out
    the cells next door (``edge_nats``, when the filter weighed them: see :data:`CLAIM_NATS`)."""
    return lost_s == 0.0 and not any(claim_gaps(mission, offset_cm, sd_rc_cm, fix_cm, leash_cm, edge_nats))


def claim_gaps(
    mission: Mission,
    offset_cm: tuple[float, float],
    sd_rc_cm: tuple[float, float],
    fix_cm: tuple[float, float],
    leash_cm: float = 0.0,
    edge_nats: tuple[float, float] | None = None,
) -> tuple[bool, bool]:
    """Along which axes (rows, columns) the belief falls short of a claim (see :func:`surely_in_cell`): too
    near the cell's edge for its spread (``LEASH_SDS`` of it along an axis whose fix is older than
    ``FIX_CELLS``), not confirmed by a fix within ``FIX_CELLS`` (+ ``leash_cm``) of
    driving, or not ruling out the cell next door (``edge_nats`` under :data:`CLAIM_NATS`; None: not
    weighed)."""
    limit = fix_limit_cm(mission, leash_cm)
    nats = edge_nats if edge_nats is not None else (math.inf, math.inf)
    fresh = fix_limit_cm(mission)
    sds = tuple(LEASH_SDS if fix > fresh else SURE_SDS for fix in fix_cm)
    gaps = spread_gaps(mission, offset_cm, sd_rc_cm, sds)
    row, col = (wide or fix > limit or n < CLAIM_NATS for wide, fix, n in zip(gaps, fix_cm, nats))
    return row, col


def spread_gaps(
    mission: Mission,
    offset_cm: tuple[float, float],
    sd_rc_cm: tuple[float, float],
    sds: tuple[float, ...] = (SURE_SDS, SURE_SDS),
) -> tuple[bool, bool]:
    """Along which axes (rows, columns) the belief is too near the cell's edge for its spread to claim it,
    ``sds`` spreads inside the cell on each (the first half of :func:`claim_gaps`: what a sweep cannot mend
    where no wall is in reach)."""
    half = 0.5 * mission.cell_size_cm
    row, col = (abs(o) + k * math.hypot(sd, CLAIM_FLOOR_CM) >= half for o, sd, k in zip(offset_cm, sd_rc_cm, sds))
    return row, col


def leash_at(leash: tuple[Cell, float] | None, cell: Cell) -> float:
    """The driving since a fix that ``/robot/fix_leash`` allows a claim of ``cell`` beyond ``FIX_CELLS``."""
    return leash[1] if leash is not None and leash[0] == cell else 0.0


def confirmed(mission: Mission, lost_s: float, fix_cm: tuple[float, float], leash_cm: float = 0.0) -> bool:
    """Whether the map fits the readings (``lost_s`` 0) and confirmed the belief on both axes within
    ``FIX_CELLS`` (+ ``leash_cm``) of driving (``fix_cm``, along rows and columns)."""
    return lost_s == 0.0 and max(fix_cm) <= fix_limit_cm(mission, leash_cm)


def fix_limit_cm(mission: Mission, leash_cm: float = 0.0) -> float:
    """How far the robot may have driven since a position fix for the map to still confirm its belief."""
    return FIX_CELLS * mission.cell_size_cm + leash_cm


class MissionBehaviour(PortsMixin, py_trees.behaviour.Behaviour, register=False):
    """A behaviour of a mission: ``READS`` / ``WRITES`` name the keys it may touch (shown in renderings),
    ``PORTS`` its parameters (py_trees' typed input ports), read with :meth:`port`.

    A port's value is the mission's (``Port.field`` of its ``behaviour:`` section) unless the node is given
    its own: ``ObstacleWait(mission, wait_s=8)`` in Python, ``<ObstacleWait wait_s="8"/>`` in a tree file.
    ``NAME`` is the node's name when none is given; it may mention ports, as ``"Plan path to {kp}"``.
    """

    READS: tuple[Key[Any], ...] = ()
    WRITES: tuple[Key[Any], ...] = ()
    PORTS: tuple[Port, ...] = ()
    NAME = ""
    INPUT_PORTS: dict[str, PortInformation] = {}
    OUTPUT_PORTS: dict[str, PortInformation] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Declare ``PORTS`` to py_trees as the class's input ports (and register it under its class name)."""
        cls.INPUT_PORTS = {
            p.name: PortInformation(data_type=p.type, required=p.field is None, description=p.doc) for p in cls.PORTS
        }
        cls.OUTPUT_PORTS = {}
        super().__init_subclass__(**kwargs)

    def __init__(
        self, mission: Mission, name: str | None = None, *, behaviour_class_name: str | None = None, **ports: Any
    ) -> None:
        self.mission = mission
        self.port_values: dict[str, Any] = {p.name: p.default(mission) for p in self.PORTS if p.field is not None}
        for port, value in ports.items():
            self.port_values[port] = self.declared(port).check(value)
        if name is None:
            try:
                name = self.NAME.format(**self.port_values)
            except KeyError as exc:
                raise TypeError(f"{type(self).__name__} needs its port {exc.args[0]}") from None
        super().__init__(name=name, behaviour_class_name=behaviour_class_name)
        self.board = self.attach_blackboard_client(name=name)
        for key in self.READS:
            if key not in self.WRITES:
                self.board.register_key(key.path, access=Access.READ)
        for key in self.WRITES:
            self.board.register_key(key.path, access=Access.WRITE)
        self._writable = frozenset(key.path for key in self.WRITES)
        self._readable = frozenset(key.path for key in self.READS) | self._writable

    def rename(self, name: str) -> None:
        """Give the node its name after py_trees' XML parser made it (and its blackboard client, which
        renderings show by name)."""
        self.name = name
        # A Client takes its attributes as blackboard keys, and cannot unregister a key it both reads and
        # writes (py_trees 2.6): set its name as its own constructor does.
        object.__setattr__(self.board, "name", name)
        py_trees.blackboard.Blackboard.clients[self.board.unique_identifier] = name

    @classmethod
    def declared(cls, port: str) -> Port:
        """The declaration of ``port``; TypeError naming the ports there are when it is not one."""
        found = next((p for p in cls.PORTS if p.name == port), None)
        if found is None:
            known = ", ".join(p.name for p in cls.PORTS) or "none"
            raise TypeError(f"{cls.__name__} has no port {port!r} (its ports: {known})")
        return found

    def port(self, name: str) -> Any:
        """The value of the port ``name`` for this node."""
        return self.port_values[name]

    def setup_ports(
        self, port_remappings: dict[str, str] | None = None, subtree_namespace: str = "/", logger: Any = None
    ) -> None:
        """Take the values py_trees' XML parser hands the ports, once, when it builds the tree.

        The parser wires every attribute of the node to a blackboard key holding a constant; btnav's
        ports are parameters, so the constants are decoded here and no key is registered per port (the
        tick reads plain values, renderings show only the mission's keys). A port wired to a key that
        holds no constant is refused: btnav never reads parameters from the blackboard.
        """
        self._subtree_namespace = subtree_namespace
        for port, key in (port_remappings or {}).items():
            if CONST_PREFIX not in key:
                raise PortValueError(f"{self.name}: port {port}: {key} holds no value")
            self.port_values[port] = self.declared(port).parse(decode_const_value(key))

    def get(self, key: Key[T]) -> T:
        """The value at ``key``, which the behaviour must have declared (READS or WRITES)."""
        if key.path not in self._readable:
            raise KeyError(f"{self.name} reads {key.path} without declaring it in READS")
        return cast(T, bb.STORAGE[key.path])

    def put(self, key: Key[T], value: T) -> None:
        """Write ``value`` at ``key``, which the behaviour must have declared in WRITES (through its py_trees
        client while an activity stream watches, so the stream sees every write)."""
        if key.path not in self._writable:
            raise AttributeError(f"{self.name} writes {key.path} without declaring it in WRITES")
        if bb.watched():
            self.board.set(key.path, value)
        else:
            bb.STORAGE[key.path] = value

    def command(self, action: Action, pwm: float = 0.0) -> None:
        """Write the motor command: ``action`` at ``pwm`` (``stop`` ignores the PWM)."""
        self.put(bb.MOTION, STOP if action == "stop" else Motion(action, pwm))

    def fail_with_fault(self, reason: str) -> Status:
        """Stop, record ``reason`` as the fault that ends the mission, and fail with it as feedback."""
        self.command("stop")
        self.put(bb.FAULT, reason)
        self.feedback_message = reason
        return Status.FAILURE

    def leg_from_here(self) -> list[Cell]:
        """``/mission/leg``, planned again from ``/robot/cell`` to its goal when the robot has left it (a
        veer, a relocalisation, a push): the leg always starts where the robot believes it is."""
        leg, here = self.get(bb.LEG), self.get(bb.CELL)
        if not leg or here in leg:
            return leg
        path = astar(self.mission.grid, here, leg[-1])
        if path is None:
            return leg
        self.put(bb.LEG, path)
        return path

    def run_from_here(self) -> tuple[Cell, str] | None:
        """The straight run to drive next: along the leg from the robot's cell, or at the leg's last cell
        toward its centre along the larger offset (None there once the robot is near enough)."""
        leg, here = self.leg_from_here(), self.get(bb.CELL)
        run = straight_run(leg, here)
        if run is None or here != leg[-1]:
            return run
        near = CENTRE_SHARE * self.mission.cell_size_cm
        direction = toward_centre(self.mission, self.get(bb.POSE), here, near)
        return None if direction is None else (here, direction)

    def nothing_to_drive(self) -> Status:
        """Stopped: SUCCESS at the leg's end with nothing left to drive there (the step is done; the tree
        judges the arrival), FAILURE off the leg."""
        self.command("stop")
        leg, here = self.get(bb.LEG), self.get(bb.CELL)
        if leg and here == leg[-1]:
            self.feedback_message = f"at the leg's end {here}: nothing left to drive"
            return Status.SUCCESS
        self.feedback_message = f"{here} is not on the leg"
        return Status.FAILURE

    def too_wide_across(self, direction: str) -> float | None:
        """The belief's spread across a run in ``direction`` (cm) when it is wider than the node's
        ``relocalise_sd_cm`` port beside a wall, too wide to hold the run's centre line; None when it is
        narrow enough, when nothing is beside this cell or the next one to run into (as far to either side as
        ``SURE_SDS`` spreads reach, ``BESIDE_MAX_CELLS`` at most), or when sweeps here could not narrow it
        (``/robot/swept_at``: drive on by what the robot has)."""
        sd_row, sd_col = self.get(bb.POSE_SD_RC_CM)
        across = sd_col if direction in ("forward", "backward") else sd_row
        here = self.get(bb.CELL)
        if across <= self.port("relocalise_sd_cm") or self.get(bb.SWEPT_AT) == here:
            return None
        grid, size = self.mission.grid, self.mission.cell_size_cm
        reach = min(BESIDE_MAX_CELLS, max(1, math.ceil(SURE_SDS * across / size)))  # where the robot may truly be
        beside = []
        for start in (here, step(here, direction)):
            for side in (-1, 1):
                cell = start
                for _ in range(reach):
                    cell = step(cell, turn(direction, side))
                    beside.append(cell)
        if all(grid.in_bounds(c) and grid.is_free(c) for c in beside):
            return None
        return across

    def turner_to(self, target_deg: float) -> Turner:
        """A turn toward map angle ``target_deg`` with what the motors have taught so far (gain, floor)."""
        return Turner(self.turn_params(), target_deg, self.get(bb.TURN_GAIN), self.get(bb.MIN_TURN_PWM))

    def turn(self, turner: Turner) -> TurnStep:
        """One tick of ``turner`` toward its target map angle on the believed heading (the filter's: the
        compass through its bias, smoothed by the wheels), or None while the compass is unreadable; the
        command goes to ``/cmd/motion``; while it turns far from the target the turn gain learns the PWM
        that turns at ``turn_speed_deg_s``."""
        heading = None if self.get(bb.HEADING_DEG) is None else self.get(bb.POSE)[2]
        turned = turner.step(heading, self.get(bb.NOW_S), self.get(bb.TICKS))
        self.put(bb.MOTION, turned.motion)
        if turner.min_pwm > self.get(bb.MIN_TURN_PWM):  # a stall taught where these motors start turning
            self.put(bb.MIN_TURN_PWM, turner.min_pwm)
        target = self.mission.behaviour.turn_speed_deg_s
        if (
            target is not None
            and turned.state == TurnState.TURNING
            and turned.error_deg is not None
            and abs(turned.error_deg) > SPEED_JUDGED_DEG
            and turner.swings == 0
            and turner.boosts == 0
            and turner.turning_since is not None
            and self.get(bb.NOW_S) - turner.turning_since >= RATE_SETTLED_S
        ):
            gain = adapt_gain(self.get(bb.TURN_GAIN), self.get(bb.TURN_RATE_DEG_S), target)
            self.put(bb.TURN_GAIN, gain)
            turner.pwm = min(1.0, max(turner.params.pwm * gain, turner.min_pwm))
        return turned

    def turn_params(self) -> TurnParams:
        """How this node turns: the values of its TURN_PORTS (a behaviour that turns declares them)."""
        return TurnParams(*(self.port(p.name) for p in TURN_PORTS))

    def follow_turn(self, turned: TurnStep, doing: str, pwm: float) -> Status | None:
        """What a turn step means for a behaviour that turns: RUNNING (turning, settling, waiting for the
        compass), FAILURE with a fault (the compass lost, the turn stalled), or None once it is aligned.
        ``doing`` says what the turn is for ("face right (101.5°)"), for the feedback."""
        state = turned.state
        if state == TurnState.ALIGNED:
            return None
        if state == TurnState.TURNING:
            error = turned.error_deg or 0.0
            self.feedback_message = f"turning {turned.motion.action} to {doing}: error {error:+.1f}°"
            return Status.RUNNING
        if state == TurnState.SETTLING:
            self.feedback_message = f"stopped to {doing}: checking the heading again"
            return Status.RUNNING
        cell = self.get(bb.CELL)
        if state == TurnState.LOST:
            return self.fail_with_fault(f"compass unreadable for {turned.unreadable_s:.1f} s at {cell}")
        if state == TurnState.STALLED:
            return self.fail_with_fault(
                f"turn stalled at {cell}: the heading did not move at PWM {pwm:.2f} "
                "(motors below their dead band, or the compass stuck)"
            )
        limit = self.port("compass_timeout_s")
        self.feedback_message = f"compass unreadable: waiting {turned.unreadable_s:.1f} / {limit:g} s"
        return Status.RUNNING

    def way_blocked(self, reading: float | None, to_go_cm: float) -> bool:
        """The blocked rule (a trusted reading nearer than the next cell's centre plus the margin), less what
        the static map explains given the belief (a wall the robot is simply close to, or sees at an angle).
        ``/robot/range_explained`` is about the reading along the robot's heading now."""
        return is_blocked(self.mission, reading, to_go_cm) and self.get(bb.RANGE_EXPLAINED) < EXPLAINED_MIN

    def note_obstacle(self, direction: str, now_s: float) -> None:
        """Remember that the way ``direction`` from the robot's cell is blocked at ``now_s``."""
        seen = self.recent_obstacle(direction, now_s)
        first = seen[2] if seen is not None else now_s
        self.put(bb.OBSTACLE_SEEN, (self.get(bb.CELL), direction, first, now_s))

    def recent_obstacle(self, direction: str, now_s: float) -> ObstacleSeen | None:
        """The obstacle seen on this same step within ``ECHO_HOLD_S``, if any."""
        seen = self.get(bb.OBSTACLE_SEEN)
        if seen is None or seen[0] != self.get(bb.CELL) or seen[1] != direction or now_s - seen[3] > ECHO_HOLD_S:
            return None
        return seen

    def terminate(self, new_status: Status) -> None:
        """A behaviour that is pre-empted leaves the robot stopped."""
        if new_status == Status.INVALID and bb.MOTION in self.WRITES:
            self.put(bb.MOTION, STOP)

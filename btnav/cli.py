"""The command line: parse, call the API or a tool, print, and the exit codes.

Exit codes: 0 done, 1 mission failed (reason printed), 2 bad input or usage (one line on stderr, never a
traceback), 128 + N stopped by signal N (130 Ctrl-C or a viewer's Stop, 143 SIGTERM, 129 SIGHUP), the
motors stopped. An error that points into a file is ``PATH:LINE:COL: error: FIELD: message`` (what
editors and CI understand); every other is ``btnav COMMAND: error: message``, as argparse's are.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from btnav import __version__
from btnav.errors import BtnavError, CalibrationError, MissionError, UsageError
from btnav.formats.mission import Mission, load_mission, mission_schema
from btnav.runner.safety import Stopped

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
EXIT_CODES = (
    "Exit codes: 0 done, 1 mission failed, 2 bad input, 128+N stopped by signal N "
    "(130 Ctrl-C or Stop from the viewer, 129 SIGHUP, 143 SIGTERM), the motors stopped."
)
#: Sane bounds for the numbers given on the command line.
HZ_RANGE = (1.0, 1000.0)
SPEED_RANGE = (0.01, 10000.0)
MAX_SECONDS = 1e7
SEED_MAX = 2**32 - 1
RUN_HZ = 20.0  # btnav run's tick rate unless --hz says otherwise


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit 2, like every other bad input."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(EXIT_USAGE)


def _emit_json(obj: object) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


def _print_lines(text: str) -> None:
    sys.stdout.write(text if text.endswith("\n") else text + "\n")


# --- argument types ---------------------------------------------------------------------------------


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text} is not a finite number")
    return value


def _positive(text: str) -> float:
    value = _number(text)
    if not 0 < value <= MAX_SECONDS:
        raise argparse.ArgumentTypeError(f"{text} must be a positive number (at most {MAX_SECONDS:g})")
    return value


def _between(low: float, high: float) -> Callable[[str], float]:
    def parse(text: str) -> float:
        value = _number(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} is out of range; give a number from {low:g} to {high:g}")
        return value

    return parse


def _pwm(text: str) -> float:
    value = _number(text)
    if not 0 < value <= 1:
        raise argparse.ArgumentTypeError(f"{text} is not a PWM duty cycle; give a number > 0 and <= 1")
    return value


def _whole(low: int, high: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{text} is out of range; give a whole number from {low} to {high}")
        return value

    return parse


_seed = _whole(0, SEED_MAX)


def _input_path(text: str) -> str:
    """A file to read; ``-`` is standard input."""
    return "/dev/stdin" if text == "-" else text


def _mission_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", metavar="MISSION", type=_input_path, help="the mission YAML file ('-': standard input)")


# --- check, schema, plan, tree, map ---------------------------------------------------------------------


def _error_json(exc: BtnavError) -> dict[str, Any]:
    if isinstance(exc, MissionError):
        return {
            "path": exc.file,
            "line": exc.line,
            "col": exc.column,
            "field": exc.field,
            "message": exc.message,
        }
    return {"path": None, "line": None, "col": None, "field": None, "message": str(exc)}


def cmd_check(args: argparse.Namespace) -> int:
    from btnav.api import plan
    from btnav.trees.mission import check_mission_tree

    try:
        mission = load_mission(args.mission)
        check_mission_tree(mission)
        estimate = _estimate(mission, plan(mission))  # a tour over the planner's limits is an error too
    except BtnavError as exc:
        if not args.json:
            raise
        _emit_json({"ok": False, "path": args.mission, "errors": [_error_json(exc)]})
        return EXIT_USAGE
    summary = {
        "ok": True,
        "path": args.mission,
        "name": mission.name,
        "rows": mission.grid.rows,
        "cols": mission.grid.cols,
        "free_cells": mission.grid.free_cells,
        "keypoints": len(mission.keypoints),
        "ticks_per_cell": round(mission.ticks_per_cell, 3),
        "estimate": estimate,
    }
    if args.json:
        _emit_json(summary)
    else:
        print(
            f"{args.mission}: ok: {mission.name}: {mission.grid.rows} x {mission.grid.cols} grid, "
            f"{mission.grid.free_cells} free cells, {len(mission.keypoints)} key points, "
            f"{mission.ticks_per_cell:.1f} ticks per cell; {_estimate_line(estimate)}"
        )
    _warn_if_late(mission, estimate)
    return EXIT_OK


def _estimate(mission: Mission, route: Any) -> dict[str, Any]:
    """The planned tour's estimated driving time (see btnav.planning.estimate) as JSON-ready numbers."""
    from btnav.behaviours.turning import Turner
    from btnav.planning.estimate import estimate

    forward = mission.robot.speed_cm_s * mission.behaviour.forward_pwm
    turn = mission.robot.turn_rate_deg_s * mission.behaviour.turn_pwm
    paths = (leg.path for leg in route.legs)
    # A step starts on one tick and is judged done on the next: two ticks a run and a turn.
    b = mission.behaviour
    found = estimate(
        paths,
        mission.start_facing,
        mission.cell_size_cm,
        forward,
        turn,
        2 / RUN_HZ,
        Turner.SETTLE_S,
        b.heading_tolerance_deg,
    )
    return {
        "seconds": round(found.seconds, 1),
        "cells": found.cells,
        "quarter_turns": found.quarter_turns,
        "forward_cm_s": round(forward, 3),
        "turn_deg_s": round(turn, 3),
        "mission_timeout_s": mission.behaviour.mission_timeout_s,
    }


def _estimate_line(estimate: dict[str, Any]) -> str:
    return (
        f"estimated mission time {estimate['seconds']:.0f} s: {estimate['cells']} cells at "
        f"{estimate['forward_cm_s']:g} cm/s, {estimate['quarter_turns']} quarter turns at "
        f"{estimate['turn_deg_s']:g} deg/s (timeout {estimate['mission_timeout_s']:g} s)"
    )


def _warn_if_late(mission: Mission, estimate: dict[str, Any]) -> None:
    """One line on stderr when the tour alone would take longer than behaviour.mission_timeout_s."""
    if estimate["seconds"] > mission.behaviour.mission_timeout_s:
        sys.stderr.write(
            f"{mission.path}: warning: the estimated mission time {estimate['seconds']:.0f} s is over "
            f"behaviour.mission_timeout_s ({mission.behaviour.mission_timeout_s:g} s), so the run would fail "
            "out of time; raise the timeout, drive faster or split the mission\n"
        )


def cmd_schema(args: argparse.Namespace) -> int:
    _emit_json(mission_schema())
    return EXIT_OK


def cmd_plan(args: argparse.Namespace) -> int:
    from btnav.api import plan

    mission = load_mission(args.mission)
    route = plan(mission, method=args.method, seed=args.seed)
    estimate = _estimate(mission, route)
    if args.json:
        _emit_json(
            {
                "order": list(route.order),
                "length": route.length,
                "legs": [
                    {"from": leg.origin, "to": leg.to, "length": leg.length, "path": [list(c) for c in leg.path]}
                    for leg in route.legs
                ],
                "method": route.method,
                "optimal": route.optimal,
                "baseline_length": route.baseline_length,
                "estimate": estimate,
            }
        )
        _warn_if_late(mission, estimate)
        return EXIT_OK
    metres = route.length * mission.cell_size_cm / 100
    print(f"{mission.name}: {' -> '.join(route.order)}")
    width = max(len(name) for name in route.order)
    for leg in route.legs:
        print(f"  {leg.origin:>{width}} -> {leg.to:<{width}} {leg.length:5d} cells")
    proof = "proved optimal" if route.optimal else "not proved optimal"
    print(f"total {route.length} cells ({metres:.1f} m), {route.method}, {proof}")
    saved = route.baseline_length - route.length
    pct = 100 * saved / route.baseline_length if route.baseline_length else 0.0
    print(
        f"nearest neighbour (the paper's 'without SA'): {route.baseline_length} cells; "
        f"{saved} cells saved ({pct:.1f} %)"
    )
    print(_estimate_line(estimate))
    _warn_if_late(mission, estimate)
    return EXIT_OK


#: What an output file's extension says its format is.
_EXTENSIONS = {".txt": "text", ".dot": "dot", ".gv": "dot", ".svg": "svg", ".png": "png", ".xml": "xml"}


def _format_for(args: argparse.Namespace, default: str, allowed: Sequence[str]) -> str:
    """``--format`` when given, else what ``-o FILE``'s extension says, else ``default``."""
    if args.format is not None:
        return str(args.format)
    if args.output:
        ext = os.path.splitext(args.output)[1].lower()
        fmt = _EXTENSIONS.get(ext)
        if fmt == "text" and "text" not in allowed:
            fmt = allowed[0]
        if fmt is not None and fmt in allowed:
            return fmt
        if ext:
            raise UsageError(
                f"-o {args.output}: cannot tell the format from {ext!r}; give --format {'|'.join(allowed)}"
            )
    return default


def _output_kinds(fmt: str) -> set[str]:
    """What ``-o FILE`` in ``fmt`` may replace (see :mod:`btnav.formats.outputs`)."""
    from btnav.formats import outputs

    by_format = {"png": outputs.PNG, "svg": outputs.XML, "xml": outputs.XML, "dot": outputs.DOT}
    return {by_format[fmt]} if fmt in by_format else {outputs.TEXT, outputs.GRID}


def _write_output(data: str | bytes, out: str | None, fmt: str, inputs: dict[str, str | None]) -> None:
    """``data`` on standard output, or replacing ``out`` whole when it holds nothing precious."""
    if out is None:
        if isinstance(data, bytes):
            raise UsageError("png output is binary: give -o FILE")
        _print_lines(data)
        return
    from btnav.formats.atomic import replacing
    from btnav.formats.outputs import check_output

    check_output(out, _output_kinds(fmt), inputs=inputs)
    try:
        with replacing(out, durable=False, shared=True) as tmp:
            tmp.write_bytes(data.encode() if isinstance(data, str) else data)
    except OSError as exc:
        raise UsageError(f"-o {out}: cannot write: {exc.strerror or exc}") from None


def cmd_tree(args: argparse.Namespace) -> int:
    from btnav import blackboard as bb
    from btnav.trees.mission import create_mission_tree
    from btnav.trees.render import FORMATS, render

    mission = load_mission(args.mission)
    bb.reset(mission)
    root = create_mission_tree(mission)
    fmt = _format_for(args, "ascii", FORMATS)
    tree = render(root, fmt, blackboard=args.blackboard, collapse=args.collapse)
    _write_output(tree, args.output, fmt, {"mission": args.mission})
    return EXIT_OK


def cmd_map(args: argparse.Namespace) -> int:
    from btnav.tools.mapview import Drive, drive_of, picture, text_map

    mission = load_mission(args.mission)
    route: list[tuple[int, int]] = []
    if args.route:
        from btnav.api import plan

        route = [c for leg in plan(mission).legs for c in leg.path]
    drive = Drive()
    if args.trace:
        from btnav.formats.trace import TraceReader
        from btnav.tools.replay import trace_mission

        reader = TraceReader(args.trace)
        if trace_mission(reader, args.mission).digest != mission.digest:  # pragma: no cover - trace_mission checks
            raise UsageError(f"--trace {args.trace} was recorded on another mission")
        ticks, report = [], None
        for _, record in reader.records(mission.grid.shape):  # each tick's cell checked on the map
            if record["type"] == "tick":
                ticks.append(record)
            elif record["type"] == "end":
                report = record["report"]
        drive = drive_of(ticks, report)
    fmt = _format_for(args, "text", ("text", "png", "svg"))
    drawn = text_map(mission, route, drive.cells) if fmt == "text" else picture(mission, fmt, route, drive)
    _write_output(drawn, args.output, fmt, {"mission": args.mission, "trace": args.trace})
    return EXIT_OK


# --- run, replay ---------------------------------------------------------------------------------------


def cmd_run(args: argparse.Namespace) -> int:
    from btnav.api import run_mission
    from btnav.runner.report import report_text
    from btnav.tools.progress import Progress

    if args.realtime and args.speed is not None:
        raise UsageError("give --realtime or --speed X, not both (--realtime is --speed 1)")
    if args.show_tree and args.json:
        raise UsageError("--show-tree prints the active branch on standard output; it does not go with --json")
    mission = load_mission(args.mission)
    progress = Progress.for_terminal(sys.stderr, tree_out=sys.stdout if args.show_tree else None)
    speed = 1.0 if args.realtime else args.speed
    view = None
    if args.serve:
        from btnav.tools.view.live import LiveView

        view = LiveView(mission, args.serve)
        if args.driver == "sim" and speed is None:
            speed = 1.0  # a simulated run served is watched: real time unless --speed says otherwise
    callbacks = [f for f in (progress.update if progress else None, view.on_tick if view else None) if f]
    if view is not None:
        view.start()
    result = None
    try:
        result = run_mission(
            mission,
            driver=args.driver,
            scenario=args.scenario,
            seed=args.seed,
            hz=args.hz,
            max_time_s=args.max_time,
            trace=args.trace,
            state=args.state,
            resume=args.resume,
            restart=args.restart,
            force=args.force,
            speed=speed,
            on_tick=_each(callbacks),
            should_stop=view.should_stop if view else None,
        )
    finally:
        if view is not None:
            view.finish(result)
    if progress:
        progress.finish()
    if result.status == "interrupted":
        sys.stderr.write(f"btnav run: {result.reason}; motors stopped\n")
    try:
        if args.json:
            _emit_json(result.as_json())
        else:
            print(report_text(mission, result))
    except BrokenPipeError:
        pass  # the report could not be printed; the exit code still says how the mission went
    return result.exit_code


def _each(callbacks: Sequence[Callable[[Any], None]]) -> Callable[[Any], None] | None:
    """One on_tick that calls each of ``callbacks`` in turn (None when there are none)."""
    if not callbacks:
        return None
    if len(callbacks) == 1:
        return callbacks[0]

    def call(view: Any) -> None:
        for f in callbacks:
            f(view)

    return call


def cmd_view(args: argparse.Namespace) -> int:
    import signal
    import threading

    from btnav.tools.view.recording import Recording
    from btnav.tools.view.server import ViewServer, parse_address

    sys.stderr.write(f"btnav view: replaying {args.trace} ...\n")
    recording = Recording(args.trace, args.mission)
    host, port = parse_address(args.serve or DEFAULT_VIEW_ADDRESS)
    try:
        server = ViewServer(recording, host, port)
    except UsageError:
        if args.serve:
            raise
        server = ViewServer(recording, host, 0)  # the default port is taken: any free one
    server.start().announce()
    sys.stderr.write(f"btnav view: {recording.ticks} ticks of {recording.mission.name}; Ctrl-C to stop\n")
    # Ctrl-C stops the viewer even when it was started with SIGINT ignored (a child of a process that
    # ignores it inherits that), so that a served trace can always be ended.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    idle = threading.Event()
    try:
        while not idle.wait(0.5):  # timed: a Ctrl-C the kernel hands to a server thread is seen within 0.5 s
            pass
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    return EXIT_OK


def cmd_replay(args: argparse.Namespace) -> int:
    from btnav.tools.replay import check, replay

    if args.check:
        ok, summary = check(args.trace, args.mission)
        print(summary)
        return EXIT_OK if ok else EXIT_FAILED
    print(replay(args.trace, tick=args.tick, time_s=args.time, mission_path=args.mission))
    return EXIT_OK


# --- sensors, calibrate -------------------------------------------------------------------------------


def _tool_drivers(args: argparse.Namespace, mission: Mission) -> Any:
    """The driver set for a sensors / calibrate command."""
    from btnav.drivers import build_drivers

    if args.driver != "sim":
        if args.scenario is not None or args.seed is not None:
            raise UsageError("--scenario and --seed describe the simulator; they only go with --driver sim")
        return build_drivers(args.driver, mission)
    scenario = None
    if args.scenario is not None:
        from btnav.formats.scenario import load_scenario

        scenario = load_scenario(args.scenario, mission)
    return build_drivers("sim", mission, scenario=scenario, seed=args.seed or 0)


def cmd_sensors(args: argparse.Namespace) -> int:
    from btnav.tools.sensors import probe, sample, watch

    mission = load_mission(args.mission)
    if args.probe:
        print("\n".join(probe(args.bus if args.bus is not None else mission.drivers.compass.bus)))
        return EXIT_OK
    drivers = _tool_drivers(args, mission)
    try:
        if args.json:
            _emit_json(sample(drivers))
        else:
            if args.driver == "sim":
                from btnav.drivers.clock import PacedClock

                drivers.clock = PacedClock(drivers.clock)
            watch(drivers, sys.stdout, hz=args.hz, max_samples=args.count)
    finally:
        drivers.close()
    return EXIT_OK


def cmd_doctor(args: argparse.Namespace) -> int:
    """The preflight: every check with its fix; exit 0 when all pass, 1 when any fails."""
    from btnav.tools.doctor import format_checks, run_checks

    def ask(prompt: str) -> bool:
        sys.stderr.write(prompt)
        sys.stderr.flush()
        try:
            return input().strip().lower() in ("y", "yes")
        except EOFError:  # no terminal to answer from: the wheels stay still
            sys.stderr.write("\n")
            return False

    mission = load_mission(args.mission)
    checks = run_checks(mission, move=args.move, ask=ask)
    ok = all(c.ok for c in checks)
    if args.json:
        _emit_json({"checks": [c.to_json() for c in checks], "ok": ok})
    else:
        print(f"btnav doctor: {args.mission} (driver {args.driver})")
        print(format_checks(checks))
    return EXIT_OK if ok else EXIT_FAILED


def _ask(prompt: str) -> str:
    """One answer typed at a prompt; the end of input is a one-line error, not a traceback."""
    try:
        return input(prompt)
    except EOFError:
        raise CalibrationError(
            "no answer (the input ended); run calibration on a terminal (ssh -t), or give the value as an option"
        ) from None


_DISTANCE = re.compile(r"\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+)\s*(cm|m|mm)?\s*\Z", re.IGNORECASE)
_TO_CM = {"cm": 1.0, "m": 100.0, "mm": 0.1}


def parse_distance_cm(text: str) -> float | None:
    """A distance typed by a person: ``48.5``, ``48.5 cm``, ``0.485 m`` or ``485 mm``; None if unreadable."""
    match = _DISTANCE.match(text)
    if match is None:
        return None
    value = float(match.group(1)) * _TO_CM[(match.group(2) or "cm").lower()]
    return value if 0 < value <= 100_000 else None


def _ask_distance(prompt: str) -> float:
    while True:
        value = parse_distance_cm(_ask(prompt))
        if value is not None:
            return value
        sys.stderr.write("  give the distance as a positive number of centimetres, such as 48.5 (or 0.485 m)\n")


def cmd_calibrate(args: argparse.Namespace) -> int:
    import dataclasses

    from btnav.tools import calibrate as cal

    mission = load_mission(args.mission)
    on_robot = args.driver != "sim"
    watchdog_s = 3.0 / args.hz if on_robot else None
    drivers = _tool_drivers(args, mission)
    try:
        if args.what == "bearings":
            ask: Callable[[str], object] = (
                cal.hand_turner(drivers) if not on_robot else (lambda m: _ask(f"{m}, then press Enter "))
            )
            measured = cal.measure_bearings(drivers, ask, samples=args.samples, hz=args.hz)
            lines = cal.report_bearings(measured, dataclasses.asdict(mission.bearings))
            sections: dict[str, dict[str, Any]] = {"bearings": dict(measured)}
            data: dict[str, Any] = {"bearings": measured, "mission": dataclasses.asdict(mission.bearings)}
        elif args.what == "compass":
            if on_robot:
                _ask("the robot will spin in place: clear the space around it, then press Enter ")
            result = cal.calibrate_compass(
                drivers,
                duration_s=args.seconds or 20.0,
                pwm=args.pwm or mission.behaviour.turn_pwm,
                hz=args.hz,
                watchdog_s=watchdog_s,
                progress=sys.stderr if on_robot else None,
            )
            lines, sections = result.report(), {"drivers.compass": dict(result.mission_values())}
            data = dataclasses.asdict(result)
        else:
            lines, sections, data = _calibrate_drive(args, mission, drivers, watchdog_s)
    finally:
        drivers.close()
    if args.json:
        _emit_json(data)
    else:
        print("\n".join(lines))
    if args.write:
        from btnav.formats.mission_edit import write_mission_sections

        write_mission_sections(args.mission, sections)
        if not args.json:
            print(f"written to {args.mission} ({', '.join(sections)})")
    return EXIT_OK


def _calibrate_drive(
    args: argparse.Namespace, mission: Mission, drivers: Any, watchdog_s: float | None
) -> tuple[list[str], dict[str, dict[str, Any]], dict[str, Any]]:
    """``btnav calibrate drive``: the timed run (its distance asked for at once on a robot), then the
    dead-band ramps (a turn in place, then a forward drive: they move the robot a few cm). Returns the
    printed lines, the mission values by section and the JSON."""
    import dataclasses

    from btnav.tools import calibrate as cal

    measure = None
    if args.driver != "sim":
        _ask("the robot will drive forward, then turn in place: clear the space around it, then press Enter ")
        if args.distance_cm is None:
            measure = _ask_distance
    drive = cal.calibrate_drive(
        drivers,
        mission,
        seconds=args.seconds or 3.0,
        measured_cm=args.distance_cm,
        hz=args.hz,
        measure=measure,
        watchdog_s=watchdog_s,
    )
    turn = cal.measure_dead_band(drivers, "right", hz=args.hz, watchdog_s=watchdog_s)
    lines = drive.report() + turn.report()
    try:  # informative only (nothing is written from it): a failure is a line, not the end of the calibration
        forward: cal.DeadBand | None = cal.measure_dead_band(
            drivers, "forward", stop_cm=mission.behaviour.stop_margin_cm, hz=args.hz, watchdog_s=watchdog_s
        )
    except CalibrationError as exc:
        forward = None
        lines.append(f"dead band driving forward: not measured ({exc})")
    if forward is not None:
        lines += forward.report()
    lines.append(
        f"behaviour.min_turn_pwm {turn.min_turn_pwm:g} would match (the dead band plus {cal.DEAD_BAND_MARGIN:g}; "
        f"the mission says {mission.behaviour.min_turn_pwm:g})"
    )
    for name, band in (("turn_pwm", turn), ("forward_pwm", forward)):
        pwm = getattr(mission.behaviour, name)
        if band is not None and pwm < band.pwm + cal.DEAD_BAND_MARGIN:
            lines.append(
                f"warning: behaviour.{name} {pwm:g} is within {cal.DEAD_BAND_MARGIN:g} of the dead band: "
                f"raise it to at least {min(1.0, band.pwm + cal.DEAD_BAND_MARGIN):.2f}"
            )
    sections = {
        "robot": {"wheel_circumference_cm": round(drive.wheel_circumference_cm, 3)},
        "behaviour": {"min_turn_pwm": turn.min_turn_pwm},
    }
    data = {
        **dataclasses.asdict(drive),
        "dead_band": {"turn": dataclasses.asdict(turn), "forward": forward and dataclasses.asdict(forward)},
        "min_turn_pwm": turn.min_turn_pwm,
    }
    return lines, sections, data


# --- ROS maps (issue 15) ---------------------------------------------------------------------------------


def cmd_import_map(args: argparse.Namespace) -> int:
    from btnav.formats import outputs
    from btnav.formats.atomic import replacing
    from btnav.formats.mission import MAX_GRID_CELLS
    from btnav.formats.rosmap import load_ros_grid

    outputs.check_output(args.output, {outputs.GRID}, inputs={"ROS map": args.ros_map})
    grid, _ = load_ros_grid(args.ros_map, args.cell_size_cm, args.occupied_fraction, MAX_GRID_CELLS)
    try:
        with replacing(args.output, durable=False, shared=True) as tmp:
            tmp.write_text("\n".join(grid.to_rows()) + "\n")
    except OSError as exc:
        raise UsageError(f"{args.output}: cannot write: {exc.strerror or exc}") from None
    blocked = grid.blocked.size - grid.free_cells
    print(
        f"{args.output}: {grid.rows} x {grid.cols} grid (rows x cols) of {args.cell_size_cm:g} cm cells, "
        f"{grid.free_cells} free, {blocked} blocked"
    )
    return EXIT_OK


def cmd_export_map(args: argparse.Namespace) -> int:
    from btnav.formats import outputs
    from btnav.formats.rosmap import ros_map_image_path, write_ros_map

    mission = load_mission(args.mission)
    for path, kind in ((args.output, outputs.ROS_MAP), (ros_map_image_path(args.output), outputs.PGM)):
        outputs.check_output(path, {kind}, inputs={"mission": args.mission})
    image = write_ros_map(mission.grid, mission.cell_size_cm, args.output)
    print(
        f"{args.output} + {image}: {mission.grid.rows} x {mission.grid.cols} cells as pixels of "
        f"{mission.cell_size_cm / 100:g} m (trinary: 0 blocked, 254 free)"
    )
    return EXIT_OK


def _fraction(text: str) -> float:
    value = _number(text)
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"{text} must be at least 0 and below 1")
    return value


def _add_import_map(sub: Any) -> None:
    p = sub.add_parser(
        "import-map",
        help="convert a ROS map (map_server YAML + PGM/PNG) into a btnav grid file",
        description="Read a ROS map_server map (its YAML and PGM or PNG image) and downsample it to "
        "btnav cells: row 0 is the image's top row, cells tile the image from its top-left pixel, a "
        "cell is blocked when more than --occupied-fraction of it is occupied or unknown (past the "
        "image's edge counts as unknown). Writes the grid text for a mission's map: {file: GRID.txt}.",
    )
    p.add_argument("ros_map", metavar="ROS_MAP.yaml", help="the map_server YAML file")
    p.add_argument(
        "--cell-size-cm", type=_between(0.1, 10_000.0), default=60.96, help="side of one cell (default 60.96)"
    )
    p.add_argument(
        "--occupied-fraction",
        type=_fraction,
        default=0.0,
        metavar="F",
        help="block a cell when more than this share of it is occupied or unknown (default 0: any)",
    )
    p.add_argument("-o", "--output", metavar="GRID.txt", required=True, help="the grid file to write")
    p.set_defaults(func=cmd_import_map)


def _add_export_map(sub: Any) -> None:
    p = sub.add_parser(
        "export-map",
        help="write a mission's grid as a ROS map (YAML + PGM)",
        description="Write MISSION's grid as a ROS map_server map that rviz and Nav2's map_server "
        "load: MAP.yaml and MAP.pgm beside it, one pixel per cell, 0 for blocked and 254 for free.",
    )
    _mission_arg(p)
    p.add_argument("-o", "--output", metavar="MAP.yaml", required=True, help="the map YAML to write")
    p.set_defaults(func=cmd_export_map)


# --- MCAP (issue 17) -----------------------------------------------------------------------------------


def cmd_export_trace(args: argparse.Namespace) -> int:
    from btnav.formats import outputs
    from btnav.tools.export_trace import export_trace

    outputs.check_output(args.output, {outputs.MCAP}, inputs={"trace": args.trace, "mission": args.mission})
    counts = export_trace(args.trace, args.output, args.mission)
    shown = ", ".join(f"{topic} {n}" for topic, n in counts.items())
    print(f"{args.output}: {counts['/btnav/tick']} ticks; messages: {shown}")
    return EXIT_OK


def _add_export_trace(sub: Any) -> None:
    p = sub.add_parser(
        "export-trace",
        help="write a trace as an MCAP file for Foxglove (map, poses, ticks, tree, events)",
        description="Write TRACE as one MCAP file (JSON messages with JSON Schema): /map "
        "(foxglove.Grid), /robot/pose and /robot/true_pose (foxglove.PoseInFrame, one per tick), "
        "/btnav/tick, /btnav/tree (the tree with statuses whenever the running branch changes, rebuilt "
        "by replaying the trace) and /btnav/events (foxglove.Log). Needs the mcap extra: "
        "pip install 'btnav[mcap]'.",
    )
    p.add_argument("trace", metavar="TRACE", type=_input_path, help="a trace written by btnav run --trace")
    p.add_argument("-o", "--output", metavar="RUN.mcap", required=True, help="the MCAP file to write")
    p.add_argument("--mission", metavar="FILE", help="the mission file, when it moved since the trace was recorded")
    p.set_defaults(func=cmd_export_trace)


# --- the parser ----------------------------------------------------------------------------------------


def _add_check(sub: Any) -> None:
    p = sub.add_parser(
        "check",
        help="validate a mission file and summarise it",
        description="Validate MISSION and print one summary line; errors are one line "
        'PATH:LINE:COL: error: FIELD: message, exit 2 (with --json, {"ok": false, "errors": [...]}).',
    )
    _mission_arg(p)
    p.add_argument("--json", action="store_true", help="print the summary (or the errors) as JSON")
    p.set_defaults(func=cmd_check)


def _add_plan(sub: Any) -> None:
    p = sub.add_parser(
        "plan",
        help="order the key points into the shortest tour and print it",
        description="Plan MISSION's tour: A* distances between key points, then the exact "
        "solver (small missions) or simulated annealing; compare with nearest neighbour.",
    )
    _mission_arg(p)
    p.add_argument(
        "--method",
        choices=["auto", "exact", "anneal", "nearest"],
        help="tour solver (default: the mission's planner.tsp)",
    )
    p.add_argument("--seed", type=_seed, help="annealing seed (default: the mission's planner.seed)")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.set_defaults(func=cmd_plan)


def _add_tree(sub: Any) -> None:
    from btnav.trees.render import FORMATS

    p = sub.add_parser(
        "tree",
        help="render the mission's behaviour tree",
        description="Render MISSION's behaviour tree as text, Graphviz dot, or an SVG/PNG "
        "picture (svg/png need Graphviz's dot program). The format follows -o FILE's extension.",
    )
    _mission_arg(p)
    p.add_argument("--format", choices=FORMATS, help="output format (default: from -o FILE, else ascii)")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of standard output")
    p.add_argument("--blackboard", action="store_true", help="show the blackboard keys each behaviour reads and writes")
    p.add_argument(
        "--collapse",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="fold every visit but the first into one box (default: when there are more than 6 visits)",
    )
    p.set_defaults(func=cmd_tree)


def _add_run(sub: Any) -> None:
    p = sub.add_parser(
        "run",
        help="run a mission on the simulator (default) or a robot",
        description="Run MISSION tick by tick and print a report. Exit 0 when every key point "
        "was visited and the robot is home, 1 when the mission failed (reason printed), 128+N when "
        "signal N stopped it (the motors stopped, progress checkpointed for --resume).",
        epilog=EXIT_CODES,
    )
    _mission_arg(p)
    p.add_argument("--driver", default="sim", help="driver set: sim (default), pi, or an installed plugin")
    p.add_argument("--scenario", metavar="FILE", help="simulated world: obstacles, noise, faults (sim only)")
    p.add_argument("--seed", type=_seed, help="simulator seed: same seed, same trace (default 0; sim only)")
    p.add_argument("--hz", type=_between(*HZ_RANGE), default=RUN_HZ, help=f"tick rate (default {RUN_HZ:g})")
    p.add_argument("--realtime", action="store_true", help="pace the simulator to the wall clock")
    p.add_argument("--speed", type=_between(*SPEED_RANGE), metavar="X", help="pace the simulator at X times real time")
    p.add_argument("--max-time", type=_positive, metavar="S", help="stop after S seconds of mission time")
    p.add_argument("--trace", metavar="FILE", help="write a JSON Lines trace, one line per tick")
    p.add_argument("--force", action="store_true", help="replace an older trace at --trace FILE")
    p.add_argument(
        "--show-tree", action="store_true", help="print the active branch on standard output when it changes"
    )
    p.add_argument(
        "--state",
        metavar="FILE",
        help="checkpoint file, written when the run starts, at every key point and stop (on a robot also "
        "every cell; default: TRACE.state.json beside the trace, else ~/.local/state/btnav/NAME-DIGEST.state.json)",
    )
    again = p.add_mutually_exclusive_group()
    again.add_argument(
        "--resume", action="store_true", help="continue from the checkpoint: no key point is visited twice"
    )
    again.add_argument("--restart", action="store_true", help="start again over the checkpoint of an interrupted run")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--serve",
        metavar="[HOST:]PORT",
        help="serve a live view of the run (map, tree, sensors, a Stop button) at http://HOST:PORT/; HOST "
        "defaults to 127.0.0.1, any other address needs the token printed at start; PORT 0 picks a free one; "
        "on the simulator the run goes at real time unless --speed says otherwise",
    )
    p.set_defaults(func=cmd_run)


def _add_map(sub: Any) -> None:
    p = sub.add_parser(
        "map",
        help="draw the map with key points, route and the path driven",
        description="Draw MISSION's map: obstacles, key points, with --route the planned tour, "
        "with --trace the cells actually driven. png/svg need matplotlib (extra 'plot'); the format "
        "follows -o FILE's extension.",
    )
    _mission_arg(p)
    p.add_argument("--route", action="store_true", help="draw the planned route")
    p.add_argument("--trace", metavar="FILE", help="draw the path driven in a trace of this mission")
    p.add_argument("--format", choices=["text", "png", "svg"], help="output format (default: from -o FILE, else text)")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of standard output")
    p.set_defaults(func=cmd_map)


def _add_replay(sub: Any) -> None:
    p = sub.add_parser(
        "replay",
        help="show the tree, sensors and map at one moment of a trace, or check a whole trace",
        description="Rebuild a run from its trace by feeding the recorded sensor frames to a "
        "fresh tree, and show the tree with statuses, the sensors and the map at that tick. "
        "--check replays every tick: exit 0 when every rebuilt command equals the recorded one, "
        "else exit 1 naming the first tick that differs.",
    )
    p.add_argument("trace", metavar="TRACE", type=_input_path, help="a trace written by btnav run --trace")
    p.add_argument("--mission", metavar="FILE", help="the mission file, when it moved since the trace was recorded")
    when = p.add_mutually_exclusive_group()
    when.add_argument("--tick", type=_whole(1, 10**12), metavar="N", help="the tick to show (default: the last)")
    when.add_argument(
        "--time", type=_between(0.0, MAX_SECONDS), metavar="S", help="the first tick at or after S seconds"
    )
    when.add_argument("--check", action="store_true", help="replay every tick and compare the commands")
    p.set_defaults(func=cmd_replay)


def _tool_options(p: argparse.ArgumentParser) -> None:
    _mission_arg(p)
    p.add_argument("--driver", default="sim", help="driver set: sim (default), pi, or an installed plugin")
    p.add_argument("--scenario", metavar="FILE", help="simulated world (sim only)")
    p.add_argument("--seed", type=_seed, help="simulator seed (default 0; sim only)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def _add_sensors(sub: Any) -> None:
    p = sub.add_parser(
        "sensors",
        help="show live compass, ultrasonic and encoder readings",
        description="Show the robot's sensors: heading, range and wheel ticks, refreshed on a "
        "terminal (Ctrl-C to stop); --json prints one sample; --probe lists which compass "
        "answers on the I2C bus, like i2cdetect.",
    )
    _tool_options(p)
    p.add_argument("--hz", type=_between(0.1, 100.0), default=5.0, help="refresh rate (default 5)")
    p.add_argument("--count", type=_whole(1, 10**9), metavar="N", help="stop after N samples")
    p.add_argument("--probe", action="store_true", help="list the compasses that answer on the I2C bus")
    p.add_argument("--bus", type=_whole(0, 255), metavar="N", help="I2C bus to probe (default: the mission's)")
    p.set_defaults(func=cmd_sensors)


def _add_doctor(sub: Any) -> None:
    p = sub.add_parser(
        "doctor",
        help="check the robot's Pi before a run: GPIO, I2C, compass, ultrasonic, encoders, mission",
        description="A preflight on the robot: Python and OS, the GPIO pin factory and its PWM, the I2C "
        "bus, the compass (identity, configuration read back, a plausible field), the ultrasonic, "
        "the wheel encoders (counting only with --move, after a prompt) and the mission's bearings "
        "and calibration. Each failure says how to fix it in one line. Exit 0 when every check "
        "passes, 1 when any fails.",
    )
    _mission_arg(p)
    p.add_argument("--driver", default="pi", choices=["pi"], help="driver set to check (pi, the default)")
    p.add_argument("--json", action="store_true", help='print {"checks": [{name, ok, detail, fix}], "ok"}')
    p.add_argument(
        "--move", action="store_true", help="drive each wheel briefly to check its encoder counts (asks first)"
    )
    p.set_defaults(func=cmd_doctor)


def _add_calibrate(sub: Any) -> None:
    p = sub.add_parser(
        "calibrate",
        help="measure bearings, compass offsets, ticks per cell or the motors' dead band",
        description="Calibrate the robot for MISSION: 'bearings' measures the compass bearing of "
        "each map direction (point the robot, press Enter; the paper's set-up step), 'compass' "
        "spins slowly and finds hard-iron offsets and soft-iron scales, 'drive' drives a measured "
        "distance and reports ticks per cell and drift, then measures the motors' dead band (the PWM "
        "of a turn in place, then of a forward drive, ramped up from 0 in steps of 0.05, each held up "
        "to 1 s, until both wheels count: the smallest PWM that moves them). --write puts "
        "the result into the mission file (drive: robot.wheel_circumference_cm and "
        "behaviour.min_turn_pwm = the turn's dead band + 0.05), keeping its comments and layout. "
        "A dead band not found up to PWM 1.0 is one line and exit 2. The motors stop on every way out.",
    )
    p.add_argument("what", choices=["bearings", "compass", "drive"], help="what to calibrate")
    _tool_options(p)
    p.add_argument("--write", action="store_true", help="write the result into the mission file")
    p.add_argument("--hz", type=_between(1.0, 200.0), default=20.0, help="sampling rate (default 20)")
    p.add_argument(
        "--samples", type=_whole(1, 10000), default=20, help="bearings: readings averaged per direction (default 20)"
    )
    p.add_argument(
        "--seconds",
        type=_between(0.1, 600.0),
        help="compass: spin at least this long (default 20); drive: drive this long (default 3)",
    )
    p.add_argument("--pwm", type=_pwm, help="compass: spin PWM in (0, 1] (default: the mission's turn_pwm)")
    p.add_argument(
        "--distance-cm",
        type=_between(0.5, 100_000.0),
        metavar="CM",
        help="drive: the distance measured with a tape (default: asked after the run; the simulator knows it)",
    )
    p.set_defaults(func=cmd_calibrate)


def _add_schema(sub: Any) -> None:
    p = sub.add_parser(
        "schema",
        help="print the JSON Schema of mission files",
        description="Print the JSON Schema (draft 2020-12) of the mission format, for "
        "editors: save it and add '# yaml-language-server: $schema=FILE' to a mission.",
    )
    p.set_defaults(func=cmd_schema)


#: Where ``btnav view`` serves by default (any free port when it is taken).
DEFAULT_VIEW_ADDRESS = "127.0.0.1:8765"


def _add_view(sub: Any) -> None:
    p = sub.add_parser(
        "view",
        help="browse a recorded trace in the web view: scrub to any tick",
        description="Serve the live view's page over a trace written by btnav run --trace: the map, the tree "
        "with its statuses, the sensors and the events at any tick, with a timeline to scrub and play. "
        "Ctrl-C stops it.",
    )
    p.add_argument("trace", metavar="TRACE", type=_input_path, help="a trace written by btnav run --trace")
    p.add_argument("--mission", metavar="FILE", help="the mission file, when it moved since the trace was recorded")
    p.add_argument(
        "--serve",
        metavar="[HOST:]PORT",
        help=f"address to serve on (default {DEFAULT_VIEW_ADDRESS}, or any free port if taken); "
        "another host than 127.0.0.1 needs the token printed at start",
    )
    p.set_defaults(func=cmd_view)


#: Every subcommand, in the order ``btnav --help`` lists them.
COMMANDS: tuple[Callable[[Any], None], ...] = (
    _add_check,
    _add_plan,
    _add_tree,
    _add_run,
    _add_map,
    _add_replay,
    _add_view,
    _add_sensors,
    _add_doctor,
    _add_calibrate,
    _add_import_map,
    _add_export_map,
    _add_export_trace,
    _add_schema,
)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="btnav",
        description="Behaviour-tree missions for small indoor robots: plan the shortest tour of a grid "
        "map's key points, then drive it cell by cell with a compass, wheel encoders and an ultrasonic "
        "sensor, waiting for people and replanning around what stays.",
        epilog=EXIT_CODES,
    )
    parser.add_argument("--version", action="version", version=f"btnav {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for add in COMMANDS:
        add(sub)
    return parser


def _located(exc: BtnavError) -> bool:
    """True for an error whose line starts with the file it points into (``PATH:LINE: error: ...``)."""
    return isinstance(exc, MissionError) or ": error: " in str(exc)


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; every error a user can cause is one line on stderr and exit 2."""
    if os.environ.get("NO_COLOR"):  # https://no-color.org; py_trees reads its own switch when first imported
        os.environ.setdefault("PY_TREES_DISABLE_COLORS", "1")
    args = build_parser().parse_args(argv)
    command = f"btnav {args.command}"
    try:
        return int(args.func(args))
    except BtnavError as exc:
        line = str(exc) if _located(exc) else f"{command}: error: {exc}"
        sys.stderr.write(line.replace("\n", " ") + "\n")
        return EXIT_USAGE
    except Stopped as exc:
        sys.stderr.write(f"{command}: {exc.reason}; motors stopped\n")
        return exc.exit_code
    except KeyboardInterrupt:
        sys.stderr.write(f"{command}: interrupted; motors stopped\n")
        return 130
    except BrokenPipeError:
        return EXIT_OK

"""The command line: ``btnav check|plan|tree|map|run|replay|calibrate|sensors|schema``.

Exit codes: 0 done, 1 mission failed (reason printed), 2 bad input or usage (one line on stderr,
never a traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from btnav import __version__
from btnav.errors import BtnavError
from btnav.mission import Mission, load_mission, mission_schema

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(BtnavError):
    """A command line that cannot be carried out; printed as one line, exit 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line and exit 2, like every other bad input."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(EXIT_USAGE)


def _emit_json(obj: object) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")


# --- commands ---------------------------------------------------------------------------------------


def cmd_check(args: argparse.Namespace) -> int:
    mission = load_mission(args.mission)
    summary = {
        "name": mission.name,
        "rows": mission.grid.rows,
        "cols": mission.grid.cols,
        "free_cells": mission.grid.free_cells,
        "keypoints": len(mission.keypoints),
        "ticks_per_cell": round(mission.ticks_per_cell, 3),
    }
    if args.json:
        _emit_json(summary)
    else:
        print(
            f"{args.mission}: ok: {mission.name}: {mission.grid.rows} x {mission.grid.cols} grid, "
            f"{mission.grid.free_cells} free cells, {len(mission.keypoints)} key points, "
            f"{mission.ticks_per_cell:.1f} ticks per cell"
        )
    return EXIT_OK


def cmd_schema(args: argparse.Namespace) -> int:
    _emit_json(mission_schema())
    return EXIT_OK


# --- the parser ---------------------------------------------------------------------------------------

Command = Callable[[argparse.Namespace], int]


def _mission_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("mission", metavar="MISSION", help="the mission YAML file")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="btnav",
        description="Behaviour-tree missions for small indoor robots: plan the shortest tour of a grid "
        "map's key points, then drive it cell by cell with a compass, wheel encoders and an ultrasonic "
        "sensor, waiting for people and replanning around what stays.",
        epilog="Exit codes: 0 done, 1 mission failed, 2 bad input, 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"btnav {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("check", help="validate a mission file and summarise it",
                       description="Validate MISSION and print one summary line; errors are one line "
                       "PATH:LINE:COL: error: FIELD: message, exit 2.")
    _mission_arg(p)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("schema", help="print the JSON Schema of mission files",
                       description="Print the JSON Schema (draft 2020-12) of the mission format, for "
                       "editors: save it and add '# yaml-language-server: $schema=FILE' to a mission.")
    p.set_defaults(func=cmd_schema)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; every error a user can cause is one line on stderr and exit 2."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except BtnavError as exc:
        sys.stderr.write(f"{exc}\n")
        return EXIT_USAGE
    except KeyboardInterrupt:
        sys.stderr.write("btnav: interrupted\n")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK

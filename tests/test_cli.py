"""The command line as a user meets it: real processes, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from tests.helpers import MISSIONS, REPO, btnav


@pytest.mark.parametrize("path", sorted(MISSIONS.glob("*.yaml")), ids=lambda p: p.name)
def test_check_passes_every_example(path):
    """`btnav check` accepts every shipped mission with one summary line."""
    out = btnav("check", str(path))
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("\n") == 1 and "ticks per cell" in out.stdout


def test_check_json():
    """`btnav check --json` gives the summary fields."""
    out = btnav("check", "missions/paper.yaml", "--json")
    data = json.loads(out.stdout)
    assert data == {
        "ok": True,
        "path": "missions/paper.yaml",
        "name": "paper-figure",
        "rows": 10,
        "cols": 8,
        "free_cells": 66,
        "keypoints": 4,
        "ticks_per_cell": pytest.approx(59.765, abs=1e-3),
        "estimate": {
            "seconds": 73.4,
            "cells": 32,
            "quarter_turns": 7,
            "forward_cm_s": 60.0,
            "turn_deg_s": 54.0,
            "mission_timeout_s": 1800.0,
        },
    }


def test_check_error_is_one_line_exit_2(tmp_path):
    """A bad mission prints PATH:LINE:COL: error: FIELD: message and exits 2, no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        (MISSIONS / "paper.yaml")
        .read_text()
        .replace("forward_pwm", "x")
        .replace("planner: {tsp: auto, seed: 7}", "planner: {tsp: auto, seed: 7, sed: 1}")
    )
    out = btnav("check", str(bad))
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert out.stderr.startswith(f"{bad}:")
    assert "planner.sed: unknown key 'sed' (did you mean 'seed'?)" in out.stderr


def test_usage_error_is_one_line_exit_2():
    """A mistyped command is one line and exit 2."""
    out = btnav("chek", "x")
    assert out.returncode == 2 and out.stderr.count("\n") == 1


def test_help_explains_every_command():
    """`btnav --help` lists the commands and each command has its own help."""
    out = btnav("--help")
    assert out.returncode == 0
    for command in ("check", "plan", "tree", "run", "map", "replay", "sensors", "calibrate", "schema"):
        assert command in out.stdout
        assert btnav(command, "--help").returncode == 0


def test_schema_validates_examples_and_is_committed():
    """The schema accepts every example mission, and missions/mission.schema.json is up to date."""
    jsonschema = pytest.importorskip("jsonschema")
    import yaml

    out = btnav("schema")
    schema = json.loads(out.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    for path in MISSIONS.glob("*.yaml"):
        jsonschema.validate(yaml.safe_load(path.read_text()), schema)
    assert json.loads((MISSIONS / "mission.schema.json").read_text()) == schema, (
        "run: btnav schema > missions/mission.schema.json"
    )
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(
            {"map": {"grid": "."}, "keypoints": {}, "start": "x", "bearings": {}, "behavior": {}}, schema
        )


def test_calibrate_bearings_writes_back_on_the_simulator(tmp_path):
    """`btnav calibrate bearings --write` on the simulator measures the bearings and keeps the file's comments."""
    path = tmp_path / "m.yaml"
    path.write_text((MISSIONS / "paper.yaml").read_text())
    out = btnav("calibrate", "bearings", str(path), "--write")
    assert out.returncode == 0, out.stderr
    assert "forward" in out.stdout and "written to" in out.stdout
    text = path.read_text()
    assert "# The paper's 10 x 8 grid" in text and btnav("check", str(path)).returncode == 0


def test_calibrate_compass_and_drive_json(tmp_path):
    """`btnav calibrate compass|drive --json` report offsets / ticks per cell on the simulator."""
    compass = json.loads(btnav("calibrate", "compass", "missions/paper.yaml", "--json", "--seconds", "5").stdout)
    assert len(compass["offsets"]) == 2 and compass["residual_deg"] < 1.0
    drive = json.loads(btnav("calibrate", "drive", "missions/paper.yaml", "--json").stdout)
    assert drive["ticks_per_cell"] == pytest.approx(59.8, rel=0.05)


def test_calibrate_drive_writes_the_dead_band_keeping_comments(tmp_path):
    """`btnav calibrate drive --write` on a robot with dead_band_pwm 0.25 writes behaviour.min_turn_pwm 0.35
    (the ramp's 0.3 plus the 0.05 margin) and the wheel circumference, keeping every comment."""
    path, scenario = tmp_path / "m.yaml", tmp_path / "s.yaml"
    original = (MISSIONS / "paper.yaml").read_text()
    path.write_text(original)
    scenario.write_text("robot:\n  dead_band_pwm: 0.25\n")
    out = btnav("calibrate", "drive", str(path), "--scenario", str(scenario), "--write")
    assert out.returncode == 0, out.stderr
    assert "dead band turning right in place: the wheels first counted at PWM 0.3 " in out.stdout
    assert "behaviour.min_turn_pwm 0.35 would match" in out.stdout
    assert "written to" in out.stdout and "(robot, behaviour)" in out.stdout
    text = path.read_text()
    assert [line for line in original.splitlines() if line.lstrip().startswith("#")] == [
        line for line in text.splitlines() if line.lstrip().startswith("#")
    ]
    assert "min_turn_pwm: 0.35" in text and btnav("check", str(path)).returncode == 0


def test_calibrate_drive_without_a_dead_band_is_one_line(tmp_path):
    """Wheels that stop counting after the timed run: no dead band up to PWM 1.0, one line, exit 2, and
    the mission file is not touched."""
    path, scenario = tmp_path / "m.yaml", tmp_path / "s.yaml"
    path.write_text((MISSIONS / "paper.yaml").read_text())
    before = path.read_bytes()
    scenario.write_text("faults:\n  - {sensor: encoders, kind: none, from_s: 4.6}\n")
    out = btnav("calibrate", "drive", str(path), "--scenario", str(scenario), "--write")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert out.stderr.startswith("btnav calibrate: error: no dead band found") and "PWM up to 1.0" in out.stderr
    assert path.read_bytes() == before


def test_calibrate_help_explains_the_dead_band():
    """`btnav calibrate --help` says what the dead-band ramp does and what it writes."""
    out = btnav("calibrate", "--help").stdout
    flat = " ".join(out.split())
    assert "dead band" in flat and "behaviour.min_turn_pwm" in flat and "exit 2" in flat


def test_sensors_json_sample():
    """`btnav sensors --json` prints one sample of every sensor."""
    data = json.loads(btnav("sensors", "missions/paper.yaml", "--json").stdout)
    assert {"heading_deg", "range_cm", "ticks", "errors"} <= set(data)


def test_pi_without_gpio_is_one_line():
    """`--driver pi` on a machine without GPIO says what is missing, in one line, exit 2."""
    import os

    env = {k: v for k, v in os.environ.items() if not k.startswith("GPIOZERO")}
    out = subprocess.run(
        [sys.executable, "-m", "btnav", "run", "missions/paper.yaml", "--driver", "pi"],
        capture_output=True,
        text=True,
        cwd=REPO,
        env=env,
    )
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "pin factory" in out.stderr


def test_check_json_errors_are_json_too(tmp_path):
    """`btnav check --json` on a broken mission prints {"ok": false, "errors": [...]} and exits 2."""
    bad = tmp_path / "bad.yaml"
    bad.write_text((MISSIONS / "paper.yaml").read_text() + "behaviour: {forward_pwm: 1.5}\n")
    out = btnav("check", str(bad), "--json")
    assert out.returncode == 2
    data = json.loads(out.stdout)
    assert data["ok"] is False
    (error,) = data["errors"]
    assert set(error) == {"path", "line", "col", "field", "message"}
    assert error["field"] == "behaviour.forward_pwm" and error["line"] > 1 and "out of range" in error["message"]


MOCK_PINS = {"GPIOZERO_PIN_FACTORY": "mock", "GPIOZERO_MOCK_PIN_CLASS": "mockpwmpin"}


def btnav_on_mock_pins(*args: str, stdin: str) -> subprocess.CompletedProcess[str]:
    return btnav(*args, stdin=stdin, env=MOCK_PINS)


@pytest.mark.parametrize(
    ("answers", "says"),
    [
        ("\n180 cm\n", "encoders counted"),  # accepted with its unit; the mock wheels did not turn
        ("\nabc\n-5\n48.5\n", "encoders counted"),  # asked again until a distance comes
        ("\n", "no answer"),  # the input ended at the distance prompt
        ("", "no answer"),  # the input ended at the first prompt
    ],
)
def test_calibrate_drive_prompts_never_trace_back(answers, says):
    """At the drive calibration's prompts a unit, nonsense, a negative number or the end of input is
    asked again or one line, exit 2, never a traceback; the ticks counted are named."""
    out = btnav_on_mock_pins(
        "calibrate", "drive", "missions/paper.yaml", "--driver", "pi", "--seconds", "0.3", stdin=answers
    )
    assert out.returncode == 2, out.stderr
    last = out.stderr.splitlines()[-1]
    assert last.startswith("btnav calibrate: error:") and "Traceback" not in out.stderr
    assert says in last
    if "abc" in answers:
        assert out.stderr.count("give the distance") == 2


def test_calibrate_bearings_end_of_input_is_one_line():
    """EOF at the bearings prompt: one line, exit 2."""
    out = btnav_on_mock_pins("calibrate", "bearings", "missions/paper.yaml", "--driver", "pi", stdin="")
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "no answer" in out.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["calibrate", "compass", "missions/paper.yaml", "--pwm", "1.5"],
        ["calibrate", "bearings", "missions/paper.yaml", "--samples", "0"],
        ["run", "missions/paper.yaml", "--seed", "-1"],
        ["run", "missions/paper.yaml", "--speed", "1e-300"],
        ["run", "missions/paper.yaml", "--hz", "1e20"],
        ["sensors", "missions/paper.yaml", "--probe", "--bus", "-1"],
        ["replay", "t.jsonl", "--tick", "0"],
    ],
)
def test_numbers_out_of_range_are_argparse_lines(args):
    """Numbers out of their sane range are refused by argparse: `btnav CMD: error: argument ...`, exit 2."""
    out = btnav(*args)
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert out.stderr.startswith(f"btnav {args[0]}: error: argument")


def test_errors_name_the_command():
    """An error that is not in a file names the command, as argparse's do."""
    out = btnav("tree", "missions/paper.yaml", "--format", "png")
    assert out.returncode == 2 and out.stderr.startswith("btnav tree: error:")


def test_a_failed_mission_keeps_its_exit_code_into_a_closed_pipe(tmp_path):
    """A failed run whose report cannot be printed (stdout closed) still exits 1."""
    dead = tmp_path / "dead.yaml"
    dead.write_text("faults: [{sensor: compass, kind: error, from_s: 0}]\n")
    proc = subprocess.Popen(
        [sys.executable, "-m", "btnav", "run", "missions/paper.yaml", "--scenario", str(dead), "--json"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None
    proc.stdout.close()
    proc.wait(timeout=60)
    assert proc.returncode == 1


def test_standard_input_as_the_mission():
    """`-` reads the mission from standard input."""
    out = btnav("check", "-", stdin=(MISSIONS / "paper.yaml").read_text())
    assert out.returncode == 0 and "paper-figure" in out.stdout


def test_help_names_every_exit_code():
    """`btnav --help` lists 0, 1, 2, 130 and 143."""
    text = btnav("--help").stdout
    for code in ("0 done", "1 mission failed", "2 bad input", "130", "143", "129"):
        assert code in text

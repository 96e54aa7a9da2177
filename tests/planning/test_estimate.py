"""Mission time estimates: cells at the forward speed, quarter turns at the turning speed, a tick for each."""

from __future__ import annotations

import json

import pytest

from btnav.cli import main
from btnav.planning.estimate import estimate, quarter_turns
from tests.helpers import MISSIONS


def test_quarter_turns_count_the_shortest_way_round():
    """A left is one quarter turn, a U-turn two, the first step turns from the start facing."""
    assert quarter_turns([((2, 0), (1, 0), (0, 0))], "forward") == 0
    assert quarter_turns([((0, 0), (0, 1))], "forward") == 1  # to the right
    assert quarter_turns([((0, 0), (0, 1))], "left") == 2  # the robot faces away
    assert quarter_turns([((0, 0), (0, 1), (1, 1)), ((1, 1), (0, 1))], "right") == 3  # right, back, up


def test_estimate_adds_cells_turns_runs_and_settling():
    """Two cells of 60 cm at 60 cm/s in one run, a quarter turn at 45 deg/s stopping 9 deg short in the band,
    0.1 s a step and 0.1 s to settle, and at the key point a sweep: 2 s + 0.1 s + (1.8 s + 0.2 s) +
    (8 s + 0.2 s)."""
    found = estimate([((0, 0), (0, 1), (0, 2))], "forward", 60.0, 60.0, 45.0, step_s=0.1, settle_s=0.1, tolerance_deg=9)
    assert (found.cells, found.quarter_turns) == (2, 1)
    assert found.seconds == pytest.approx(2.0 + 0.1 + 1.8 + 0.2 + 8.0 + 0.2)


@pytest.mark.parametrize("name", ["paper.yaml", "mall.yaml", "restaurant.yaml"])
def test_estimate_matches_the_simulator(name, capsys):
    """Without a scenario the simulated run takes within 20 % of the estimate that `check` prints (the approach
    to a key point may take extra stops, and a part sweep to confirm the belief may come on top)."""
    main(["check", str(MISSIONS / name), "--json"])
    estimated = json.loads(capsys.readouterr().out)["estimate"]["seconds"]
    main(["run", str(MISSIONS / name), "--json"])
    run = json.loads(capsys.readouterr().out)
    assert run["status"] == "success"
    assert run["time_s"] == pytest.approx(estimated, rel=0.2)


def test_check_and_plan_warn_when_over_the_timeout(tmp_path, capsys):
    """Speeds from robot.* times the PWMs; a tour estimated past behaviour.mission_timeout_s warns in one line."""
    text = (MISSIONS / "paper.yaml").read_text()
    robot = "robot: {wheel_circumference_cm: 20.4, encoder_counts_per_rev: 20, edges: rising}"
    assert robot in text and "behaviour:" not in text
    path = tmp_path / "late.yaml"
    path.write_text(
        text.replace(robot, "robot: {speed_cm_s: 50, turn_rate_deg_s: 90}") + "behaviour: {mission_timeout_s: 10}\n"
    )
    for command in (["check"], ["plan"], ["plan", "--json"]):
        assert main([*command, str(path)]) == 0
        captured = capsys.readouterr()
        assert captured.err.count("\n") == 1 and "warning: the estimated mission time" in captured.err
        assert "mission_timeout_s (10 s)" in captured.err
    main(["check", str(path), "--json"])
    data = json.loads(capsys.readouterr().out)["estimate"]
    assert data["forward_cm_s"] == 30.0 and data["turn_deg_s"] == 27.0  # x forward_pwm 0.6, turn_pwm 0.3
    main(["check", str(MISSIONS / "paper.yaml")])
    assert capsys.readouterr().err == ""

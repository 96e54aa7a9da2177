"""The truth judge: key points count only where the true robot stood, and success needs truth, not belief."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from btnav import blackboard as bb
from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import Bearings, Mission
from btnav.formats.scenario import Scenario, SimRobotConfig
from btnav.formats.trace import TraceWriter
from btnav.planning.grid import Grid
from btnav.runner.loop import Runner, trace_header
from btnav.runner.report import RunResult
from btnav.runner.truth import TruthJudge, cell_of

CELL = 60.96


def mission() -> Mission:
    """A 3 x 6 floor: home (2, 0), then a (0, 2) and cafe (2, 5)."""
    return Mission(
        name="t",
        grid=Grid.from_rows(["......"] * 3),
        cell_size_cm=CELL,
        keypoints={"home": (2, 0), "a": (0, 2), "cafe": (2, 5)},
        start="home",
        start_facing="forward",
        bearings=Bearings(forward=0, right=90, backward=180, left=270),
    )


def visit_all(judge: TruthJudge, true_at: dict[str, tuple[float, float]] | None = None) -> None:
    """Believe in each key point in turn (a, cafe, home), truly standing where ``true_at`` says (else there)."""
    true_at = true_at or {}
    judge.observe((2.0, 0.0), (2.0, 0.0), (2, 0), [])
    for name, cell in (("a", (0, 2)), ("cafe", (2, 5)), ("home", (2, 0))):
        believed = (float(cell[0]), float(cell[1]))
        judge.observe(believed, true_at.get(name, believed), cell, [name])


def test_a_run_true_to_its_belief_keeps_its_success() -> None:
    """Every visit inside its cell and home at the end: success stands, the truth says all three."""
    judge = TruthJudge(mission())
    visit_all(judge, {"a": (0.3, 2.4)})  # off centre but inside the cell
    truth = judge.truth()
    assert truth.ok and truth.visited == ["a", "cafe", "home"] and truth.missed == []
    assert truth.final_cell == [2, 0] and truth.ends_home
    assert judge.verdict("success", "every key point visited and home") == (
        "success",
        "every key point visited and home",
    )


def test_a_visit_marked_outside_its_cell_turns_success_into_failure() -> None:
    """Believing cafe while truly 0.56 cells away fails the run: believed 3 of 3, truly 2, missed cafe by 34 cm."""
    judge = TruthJudge(mission())
    visit_all(judge, {"cafe": (2.0, 4.44)})
    truth = judge.truth()
    assert truth.visited == ["a", "home"] and truth.missed == ["cafe"]
    assert truth.missed_by_cm == pytest.approx([0.56 * CELL])
    assert judge.verdict("success", "every key point visited and home") == (
        "failure",
        "believed 3 of 3, truly 2: missed cafe, 34 cm off",
    )


def test_a_robot_that_does_not_truly_end_home_fails() -> None:
    """All visits true but the last tick truly outside home: the reason says where it ends."""
    judge = TruthJudge(mission())
    visit_all(judge)
    judge.observe((2.0, 0.0), (1.4, 0.0), (2, 0), [])
    status, reason = judge.verdict("success", "every key point visited and home")
    assert status == "failure" and reason == "believed 3 of 3, truly 3: ends in (1, 0), not home"


def test_a_failure_stays_the_failure_it_was() -> None:
    """A believed failure keeps its own reason; truth never turns failure into success."""
    judge = TruthJudge(mission())
    judge.observe((2.0, 0.0), (2.0, 0.0), (2, 0), [])
    assert judge.verdict("failure", "out of time after 10.0 s") == ("failure", "out of time after 10.0 s")


def test_errors_are_measured_in_cm_between_belief_and_truth() -> None:
    """max and mean error are the believed-to-true distance over the ticks, in cm."""
    judge = TruthJudge(mission())
    judge.observe((2.0, 0.0), (2.0, 0.0), (2, 0), [])
    judge.observe((2.0, 1.0), (2.3, 1.4), (2, 1), [])  # 0.5 cells off
    truth = judge.truth()
    assert truth.max_error_cm == pytest.approx(0.5 * CELL)
    assert truth.mean_error_cm == pytest.approx(0.25 * CELL)


def test_arrivals_in_the_wrong_cell_are_counted() -> None:
    """Each change of believed cell is an arrival; it is wrong when the true position is in another cell."""
    judge = TruthJudge(mission())
    judge.observe((2.0, 0.0), (2.0, 0.0), (2, 0), [])
    judge.observe((2.0, 1.0), (2.0, 1.0), (2, 1), [])
    judge.observe((2.0, 1.1), (2.0, 1.2), (2, 1), [])  # no change of cell: no arrival
    judge.observe((2.0, 2.0), (2.0, 1.45), (2, 2), [])
    truth = judge.truth()
    assert (truth.arrivals, truth.wrong_cell_arrivals) == (2, 1)


def test_the_json_form_has_the_issues_fields() -> None:
    """--json's truth object: visited, missed, wrong_cell_arrivals, max_error_cm, mean_error_cm, final_cell."""
    judge = TruthJudge(mission())
    visit_all(judge, {"a": (0.0, 3.0)})
    assert judge.truth().as_json() == {
        "visited": ["cafe", "home"],
        "missed": ["a"],
        "wrong_cell_arrivals": 1,
        "max_error_cm": round(CELL, 2),
        "mean_error_cm": round(CELL / 4, 2),
        "final_cell": [2, 0],
    }


def test_visits_from_before_a_resume_count_as_they_were_judged() -> None:
    """A resumed run starts with the earlier visits, believed and true."""
    judge = TruthJudge(mission(), resumed=["a"])
    judge.observe((2.0, 5.0), (2.0, 5.0), (2, 5), ["cafe"])
    judge.observe((2.0, 0.0), (2.0, 0.0), (2, 0), ["home"])
    truth = judge.truth()
    assert truth.ok and truth.visited == ["a", "cafe", "home"] and truth.believed == 3


@pytest.mark.parametrize(
    ("rc", "cell"),
    [((0.49, 0.0), (0, 0)), ((0.5, 0.0), (1, 0)), ((-0.5, 2.2), (0, 2)), ((3.0, -0.51), (3, -1))],
)
def test_a_cell_spans_half_a_cell_either_side_of_its_centre(rc: tuple[float, float], cell: tuple[int, int]) -> None:
    """Cell (r, c) holds r - 0.5 <= row < r + 0.5, and the same for columns."""
    assert cell_of(rc) == cell


# --- the judge in the runner ------------------------------------------------------------------------


def floor(rows: int, cols: int, home: tuple[int, int], a: tuple[int, int]) -> Mission:
    """An empty ``rows`` x ``cols`` floor with home and the key point a, the robot facing right."""
    return Mission(
        name=f"floor-{rows}x{cols}",
        grid=Grid.from_rows(["." * cols] * rows),
        cell_size_cm=CELL,
        keypoints={"home": home, "a": a},
        start="home",
        start_facing="right",
        bearings=Bearings(forward=0, right=90, backward=180, left=270),
    )


def open_floor() -> Mission:
    """A 20 x 20 open floor: home (10, 10), the key point a three cells to its right, walls out of sonar range."""
    return floor(20, 20, (10, 10), (10, 13))


def room() -> Mission:
    """A 5 x 8 room: home (2, 1), the key point a four cells to its right, every wall within sonar range."""
    return floor(5, 8, (2, 1), (2, 5))


def run_on(mission: Mission, robot: SimRobotConfig, trace: TraceWriter | None = None) -> RunResult:
    drivers = build_sim_drivers(mission, Scenario(robot=robot), seed=1)
    try:
        return Runner(mission, drivers, trace=trace).run()
    finally:
        drivers.close()


def test_slip_that_makes_the_robot_believe_it_arrived_is_not_a_success() -> None:
    """With 30 % slip the robot counts three cells while it truly drives two, on a floor where nothing is in
    sonar range: its belief is in a's cell, but no reading confirms it (before the edge check it claimed a
    there, truly two cells short), so it claims nothing and fails by name; the truth agrees."""
    result = run_on(open_floor(), SimRobotConfig(encoder_slip=0.3))
    assert result.visited == [] and result.status == "failure" and result.exit_code != 0
    assert result.reason.startswith("unsure at (10, 13)")
    assert result.truth is not None and result.truth["visited"] == []


def test_a_true_run_reports_its_truth_and_succeeds() -> None:
    """On the ideal robot the truth agrees: success, every key point truly visited, the error a few cm."""
    result = run_on(room(), SimRobotConfig())
    assert result.status == "success" and result.exit_code == 0
    assert result.truth is not None and result.truth["visited"] == ["a", "home"] and result.truth["missed"] == []
    assert result.truth["max_error_cm"] < 10


def test_the_trace_carries_the_true_pose_in_cell_units(tmp_path: Path) -> None:
    """Every tick record has true_pose [row, col, theta] with cell (r, c) centred at (r, c); the end has truth."""
    mission = room()
    trace = TraceWriter.create(tmp_path / "t.jsonl", trace_header(mission, None, 1, 20.0, "sim"))
    run_on(mission, SimRobotConfig(), trace)
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    ticks = [r for r in records if r["type"] == "tick"]
    assert ticks[0]["true_pose"] == [2.0, 1.0, 90.0]
    assert all(abs(t["true_pose"][0] - 2.0) < 0.2 and 0.5 <= t["true_pose"][1] <= 5.5 for t in ticks)
    assert records[-1]["report"]["truth"]["visited"] == ["a", "home"]


def test_a_visit_is_judged_where_the_robot_stood_when_the_tick_sensed_it() -> None:
    """The tick that claims a carries the robot off as its command is acted on (what a kidnap does the moment
    a stop lets the robot stand): the claim was made, and true, where the robot stood when the tick read its
    sensors, so a counts as truly visited."""
    mission = room()
    drivers = build_sim_drivers(mission, Scenario(robot=SimRobotConfig()), seed=1)
    world, apply = drivers.world, drivers.motors.apply
    carried: list[tuple[float, float, float]] = []

    def apply_then_carry(motion):  # type: ignore[no-untyped-def]
        apply(motion)
        if "a" in bb.get(bb.VISITED) and not carried:
            carried.append(world.pose_rc())
            world._y -= 2 * CELL  # two rows off, at once, as the tick's command is acted on

    drivers.motors.apply = apply_then_carry  # type: ignore[method-assign]
    try:
        result = Runner(mission, drivers, max_time_s=60.0).run()
    finally:
        drivers.close()
    assert carried and cell_of(carried[0][:2]) == (2, 5)
    assert result.truth is not None and result.truth["visited"][:1] == ["a"] and "a" not in result.truth["missed"]

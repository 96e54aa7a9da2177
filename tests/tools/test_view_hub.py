"""The hand-over between the tick loop and the viewers: capture only when asked, never wait on a viewer."""

from __future__ import annotations

import threading

from btnav.drivers.sim import build_sim_drivers
from btnav.formats.mission import load_mission
from btnav.runner.loop import Runner, TickView
from btnav.tools.view import hub as hub_module
from btnav.tools.view.hub import Hub
from tests.helpers import MISSIONS
from tests.tools.viewing import poll


def runner_with_hub(max_time_s: float = 5.0) -> tuple[Runner, Hub]:
    mission = load_mission(MISSIONS / "paper.yaml")
    runner = Runner(mission, build_sim_drivers(mission, seed=0), max_time_s=max_time_s)
    hub = Hub(mission)
    runner.on_tick = hub.on_tick
    return runner, hub


def test_no_capture_while_no_viewer_waits():
    """After the first capture nobody asks for another, so a whole run makes no more."""
    runner, hub = runner_with_hub()
    runner.run()
    assert hub.captures == 1
    assert len(hub.trail.cells) > 1 and len(hub.trail.true) > 1  # the trails grow every tick all the same


def test_a_waiting_viewer_gets_the_next_tick(monkeypatch):
    """A viewer waiting for something newer than what it has gets a capture of a later tick."""
    monkeypatch.setattr(hub_module, "MIN_INTERVAL_S", 0.0)
    runner, hub = runner_with_hub()
    seq0, cap0 = 0, None
    got = {}
    viewer = threading.Thread(target=lambda: got.setdefault("cap", hub.wait_newer(seq0, 30)))
    viewer.start()
    poll(lambda: hub.wanted, what="the viewer asking")
    runner.run()
    viewer.join(30)
    seq, cap = got["cap"]
    assert seq > seq0 and cap is not None and cap.tick >= 1 and cap0 is None


def test_captures_are_rate_limited(monkeypatch):
    """However eager the viewers, captures are at least MIN_INTERVAL_S of wall time apart."""
    clock = iter(i * 0.01 for i in range(100000))
    monkeypatch.setattr(hub_module.time, "monotonic", lambda: next(clock))
    runner, hub = runner_with_hub(max_time_s=2.0)  # 40 ticks, 0.01 s of "wall time" apart

    def eager(view: TickView) -> None:
        hub.wanted = True
        hub.on_tick(view)

    runner.on_tick = eager
    runner.run()
    assert 7 <= hub.captures <= 9  # 40 ticks x 0.01 s / 0.05 s


def test_the_loop_does_not_wait_for_a_viewer_encoding(monkeypatch):
    """A viewer busy turning a capture into JSON does not hold the loop up."""
    monkeypatch.setattr(hub_module, "MIN_INTERVAL_S", 0.0)
    runner, hub = runner_with_hub(max_time_s=1.0)
    with hub._json_lock:  # as if a viewer were encoding right now
        hub.wanted = True
        runner.run()
    assert hub.captures >= 1


def test_snapshot_json_is_made_once_per_capture():
    """Every viewer of the same capture gets the same bytes, encoded once."""
    runner, hub = runner_with_hub()
    runner.run()
    seq, cap = hub.wait_newer(-1, 0)
    assert hub.snapshot_bytes(seq, cap) is hub.snapshot_bytes(seq, cap)


def test_finish_publishes_the_end_and_nothing_is_left_to_stop():
    """The final capture carries the report; waiting viewers wake at once; Stop then has nothing to do."""
    runner, hub = runner_with_hub()
    result = runner.run()
    hub.finish(result.as_json())
    seq, cap = hub.wait_newer(10**9, 30)
    assert cap is not None and cap.end is not None and cap.end["status"] == result.status
    assert cap.tick == result.ticks
    assert hub.request_stop() is False and not hub.stop_requested


def test_stop_is_asked_of_the_runner():
    """Stop from a viewer is a flag the runner's should_stop reads at its next tick."""
    runner, hub = runner_with_hub(max_time_s=60)
    runner.should_stop = lambda: "stopped from the viewer" if hub.stop_requested else None

    def on_tick(view: TickView) -> None:
        hub.on_tick(view)
        if view.tick == 30:  # a viewer presses Stop
            assert hub.request_stop()

    runner.on_tick = on_tick
    result = runner.run()
    assert result.status == "interrupted" and result.reason == "stopped from the viewer"
    assert result.exit_code == 130 and result.ticks == 30

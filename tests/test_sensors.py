"""btnav sensors: one sample of every sensor, the live view, and the I2C probe on fake buses."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from btnav.drivers.base import DriverSet
from btnav.drivers.pi.fakes import FakeHMC5883L, FakeQMC5883L, FakeQMC5883P, FakeSMBus
from btnav.drivers.sim import build_sim_drivers
from btnav.errors import DriverError
from btnav.formats.mission import Bearings, Mission
from btnav.formats.scenario import Fault, Scenario, SimRobotConfig
from btnav.planning.grid import Grid
from btnav.tools.sensors import format_sample, probe, sample, watch
from tests.helpers import InterruptingClock

CELL = 60.96
QUIET = SimRobotConfig(compass_noise_deg=0.0, range_noise_cm=0.0)


def drivers(*faults: Fault, robot: SimRobotConfig = QUIET) -> DriverSet:
    """A 4 x 3 open map, the robot in the bottom middle cell facing forward (bearing 12°)."""
    mission = Mission(
        name="t",
        grid=Grid.from_rows(["..."] * 4),
        cell_size_cm=CELL,
        keypoints={"home": (3, 1)},
        start="home",
        start_facing="forward",
        bearings=Bearings(forward=12.0, right=101.5, backward=191.0, left=283.0),
    )
    return build_sim_drivers(mission, Scenario(robot=robot, faults=faults))


class TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


# --- sample -------------------------------------------------------------------------------------


def test_a_sample_reads_every_sensor() -> None:
    """Heading, range to the wall 3.5 cells ahead, zero ticks, the raw field and no errors."""
    reading = sample(drivers())
    assert reading["t_s"] == 0.0
    assert reading["heading_deg"] == pytest.approx(12.0)
    assert reading["range_cm"] == pytest.approx(3.5 * CELL)
    assert reading["ticks"] == [0, 0]
    assert len(reading["field"]) == 3
    assert reading["errors"] == {}


def test_a_failing_sensor_is_reported_not_raised() -> None:
    """A compass raising DriverError gives heading None and its message; the other sensors still read."""
    reading = sample(drivers(Fault("compass", "error")))
    assert reading["heading_deg"] is None
    assert reading["field"] is None
    assert "simulated compass: injected read error" in reading["errors"]["compass"]
    assert set(reading["errors"]) == {"compass", "field"}
    assert reading["range_cm"] == pytest.approx(3.5 * CELL)
    assert reading["ticks"] == [0, 0]


def test_any_exception_from_a_part_is_reported() -> None:
    """Even an exception that is not a DriverError is shown with its type instead of stopping the tool."""

    class Broken:
        def range_cm(self) -> float:
            raise RuntimeError("echo pin not set up")

    d = drivers()
    d.rangefinder = Broken()
    reading = sample(d)
    assert reading["range_cm"] is None
    assert reading["errors"] == {"rangefinder": "RuntimeError: echo pin not set up"}


def test_a_missing_reading_is_not_an_error() -> None:
    """A dead ultrasonic (no echo ever) reads None with no error, and shows as -- in the line."""
    reading = sample(drivers(Fault(sensor="range", kind="dead")))
    assert reading["range_cm"] is None
    assert reading["errors"] == {}
    assert "range --" in format_sample(reading)


def test_the_line_names_each_failure() -> None:
    """A failed read shows ERR in its place and its message after a bar."""
    line = format_sample(sample(drivers(Fault("encoders", "error"))))
    assert "ticks ERR" in line
    assert "| encoders: simulated wheel encoders: injected read error" in line
    assert "heading  12.0°" in line


# --- watch --------------------------------------------------------------------------------------


def test_watch_writes_one_line_per_sample_when_not_a_terminal() -> None:
    """Into a file or pipe, watch writes max_samples lines paced on the drivers' clock."""
    out = io.StringIO()
    d = drivers()
    assert watch(d, out, hz=5.0, max_samples=3) == 3
    lines = out.getvalue().splitlines()
    assert [line.split()[1] for line in lines] == ["0.0", "0.2", "0.4"]
    assert "\r" not in out.getvalue()
    assert d.clock.now_s() == pytest.approx(0.4)


def test_watch_redraws_one_line_on_a_terminal() -> None:
    """On a terminal each sample overwrites the line with a carriage return; one newline at the end."""
    out = TTY()
    watch(drivers(), out, hz=5.0, max_samples=3)
    text = out.getvalue()
    assert text.count("\r") == 3
    assert text.count("\n") == 1 and text.endswith("\n")
    assert "\x1b[K" in text


def test_watch_finishes_its_line_on_ctrl_c() -> None:
    """Ctrl-C while watching ends the redrawn line and reaches the caller (the CLI exits 130)."""
    out = TTY()
    d = drivers()
    d.clock = InterruptingClock(d.clock, 3)
    with pytest.raises(KeyboardInterrupt):
        watch(d, out, hz=5.0)
    text = out.getvalue()
    assert text.count("\r") == 2
    assert text.endswith("\n")


# --- probe --------------------------------------------------------------------------------------


def test_probe_finds_both_compasses() -> None:
    """An HMC5883L at 0x1e and a QMC5883L at 0x0d show in the i2cdetect grid and are named."""
    bus = FakeSMBus(1)
    FakeHMC5883L(bus)
    FakeQMC5883L(bus)
    lines = probe(bus)
    assert lines[0].startswith("I2C bus 1")
    assert lines[1].split() == [f"{c:x}" for c in range(16)]
    assert lines[2] == "00:                         -- -- -- -- -- 0d -- --"
    assert lines[3] == "10: -- -- -- -- -- -- -- -- -- -- -- -- -- -- 1e --"
    assert lines[9] == "70: -- -- -- -- -- -- -- --"
    assert lines[10].startswith("0x0d: QMC5883L compass")
    assert lines[11] == "0x1e: HMC5883L compass (identity H43)"
    assert len(lines) == 12


def test_probe_says_when_the_compass_is_the_clone() -> None:
    """Only a QMC5883L answering: the line says which chip setting to use."""
    bus = FakeSMBus(1)
    FakeQMC5883L(bus)
    lines = probe(bus, scan=False)
    assert lines[0].startswith("0x0d: QMC5883L compass")
    assert lines[1] == "the compass is a QMC5883L: set drivers.compass.chip: qmc5883l (or auto)"


def test_probe_lists_other_devices_and_says_no_compass() -> None:
    """A bus with only an unknown device lists it and says no compass answered, naming both addresses."""
    bus = FakeSMBus(1)
    bus.add_device(0x68)
    lines = probe(bus)
    assert "60: -- -- -- -- -- -- -- -- 68 -- -- -- -- -- -- --" in lines
    assert "0x68: some device (not a compass btnav knows at this address)" in lines
    assert lines[-1].startswith("no compass answered on I2C bus 1: nothing at 0x1e (HMC5883L) or 0x0d (QMC5883L)")


def test_probe_without_the_i2c_device_is_one_clear_error() -> None:
    """A bus number with no /dev/i2c-N is a one-line DriverError saying how to enable I2C."""
    number = 97
    if Path(f"/dev/i2c-{number}").exists():
        pytest.skip(f"/dev/i2c-{number} exists here")
    with pytest.raises(DriverError, match=f"/dev/i2c-{number} is missing: enable I2C") as info:
        probe(number)
    assert "\n" not in str(info.value)


def test_probe_names_a_qmc5883p_as_unsupported() -> None:
    """A QMC5883P at 0x2C is listed by name, as a chip btnav does not support."""
    bus = FakeSMBus(1)
    FakeQMC5883P(bus)
    lines = probe(bus, scan=False)
    assert lines[0].startswith("0x2c: QMC5883P compass") and "does not support" in lines[0]
    assert lines[-1].startswith("no compass answered on I2C bus 1")

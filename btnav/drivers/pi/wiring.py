"""The ``pi`` driver set: a mission's ``drivers:`` wiring -> compass, rangefinder, encoders, motors, clock.

Dry-run rule: the compass talks to a :class:`~btnav.drivers.fakes.FakeSMBus` (carrying a fake compass
that reads the bearing of the mission's ``start_facing``) exactly when no ``smbus`` is passed and the
GPIO pins are gpiozero mock pins — ``GPIOZERO_PIN_FACTORY=mock`` in the environment, or a
``MockFactory`` passed as ``pin_factory``. ``BTNAV_FAKE_I2C=1`` forces the fake bus (say, a Pi whose
compass is not wired yet), ``BTNAV_FAKE_I2C=0`` forces the real one. So on a laptop::

    GPIOZERO_PIN_FACTORY=mock GPIOZERO_MOCK_PIN_CLASS=mockpwmpin btnav run MISSION --driver pi

runs end to end on mock pins: nothing moves, so the mission does not reach its goals, but every part is
built, read, commanded and closed as on the robot.

Whatever is missing (a pin factory, PWM, ``/dev/i2c-N``, the compass) is one DriverError line that says
how to fix it. The motors tell the encoders each command (``on_command``), which is how single-channel
encoders get their sign. Each part has its own builder (:func:`open_i2c_bus`, :func:`open_compass`,
:func:`build_encoders`, :func:`build_motors`, :func:`build_rangefinder`), which ``btnav doctor`` uses
one by one, so that one missing part does not hide the others.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

from btnav.drivers.base import DriverSet
from btnav.drivers.clock import RealClock
from btnav.drivers.pi.chips import find_compass
from btnav.drivers.pi.encoders import WheelEncoders
from btnav.drivers.pi.factories import is_mock, no_pwm_fix, resolve_pin_factory
from btnav.drivers.pi.fakes import FakeHMC5883L, FakeQMC5883L, FakeSMBus
from btnav.drivers.pi.hcsr04 import UltrasonicRangefinder
from btnav.drivers.pi.hmc5883l import HMC5883L
from btnav.drivers.pi.i2c_compass import I2CBus, open_smbus
from btnav.drivers.pi.motors import GpioMotors
from btnav.drivers.pi.qmc5883l import QMC5883L
from btnav.errors import DriverError
from btnav.motion import Motion

if TYPE_CHECKING:
    from btnav.formats.mission import CompassWiring, Mission

__all__ = [
    "build_encoders",
    "build_motors",
    "build_pi_drivers",
    "build_rangefinder",
    "dry_run_bus",
    "open_compass",
    "open_i2c_bus",
    "wants_fake_i2c",
]

FAKE_I2C_ENV = "BTNAV_FAKE_I2C"
_DRIVERS: dict[str, type[HMC5883L] | type[QMC5883L]] = {"hmc5883l": HMC5883L, "qmc5883l": QMC5883L}


def wants_fake_i2c(pin_factory: Any, environ: Mapping[str, str] = os.environ) -> bool:
    """True when the compass should use a FakeSMBus: ``BTNAV_FAKE_I2C`` if set (1 yes, 0 no), else mock pins."""
    setting = environ.get(FAKE_I2C_ENV, "").strip()
    if setting:
        if setting not in ("0", "1"):
            raise DriverError(f"{FAKE_I2C_ENV}={setting!r}: use 1 (fake I2C bus) or 0 (the real /dev/i2c-N)")
        return setting == "1"
    return pin_factory is not None and is_mock(pin_factory)


def open_compass(wiring: CompassWiring, smbus: I2CBus) -> HMC5883L | QMC5883L:
    """The compass the wiring names on ``smbus``, configured and read back; ``chip: auto`` tries the
    configured address, then 0x1E (HMC5883L), then 0x0D (QMC5883L). When the chip is not where the
    wiring says, the DriverError names what answers instead and the setting that fixes it."""
    search = find_compass(smbus, wiring.chip, wiring.address, wiring.bus)
    if search.chip is None or search.address is None:
        raise DriverError(search.message())
    return _DRIVERS[search.chip](
        bus=wiring.bus,
        address=search.address,
        declination_deg=wiring.declination_deg,
        offsets=wiring.offsets,
        scales=wiring.scales,
        flip=wiring.flip,
        smbus=smbus,
    )


def dry_run_bus(mission: Mission) -> FakeSMBus:
    """A FakeSMBus with a fake compass that reads the bearing the mission starts facing."""
    wiring = mission.drivers.compass
    bus = FakeSMBus(wiring.bus)
    model_class = FakeQMC5883L if wiring.chip == "qmc5883l" else FakeHMC5883L
    model = model_class(bus, wiring.address)
    model.set_heading(
        mission.bearings.of(mission.start_facing),
        offsets=wiring.offsets,
        scales=wiring.scales,
        declination_deg=wiring.declination_deg,
        flip=wiring.flip,
    )
    return bus


def open_i2c_bus(mission: Mission, pin_factory: Any) -> Any:
    """The compass's bus: a FakeSMBus carrying a fake compass when :func:`wants_fake_i2c`, else
    ``/dev/i2c-N`` (a DriverError saying how to enable I2C when it is missing). The caller closes it."""
    if wants_fake_i2c(pin_factory):
        return dry_run_bus(mission)
    return open_smbus(mission.drivers.compass.bus, "compass")


def _gpio_part(part: str, pins: str, pin_factory: Any, build: Callable[[], Any]) -> Any:
    """Build one GPIO part, turning gpiozero's errors into one DriverError line naming the part and pins."""
    from gpiozero import GPIOZeroError, PinPWMUnsupported

    try:
        return build()
    except PinPWMUnsupported as exc:
        raise DriverError(
            f"{part} on {pins}: the pin factory {type(pin_factory).__name__} has no PWM: {no_pwm_fix(pin_factory)}"
        ) from exc
    except (GPIOZeroError, ValueError) as exc:
        raise DriverError(f"{part} on {pins}: {type(exc).__name__}: {exc}") from exc


def _encoder_pins(mission: Mission) -> str:
    """The encoders' pins for messages: ``GPIO17 and GPIO27`` or ``GPIO17/22 and GPIO27/23``."""
    enc = mission.drivers.encoders
    if enc.left_b is None:
        return f"GPIO{enc.left} and GPIO{enc.right}"
    return f"GPIO{enc.left}/{enc.left_b} and GPIO{enc.right}/{enc.right_b}"


def build_encoders(mission: Mission, pin_factory: Any) -> WheelEncoders:
    """The wheel encoders ``drivers.encoders`` describes (single channel or quadrature, with debounce)."""
    enc = mission.drivers.encoders
    if (enc.left_b is None) != (enc.right_b is None):
        raise DriverError("encoders: set both drivers.encoders.left_b and right_b for quadrature encoders, or neither")
    quadrature = enc.left_b is not None
    if quadrature and mission.robot.edges != "rising":
        raise DriverError(
            f"encoders on {_encoder_pins(mission)}: quadrature encoders count one tick per full cycle; "
            f"set robot.edges: rising"
        )
    return _gpio_part(
        "wheel encoders",
        _encoder_pins(mission),
        pin_factory,
        lambda: WheelEncoders(
            enc.left,
            enc.right,
            quadrature=quadrature,
            left_b=enc.left_b,
            right_b=enc.right_b,
            edges=mission.robot.edges,
            pin_factory=pin_factory,
            bounce_ms=enc.bounce_ms,
        ),
    )


def build_motors(mission: Mission, pin_factory: Any, on_command: Callable[[Motion], None] | None = None) -> GpioMotors:
    """The two PWM motors ``drivers.motors`` describes; ``on_command`` hears every command."""
    mot = mission.drivers.motors
    pins = f"GPIO{mot.left[0]}/{mot.left[1]} and GPIO{mot.right[0]}/{mot.right[1]}"
    if mot.enable is not None:
        pins += f" (enable GPIO{mot.enable[0]}/{mot.enable[1]})"
    return _gpio_part(
        "motors",
        pins,
        pin_factory,
        lambda: GpioMotors(mot.left, mot.right, enable=mot.enable, pin_factory=pin_factory, on_command=on_command),
    )


def build_rangefinder(mission: Mission, pin_factory: Any) -> UltrasonicRangefinder:
    """The HC-SR04 ``drivers.rangefinder`` describes."""
    rng = mission.drivers.rangefinder
    return _gpio_part(
        "HC-SR04 rangefinder",
        f"trigger GPIO{rng.trigger}, echo GPIO{rng.echo}",
        pin_factory,
        lambda: UltrasonicRangefinder(
            rng.trigger,
            rng.echo,
            max_distance_m=rng.max_distance_m,
            queue_len=rng.queue_len,
            pin_factory=pin_factory,
        ),
    )


def build_pi_drivers(mission: Mission, *, pin_factory: Any = None, smbus: I2CBus | None = None) -> DriverSet:
    """The Pi drivers for ``mission.drivers`` plus a RealClock, as a DriverSet whose close() stops the
    motors and releases every pin and bus. A bus passed as ``smbus`` stays the caller's to close."""
    factory = resolve_pin_factory(pin_factory)
    closers: list[Callable[[], None]] = []

    def unwind() -> None:
        for close in reversed(closers):
            with contextlib.suppress(Exception):  # the original error is the one to report
                close()

    try:
        bus = smbus
        if bus is None:
            bus = open_i2c_bus(mission, factory)
            closers.append(bus.close)
        compass = open_compass(mission.drivers.compass, bus)
        closers.append(compass.close)
        encoders = build_encoders(mission, factory)
        closers.append(encoders.close)
        motors = build_motors(mission, factory, on_command=encoders.set_direction_from)
        closers.append(motors.close)
        rangefinder = build_rangefinder(mission, factory)
        closers.append(rangefinder.close)
    except BaseException:
        unwind()
        raise

    return DriverSet(
        compass=compass,
        rangefinder=rangefinder,
        encoders=encoders,
        motors=motors,
        clock=RealClock(),
        # DriverSet.close stops the motors before any closer; then the reverse of the build order, bus last.
        closers=list(reversed(closers)),
    )

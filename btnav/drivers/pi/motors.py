"""Two DC motors through an H-bridge (L298N style), driven with PWM by ``gpiozero.Robot``.

``left``/``right`` rotate in place: ``left`` runs the right wheel forward and the left wheel backward.
Every call takes one lock, so a watchdog thread may call :meth:`GpioMotors.stop` while the tick loop
calls :meth:`GpioMotors.apply`. ``on_command`` is the seam to single-channel wheel encoders, which
cannot tell direction themselves: it is called with every command once the pins carry it
(``WheelEncoders.set_direction_from``). With the pigpio pin factory the PWM outlives the process (the
pigpiod daemon keeps it), which the driver says once when it is built
(:func:`~btnav.drivers.pi.factories.pwm_crash_caveat`).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from btnav.drivers.pi.factories import pwm_crash_caveat, say_once
from btnav.errors import DriverError
from btnav.motion import STOP, Motion

__all__ = ["GpioMotors"]


class GpioMotors:
    """Two PWM motors: ``apply(Motion)`` drives them until the next command; ``stop()`` any time.

    ``left`` and ``right`` are (forward pin, backward pin) in BCM numbers; ``enable`` the optional
    (left, right) enable pins of bridges that have them (held high). ``pin_factory`` as in gpiozero.
    """

    def __init__(
        self,
        left: tuple[int, int] = (5, 6),
        right: tuple[int, int] = (13, 19),
        enable: tuple[int, int] | None = None,
        pin_factory: Any = None,
        *,
        on_command: Callable[[Motion], None] | None = None,
    ) -> None:
        from gpiozero import Motor, Robot

        self.left_pins = tuple(left)
        self.right_pins = tuple(right)
        self.enable_pins = None if enable is None else tuple(enable)
        self.on_command = on_command
        self._lock = threading.Lock()
        self._last: Motion = STOP
        self._closed = False
        built: list[Any] = []
        try:
            left_motor = Motor(
                left[0], left[1], enable=None if enable is None else enable[0], pwm=True, pin_factory=pin_factory
            )
            built.append(left_motor)
            right_motor = Motor(
                right[0], right[1], enable=None if enable is None else enable[1], pwm=True, pin_factory=pin_factory
            )
            built.append(right_motor)
            self._robot = Robot(left=left_motor, right=right_motor, pin_factory=pin_factory)
        except BaseException:
            for device in reversed(built):
                device.close()
            raise
        say_once(pwm_crash_caveat(self._robot.pin_factory))

    @property
    def last_command(self) -> Motion:
        """The last motion the pins were set to (STOP after stop() or close())."""
        return self._last

    def apply(self, motion: Motion) -> None:
        """Drive as ``motion`` says: forward (steered by ``motion.curve``), rotate left, rotate right or stop,
        at ``motion.pwm``.

        After close() a stop is a no-op and anything else raises DriverError."""
        with self._lock:
            if self._closed:
                if motion.action == "stop":
                    return
                raise DriverError(f"motors on GPIO {self.left_pins} and {self.right_pins}: {motion} after close()")
            if motion.action == "forward":
                curve = motion.curve  # gpiozero slows one wheel: curve_right bears right, curve_left left
                self._robot.forward(motion.pwm, curve_left=max(-curve, 0.0), curve_right=max(curve, 0.0))
            elif motion.action == "left":
                self._robot.left(motion.pwm)
            elif motion.action == "right":
                self._robot.right(motion.pwm)
            else:
                self._robot.stop()
            self._last = motion
            if self.on_command is not None:
                self.on_command(motion)

    def spin_wheel(self, side: str, pwm: float) -> None:
        """Run one wheel (``left`` or ``right``) forward at ``pwm`` and hold the other still, until the next
        command: how ``btnav doctor`` checks that each encoder counts its own wheel. ``on_command`` hears
        it as ``forward`` (the wheel that turns goes forward)."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', not {side!r}")
        with self._lock:
            if self._closed:
                raise DriverError(f"motors on GPIO {self.left_pins} and {self.right_pins}: spin after close()")
            turning, still = (
                (self._robot.left_motor, self._robot.right_motor)
                if side == "left"
                else (self._robot.right_motor, self._robot.left_motor)
            )
            still.stop()
            turning.forward(pwm)
            self._last = Motion("forward", pwm)
            if self.on_command is not None:
                self.on_command(self._last)

    def stop(self) -> None:
        """Both wheels off now; safe from any thread, repeatedly, and after close()."""
        self.apply(STOP)

    def close(self) -> None:
        """Stop, then release the pins; safe to call twice."""
        with self._lock:
            if self._closed:
                return
            try:
                self._robot.stop()
                self._last = STOP
            finally:
                self._closed = True
                self._robot.close()

    def __enter__(self) -> GpioMotors:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"GpioMotors(left={self.left_pins}, right={self.right_pins}, enable={self.enable_pins})"

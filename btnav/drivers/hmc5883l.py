"""The HMC5883L three-axis compass over I2C (smbus2), plus the I2C and heading helpers both compasses share.

The part is checked by its identity bytes (``H43``), set to 8-sample averaging at 15 Hz, gain 1090 LSB/G
and continuous mode; each heading is one six-byte block read (X, Z, Y, big-endian), so the part never
mixes two samples. Many boards sold as HMC5883L carry a QMC5883L clone at 0x0D instead: the identity
check says so and names the setting that fixes it. The register map is in the project's HARDWARE.md.
"""

from __future__ import annotations

import errno as errno_codes
import math
import os
import time
from collections.abc import Sequence
from typing import Any, Protocol

from btnav.errors import DriverError

__all__ = [
    "DEFAULT_ADDRESS",
    "HMC5883L",
    "I2CBus",
    "answers_as_hmc5883l",
    "check_measured",
    "describe_oserror",
    "heading_from_field",
    "i2c_error",
    "open_smbus",
    "wrap_deg",
]

DEFAULT_ADDRESS = 0x1E
#: The errno of an I2C transfer nobody acknowledged on Linux (the name is missing on macOS).
EREMOTEIO = getattr(errno_codes, "EREMOTEIO", 121)
IDENTITY = b"H43"

REG_CONFIG_A = 0x00
REG_CONFIG_B = 0x01
REG_MODE = 0x02
REG_DATA = 0x03  # X msb, X lsb, Z msb, Z lsb, Y msb, Y lsb
REG_STATUS = 0x09
REG_IDENTITY = 0x0A  # 0x0A-0x0C

CONFIG_A = 0b0111_0000  # bits 6:5 = 11 -> 8-sample average; bits 4:2 = 100 -> 15 Hz; normal measurement
CONFIG_B = 0b0010_0000  # bits 7:5 = 001 -> gain 1090 LSB/gauss (+-1.3 G)
MODE_CONTINUOUS = 0x00
OVERFLOW = -4096
STATUS_READY = 0x01
#: Polls of the status register while waiting for the first sample after the gain change (~10 ms apart;
#: one sample takes 67 ms at 15 Hz).
READY_POLLS = 12


class I2CBus(Protocol):
    """The part of ``smbus2.SMBus`` the compass drivers use (a :class:`~btnav.drivers.fakes.FakeSMBus` fits)."""

    def read_byte_data(self, i2c_addr: int, register: int) -> int: ...

    def write_byte_data(self, i2c_addr: int, register: int, value: int) -> None: ...

    def read_i2c_block_data(self, i2c_addr: int, register: int, length: int) -> list[int]: ...

    def close(self) -> None: ...


def wrap_deg(angle_deg: float) -> float:
    """``angle_deg`` wrapped into [0, 360); folds the 360.0 that ``-1e-15 % 360.0`` gives back to 0.0."""
    wrapped = angle_deg % 360.0
    return 0.0 if wrapped >= 360.0 else wrapped


def heading_from_field(
    x: float,
    y: float,
    *,
    offsets: Sequence[float] = (0.0, 0.0),
    scales: Sequence[float] = (1.0, 1.0),
    declination_deg: float = 0.0,
) -> float:
    """Heading in [0, 360) from horizontal field components: subtract hard-iron offsets, multiply by
    soft-iron scales, then ``atan2(y, x)`` in degrees plus the declination."""
    xc = (x - offsets[0]) * scales[0]
    yc = (y - offsets[1]) * scales[1]
    return wrap_deg(math.degrees(math.atan2(yc, xc)) + declination_deg)


def describe_oserror(exc: OSError, bus: int | None = None) -> str:
    """``errno 121 (Remote I/O error)`` with a hint for the errnos a Pi's I2C controller gives."""
    if exc.errno is None:
        return f"{exc} (no errno)"
    text = f"errno {exc.errno} ({os.strerror(exc.errno)})"
    if exc.errno == EREMOTEIO:
        where = "BUS" if bus is None else bus
        text += f": nothing acknowledged; check SDA/SCL wiring, power and the address (i2cdetect -y {where})"
    elif exc.errno == errno_codes.ETIMEDOUT:
        text += ": the bus timed out; check for a part holding SDA low and the pull-ups"
    return text


def i2c_error(part: str, bus: int, address: int, action: str, exc: OSError) -> DriverError:
    """A DriverError naming the part, the bus, the address in hex and the errno of a failed transfer."""
    return DriverError(f"{part} on I2C bus {bus} at 0x{address:02x}: {action} failed: {describe_oserror(exc, bus)}")


def open_smbus(bus: int, part: str) -> Any:
    """``smbus2.SMBus(bus)``, or a DriverError saying /dev/i2c-N is missing and how to enable I2C."""
    from smbus2 import SMBus

    device = f"/dev/i2c-{bus}"
    try:
        return SMBus(bus)
    except FileNotFoundError as exc:
        raise DriverError(
            f"{part}: {device} is missing: enable I2C (sudo raspi-config -> Interface Options -> I2C, "
            f"or dtparam=i2c_arm=on in /boot/firmware/config.txt) and reboot"
        ) from exc
    except PermissionError as exc:
        raise DriverError(
            f"{part}: no permission to open {device}: add the user to the i2c group (sudo adduser $USER i2c) "
            f"and log in again"
        ) from exc
    except OSError as exc:
        raise DriverError(f"{part}: opening {device} failed: {describe_oserror(exc, bus)}") from exc


def to_int16(msb: int, lsb: int) -> int:
    """Two bytes as a signed 16-bit two's complement integer."""
    value = (msb << 8) | lsb
    return value - 0x10000 if value & 0x8000 else value


def check_measured(part: str, bus: int, address: int, x: int, y: int) -> None:
    """Raise DriverError when x and y are both exactly 0: the part has not measured yet (a real field
    never gives that), and atan2(0, 0) would pass for a heading of 0."""
    if x == 0 and y == 0:
        raise DriverError(
            f"{part} on I2C bus {bus} at 0x{address:02x}: x and y both read 0: no measurement yet "
            f"(the part is not in continuous mode or was just reset)"
        )


def answers_as_hmc5883l(smbus: I2CBus, address: int = DEFAULT_ADDRESS) -> bool:
    """True when ``address`` answers with the HMC5883L identity ``H43``; a silent address is False."""
    try:
        return bytes(smbus.read_i2c_block_data(address, REG_IDENTITY, 3)) == IDENTITY
    except OSError:
        return False


class HMC5883L:
    """An HMC5883L compass: ``heading_deg()`` in [0, 360) after calibration and declination.

    ``smbus`` is any object with smbus2's methods (tests pass a FakeSMBus); without one the driver opens
    ``/dev/i2c-<bus>`` itself and closes it in :meth:`close`. A bus passed in stays the caller's to close.
    """

    part = "HMC5883L compass"

    def __init__(
        self,
        bus: int = 1,
        address: int | None = DEFAULT_ADDRESS,
        declination_deg: float = 0.0,
        offsets: Sequence[float] = (0.0, 0.0),
        scales: Sequence[float] = (1.0, 1.0),
        smbus: I2CBus | None = None,
    ) -> None:
        self.bus = bus
        self.address = DEFAULT_ADDRESS if address is None else address
        self.declination_deg = float(declination_deg)
        self.offsets = (float(offsets[0]), float(offsets[1]))
        self.scales = (float(scales[0]), float(scales[1]))
        self._owns_bus = smbus is None
        self._smbus: I2CBus = open_smbus(bus, self.part) if smbus is None else smbus
        self._closed = False
        try:
            self._check_identity()
            self._configure()
        except BaseException:
            self.close()
            raise

    def _check_identity(self) -> None:
        try:
            identity = bytes(self._smbus.read_i2c_block_data(self.address, REG_IDENTITY, 3))
        except OSError as exc:
            raise DriverError(
                f"{self.part} on I2C bus {self.bus} at 0x{self.address:02x}: reading the identity failed: "
                f"{describe_oserror(exc, self.bus)}{self._qmc_hint()}"
            ) from exc
        if identity != IDENTITY:
            raise DriverError(
                f"{self.part} on I2C bus {self.bus} at 0x{self.address:02x}: identity registers 0x0A-0x0C read "
                f"{identity.hex(' ')} ({identity!r}), expected 48 34 33 (b'H43'): not an HMC5883L"
                f"{self._qmc_hint()}"
            )

    def _qmc_hint(self) -> str:
        from btnav.drivers.qmc5883l import DEFAULT_ADDRESS as QMC_ADDRESS
        from btnav.drivers.qmc5883l import answers_as_qmc5883l

        if self.address != QMC_ADDRESS and answers_as_qmc5883l(self._smbus, QMC_ADDRESS):
            return "; found a QMC5883L at 0x0D; set drivers.compass.chip: qmc5883l"
        return ""

    def _configure(self) -> None:
        try:
            self._smbus.write_byte_data(self.address, REG_CONFIG_A, CONFIG_A)
            self._smbus.write_byte_data(self.address, REG_CONFIG_B, CONFIG_B)
            self._smbus.write_byte_data(self.address, REG_MODE, MODE_CONTINUOUS)
            # The first sample after a gain change still uses the old gain: wait for it and drop it.
            for _ in range(READY_POLLS):
                if self._smbus.read_byte_data(self.address, REG_STATUS) & STATUS_READY:
                    break
                time.sleep(0.01)
            self._smbus.read_i2c_block_data(self.address, REG_DATA, 6)
        except OSError as exc:
            raise i2c_error(self.part, self.bus, self.address, "configuring the part", exc) from exc

    def read_raw(self) -> tuple[int, int, int]:
        """The raw (x, y, z) field in LSB (no calibration): for calibration tooling. Raises DriverError on a
        bus fault or an overflowed axis."""
        if self._closed:
            raise DriverError(f"{self.part} on I2C bus {self.bus} at 0x{self.address:02x}: read after close()")
        try:
            data = self._smbus.read_i2c_block_data(self.address, REG_DATA, 6)
        except OSError as exc:
            raise i2c_error(self.part, self.bus, self.address, "reading the data registers", exc) from exc
        if len(data) != 6:
            raise DriverError(
                f"{self.part} on I2C bus {self.bus} at 0x{self.address:02x}: read {len(data)} data bytes, expected 6"
            )
        x = to_int16(data[0], data[1])
        z = to_int16(data[2], data[3])
        y = to_int16(data[4], data[5])
        for name, value in (("x", x), ("y", y), ("z", z)):
            if value == OVERFLOW:
                raise DriverError(
                    f"{self.part} on I2C bus {self.bus} at 0x{self.address:02x}: axis {name} overflowed (-4096): "
                    f"the field is beyond the gain's range (a magnet or motor too close?)"
                )
        return (x, y, z)

    def heading_deg(self) -> float:
        """Heading in [0, 360): calibrated x, y -> atan2 in degrees + declination. Raises DriverError."""
        x, y, _ = self.read_raw()
        check_measured(self.part, self.bus, self.address, x, y)
        return heading_from_field(x, y, offsets=self.offsets, scales=self.scales, declination_deg=self.declination_deg)

    def close(self) -> None:
        """Release the bus if this driver opened it; safe to call twice."""
        if self._closed:
            return
        self._closed = True
        if self._owns_bus:
            self._smbus.close()

    def __enter__(self) -> HMC5883L:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"HMC5883L(bus={self.bus}, address=0x{self.address:02x})"

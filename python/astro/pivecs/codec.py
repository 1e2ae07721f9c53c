"""PIVECS header formula and typed payload codecs (SPEC §4; PVASTRO.MSG, PVSECS.MSG).

A message is one header byte ``number << 3 | data_length`` followed by its data bytes. Each
payload codec turns the data bytes of one message into a Python value and back. The packings
are the ones the 1990 handlers in ASTROMSG.C and SECSMSGS.C put on the wire:

* ``TX_PGauge`` / ``TX_Gyros``: 12-bit counts, high nibble in the high half of one byte, low
  byte in the next (gauges 3 and 4 share a middle byte). We decode exactly as they pack, not as
  the 1990 ``RX_PGauge`` did (SPEC §3.1 defect 3).
* ``TX_Euler`` / ``RX_Euler``: sign-magnitude degrees, magnitudes first, then sign bytes
  (non-zero means negative, as ``RX_Euler`` tests ``tmp > 0``).
* ``TX_Count``: 16-bit big-endian sample count.

Every encoder raises ``ValueError`` naming the field that is out of range; every decoder
accepts any bytes of the right length (the wire has no spare bits to check, so a decoder never
refuses a frame the parser has already accepted).
"""

from __future__ import annotations

import enum
from collections import namedtuple
from typing import Any, Iterable

from astro.scalars import as_integer as _integer

MAX_NUMBER = 31  # 5 bits of message number
MAX_LENGTH = 7  # 3 bits of data length


def header(number: int, length: int) -> int:
    """Header byte of message ``number`` (0–31) with ``length`` data bytes (0–7)."""
    if not isinstance(number, int) or not 0 <= number <= MAX_NUMBER:
        raise ValueError(f"message number must be an int 0..31, got {number!r}")
    if not isinstance(length, int) or not 0 <= length <= MAX_LENGTH:
        raise ValueError(f"data length must be an int 0..7, got {length!r}")
    return (number << 3) | length


def split_header(byte: int) -> tuple[int, int]:
    """Inverse of :func:`header`: ``(number, data_length)`` of a header byte 0–255."""
    if not isinstance(byte, int) or not 0 <= byte <= 0xFF:
        raise ValueError(f"header must be a byte 0..255, got {byte!r}")
    return byte >> 3, byte & 0x07


class SwitchPanel(enum.IntFlag):
    """SECS switch-panel byte (RXSPANEL; PVASTRO.H switch names, SPEC §3).

    In zero-reset mode (``ZERO_RESET`` set) bits 0x08/0x04/0x02 select the gauge pair to level:
    ``PGADJ1`` (1 to 2), ``PGADJ4`` (4 to 3), ``PGADJ23`` (2 to 3); they are aliases of
    ``DEPTH``, ``INTEGRAL`` and ``HC_DISABLED``.
    """

    NONE = 0x00
    TAKE_DATA = 0x01  # TKDATA
    HC_DISABLED = 0x02  # NOHCCMD
    INTEGRAL = 0x04  # IntgrlCtl
    DEPTH = 0x08  # DepthCtl
    ZERO_RESET = 0x10  # GYRO_RESET
    D = 0x20  # DerFdBk
    P = 0x40  # PropCtl
    MAIN_POWER = 0x80  # PWR_SWITCH
    PGADJ23 = 0x02
    PGADJ4 = 0x04
    PGADJ1 = 0x08


class Status(enum.IntFlag):
    """ASTRO status byte (RXSTATS; TX_Stats sends ``(PORT3B & LKMASK) | DumpFlg``)."""

    NONE = 0x00
    DUMPING = 0x01  # DATADUMP: a data dump is in progress
    CAMERA_LEAK = 0x02  # LK_CAMERA
    CONTROL_LEAK = 0x04  # LK_CNTRL
    BATTERY_LEAK = 0x08  # LK_BATBOX
    SPARE_10 = 0x10  # bits the 1990 vehicle never set, kept so any byte round-trips
    SPARE_20 = 0x20
    SPARE_40 = 0x40
    SPARE_80 = 0x80


LEAKS = Status.CAMERA_LEAK | Status.CONTROL_LEAK | Status.BATTERY_LEAK

# Payload value types. Fields are raw wire units: hand controllers 0–255 with 0x80 centre,
# gains as the integers the handlers store, counts 0–4095, Euler angles integer degrees.
Translation = namedtuple("Translation", "x y z")
"""Translational hand controller (RXTHC): x, y, z, each 0–255, 0x80 centred."""
Rotation = namedtuple("Rotation", "roll pitch yaw")
"""Rotational hand controller (RXRHC): roll, pitch, yaw, each 0–255, 0x80 centred."""
Gains3 = namedtuple("Gains3", "roll pitch yaw")
"""Proportional or rate gains (RXPGAIN, RXRGAIN): roll, pitch, yaw, each 0–255."""
IntegralGains = namedtuple("IntegralGains", "roll pitch")
"""Integral gains (RXIGAIN): roll, pitch, each 0–255."""
DepthGains = namedtuple("DepthGains", "x y z")
"""Depth gains (RXDPGAIN): x, y, z, each 0–255."""
Euler = namedtuple("Euler", "roll pitch")
"""Desired orientation (RXEULER): roll, pitch in integer degrees, −255…255."""
Gauges = namedtuple("Gauges", "g1 g2 g3 g4")
"""Pressure gauge counts (RXPGAUGE): four 12-bit counts 0–4095."""
Gyros = namedtuple("Gyros", "roll pitch yaw")
"""Rate gyro counts (RXGYROS): three 12-bit counts 0–4095, 2048 ≈ zero rate."""


def _byte(value: Any, what: str, hi: int = 0xFF) -> int:
    v = _integer(value)
    if v is None or not 0 <= v <= hi:
        raise ValueError(f"{what} must be an int 0..{hi}, got {value!r}")
    return v


class Codec:
    """Payload codec: ``length`` data bytes ⇄ a Python value."""

    length: int = 0

    def encode(self, value: Any) -> bytes:  # pragma: no cover - interface
        raise NotImplementedError

    def decode(self, data: bytes) -> Any:  # pragma: no cover - interface
        raise NotImplementedError

    def _check(self, data: bytes) -> None:
        if len(data) != self.length:
            raise ValueError(f"{type(self).__name__} needs {self.length} data bytes, got {len(data)}")


class NoData(Codec):
    """No data bytes (commands and requests); the value is ``None``."""

    length = 0

    def encode(self, value: Any = None) -> bytes:
        if value is not None:
            raise ValueError(f"this message carries no data, got {value!r}")
        return b""

    def decode(self, data: bytes) -> None:
        self._check(data)
        return None


class ByteFields(Codec):
    """Several unsigned bytes, one per field of a namedtuple type (hand controllers, gains)."""

    def __init__(self, kind: type) -> None:
        self.kind = kind
        self.length = len(kind._fields)

    def encode(self, value: Iterable[int]) -> bytes:
        values = tuple(value)
        if len(values) != self.length:
            raise ValueError(f"{self.kind.__name__} needs {self.length} values {self.kind._fields}, got {values!r}")
        return bytes(_byte(v, f"{self.kind.__name__}.{f}") for f, v in zip(self.kind._fields, values))

    def decode(self, data: bytes) -> Any:
        self._check(data)
        return self.kind._make(data)


class FlagByte(Codec):
    """One byte of flag bits (RXSPANEL switch panel, RXSTATS status)."""

    length = 1

    def __init__(self, kind: type[enum.IntFlag]) -> None:
        self.kind = kind

    def encode(self, value: int) -> bytes:
        return bytes((_byte(int(value) if isinstance(value, enum.IntFlag) else value, self.kind.__name__),))

    def decode(self, data: bytes) -> enum.IntFlag:
        self._check(data)
        return self.kind(data[0])


class Nibble(Codec):
    """Camera iris (RXCAMERA): low nibble 0–15; ``RX_Camera`` masks the high nibble away."""

    length = 1

    def encode(self, value: int) -> bytes:
        return bytes((_byte(value, "iris", 0x0F),))

    def decode(self, data: bytes) -> int:
        self._check(data)
        return data[0] & 0x0F


class SignMagnitudeEuler(Codec):
    """RXEULER: ``|roll|, |pitch|, roll<0, pitch<0`` (TX_Euler / RX_Euler), integer degrees."""

    length = 4

    def encode(self, value: Iterable[int]) -> bytes:
        values = tuple(value)
        if len(values) != 2:
            raise ValueError(f"Euler needs (roll, pitch), got {values!r}")
        roll, pitch = values
        out = []
        for name, value in (("roll", roll), ("pitch", pitch)):
            v = _integer(value)
            if v is None or not -255 <= v <= 255:
                raise ValueError(f"Euler.{name} must be an int of degrees −255..255, got {value!r}")
            out.append(v)
        return bytes((abs(out[0]), abs(out[1]), int(out[0] < 0), int(out[1] < 0)))

    def decode(self, data: bytes) -> Euler:
        self._check(data)
        roll = -data[0] if data[2] else data[0]
        pitch = -data[1] if data[3] else data[1]
        return Euler(roll, pitch)


def _count12(value: Any, what: str) -> int:
    return _byte(value, what, 0x0FFF)


class GaugeCounts(Codec):
    """RXPGAUGE, 7 bytes, packed as TX_Pgauge (SPEC §4)::

        g1: (g1 >> 4) & 0xF0, g1 & 0xFF
        g2: (g2 >> 4) & 0xF0, g2 & 0xFF
        g3 & 0xFF, ((g3 >> 4) & 0xF0) | ((g4 >> 8) & 0x0F), g4 & 0xFF
    """

    length = 7

    def encode(self, value: Iterable[int]) -> bytes:
        values = tuple(value)
        if len(values) != 4:
            raise ValueError(f"Gauges needs 4 counts, got {values!r}")
        g1, g2, g3, g4 = (_count12(v, f"Gauges.{f}") for f, v in zip(Gauges._fields, values))
        return bytes((
            (g1 >> 4) & 0xF0, g1 & 0xFF,
            (g2 >> 4) & 0xF0, g2 & 0xFF,
            g3 & 0xFF, ((g3 >> 4) & 0xF0) | ((g4 >> 8) & 0x0F), g4 & 0xFF,
        ))  # fmt: skip

    def decode(self, data: bytes) -> Gauges:
        self._check(data)
        return Gauges(
            ((data[0] & 0xF0) << 4) | data[1],
            ((data[2] & 0xF0) << 4) | data[3],
            ((data[5] & 0xF0) << 4) | data[4],
            ((data[5] & 0x0F) << 8) | data[6],
        )


class GyroCounts(Codec):
    """RXGYROS, 6 bytes: for each gyro ``(v >> 4) & 0xF0`` then ``v & 0xFF`` (TX_Gyros)."""

    length = 6

    def encode(self, value: Iterable[int]) -> bytes:
        values = tuple(value)
        if len(values) != 3:
            raise ValueError(f"Gyros needs 3 counts, got {values!r}")
        out = bytearray()
        for f, v in zip(Gyros._fields, values):
            v = _count12(v, f"Gyros.{f}")
            out += bytes(((v >> 4) & 0xF0, v & 0xFF))
        return bytes(out)

    def decode(self, data: bytes) -> Gyros:
        self._check(data)
        return Gyros(*(((data[i] & 0xF0) << 4) | data[i + 1] for i in (0, 2, 4)))


class Count16(Codec):
    """RXCOUNT: sample count, high byte then low byte (TX_Count), 0–65535."""

    length = 2

    def encode(self, value: int) -> bytes:
        v = _byte(value, "count", 0xFFFF)
        return bytes((v >> 8, v & 0xFF))

    def decode(self, data: bytes) -> int:
        self._check(data)
        return (data[0] << 8) | data[1]


class RawBytes(Codec):
    """Opaque data bytes of a fixed length (for extension messages without a typed codec)."""

    def __init__(self, length: int) -> None:
        if not 0 <= length <= MAX_LENGTH:
            raise ValueError(f"data length must be 0..7, got {length!r}")
        self.length = length

    def encode(self, value: bytes) -> bytes:
        data = bytes(value)
        self._check(data)
        return data

    def decode(self, data: bytes) -> bytes:
        self._check(data)
        return bytes(data)

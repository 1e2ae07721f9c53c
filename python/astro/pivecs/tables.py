"""The two 1990 PIVECS message tables as data (PVASTRO.MSG, PVSECS.MSG; SPEC §4).

Each side has a table of what THAT side recognises (receives). The vehicle's table is
PVASTRO.MSG (``VEHICLE_TABLE``: what the station sends to it); the station's table is PVSECS.MSG
(``STATION_TABLE``: what the vehicle sends to it). A side sends headers from the other side's
table. A zero-length entry other than 0–3 is a request (``pvRequest``): its handler answers with
the message named in ``answers``, which lives in the asker's table.

An extension message (SPEC §4) is one more :class:`MessageSpec` in a table
(:meth:`MessageTable.extended`): the parser, dispatcher and codecs need no new code path.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from .codec import (
    ByteFields,
    Codec,
    Count16,
    DepthGains,
    FlagByte,
    Gains3,
    GaugeCounts,
    GyroCounts,
    IntegralGains,
    Nibble,
    NoData,
    Rotation,
    SignMagnitudeEuler,
    Status,
    SwitchPanel,
    Translation,
    header,
)


class Side(enum.Enum):
    """The two ends of a PIVECS link."""

    VEHICLE = "vehicle"  # ASTRO, runs WPVASTRO.C
    STATION = "station"  # SECS, runs WPVSECS.C

    @property
    def peer(self) -> "Side":
        return Side.STATION if self is Side.VEHICLE else Side.VEHICLE


@dataclass(frozen=True)
class MessageSpec:
    """One table entry: message ``number`` (0–31) with ``length`` data bytes, received by ``receiver``.

    ``answers`` (requests only) names the message, in the other side's table, that the handler
    sends back. ``doc`` says what the data mean, with units.
    """

    number: int
    name: str
    codec: Codec
    receiver: Side
    answers: str | None = None
    doc: str = ""
    header: int = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "header", header(self.number, self.codec.length))

    @property
    def length(self) -> int:
        """Number of data bytes (0–7)."""
        return self.codec.length

    @property
    def size(self) -> int:
        """Bytes on the wire: header plus data."""
        return 1 + self.codec.length

    @property
    def direction(self) -> str:
        """``"station->vehicle"`` or ``"vehicle->station"``."""
        return f"{self.receiver.peer.value}->{self.receiver.value}"

    @property
    def is_request(self) -> bool:
        return self.answers is not None

    def encode(self, value=None) -> bytes:
        """Full wire frame (header + data) carrying ``value`` (ValueError naming what is wrong)."""
        try:
            data = self.codec.encode(value)
        except ValueError as exc:
            raise ValueError(f"{self.name}: {exc}") from None
        except TypeError:  # e.g. None or an int where a tuple of fields belongs
            raise ValueError(f"{self.name}: cannot encode {value!r} ({self.doc})") from None
        return bytes((self.header,)) + data

    def decode(self, data: bytes):
        """Value of the data bytes (without header)."""
        return self.codec.decode(data)


class MessageTable:
    """What one side recognises: lookup by header byte, name and number (the 1990 ``Headers``).

    Numbers and names are unique within a table. ``by_header`` is a 256-entry list (``None``
    for an unrecognised header byte, the 1990 BADMSG placeholder) for the parser's fast path.
    """

    def __init__(self, side: Side, title: str, entries: list[MessageSpec]) -> None:
        self.side = side
        self.title = title
        self.entries: tuple[MessageSpec, ...] = tuple(sorted(entries, key=lambda s: s.number))
        self.by_name: dict[str, MessageSpec] = {}
        self.by_number: dict[int, MessageSpec] = {}
        self.by_header: list[MessageSpec | None] = [None] * 256
        for spec in self.entries:
            if spec.receiver is not side:
                raise ValueError(f"{spec.name} is received by the {spec.receiver.value}, not in the {side.value} table")
            if spec.name in self.by_name:
                raise ValueError(f"duplicate message name {spec.name} in {title}")
            if spec.number in self.by_number:
                raise ValueError(f"message number {spec.number} used by both {self.by_number[spec.number].name} and {spec.name}")
            self.by_name[spec.name] = spec
            self.by_number[spec.number] = spec
            self.by_header[spec.header] = spec

    def __getitem__(self, name: str) -> MessageSpec:
        try:
            return self.by_name[name]
        except KeyError:
            raise KeyError(f"{name!r} is not in {self.title} ({self.side.value} recognises {', '.join(self.by_name)})") from None

    def __contains__(self, name: object) -> bool:
        return name in self.by_name

    def __iter__(self):
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def extended(self, *specs: MessageSpec, title: str | None = None) -> "MessageTable":
        """A new table with extension entries added (the 1990 table itself is never changed)."""
        return MessageTable(self.side, title or f"{self.title} + extensions", [*self.entries, *specs])


def _common(side: Side) -> list[MessageSpec]:
    # Messages 0–3 are in both tables (ComCheck, ComAOK, ShutDown; STOP maps to BadMsg in 1990).
    return [
        MessageSpec(0, "COMTEST", NoData(), side, doc="link test (1990 ComCheck)"),
        MessageSpec(1, "COMAOK", NoData(), side, doc="link OK (1990 ComAOK)"),
        MessageSpec(2, "SHUTDN", NoData(), side, doc="shut down: switches off, hand controllers centred, motors off"),
        MessageSpec(3, "STOP", NoData(), side, doc="stop (no 1990 handler: BadMsg)"),
    ]


V, S = Side.VEHICLE, Side.STATION

VEHICLE_TABLE = MessageTable(V, "PVASTRO.MSG", [
    *_common(V),
    MessageSpec(13, "TXSTATS", NoData(), V, answers="RXSTATS", doc="request: vehicle answers its status"),
    MessageSpec(14, "TXPGAUGE", NoData(), V, answers="RXPGAUGE", doc="request: vehicle answers gauge counts (next stored sample while dumping)"),
    MessageSpec(15, "TXGYROS", NoData(), V, answers="RXGYROS", doc="request: vehicle answers gyro counts (next stored sample while dumping)"),
    MessageSpec(16, "TXCOUNT", NoData(), V, answers="RXCOUNT", doc="request: vehicle answers the stored sample count"),
    MessageSpec(20, "RXTHC", ByteFields(Translation), V, doc="translational hand controller x, y, z: 0–255, 0x80 centre"),
    MessageSpec(21, "RXRHC", ByteFields(Rotation), V, doc="rotational hand controller roll, pitch, yaw: 0–255, 0x80 centre"),
    MessageSpec(22, "RXSPANEL", FlagByte(SwitchPanel), V, doc="switch panel byte (SwitchPanel flags)"),
    MessageSpec(23, "RXCAMERA", Nibble(), V, doc="camera iris 0–15 (low nibble)"),
    MessageSpec(24, "RXEULER", SignMagnitudeEuler(), V, doc="desired roll, pitch, integer degrees, sign-magnitude"),
    MessageSpec(25, "RXPGAIN", ByteFields(Gains3), V, doc="proportional gains roll, pitch, yaw (0–255)"),
    MessageSpec(26, "RXRGAIN", ByteFields(Gains3), V, doc="rate (derivative) gains roll, pitch, yaw (0–255)"),
    MessageSpec(27, "RXIGAIN", ByteFields(IntegralGains), V, doc="integral gains roll, pitch (0–255)"),
    MessageSpec(28, "RXDPGAIN", ByteFields(DepthGains), V, doc="depth gains x, y, z (0–255)"),
])  # fmt: skip
"""PVASTRO.MSG: what the vehicle recognises (station → vehicle)."""

STATION_TABLE = MessageTable(S, "PVSECS.MSG", [
    *_common(S),
    MessageSpec(10, "TXTHC", NoData(), S, answers="RXTHC", doc="request: station answers the translational hand controller"),
    MessageSpec(11, "TXRHC", NoData(), S, answers="RXRHC", doc="request: station answers the rotational hand controller"),
    MessageSpec(12, "TXSPANEL", NoData(), S, answers="RXSPANEL", doc="request: station answers the switch panel"),
    MessageSpec(13, "TXEULER", NoData(), S, answers="RXEULER", doc="request: station answers the desired Euler angles"),
    MessageSpec(14, "TXPGAIN", NoData(), S, answers="RXPGAIN", doc="request: station answers the proportional gains"),
    MessageSpec(15, "TXRGAIN", NoData(), S, answers="RXRGAIN", doc="request: station answers the rate gains"),
    MessageSpec(16, "TXIGAIN", NoData(), S, answers="RXIGAIN", doc="request: station answers the integral gains"),
    MessageSpec(17, "TXDPGAIN", NoData(), S, answers="RXDPGAIN", doc="request: station answers the depth gains"),
    MessageSpec(22, "RXSTATS", FlagByte(Status), S, doc="vehicle status (Status flags: dumping, leaks)"),
    MessageSpec(23, "RXPGAUGE", GaugeCounts(), S, doc="four gauge counts 0–4095 (TX_PGauge packing)"),
    MessageSpec(24, "RXGYROS", GyroCounts(), S, doc="three gyro counts 0–4095 (TX_Gyros packing)"),
    MessageSpec(25, "RXCOUNT", Count16(), S, doc="number of stored samples 0–65535"),
])  # fmt: skip
"""PVSECS.MSG: what the station recognises (vehicle → station)."""

TABLES = {V: VEHICLE_TABLE, S: STATION_TABLE}


def table_for(side: Side) -> MessageTable:
    """The 1990 table of what ``side`` recognises."""
    return TABLES[Side(side)]

"""Vehicle extension messages (SPEC §4: numbers neither 1990 table uses; docs/vehicle.md).

Both are requests the station may send; a 1990 station never does, so a 1990 station never sees
their answers and still works with this vehicle.

| no. | name | side that recognises it | data |
|---|---|---|---|
| 6 | TXLOOPST | vehicle | — → answers RXLOOPST |
| 7 | RXLOOPST | station | mean period µs (3 bytes), period std µs (2), p99 lateness 0.1 ms (1), skipped cycles (1); big-endian, saturating |
| 8 | TXMOTORS | vehicle | — → answers RXMOTORS |
| 9 | RXMOTORS | station | the five EngageMotors words actually written: UY\\|LY, UPX\\|LPX, USX\\|LSX, PZ\\|SZ magnitudes (upper motor in the high nibble), then the direction bits |

Use on the station: ``Endpoint(Side.STATION, link, recv_table=STATION_EXT,
send_table=VEHICLE_EXT)``, then ``request("TXLOOPST")`` / ``request("TXMOTORS")``.
"""

from __future__ import annotations

from collections import namedtuple
from typing import Iterable

from astro.pivecs import STATION_TABLE, VEHICLE_TABLE, MessageSpec, Side
from astro.pivecs.codec import Codec, NoData

__all__ = ["LoopStatsMsg", "MotorWords", "VEHICLE_EXT", "STATION_EXT", "motors_from_words"]

LoopStatsMsg = namedtuple("LoopStatsMsg", "mean_period_us std_period_us p99_late_100us skipped")
"""RXLOOPST: mean and std of the loop period (µs of loop time), p99 start lateness (0.1 ms of
wall time), cycles skipped; each saturates at its field's maximum."""

MotorWords = namedtuple("MotorWords", "uy_ly upx_lpx usx_lsx pz_sz signs")
"""RXMOTORS: EngageMotors port words (PORT1A, PORT1B, PORT1C, PORT2A, PORT2C)."""


def _sat(v: float, hi: int) -> int:
    return max(0, min(hi, int(round(v))))


class LoopStatsCodec(Codec):
    length = 7

    def encode(self, value: Iterable[int]) -> bytes:
        m, s, p, k = (int(x) for x in value)
        m, s, p, k = _sat(m, 0xFFFFFF), _sat(s, 0xFFFF), _sat(p, 0xFF), _sat(k, 0xFF)
        return bytes((m >> 16, (m >> 8) & 0xFF, m & 0xFF, s >> 8, s & 0xFF, p, k))

    def decode(self, data: bytes) -> LoopStatsMsg:
        self._check(data)
        return LoopStatsMsg((data[0] << 16) | (data[1] << 8) | data[2], (data[3] << 8) | data[4],
                            data[5], data[6])


class MotorWordsCodec(Codec):
    length = 5

    def encode(self, value: Iterable[int]) -> bytes:
        words = tuple(value)
        if len(words) != 5 or any(not isinstance(w, int) or not 0 <= w <= 255 for w in words):
            raise ValueError(f"RXMOTORS needs 5 bytes 0..255, got {words!r}")
        return bytes(words)

    def decode(self, data: bytes) -> MotorWords:
        self._check(data)
        return MotorWords(*data)


def motors_from_words(w: Iterable[int]) -> tuple[int, ...]:
    """8 signed thruster levels (LSX USX LPX UPX LY UY SZ PZ) from the five words."""
    uy_ly, upx_lpx, usx_lsx, pz_sz, signs = tuple(w)
    mags = (usx_lsx & 15, usx_lsx >> 4, upx_lpx & 15, upx_lpx >> 4, uy_ly & 15, uy_ly >> 4,
            pz_sz & 15, pz_sz >> 4)
    return tuple(-m if signs >> i & 1 else m for i, m in enumerate(mags))


VEHICLE_EXT = VEHICLE_TABLE.extended(
    MessageSpec(6, "TXLOOPST", NoData(), Side.VEHICLE, answers="RXLOOPST",
                doc="request: vehicle answers its control-loop timing statistics (extension)"),
    MessageSpec(8, "TXMOTORS", NoData(), Side.VEHICLE, answers="RXMOTORS",
                doc="request: vehicle answers the thruster words it last wrote (extension)"),
)
STATION_EXT = STATION_TABLE.extended(
    MessageSpec(7, "RXLOOPST", LoopStatsCodec(), Side.STATION,
                doc="vehicle loop timing: mean/std period µs, p99 lateness 0.1 ms, skipped"),
    MessageSpec(9, "RXMOTORS", MotorWordsCodec(), Side.STATION,
                doc="thruster words PORT1A, 1B, 1C, 2A magnitudes and PORT2C directions"),
)

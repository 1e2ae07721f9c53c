"""Sensor/thruster backends: what the flight software reads and drives (thesis §2.2).

One small interface, :class:`Backend`:

* ``read(t)`` → :class:`SensorFrame`: the seven 12-bit A/D counts exactly as ``RdAtoD``
  reads them (``adnum[0..3]`` gauges, ``adnum[4..6]`` gyros, before any zeroing or flipping)
  and the leak bits of PORT3B (``LKMASK`` 0x0E: 0x02 camera, 0x04 control, 0x08 battery box);
* ``write(motors)`` ← 8 ints −15…15 in the listing's order LSX USX LPX UPX LY UY SZ PZ
  (negative = reverse); the vehicle writes every command through ``write_with_signs(motors,
  signs)``, with the direction bits the controller core believes the thrusters have (a level
  of 0 cannot carry one): FireMotors' reversal-through-zero step (the reversing thrusters at
  zero with the NEW direction bits, then the command), and every zero the vehicle writes on
  its own (power off, failsafe, dump, SHUTDN) with the bits last commanded, so a direction
  line never switches under a non-zero magnitude;
* ``set_power(on)``: main thruster power (``FirePneu``: CNTRL3 bit 7); ``set_iris(n)``: camera
  iris nibble 0–15 (``FireCamera``: PORT2B); ``close()``.

:class:`SimBackend` runs ``astro_core.Plant``; :class:`BoardBackend` is the seam for real
hardware: it needs a :class:`Board` (seven A/D channels, leak bits, five thruster port words,
power, iris); :class:`PortIOBoard` is an example skeleton of the 1990 AMPRO/8255/AD363 board
driven through ``inp``/``outp`` callables.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, Callable, Protocol, Sequence

from .failsafe import LEAKS_FAILED  # SensorFrame.failed: the leak port's read failed

__all__ = ["SensorFrame", "Backend", "SimBackend", "Board", "BoardBackend", "PortIOBoard",
           "port_words", "NullBackend", "LEAKS_FAILED"]

N_MOTORS = 8
TMAX = 15  # PVASTRO.H: largest thruster magnitude


@dataclass(frozen=True)
class SensorFrame:
    """One sensor reading: A/D counts (12-bit, 0–4095, as the converter gave them: the
    vehicle's failsafes clamp, log and count any outside), leak bits as in the RXSTATS byte.

    ``failed``: what could not be read this time, bit ``ch`` for A/D channel 0–6 (its count is
    the last good one, or 2048 if it never read), ``LEAKS_FAILED`` (0x80) for the leak port
    (``leaks`` are the last good bits); the vehicle's failsafes judge it."""

    gauges: tuple[int, int, int, int]
    gyros: tuple[int, int, int]
    leaks: int = 0
    failed: int = 0


def check_motors(motors: Sequence[int]) -> tuple[int, ...]:
    """Validate a thruster command: 8 ints −15…15 (ValueError naming the index)."""
    m = tuple(motors)
    if len(m) != N_MOTORS:
        raise ValueError(f"motors must have 8 values (LSX USX LPX UPX LY UY SZ PZ), got {len(m)}")
    for i, v in enumerate(m):
        if isinstance(v, bool) or not isinstance(v, int) or not -TMAX <= v <= TMAX:
            raise ValueError(f"motors[{i}] = {v!r} is outside -15..15")
    return m


class Backend(ABC):
    """Sensors in, thrusters out. Implementations must not raise on ordinary bad data:
    a stuck or noisy sensor is reported as counts and judged by the failsafes."""

    @abstractmethod
    def read(self, t: float) -> SensorFrame:
        """Sensors at loop time ``t`` (seconds since start, simulated when time-scaled)."""

    @abstractmethod
    def write(self, motors: Sequence[int]) -> None:
        """Thruster command, 8 ints −15…15 (see module doc for order and sign)."""

    def write_with_signs(self, motors: Sequence[int], signs: int) -> None:
        """``motors`` with ``signs``, the direction byte (bit i ⇔ motor i reversed) the
        controller core believes the thrusters have, where a level of 0 cannot carry it:
        FireMotors' zero step (the reversing thrusters at 0 with the new signs, as EngageMotors
        gets them) and the zeros the vehicle writes on its own (the signs last commanded).
        Default ``write(motors)``: a thruster at level 0 pushes nothing whichever way its
        direction line is set; a board with direction lines overrides it."""
        self.write(motors)

    def set_power(self, on: bool) -> None:
        """Main thruster power on/off."""

    def set_iris(self, iris: int) -> None:
        """Camera iris, 0–15."""

    def close(self) -> None:
        """Release the hardware; thrusters must be left at zero."""


class NullBackend(Backend):
    """Level vehicle at rest with no thrusters: for wiring tests and the station's dry runs."""

    def __init__(self, gauges=(2048, 2048, 2048, 2048), gyros=(2048, 2048, 2048), leaks=0):
        self.frame = SensorFrame(tuple(gauges), tuple(gyros), leaks)
        self.motors: tuple[int, ...] = (0,) * N_MOTORS
        self.power = False
        self.iris = 0

    def read(self, t: float) -> SensorFrame:
        return self.frame

    def write(self, motors: Sequence[int]) -> None:
        self.motors = check_motors(motors)

    def set_power(self, on: bool) -> None:
        self.power = bool(on)

    def set_iris(self, iris: int) -> None:
        self.iris = iris


def _preload_numpy() -> None:
    """The core looks numpy's float type up on its first float argument (the first
    ``Plant.step``'s ``dt``), importing numpy: 0.2–0.4 s of wall time that, inside the first
    control cycle, held the loop long enough to trip the link watchdog at K = 10 and to eat a
    short ``--duration``. Done here, before START and before the loop's clock starts."""
    import importlib

    try:
        importlib.import_module("numpy")
    except ImportError:
        pass


class SimBackend(Backend):
    """``astro_core.Plant`` as the vehicle: each ``read(t)`` advances the simulated world to
    ``t`` holding the thruster command (zero while main power is off), in sub-steps of at most
    ``max_dt`` seconds, then returns its sensors.

    ``actuation_delay`` (s): a command written after the read at ``t`` takes effect at
    ``t + actuation_delay``; the previous one stays on until then. The 1990 loop spent most of
    its 0.40 s computing between RdAtoD and FireMotors (the plant's closed-loop runner models
    it as 0.75·period); our loop writes within a millisecond, so 0 is the truth for it and
    0.75·period is the 1990 vehicle.

    ``plant`` is anything with ``step(motors, dt)`` returning an object with ``gauges`` (4 ints)
    and ``gyros`` (3 ints); leak bits come from ``plant.leak_bits()`` if it has one, else from
    the reading's ``leaks`` attribute, else 0.
    """

    def __init__(self, plant: Any, max_dt: float = 0.05, actuation_delay: float = 0.0):
        if not max_dt > 0:
            raise ValueError(f"max_dt = {max_dt!r} must be > 0 s")
        if not actuation_delay >= 0:
            raise ValueError(f"actuation_delay = {actuation_delay!r} must be >= 0 s")
        self.plant = plant
        self.max_dt = max_dt
        self.actuation_delay = actuation_delay
        self.t = 0.0
        self.motors: tuple[int, ...] = (0,) * N_MOTORS  # the last command written
        self._acting: tuple[int, ...] = (0,) * N_MOTORS  # the command the thrusters follow now
        self._pending: list[tuple[float, tuple[int, ...]]] = []
        self.power = False
        self.iris = 0
        self._last: SensorFrame | None = None
        _preload_numpy()

    @classmethod
    def from_config(cls, plant_cfg: Any, period: float = 0.40) -> "SimBackend":
        """A plant built from a ``[plant]`` config section (seed, leak schedule, actuation
        delay; ``period`` is the control period the delay is a fraction of)."""
        import astro_core

        plant = astro_core.Plant(seed=int(plant_cfg.seed))
        for box in ("camera", "control", "battery"):
            at = float(getattr(plant_cfg, f"leak_{box}_at"))
            if at >= 0:
                plant.leak(at, box)
        frac = float(plant_cfg.actuation_delay)
        return cls(plant, actuation_delay=frac * period)

    def _fly(self, dt: float) -> Any:
        cmd = list(self._acting) if self.power else [0] * N_MOTORS
        n = max(1, math.ceil(dt / self.max_dt - 1e-9))
        reading = None
        for _ in range(n):
            reading = self.plant.step(cmd, dt / n)
        self.t += dt
        return reading

    def read(self, t: float) -> SensorFrame:
        dt = t - self.t
        if dt <= 0.0:
            if self._last is not None:
                return self._last
            dt = 1e-6  # the very first reading: the plant needs a step to produce sensors
            t = self.t + dt
        reading = None
        while self._pending and self._pending[0][0] < t:
            t_eff, cmd = self._pending.pop(0)
            if t_eff > self.t:
                reading = self._fly(t_eff - self.t)
            self._acting = cmd
        if t > self.t:
            reading = self._fly(t - self.t)
        leak_bits = getattr(self.plant, "leak_bits", None)
        leaks = int(leak_bits()) if callable(leak_bits) else int(getattr(reading, "leaks", 0))
        self._last = SensorFrame(tuple(int(v) for v in reading.gauges),
                                 tuple(int(v) for v in reading.gyros), leaks)
        return self._last

    def write(self, motors: Sequence[int]) -> None:
        self.motors = check_motors(motors)
        if self.actuation_delay > 0:
            self._pending.append((self.t + self.actuation_delay, self.motors))
        else:
            self._acting = self.motors

    def set_power(self, on: bool) -> None:
        self.power = bool(on)

    def set_iris(self, iris: int) -> None:
        self.iris = iris


# ---------------------------------------------------------------------------------------------
# The hardware seam.


class Board(Protocol):
    """What a real vehicle's I/O board must provide (the 1990 one: AMPRO + three 8255s + AD363).

    * ``read_adc(channel)`` → 12-bit count of channel 0–6 (gauges 1–4, gyros roll/pitch/yaw);
    * ``read_leaks()`` → leak bits (0x02 camera, 0x04 control, 0x08 battery box);
    * ``write_ports(words)`` ← the five EngageMotors words PORT1A (UY|LY), PORT1B (UPX|LPX),
      PORT1C (USX|LSX), PORT2A (PZ|SZ), PORT2C (direction bits), see :func:`port_words`;
    * ``set_power(on)``, ``set_iris(n)``.
    """

    def read_adc(self, channel: int) -> int: ...
    def read_leaks(self) -> int: ...
    def write_ports(self, words: Sequence[int]) -> None: ...
    def set_power(self, on: bool) -> None: ...
    def set_iris(self, iris: int) -> None: ...


def port_words(motors: Sequence[int], signs: int | None = None) -> tuple[int, int, int, int, int]:
    """EngageMotors (ASTROFN1.C): magnitudes two to a byte, upper motor in the high nibble,
    and the direction byte (bit i ⇔ motor i reversed) — the byte the 1990 listing replaced by
    ``motormags[0]`` (SPEC §3.1 defect 5). ``signs`` (0–255) gives the direction byte where the
    levels cannot: FireMotors' zero step carries the signs of the command after it, a zero
    the vehicle writes on its own the signs last commanded."""
    m = check_motors(motors)
    mag = [abs(v) for v in m]
    if signs is None:
        signs = sum(1 << i for i, v in enumerate(m) if v < 0)
    elif isinstance(signs, bool) or not isinstance(signs, int) or not 0 <= signs <= 0xFF:
        raise ValueError(f"signs = {signs!r} is not a direction byte 0..255")
    return ((mag[5] << 4) | mag[4], (mag[3] << 4) | mag[2], (mag[1] << 4) | mag[0],
            (mag[7] << 4) | mag[6], signs)


class BoardBackend(Backend):
    """A :class:`Board` as a backend. A read error (``OSError``/``TimeoutError``) of an A/D
    channel yields its last good count (2048 before the first), of the leak port the last good
    leak bits; either is flagged in ``SensorFrame.failed`` and counted in ``read_errors``, so
    the failsafes, not an exception, deal with a flaky converter. Counts are passed on as the
    board gives them: one outside 0–4095 is clamped, logged and counted by the failsafes."""

    def __init__(self, board: Board):
        self.board = board
        self._last = [2048] * 7
        self._leaks = 0
        self.read_errors = 0

    def read(self, t: float) -> SensorFrame:
        failed = 0
        for ch in range(7):
            try:
                self._last[ch] = int(self.board.read_adc(ch))
            except (OSError, TimeoutError):
                self.read_errors += 1
                failed |= 1 << ch
        try:
            self._leaks = int(self.board.read_leaks()) & 0x0E
        except (OSError, TimeoutError):
            self.read_errors += 1
            failed |= LEAKS_FAILED
        c = self._last
        return SensorFrame((c[0], c[1], c[2], c[3]), (c[4], c[5], c[6]), self._leaks, failed)

    def write(self, motors: Sequence[int]) -> None:
        self.board.write_ports(port_words(motors))

    def write_with_signs(self, motors: Sequence[int], signs: int) -> None:
        self.board.write_ports(port_words(motors, signs))

    def set_power(self, on: bool) -> None:
        self.board.set_power(on)

    def set_iris(self, iris: int) -> None:
        self.board.set_iris(iris & 0x0F)

    def close(self) -> None:
        self.write((0,) * N_MOTORS)  # levels first, then the direction byte (PortIOBoard)
        self.board.set_power(False)


class PortIOBoard:
    """Example skeleton of the 1990 board (PVASTRO.H port map, ``AstroInit``, ``RdAtoD``,
    ``EngageMotors``, ``FirePneu``, ``FireCamera``) over ``outp(addr, byte)`` and
    ``inp(addr) -> byte`` callables — on a PC-104 today these would wrap ``/dev/port`` or a
    vendor driver. Untested against real hardware; the A/D handshake follows the listing.
    """

    PORT1A, PORT1B, PORT1C, CNTRL1 = 0x300, 0x301, 0x302, 0x303
    PORT2A, PORT2B, PORT2C, CNTRL2 = 0x304, 0x305, 0x306, 0x307
    PORT3A, PORT3B, PORT3C, CNTRL3 = 0x308, 0x309, 0x30A, 0x30B
    HTGGLE, LTGGLE = 0x09, 0x08  # 8255 bit set/reset of PC4: A/D start-convert pulse
    BIT7 = 0x0E  # bit set/reset command word for PC7, the main power relay
    LKMASK = 0x0E

    def __init__(self, outp: Callable[[int, int], None], inp: Callable[[int], int],
                 busy_limit: int = 10000):
        self.outp, self.inp = outp, inp
        self.busy_limit = busy_limit
        self.power = False
        # AstroInit: ports 1 and 2 all output, port 3 A/B input, C output.
        outp(self.CNTRL1, 0x80)
        outp(self.CNTRL2, 0x80)
        outp(self.CNTRL3, 0x92)

    def read_adc(self, channel: int) -> int:
        mask = 0x80 if self.power else 0x00  # keep PC7 (power) as it is while selecting
        self.outp(self.PORT3C, channel | mask)
        self.outp(self.CNTRL3, self.HTGGLE)
        self.outp(self.CNTRL3, self.LTGGLE)
        for _ in range(self.busy_limit):
            if not self.inp(self.PORT3B) & 0x01:
                break
        else:
            raise TimeoutError(f"A/D channel {channel} stayed busy")
        hi = self.inp(self.PORT3B)
        lo = self.inp(self.PORT3A)
        return ((hi << 4) + lo) & 0xFFF

    def read_leaks(self) -> int:
        return self.inp(self.PORT3B) & self.LKMASK

    def write_ports(self, words: Sequence[int]) -> None:
        for addr, w in zip((self.PORT1A, self.PORT1B, self.PORT1C, self.PORT2A, self.PORT2C),
                           words):
            self.outp(addr, w & 0xFF)

    def set_power(self, on: bool) -> None:
        self.power = bool(on)
        self.outp(self.CNTRL3, self.BIT7 | (1 if on else 0))

    def set_iris(self, iris: int) -> None:
        self.outp(self.PORT2B, iris & 0x0F)

"""The station's model: everything SECS knows, nothing about how it is shown or sent.

Names follow PVSECS.H (SPanel, Stats, Iris, eulerdes, propgain, ...). Gains default to the
final gains of Table 5.2.1 (SPEC §3, defect 10), not the listing's SecsInit values;
astro-run starts from the configuration's [gains] instead (engine.gains_from_config).
"""

from __future__ import annotations

import collections
import dataclasses
from dataclasses import dataclass, field

# Switch panel byte, SPEC §3 (bit, short name, label shown to the operator).
SWITCHES: tuple[tuple[int, str, str], ...] = (
    (0x80, "power", "Main power"),
    (0x40, "p", "Proportional"),
    (0x20, "d", "Derivative"),
    (0x10, "zero", "Zero reset"),
    (0x08, "depth", "Depth hold"),
    (0x04, "i", "Integral"),
    (0x02, "hcoff", "HC disabled"),
    (0x01, "data", "Take data"),
)
SWITCH_BITS: dict[str, int] = {name: bit for bit, name, _ in SWITCHES}
TKDATA = 0x01  # PVSECS.H

# Status byte from RXSTATS (PVSECS.H: LK_CNTRL, LK_CAMERA, LK_BATBOX, DATADUMP).
DATADUMP = 0x01
LEAK_BOXES: tuple[tuple[int, str], ...] = ((0x04, "control"), (0x02, "camera"), (0x08, "battery"))
LEAKS = 0x0E

HC_CENTRE = 0x80  # hand-controller byte at rest (SecsInit)
IRIS_MAX = 0x0F  # camera aperture is the low nibble of RXCAMERA

# Per-axis gyro display formulas of SECSMSGS.C RX_Gyros: rate [deg/s] = a + b * counts.
GYRO_FORMULAS: tuple[tuple[float, float], ...] = (
    (-89.668, 0.043714),
    (-89.737, 0.043595),
    (-90.218, 0.043846),
)


def gyro_rates_dps(counts: tuple[int, int, int] | list[int]) -> tuple[float, float, float]:
    """Gyro counts (0–4095) → roll, pitch, yaw rates [deg/s] with the station's formulas."""
    return tuple(a + b * float(c) for (a, b), c in zip(GYRO_FORMULAS, counts))  # type: ignore[return-value]


@dataclass
class Gains:
    """Controller gains as the operator sets them (each 0–255, dimensionless, Table 5.2.1)."""

    prop: list[int] = field(default_factory=lambda: [8, 8, 8])  # roll, pitch, yaw
    rate: list[int] = field(default_factory=lambda: [8, 8, 10])  # roll, pitch, yaw
    integral: list[int] = field(default_factory=lambda: [6, 7])  # roll, pitch
    depth: list[int] = field(default_factory=lambda: [40, 40, 40])  # x, y, z


@dataclass
class Sample:
    """One telemetry point for the strip charts: station time [s], roll/pitch [deg], depth [ft]."""

    t: float
    roll: float
    pitch: float
    depth: float


@dataclass
class Dump:
    """The data dump in progress after a run (SECSMSGS.C RX_Count / RX_PGauge / RX_Gyros)."""

    announced: int = 0  # count from RXCOUNT
    gauges: list[tuple[int, int, int, int]] = field(default_factory=list)  # data[p][0..3]
    gyros: list[tuple[int, int, int]] = field(default_factory=list)  # data[g][4..6]
    euler: tuple[int, int] = (0, 0)  # desired roll, pitch [deg] when the run started
    # the desired angles sent during the run, by sample: (first sample, (roll, pitch)) each
    # (datafile.Setpoints; the CSV's per-row desired angles, ±1 sample around a change)
    setpoints: tuple[tuple[int, tuple[int, int]], ...] = ()
    finished: bool = False  # the dumping bit has cleared and the run was written
    own: bool = True  # of a run this station took (False: a leftover, its angles unknown)
    joined: bool = False  # a leftover found already dumping: its first samples went by unseen
    run: int = 0  # own: the run it is of, as runs_ended numbers them (the last ended at its start)
    # "run" / "dump": the link was lost during the run or the dump, so the file may hold only
    # part of it (a vehicle restarted behind the loss); "": it was not
    link_lost: str = ""
    # "cut": the part of a run the vehicle ended itself (line noise) while switch 8 was still
    # on here (or before it was sent take data off); "rest": what it recorded after that,
    # dumped at take data off (its time column counts from its own first sample); "": the run
    # was not split. Either is partial
    split: str = ""
    # a split run's part: 1 its first (times count from the run's start), 2, 3 … a later one
    # (times count from its own first sample: they cannot be aligned with the run's start)
    part: int = 0

    def complete_samples(self) -> list[tuple[int, ...]]:
        """Rows of seven raw counts (g1..g4, gyro roll, pitch, yaw) received so far."""
        n = min(len(self.gauges), len(self.gyros))
        return [self.gauges[k] + self.gyros[k] for k in range(n)]


@dataclass
class LinkHealth:
    """What the operator sees of the link (filled from the PIVECS link statistics)."""

    rx_messages: int = 0
    tx_messages: int = 0
    bad_messages: int = 0
    rx_rate: float = 0.0  # messages/s received
    tx_rate: float = 0.0  # messages/s sent
    last_heard: float | None = None  # station time [s] of the last good message


@dataclass
class StationState:
    """Everything the station holds. Mutated only by `commands` and `protocol`."""

    switches: int = 0  # SPanel
    thc: list[int] = field(default_factory=lambda: [HC_CENTRE] * 3)  # x, y, z (0–255)
    rhc: list[int] = field(default_factory=lambda: [HC_CENTRE] * 3)  # roll, pitch, yaw (0–255)
    iris: int = 0  # camera aperture 0–15
    euler_des: list[int] = field(default_factory=lambda: [0, 0])  # roll, pitch [deg]
    gains: Gains = field(default_factory=Gains)
    display: bool = False  # the optional display of `s`
    alarm_sound: bool = True  # toggled by `o` (the listing's `nobeep`)
    data_file: str | None = None  # name from `a`
    status: int = 0  # Stats from RXSTATS
    status_known: bool = False
    gauges: tuple[int, int, int, int] | None = None  # latest live gauge counts
    gyros: tuple[int, int, int] | None = None  # latest live gyro counts
    attitude: tuple[float, float, float] | None = None  # roll [deg], pitch [deg], depth [ft]
    dump: Dump | None = None
    runs_ended: int = 0  # data runs this station ended that the vehicle saw (`wait dump`)
    dumps_done: int = 0  # dumps written, leftovers included
    runs_dumped: int = 0  # of those, dumps of runs this station itself ended (not a split's first part)
    # the last run (as runs_ended numbers them) whose dump ended, written or not: what `wait
    # dump` waits for, so a run whose save failed or whose dump the vehicle lost delays no later wait
    last_run_dumped: int = 0
    save_failures: int = 0  # dumps whose files could not be written
    # the log lines (numbered as log_total counts them) saying a run's data was not saved, in
    # whole (DATA NOT SAVED) or in part (CSV NOT SAVED; a part of a run the vehicle split,
    # Dump.split): astro-run --headless repeats each
    # on stderr and exits 1. A tuple, replaced on change, so a snapshot shares it safely
    unsaved_lines: tuple[int, ...] = ()
    last_file: str | None = None  # last data file written (1990 format)
    link: LinkHealth = field(default_factory=LinkHealth)
    link_lost: bool = False
    history: collections.deque = field(default_factory=lambda: collections.deque(maxlen=600))
    log: collections.deque = field(default_factory=lambda: collections.deque(maxlen=50))
    log_total: int = 0  # lines ever added to `log` (the deque keeps the last 50)
    quit: bool = False

    # ---- switches -------------------------------------------------------------------
    def switch_on(self, name: str) -> bool:
        """Whether the switch called `name` (see SWITCHES) is on."""
        return bool(self.switches & SWITCH_BITS[name])

    def set_switch(self, name: str, on: bool) -> int:
        """Set one switch; returns the new panel byte. Unknown names raise ValueError."""
        try:
            bit = SWITCH_BITS[name]
        except KeyError:
            raise ValueError(
                f"unknown switch {name!r}; switches are {', '.join(SWITCH_BITS)}"
            ) from None
        self.switches = (self.switches | bit) if on else (self.switches & ~bit & 0xFF)
        return self.switches

    # ---- link -----------------------------------------------------------------------
    @property
    def link_state(self) -> str:
        """What the link panel and the telemetry line say of the link: `LOST` (nothing heard
        for `link_lost_after` s, also when nothing was ever heard), `waiting` (nothing heard
        yet: no vehicle has answered, so the link is not known to be up), else `up`."""
        if self.link_lost:
            return "LOST"
        return "waiting" if self.link.last_heard is None else "up"

    # ---- status ---------------------------------------------------------------------
    @property
    def dumping(self) -> bool:
        return bool(self.status & DATADUMP)

    def own_dump_under_way(self) -> bool:
        """A dump of this station's own run, or of a part the vehicle split off it, is being
        received (`wait dump` waits for it)."""
        d = self.dump
        return d is not None and not d.finished and d.own

    def leaks(self) -> list[str]:
        """Boxes reporting water ("control", "camera", "battery"), from the status byte."""
        return [box for bit, box in LEAK_BOXES if self.status & bit]

    def note(self, text: str) -> None:
        """Add a line to the operator's message log."""
        self.log.append(text)
        self.log_total += 1

    def snapshot(self) -> "StationState":
        """A copy safe to read from another thread (deques and lists copied)."""
        snap = dataclasses.replace(
            self,
            thc=list(self.thc),
            rhc=list(self.rhc),
            euler_des=list(self.euler_des),
            gains=Gains(
                list(self.gains.prop),
                list(self.gains.rate),
                list(self.gains.integral),
                list(self.gains.depth),
            ),
            link=dataclasses.replace(self.link),
            history=collections.deque(self.history, maxlen=self.history.maxlen),
            log=collections.deque(self.log, maxlen=self.log.maxlen),
            dump=None
            if self.dump is None
            else dataclasses.replace(self.dump, gauges=list(self.dump.gauges), gyros=list(self.dump.gyros)),
        )
        return snap

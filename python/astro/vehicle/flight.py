"""The flight software: WPVASTRO.C's main loop on a PIVECS link, a backend and the core.

One control cycle (every ``[vehicle] period`` loop seconds, thesis 0.40 s):

1. read the backend (RdAtoD's A/D counts and the leak bits); judge the counts
   (:class:`~astro.vehicle.failsafe.SensorMonitor`) and report new leaks at once (RXSTATS);
2. unless dumping: step the controller (``astro_core.step`` semantics: P, D, depth, I,
   zero-reset, hand controllers), drive the thrusters (zero when main power is off, the link
   watchdog has tripped, or the controller failed), with ``FireMotors``'s zero step first when a
   thruster reverses; record a sample while TKDATA is on;
3. while dumping: the controller steps with the panel all off, which only reads the gauges
   (RdAtoDX runs on every pass, so a depth captured after the dump is today's); RXSTATS every
   ``status_interval``; end the dump when every sample is sent.

Between cycles the loop polls the link, so messages are handled as they arrive and the link
watchdog zeroes the thrusters at the moment the silence passes ``link_timeout``.

In-process use (the station's ``astro-run``)::

    from astro.config import load
    from astro.pivecs import memory_link_pair
    from astro.vehicle import Vehicle, SimBackend
    cfg = load("astro.toml")                       # or astro.config.defaults()
    veh_link, stn_link = memory_link_pair()
    v = Vehicle(cfg, veh_link)                     # backend: SimBackend(astro_core.Plant(seed))
    v.start()                                      # control loop in a daemon thread
    ...; v.snapshot(); v.loop_stats().line()
    v.stop()                                       # thrusters zero, power off, thread joined
"""

from __future__ import annotations

import math
import threading
from typing import Any, Callable

from astro.config import Config, defaults
from astro.pivecs import Endpoint, Side, Status, SwitchPanel
from astro.pivecs.links import MemoryLink
from astro.pivecs.parser import DEFAULT_INTER_BYTE_TIMEOUT

from . import handlers
from .backends import Backend, SimBackend
from .datatake import DataTaker
from .eventlog import EventLog
from .extensions import STATION_EXT, VEHICLE_EXT
from .failsafe import LEAKS_FAILED, LeakMonitor, LinkWatchdog, SensorMonitor
from .loop import FixedRateLoop, ScaledClock, StatsReport

__all__ = ["Vehicle", "make_controller", "describe_panel"]

ZERO8 = (0,) * 8
MEMORY_POLL_SLICE = 0.001  # wall s between polls of a memory link
STATUS_TOLERANCE = 0.25  # periods: a dump RXSTATS is due this much before its time
WATCH_MARGIN = 1e-6  # loop s past a watch's timeout: its rule is "more than timeout"
LINK_ERRORS_FATAL = 50  # consecutive failed polls after which the link is declared dead
WRITE_ERROR_LOG_EVERY = 10.0  # loop s between ERROR lines of a run of failed thruster writes
CENTRE = (0x80, 0x80, 0x80)
_PANEL_NAMES = ((0x80, "power"), (0x40, "P"), (0x20, "D"), (0x10, "zero-reset"),
                (0x08, "depth"), (0x04, "I"), (0x02, "no-HC"), (0x01, "take-data"))
_RESET_NAMES = ((0x08, "level-1-2"), (0x04, "level-4-3"), (0x02, "level-2-3"))


def describe_panel(panel: int) -> str:
    """Switch names of a panel byte, e.g. ``power P D depth I`` (zero-reset names the pair)."""
    names = []
    for bit, name in _PANEL_NAMES:
        if panel & 0x10 and bit in (0x08, 0x04, 0x02):
            name = dict(_RESET_NAMES)[bit]
        if panel & bit:
            names.append(name)
    return " ".join(names) or "all off"


def make_controller(config: Config, log: Callable[[str, str], Any] | None = None):
    """The controller the config asks for, with its initial gains (``[controller]``,
    ``[gains]``). ``implementation = "core"`` falls back to the reference, with a log line, if
    the native module has no ``Controller`` yet."""
    impl = config.controller.implementation
    ctl = None
    if impl == "core":
        try:
            import astro_core

            ctl = astro_core.Controller()
        except (ImportError, AttributeError):
            if log:
                log("START", "astro_core.Controller unavailable: using astro.reference")
    if ctl is None:
        from astro.reference import Controller

        ctl = Controller()
    g = config.gains
    ctl.set_gains(p=tuple(g.p), d=tuple(g.d), i=tuple(g.i), depth=tuple(g.depth))
    return ctl


class Vehicle:
    """The flight software on one link.

    ``config``: an :class:`astro.config.Config` (sections vehicle, gains, controller, plant).
    ``link``: a PIVECS link (``astro.pivecs.open_serial``, ``memory_link_pair``…), or None for
    a vehicle without a station (tests). ``backend``: sensors/thrusters; default a
    :class:`SimBackend` over ``astro_core.Plant(seed=[plant] seed)``. ``clock``: a
    :class:`ScaledClock` (default: ``[vehicle] time_scale``); the link's byte stamps should use
    the same clock (``open_serial(url, clock=clock.now)``). ``log``: an :class:`EventLog`.
    ``controller``: inject one (tests); default :func:`make_controller`.
    """

    def __init__(self, config: Config | None = None, link: Any = None,
                 backend: Backend | None = None, *, clock: ScaledClock | None = None,
                 log: EventLog | None = None, controller: Any = None,
                 endpoint: Endpoint | None = None):
        self.config = config or defaults()
        vc = self.config.vehicle
        self._own_clock = clock is None
        self.clock = clock or ScaledClock(vc.time_scale)
        self.log = log if log is not None else EventLog()
        if self.log.clock is None:
            self.log.clock = lambda: (self.clock.now(), self.clock.wall())
        self.ctl = controller if controller is not None else make_controller(self.config,
                                                                              self.log)
        if backend is None:
            backend = SimBackend.from_config(self.config.plant, vc.period)
        self.backend = backend
        self.data = DataTaker(vc.max_samples)
        self.watchdog = LinkWatchdog(vc.link_timeout)
        self.leaks = LeakMonitor()
        self.sensors = SensorMonitor(vc.stuck_cycles, vc.max_gauge_rate, vc.max_gyro_step,
                                     lambda line: self.log("SENSOR", line.split(" ", 1)[1]),
                                     max_gauge_step=vc.max_gauge_step)
        # Station commands (the 1990 globals SPanel, thc, rhc, Iris).
        self.panel = 0  # as received; 0 while dumping (defect 2)
        self.thc = CENTRE
        self.rhc = CENTRE
        self.iris = 0
        self.euler = (0, 0)
        # Outputs of the last cycle.
        self.out: Any = None
        self.frame: Any = None
        self.motors = ZERO8  # the last command the backend took
        self.motors_known = True  # False while the last thruster write failed
        self.signs = 0  # direction byte the core's next FireMotors compares against (OldSigns)
        self._ctl_panel = 0  # the panel the controller was last given
        self.power = False
        self.write_errors = 0
        self._write_error_run = 0
        self._write_error_logged = -math.inf
        self.cycles = 0
        self.controller_errors = 0
        self.handler_errors = 0
        self.link_errors = 0
        self._link_error_run = 0
        self._full_logged = False
        # the sample the last cycle read ((gauges, gyros) as [vehicle] record stores them):
        # a run that ends before its first cycle holds this one
        self._sample: tuple[Any, Any] | None = None
        self.discarded: str | None = None  # said at the stop: a run lost, never dumped
        self._next_status = 0.0
        self._next_stats = vc.stats_interval if vc.stats_interval > 0 else None
        self._lock = threading.RLock()
        self._thread: threading.Thread | None = None
        self.chain: Any = None  # handlers.RequestChain, set by handlers.install
        self.watches: list[Any] = []  # the endpoint's WLEN watches, set by handlers.install
        self.loop = FixedRateLoop(vc.period, self.clock, self._cycle, idle=self._idle,
                                  wake_at=self._wake_at, on_wake=self._on_wake)
        self.endpoint = endpoint
        # A memory link waits in its own clock's seconds, a serial link in wall seconds.
        self._wait_scale = self.clock.scale if isinstance(link, MemoryLink) else 1.0
        if isinstance(link, MemoryLink) and self.clock.scale != 1.0 and link.clock != self.clock.now:
            raise ValueError("a time-scaled vehicle on a memory link needs the link on its clock: "
                             "memory_link_pair(clock=clock.now, sleep=clock.sleep)")
        if self.endpoint is None and link is not None:
            # The parser's inter-byte timeout is 0.1 s of wall time, K times that in loop
            # seconds, on every link: a serial line's bytes keep wall time, and although a
            # memory link paces its bytes in loop time, the in-process station writing them
            # stalls in wall time (its link thread shares the GIL with the console's UI); 0.1
            # loop s would be 10 ms of wall time at K = 10 and cut its commands apart.
            ibt = DEFAULT_INTER_BYTE_TIMEOUT * self.clock.scale
            self.endpoint = Endpoint(Side.VEHICLE, link, clock=self.clock.now,
                                     recv_table=VEHICLE_EXT, send_table=STATION_EXT,
                                     inter_byte_timeout=ibt)
        if self.endpoint is not None:
            handlers.install(self)

    # --- time ------------------------------------------------------------------------
    def now(self) -> float:
        """Loop time (s)."""
        return self.clock.now()

    # --- commands from the station (called by handlers) ------------------------------
    def apply_panel(self, raw: int, t: float, cause: str = "") -> None:
        """RX_SPanel: a switch byte from the station at loop time ``t`` (``cause`` names a
        change the vehicle makes itself, for the SWITCH line: the station did not send it)."""
        with self._lock:
            if self.watchdog.panel(t):
                # while dumping the panel stays all off (defect 2): thrust comes back after it
                when = " after the dump" if self.data.dumping else ""
                self.log("FAILSAFE", f"cleared by switch panel 0x{raw:02X}: thrusters resume{when}")
            self._set_panel(raw, t, cause)

    def _set_panel(self, raw: int, t: float, cause: str = "") -> None:
        """The panel becomes ``raw`` (all off while dumping, defect 2), with its SWITCH line and
        the data taking it starts or ends; the watchdog is the caller's."""
        with self._lock:
            if self.data.dumping:  # defect 2: the panel is all off while dumping
                self.panel = 0
                self._sync_controller_panel()
                return
            old = self.panel
            changes = old ^ raw
            self.panel = raw
            if changes:
                self.log("SWITCH", f"0x{raw:02X} {describe_panel(raw)} (was 0x{old:02X}{cause})")
            if changes & SwitchPanel.TAKE_DATA:
                if raw & SwitchPanel.TAKE_DATA:
                    self.data.start(t)
                    self._full_logged = False
                    self.log("DATA", "take data: recording every cycle")
                else:
                    self._begin_dump(t)
                    return
            self._sync_controller_panel()

    def _sync_controller_panel(self) -> None:
        # While the watchdog holds the thrusters the controller runs with power off, so the
        # integral does not wind up against thrusters that are not there.
        p = self.panel & ~SwitchPanel.MAIN_POWER if self.watchdog.tripped else self.panel
        self.ctl.set_panel(int(p))
        self._ctl_panel = int(p)
        self._set_power(bool(p & SwitchPanel.MAIN_POWER) and not self.data.dumping)

    def _set_power(self, on: bool) -> None:
        if on != self.power:
            self.power = on
            if not on:
                self._write(ZERO8)
            self.backend.set_power(on)

    def _begin_dump(self, t: float) -> None:
        if self.data.recording and self.data.count == 0 and self._sample is not None:
            # WPVASTRO.C stores a sample on the very pass that sees the up-clock, so every
            # run the 1990 vehicle saw holds one: a take-data pulse that ended before our next
            # cycle holds the reading of the last cycle (the freshest), not none
            self.data.record(*self._sample)
        count = self.data.stop(t)
        self.panel = 0
        self._sync_controller_panel()  # main power off (WPVASTRO.C: outp(CNTRL3, BIT7|BOFF))
        self.log("DUMP", f"start: {count} samples in {self.data.duration:.2f} s "
                 f"({self.data.dropped} dropped), main power off")
        if self.endpoint is not None:
            self.endpoint.send("RXCOUNT", count & 0xFFFF)
            self.endpoint.send("RXSTATS", Status(self.status_byte()))
        self._next_status = t + self.config.vehicle.status_interval

    def set_euler(self, roll: int, pitch: int) -> None:
        with self._lock:
            self.ctl.set_euler(roll, pitch)
            self.euler = (roll, pitch)
        self.log("EULER", f"roll {roll} pitch {pitch} deg (integral cleared)")

    def set_gains(self, **gains: tuple[int, ...]) -> None:
        with self._lock:
            self.ctl.set_gains(**gains)
        self.log("GAINS", " ".join(f"{k}={list(v)}" for k, v in gains.items()))

    def set_iris(self, iris: int) -> None:
        self.iris = iris & 0x0F
        self.backend.set_iris(self.iris)
        self.log("CAMERA", f"iris {self.iris}")

    def shutdown(self, t: float) -> None:
        """SHUTDN (ShutDown): panel all off, hand controllers centred, power off, thrusters zero."""
        with self._lock:
            self.thc = self.rhc = CENTRE
            # the panel as it really becomes (all off), a run in progress ending in its dump
            self._set_panel(0, t, cause="; SHUTDN ends the run" if self.data.recording
                            else "; SHUTDN")
            self.panel = 0
            self._sync_controller_panel()
            self._write(ZERO8)
        self.log("SHUTDN", "panel all off, hand controllers centred, thrusters zero")

    # --- answers to the station ------------------------------------------------------
    def status_byte(self) -> int:
        """RXSTATS: leak bits | 0x01 while dumping (TX_Stats)."""
        return (self.leaks.bits & 0x0E) | (1 if self.data.dumping else 0)

    def gauges_for_station(self) -> tuple[int, int, int, int]:
        """TX_PGauge: next dump sample, or the last cycle's adjusted gauges (12-bit clamped)."""
        with self._lock:
            if self.data.dumping:
                s = self.data.next_gauges()
                if s is not None:
                    return s
            pg = self.out.pgauge if self.out is not None else (self.frame.gauges if self.frame
                                                                else (2048,) * 4)
            return tuple(min(max(int(v), 0), 4095) for v in pg)  # type: ignore[return-value]

    def gyros_for_station(self) -> tuple[int, int, int]:
        """TX_Gyros: next dump sample, or the last cycle's adjusted gyros."""
        with self._lock:
            if self.data.dumping:
                s = self.data.next_gyros()
                if s is not None:
                    return s
            gy = self.out.gyros if self.out is not None else (2048,) * 3
            return tuple(min(max(int(v), 0), 4095) for v in gy)  # type: ignore[return-value]

    # --- the loop --------------------------------------------------------------------
    def _write(self, motors: tuple[int, ...], signs: int | None = None) -> bool:
        """Thrusters ← ``motors`` with the direction byte ``signs`` (default the core's old
        signs, ``self.signs``: a zero the vehicle writes on its own keeps the direction lines
        as the core believes them, so its next FireMotors sees a reversal where there is one).
        A backend that raises is logged (first of a run, then every WRITE_ERROR_LOG_EVERY loop
        s with the count) and counted; the thrusters are then in an unknown state
        (``motors_known`` False, ``motors`` the last command the backend took). False if so."""
        motors = tuple(motors)
        try:
            self.backend.write_with_signs(motors, self.signs if signs is None else signs)
        except Exception as e:
            self.write_errors += 1
            self._write_error_run += 1
            self.motors_known = False
            t = self.clock.now()
            if self._write_error_run == 1 or t - self._write_error_logged >= WRITE_ERROR_LOG_EVERY:
                self._write_error_logged = t
                self.log("ERROR", f"thruster write failed: {type(e).__name__}: {e}; thrusters' "
                         f"state unknown ({self._write_error_run} failed in a row, "
                         f"{self.write_errors} in all)")
            return False
        if self._write_error_run:
            self.log("ERROR", f"thruster write ok again after {self._write_error_run} failed")
            self._write_error_run = 0
        self.motors = motors
        self.motors_known = True
        return True

    def _idle(self, timeout: float) -> None:
        if self.endpoint is None:
            self.clock.sleep(timeout * self.clock.scale)
            return
        if self._wait_scale != 1.0 or isinstance(self.endpoint.link, MemoryLink):
            # MemoryLink.wait is a plain sleep that cannot wake when the peer writes: slice it.
            timeout = min(timeout, MEMORY_POLL_SLICE)
        try:
            msgs = self.endpoint.poll(timeout * self._wait_scale)
            if self.chain is not None:
                self.chain.service(self.clock.now())
            self._link_error_run = 0
        except OSError as e:  # a link that keeps failing is gone: stop (CLI exit status 1)
            self.link_errors += 1
            self._link_error_run += 1
            if self._link_error_run == 1:
                self.log("ERROR", f"link: {e}")
            if self._link_error_run >= LINK_ERRORS_FATAL:
                raise
            self.clock.sleep(min(timeout, 0.01) * self.clock.scale)
            return
        if msgs:
            self.watchdog.heard(msgs[-1].time)
            if self.data.dumping and self.data.finished():
                # the last sample has just gone out: clear bit 0 right behind it, so the
                # station's next request (it always asks once more) is not taken for data
                with self._lock:
                    self._end_dump()

    def _wake_at(self) -> float:
        times = [self.watchdog.deadline()]
        if self.chain is not None and self.chain.next_time() is not None:
            times.append(self.chain.next_time())
        times += [t for t in map(self._watch_due, self.watches) if t is not None]
        return min(times)

    def _watch_due(self, w: Any) -> float | None:
        """Loop time at which the endpoint's WLEN watch ``w`` re-sends its request (its rule:
        more than ``wlen`` messages, or more than ``timeout`` s, since the request or its
        answer), or None while it is disabled. A serial link's poll waits for input before it
        services the watches, so without this wake a silent link was re-polled only when the
        wait ended at the next cycle (every period, up to 1 s late at long periods)."""
        if w.enabled is not None and not w.enabled():
            return None
        if self.endpoint.message_count - w.last_count > w.wlen:
            return -math.inf  # due now (the first request of a watch, too)
        return None if w.timeout is None else w.last_time + w.timeout + WATCH_MARGIN

    def _on_wake(self, t: float) -> None:
        if self.watches and self._link_error_run == 0:
            # poll without waiting: services the watches that are due (not while the link is
            # failing: the next waiting poll will try, and each failed poll counts towards
            # LINK_ERRORS_FATAL, so an extra one would halve the link's tolerance)
            self._idle(0.0)
        if self.chain is not None:
            try:
                self.chain.service(t)
            except OSError as e:
                self.log("ERROR", f"link: {e}")
        self._watchdog_wake(t)

    def _watchdog_wake(self, t: float) -> None:
        with self._lock:
            what = self.watchdog.check(t)
            if what == "trip":
                self._write(ZERO8)
                self._sync_controller_panel()
                self.log("FAILSAFE", f"link silent {t - self.watchdog.last_heard:.2f} s: "
                         "all thrusters zero until a fresh switch-panel message")

    def _cycle(self, t: float) -> None:
        with self._lock:
            try:
                self._cycle_locked(t)
            except Exception as e:  # never die of bad data; hold the thrusters at zero
                self.controller_errors += 1
                zeroed = self._write(ZERO8)
                self.log("ERROR", f"cycle: {type(e).__name__}: {e}; "
                         + ("thrusters zero" if zeroed else "thrusters' state unknown"))
        if self._next_stats is not None and t >= self._next_stats:
            self._next_stats = t + self.config.vehicle.stats_interval
            self.log("STATS", self.loop_stats().line())

    def _cycle_locked(self, t: float) -> None:
        self.cycles += 1
        self._watchdog_wake(t)
        frame = self.backend.read(t)
        failed = int(getattr(frame, "failed", 0))
        counts = self.sensors.check(t, (*frame.gauges, *frame.gyros), failed)
        self.frame = frame
        # a failed leak-port read is no all-clear: the last good bits stand
        leaks = self.leaks.bits if failed & LEAKS_FAILED else frame.leaks
        appeared, cleared = self.leaks.update(leaks)
        if appeared or cleared:
            self.log("LEAK", f"now: {LeakMonitor.names(self.leaks.bits)}"
                     + (f"; new: {LeakMonitor.names(appeared)}" if appeared else ""))
            if self.endpoint is not None:
                self.endpoint.send("RXSTATS", Status(self.status_byte()))
        if self.data.dumping:
            # WPVASTRO.C reads the A/D on every pass, dumping or not (RdAtoDX), so a depth
            # switched on after the dump captures today's depth: the panel is all off here,
            # so this step computes the gauges and nothing else.
            self.out = self.ctl.step(counts[:4], counts[4:], CENTRE, CENTRE)
            self._sample = self._sample_of(counts, self.out)
            self._dump_cycle(t)
            return
        if self.panel & SwitchPanel.ZERO_RESET:
            # WPVASTRO.C's reset branch: "clear old values", thc[i] = rhc[i] = 0x80 (the core
            # centres them only for this cycle; the stored bytes would come back after it)
            self.thc = self.rhc = CENTRE
        out = self.ctl.step(counts[:4], counts[4:], self.thc, self.rhc)
        self.out = out
        if self._ctl_panel & (SwitchPanel.MAIN_POWER | SwitchPanel.ZERO_RESET):
            self.signs = int(out.signs)  # the core ran FireMotors: its OldSigns are these now
        if self.watchdog.tripped or not self.power:
            self._write(ZERO8)
        else:
            zero_step = True
            if out.reversal:  # FireMotors: thrusters that reverse pass through zero first
                zero_step = self._write(tuple(0 if out.flips >> i & 1 else m
                                              for i, m in enumerate(out.motors)), out.signs)
            if zero_step:  # never the new directions at full level without the zero step
                self._write(tuple(out.motors), out.signs)
        self._sample = self._sample_of(counts, out)
        if self.data.recording:
            ok = self.data.record(*self._sample)
            if not ok and not self._full_logged:
                self._full_logged = True
                self.log("DATA", f"buffer full at {self.data.count} samples: dropping")

    def _sample_of(self, counts, out) -> tuple[Any, Any]:
        """(gauges, gyros) of a cycle as ``[vehicle] record`` stores them: A/D counts (raw)
        or the 1990 pgauge[] and gyros[] (adjusted)."""
        if self.config.vehicle.record == "raw":
            return tuple(counts[:4]), tuple(counts[4:])
        return tuple(out.pgauge), tuple(out.gyros)

    def _end_dump(self) -> None:
        self.data.end_dump()
        self.log("DUMP", f"done: {self.data.count} samples sent")
        if self.endpoint is not None:
            self.endpoint.send("RXSTATS", Status(self.status_byte()))

    def _dump_cycle(self, t: float) -> None:
        if self.data.finished():
            self._end_dump()
            return
        # A cycle starts a little late or early (jitter, float sums): with the interval a
        # multiple of the period, a plain t >= _next_status skipped every other due cycle.
        if t >= self._next_status - STATUS_TOLERANCE * self.config.vehicle.period \
                and self.endpoint is not None:
            # on a fixed grid from the dump's start (a late cycle does not push the rest
            # later); after a long stall, from now
            interval = self.config.vehicle.status_interval
            self._next_status += interval
            if self._next_status <= t:
                self._next_status = t + interval
            self.endpoint.send("RXSTATS", Status(self.status_byte()))

    # --- running ---------------------------------------------------------------------
    def run(self, max_cycles: int | None = None, duration: float | None = None) -> None:
        """Run the loop in this thread until :meth:`stop` (or ``max_cycles``, or ``duration``
        loop seconds from its start: FixedRateLoop.run)."""
        vc = self.config.vehicle
        if self._own_clock:
            self.clock.start()
        self.watchdog.heard(self.clock.now())
        self.log("START", f"period {vc.period} s, time scale {self.clock.scale}x, "
                 f"link timeout {vc.link_timeout} s, controller {type(self.ctl).__module__}")
        # WPVASTRO.C asks pvRequest(TXSPANEL) before its loop: the TXSPANEL watch sends that
        # first request on the first poll (a second one here would start a second chain), so
        # poll once, without waiting, before the first cycle. The loop's first poll comes
        # after that cycle and, on a serial link, only once its wait for input has ended.
        self._idle(0.0)
        try:
            self.loop.run(max_cycles, duration)
        finally:
            self._halt()

    def _halt(self) -> None:
        with self._lock:
            self.discarded = None  # what this stop loses, not an earlier one (run() again)
            d = self.data
            if d.recording and d.count:
                self.discarded = f"run of {d.count} samples discarded (never dumped)"
            elif d.dumping and not d.finished():
                self.discarded = (f"run of {d.count} samples discarded (dump stopped after "
                                  f"{min(d.progress)} sent)")
            if self.discarded:
                self.log("DATA", self.discarded)
            try:
                self._write(ZERO8)
                self.backend.set_power(False)
                self.power = False
            except Exception as e:
                self.log("ERROR", f"stop: {type(e).__name__}: {e}")
        self.log("STATS", self.loop_stats().line())
        self.log("STOP", f"after {self.cycles} cycles")

    def start(self) -> "Vehicle":
        """Run the loop in a daemon thread; returns self."""
        if self._thread is not None and self._thread.is_alive():
            raise RuntimeError("vehicle is already running")
        self._thread = threading.Thread(target=self.run, name="astro-vehicle", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the loop (thrusters zero, main power off) and join its thread."""
        self.loop.stop()
        if self._thread is not None:
            self._thread.join(timeout)

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def loop_stats(self) -> StatsReport:
        """Period/jitter statistics of the loop so far."""
        return self.loop.stats.report()

    def snapshot(self) -> dict[str, Any]:
        """What the vehicle is doing now (for displays and tests): loop time, panel, motors,
        angles (deg) of the last cycle, status, data count, failsafe state, counters."""
        with self._lock:
            out = self.out
            return {
                "t": self.now(), "cycles": self.cycles, "panel": self.panel,
                "power": self.power, "motors": self.motors,
                "roll": out.roll if out is not None else None,
                "pitch": out.pitch if out is not None else None,
                "euler": self.euler, "status": self.status_byte(),
                "recording": self.data.recording, "dumping": self.data.dumping,
                "count": self.data.count, "failsafe": self.watchdog.tripped,
                "failsafe_trips": self.watchdog.trips,
                "sensor_faults": self.sensors.counts.total(),
                "controller_errors": self.controller_errors,
                "handler_errors": self.handler_errors, "link_errors": self.link_errors,
                "motors_known": self.motors_known, "write_errors": self.write_errors,
                "read_errors": int(getattr(self.backend, "read_errors", 0)),
            }

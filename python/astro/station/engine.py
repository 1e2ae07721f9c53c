"""The station's link loop: an Endpoint, the StationProtocol and a lock, in one thread.

The console (textual, its own event loop) and the headless runner both drive the station
through `StationEngine`: `run_in_thread()` services the link continuously, and every
operator action goes through `call()`, which holds the lock so handlers and actions never
interleave. `snapshot()` gives the UI a consistent copy of the state.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

from astro.pivecs import Side
from astro.pivecs.dispatcher import Endpoint
from astro.pivecs.parser import DEFAULT_INTER_BYTE_TIMEOUT

from .protocol import StationProtocol
from .state import Gains, StationState


# Leaving waits at most this long (station s) for what is queued to reach the vehicle: at
# 9600 baud that is ~1700 bytes, far more than the station ever has queued (a few messages).
DRAIN_LIMIT_S = 2.0
DRAIN_POLL_WALL_S = 0.002
# How late the link thread may run after its wait ends (wall s): the UI thread may hold the
# GIL that long. Noise followed by a message within this (plus the inter-byte timeout) of a
# late wake-up may be read as one message here; the vehicle, which acts on what it reads,
# has no slack (its loop has a thread of its own).
UI_WAKE_SLACK_WALL_S = 0.4


class StationEngine:
    """Owns the station state, its protocol and the Endpoint on `link`.

    `clock` gives station seconds (loop time: wall time × the time scale); the link must
    stamp its bytes with the same clock (`open_serial(url, clock=clock)`, `memory_link_pair(
    clock=...)`), so every duration is in one time base. `wlen` is the WLEN of PVSECS.H;
    `time_scale` = station seconds per wall second. `gains` are the starting gains (default
    Table 5.2.1; `astro-run` passes the configuration's `[gains]`, see `gains_from_config`).
    """

    def __init__(self, link, *, clock: Callable[[], float], wlen: int = 5, time_scale: float = 1.0,
                 gains: Gains | None = None, **protocol_opts: Any) -> None:
        self.state = StationState()
        if gains is not None:  # the configuration's [gains]: what the vehicle starts with too
            self.state.gains = gains
        self.clock = clock
        self.time_scale = time_scale
        self.lock = threading.RLock()
        self.protocol = StationProtocol(self.state, clock=clock, **protocol_opts)
        # The inter-byte timeout guards the physical line, whose bytes keep wall time: 0.1 wall
        # seconds is time_scale times that in station seconds. A late read never drops a
        # message, but a late wake-up from a wait would (it is taken as the bytes' arrival),
        # and the link thread shares the GIL with the console's UI: its wake slack allows
        # for that, so a message is dropped only after 0.5 s of wall time by a late thread.
        self.endpoint = Endpoint(Side.STATION, link, clock=clock,
                                 inter_byte_timeout=DEFAULT_INTER_BYTE_TIMEOUT * time_scale,
                                 wake_slack=UI_WAKE_SLACK_WALL_S * time_scale)
        self.protocol.attach(self.endpoint, wlen=wlen)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.error: BaseException | None = None

    def step(self, timeout: float = 0.01) -> None:
        """Service the link once: read, handle, answer, re-poll; then the protocol timers."""
        if timeout > 0:
            # Outside the lock: the UI must never wait on it. The endpoint's wait (not the
            # link's) so that a wait on a silent line counts as observed silence.
            self.endpoint.wait(timeout)
        with self.lock:
            msgs = self.endpoint.poll()
            now = self.clock()
            if msgs:
                self.protocol.heard(now)
            self.protocol.tick(now)

    def call(self, fn: Callable, *args: Any, **kwargs: Any) -> Any:
        """Run an operator action (e.g. `engine.call(engine.protocol.command, "p", "8 8 8")`)."""
        with self.lock:
            return fn(*args, **kwargs)

    def snapshot(self) -> StationState:
        with self.lock:
            return self.state.snapshot()

    def run_in_thread(self) -> threading.Thread:
        """Service the link in a daemon thread until `stop()`; an exception stops it and is kept."""

        def loop() -> None:
            try:
                while not self._stop.is_set():
                    self.step()
            except BaseException as e:  # surfaced by the caller via .error
                self.error = e

        self._thread = threading.Thread(target=loop, name="station-link", daemon=True)
        self._thread.start()
        return self._thread

    def drain(self, limit: float = DRAIN_LIMIT_S) -> bool:
        """Before leaving, while the link thread runs: wait until what the station has for
        the vehicle is on its way: every changed value it only gets by asking (the panel, the
        hand controllers) answered, and every byte written has left the link (`in_flight`,
        the paced queue or pyserial's out_waiting). At most `limit` station seconds; True if
        all went. Without this a command given just before the end was never delivered."""
        end = self.clock() + limit
        wall_end = time.monotonic() + limit  # a slowed or hand-driven clock must not stall it
        while self._undelivered():
            if self.clock() >= end or time.monotonic() >= wall_end:
                return False
            time.sleep(DRAIN_POLL_WALL_S)
        return True

    def sent_within(self, seconds: float) -> bool:
        """Whether the station wrote anything in the last `seconds` (station time)."""
        last = getattr(getattr(self.endpoint, "stats", None), "last_sent", None)
        return last is not None and self.clock() - last <= seconds

    def _undelivered(self) -> bool:
        with self.lock:
            if self.protocol.unanswered():
                return True
        return getattr(self.endpoint.link, "in_flight", 0) > 0

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)



def gains_from_config(cfg) -> Gains:
    """The station's starting gains from a configuration's `[gains]` (p, d, i, depth)."""
    g = cfg.gains
    return Gains(list(g.p), list(g.d), list(g.i), list(g.depth))

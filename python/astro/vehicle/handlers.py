"""Message handlers of the vehicle (ASTROMSG.C), with the 1990 meanings (SPEC §4).

Every entry of PVASTRO.MSG gets a handler here. They act on a :class:`~astro.vehicle.flight.
Vehicle` (its controller, switch state, data taker, backend) and answer through its PIVECS
``Endpoint``. What the 1990 code did, and what we changed:

* RXSPANEL: the switch byte (see ``Vehicle.apply_panel``: edges of power, TKDATA, depth,
  integral); asks for the panel again (``pvRequest(TXSPANEL)``), as RX_SPanel did — through
  :class:`RequestChain`, so duplicate chains merge.
* RXTHC / RXRHC: hand-controller bytes (0x80 centre); while main power is on and the hand
  controllers are not disabled (0x02), ask again, as RX_THC / RX_RHC did.
* RXCAMERA: iris = low nibble (RX_Camera), sent to the backend (FireCamera).
* RXEULER: desired roll/pitch, sign-magnitude degrees; clears the integral sums (RX_Euler).
* RXPGAIN / RXRGAIN / RXIGAIN / RXDPGAIN: gains (RX_PGain …), ints 0–255.
* TXSTATS → RXSTATS: leak bits | dumping bit (TX_Stats: ``(PORT3B & LKMASK) | DumpFlg``).
* TXPGAUGE / TXGYROS → RXPGAUGE / RXGYROS: the adjusted gauges and gyros of the last cycle, or
  while dumping the next stored sample (TX_PGauge / TX_Gyros with ``DumpFlg``).
* TXCOUNT → RXCOUNT: samples of the last run (TX_Count).
* Extensions (extensions.py): TXLOOPST → RXLOOPST loop statistics, TXMOTORS → RXMOTORS the
  thruster words last written.
* COMTEST → COMAOK; COMAOK: noted; SHUTDN: panel all off, hand controllers centred, main power
  off, thrusters zero (ShutDown); STOP: the 1990 vehicle mapped it to BadMsg, so do we (logged).
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

from astro.pivecs import Status, SwitchPanel

if TYPE_CHECKING:  # pragma: no cover
    from astro.pivecs.parser import Message

    from .flight import Vehicle

__all__ = ["install", "HANDLED", "RequestChain", "CHAIN_RETRIES"]

HANDLED = ("COMTEST", "COMAOK", "SHUTDN", "STOP", "TXSTATS", "TXPGAUGE", "TXGYROS", "TXCOUNT",
           "RXTHC", "RXRHC", "RXSPANEL", "RXCAMERA", "RXEULER", "RXPGAIN", "RXRGAIN", "RXIGAIN",
           "RXDPGAIN")


CHAIN_RETRIES = 3  # a chain request left unanswered is sent again this many times
RTT_SAMPLES = 4  # round trips (request to answer) the retry delay is judged on


class RequestChain:
    """The 1990 handlers' "ask again at once" (RX_SPanel, RX_THC, RX_RHC), without its flaw.

    Without request ids, every unsolicited answer (SECS sends RXSPANEL on each switch change)
    starts one more request→answer chain in 1990, and chains never die: the line fills. Here an
    answer *schedules* the next request of its kind no sooner than ``min_interval`` (loop s)
    after the last request of that kind the endpoint sent (``ep.last_requested``: the chain's
    own or a WLEN watch's re-request, whichever was later), and a kind already scheduled is
    not scheduled twice, so duplicate chains merge into one. ``enabled = False`` leaves only
    the WLEN watches.

    A chain request that no answer follows (our station refuses a repeat within its
    ``min_answer_interval`` of its last answer, so one answer sent late makes the next
    request come too soon; or the line lost a byte) is sent again ``retry_delay()`` after
    it, and each further time twice as long after the one before (Karn's back-off, kept for
    later requests until a round trip is measured again), up to ``retries`` times; then the chain ends and the WLEN watch's re-poll (``link_timeout /
    2``) is left, so a silent link is not asked 16 times a second. ``retry_delay()`` is
    ``min_interval``, or twice the longest of the last ``RTT_SAMPLES`` round trips if that
    is longer, so an answer that is only slow (a line that runs full, a time-scaled
    vehicle on a 9600-baud port) is not asked for twice. Round trips are taken only from
    requests sent once (Karn's rule): an answer after a retry may be either request's.
    After an answer to a retried request (whose answer it was is unknown: the original's,
    late, with the retries' still to come, or the retry's, the original lost) the next
    request waits until the retries' answers, if any, would be in: twice the round trip
    measured before after the last retry (with none measured yet, twice as long as the
    answer took after the first request). A late answer then finds no
    request out and merges, so two requests of a kind are not kept in flight, and a lost
    one costs one such wait. An answer of the kind resets the count.
    ``guards`` maps a kind to a predicate checked when its request would go out: one that
    is false then drops the request and ends the chain (the hand controllers are asked for
    only while polled). With ``min_interval = 0`` (1990) there are no retries.
    """

    def __init__(self, ep, clock, min_interval: float, enabled: bool = True,
                 guards: dict | None = None, retries: int = CHAIN_RETRIES):
        self.ep = ep
        self.clock = clock
        self.min_interval = min_interval
        self.enabled = enabled
        self.guards = dict(guards or {})
        self.retries = retries if min_interval > 0 else 0
        self._due: dict[str, float] = {}  # the next request of a kind an answer asked for
        # while unanswered: (when to retry, retries left); retries left -1: give up then
        self._retry: dict[str, tuple[float, int]] = {}
        # chain requests of a kind sent since its last answer: (first, last, count)
        self._sent: dict[str, tuple[float, float, int]] = {}
        self._rtts: deque[float] = deque(maxlen=RTT_SAMPLES)
        self._backoff = 1  # Karn: doubled by each retry, back to 1 by a measured round trip
        self.merged = 0
        self.retried = 0

    def _earliest(self, name: str, now: float) -> float:
        last = self.ep.last_requested.get(name)
        return now if last is None else max(now, last + self.min_interval)

    def again(self, name: str) -> None:
        """An answer to ``name`` arrived: ask again (now or when the interval allows)."""
        if not self.enabled:
            return
        now = self.clock()
        self._retry.pop(name, None)  # answered: no retry
        first, last, n = self._sent.pop(name, (now, now, 0))
        if n == 1:
            self._rtts.append(now - first)
            self._backoff = 1
        if name in self._due:
            self.merged += 1
            return
        due = self._earliest(name, now)
        if n > 1:  # after a retry: let the retries' answers, if any, come in first (Karn):
            # twice the round trip measured before, or, with none yet, twice this answer's
            # time since the first request (not that after an outage: it grows with it)
            rtt = max(self._rtts) if self._rtts else now - first
            due = max(due, last + 2 * rtt)
        self._due[name] = due
        self.service(now)

    def service(self, now: float) -> None:
        """Send every request that is due (one a watch sent meanwhile moves it on) and whose
        guard allows it; a chain request left unanswered is sent again (see the class)."""
        for name in list(self._due) + [n for n in self._retry if n not in self._due]:
            if name in self._due:
                t, left = self._due[name], self.retries
            else:
                t, left = self._retry[name]
            if left >= 0:
                t = max(t, self._earliest(name, now))
            if t > now + 1e-9:
                if name in self._due:
                    self._due[name] = t
                else:
                    self._retry[name] = (t, left)
                continue
            retry = name not in self._due
            self._due.pop(name, None)
            self._retry.pop(name, None)
            guard = self.guards.get(name)
            if left < 0 or (guard is not None and not guard()):
                # retries used up, or no longer polled: the chain ends here
                self._sent.pop(name, None)
                continue
            self.ep.request(name)
            first, _, n = self._sent.get(name, (now, now, 0))
            self._sent[name] = (first, now, n + 1)
            if retry:
                self.retried += 1
                self._backoff = min(2 * self._backoff, 64)
            if self.retries:
                self._retry[name] = (now + self.retry_delay() * self._backoff, left - 1)

    def retry_delay(self) -> float:
        """Loop s after which an unanswered chain request is first sent again."""
        return max(self.min_interval, 2 * max(self._rtts, default=0.0))

    def next_time(self) -> float | None:
        times = list(self._due.values()) + [t for t, _ in self._retry.values()]
        return min(times) if times else None

    def cancel(self, name: str) -> None:
        for pending in (self._due, self._retry, self._sent):
            pending.pop(name, None)


def _hc_polling(v: "Vehicle") -> bool:
    # WPVASTRO.C main loop: hand controllers are asked for only when not dumping, not
    # disabled, and main power is on; tested on the panel as received (the 1990 SPanel).
    p = v.panel
    return (not v.data.dumping and not p & SwitchPanel.HC_DISABLED
            and bool(p & SwitchPanel.MAIN_POWER))


def install(v: "Vehicle") -> None:
    """Register every handler and the WLEN watches on ``v.endpoint``; sets ``v.chain``."""
    ep = v.endpoint
    vc = v.config.vehicle
    # the hand controllers' guard is checked again when a chained request would go out: one
    # scheduled before power off, HC disabled (0x02) or a dump began is not sent
    v.chain = RequestChain(ep, v.now, vc.request_interval, vc.chain_requests,
                           guards={"TXTHC": lambda: _hc_polling(v),
                                   "TXRHC": lambda: _hc_polling(v)})

    def rx_spanel(msg: "Message") -> None:
        v.apply_panel(int(msg.value), v.now())
        v.chain.again("TXSPANEL")

    def rx_thc(msg: "Message") -> None:
        v.thc = tuple(msg.value)
        if _hc_polling(v):
            v.chain.again("TXTHC")
        else:
            v.chain.cancel("TXTHC")  # answered: no retry either

    def rx_rhc(msg: "Message") -> None:
        v.rhc = tuple(msg.value)
        if _hc_polling(v):
            v.chain.again("TXRHC")
        else:
            v.chain.cancel("TXRHC")

    def rx_camera(msg: "Message") -> None:
        v.set_iris(int(msg.value))

    def rx_euler(msg: "Message") -> None:
        roll, pitch = msg.value
        v.set_euler(int(roll), int(pitch))

    def rx_pgain(msg: "Message") -> None:
        v.set_gains(p=tuple(msg.value))

    def rx_rgain(msg: "Message") -> None:
        v.set_gains(d=tuple(msg.value))

    def rx_igain(msg: "Message") -> None:
        v.set_gains(i=tuple(msg.value))

    def rx_dpgain(msg: "Message") -> None:
        v.set_gains(depth=tuple(msg.value))

    def tx_stats():
        return Status(v.status_byte())

    def tx_pgauge():
        return v.gauges_for_station()

    def tx_gyros():
        return v.gyros_for_station()

    def tx_count():
        return v.data.count & 0xFFFF

    def comtest(msg: "Message") -> None:
        ep.send("COMAOK")

    def comaok(msg: "Message") -> None:
        v.log("LINK", "COMAOK from the station")

    def shutdn(msg: "Message") -> None:
        v.shutdown(v.now())

    def stop(msg: "Message") -> None:
        v.log("LINK", "STOP received: ignored (the 1990 vehicle handled it as BadMsg)")

    def guard(name, fn):
        # One bad message must not lose the rest of the batch or stop the loop.
        def run(*a):
            try:
                return fn(*a)
            except Exception as e:
                v.handler_errors += 1
                v.log("ERROR", f"{name} handler: {type(e).__name__}: {e}")
                return None
        return run

    for name, fn in (("RXSPANEL", rx_spanel), ("RXTHC", rx_thc), ("RXRHC", rx_rhc),
                     ("RXCAMERA", rx_camera), ("RXEULER", rx_euler), ("RXPGAIN", rx_pgain),
                     ("RXRGAIN", rx_rgain), ("RXIGAIN", rx_igain), ("RXDPGAIN", rx_dpgain),
                     ("COMTEST", comtest), ("COMAOK", comaok), ("SHUTDN", shutdn),
                     ("STOP", stop)):
        ep.on(name, guard(name, fn))
    def tx_loopst():
        r = v.loop_stats()
        return (r.mean_period * 1e6, r.std_period * 1e6, r.p99_late_ms * 10, r.skipped)

    def tx_motors():
        from .backends import port_words

        return port_words(v.motors, v.signs)  # the direction byte written, a level 0's too

    for name, fn in (("TXLOOPST", tx_loopst), ("TXMOTORS", tx_motors)):
        if name in ep.recv_table:  # extensions (extensions.py), when the endpoint knows them
            ep.on_request(name, guard(name, fn))
    for name, fn in (("TXSTATS", tx_stats), ("TXPGAUGE", tx_pgauge), ("TXGYROS", tx_gyros),
                     ("TXCOUNT", tx_count)):
        ep.on_request(name, guard(name, fn))

    # WLEN policy (WPVASTRO.C main loop): the panel always, the hand controllers while polled.
    # A lost request is re-sent after half the link timeout, before the watchdog trips; the
    # loop wakes for that time (Vehicle._wake_at), so a silent serial link is re-polled on
    # time whatever the period.
    opts = {"wlen": vc.wlen, "timeout": vc.link_timeout / 2}
    v.watches = [ep.watch("TXSPANEL", **opts),
                 ep.watch("TXTHC", enabled=lambda: _hc_polling(v), **opts),
                 ep.watch("TXRHC", enabled=lambda: _hc_polling(v), **opts)]

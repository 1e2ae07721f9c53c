"""PIVECS endpoint: one side's handler registry, requests, re-request policy and link statistics.

The 1990 programs call ``pvInitMsg(Handlers, Msgs, HiPri)`` with a 32-entry ``Handlers`` array
(one function per message number, BadMsg where none) and then loop on ``CurrMsg = pvRecv()``,
re-requesting what they have not heard within ``WLEN`` = 5 received messages::

    if ((CurrMsg - LastSPanel) > WLEN) { pvRequest(TXSPANEL); LastSPanel = CurrMsg; }

with ``LastSPanel = MsgNum`` in the RX_SPanel handler (WPVASTRO.C, ASTROMSG.C). An
:class:`Endpoint` is that, for either side: ``on`` fills the handler array, ``poll`` is
``pvRecv`` plus the handlers plus every :meth:`Endpoint.watch` (the WLEN rule, and also a
wall-clock timeout so a silent link is still re-polled, which the message count alone never
would), ``request`` is ``pvRequest`` and ``send`` is ``pvSend`` of a typed value.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable

from .parser import DEFAULT_INTER_BYTE_TIMEOUT, Message, Parser
from .tables import MessageSpec, MessageTable, Side, table_for

WLEN = 5  # PVASTRO.H / PVSECS.H: re-request after more than WLEN messages without an answer
DEFAULT_REQUEST_TIMEOUT = 1.0  # s; wall-clock re-request when the link is silent (ours)

Handler = Callable[[Message], Any]


@dataclass
class LinkStats:
    """Link statistics for the console. Bytes and messages each way; times in clock seconds."""

    messages_rx: int = 0
    messages_tx: int = 0
    bytes_rx: int = 0
    bytes_tx: int = 0
    bad: int = 0  # bad messages received (one unrecognised byte each)
    dropped: int = 0  # partial messages dropped after the inter-byte timeout
    dropped_bytes: int = 0
    unhandled: int = 0  # recognised messages with no handler registered
    requests: int = 0  # headers without data sent (pvRequest), including re-requests
    re_requests: int = 0  # requests sent by a watch (WLEN rule or timeout)
    last_heard: float | None = None  # clock time of the last good message received
    last_sent: float | None = None  # clock time of the last bytes written
    rx_by_name: Counter = field(default_factory=Counter)
    tx_by_name: Counter = field(default_factory=Counter)

    def since_heard(self, now: float) -> float:
        """Seconds since the last good message (``inf`` if none yet)."""
        return math.inf if self.last_heard is None else now - self.last_heard


@dataclass
class Watch:
    """Re-request ``request`` unless ``answer`` arrived within ``wlen`` messages / ``timeout`` s."""

    request: MessageSpec
    answer: MessageSpec
    enabled: Callable[[], bool] | None
    wlen: int
    timeout: float | None
    last_count: float
    last_time: float


class Endpoint:
    """One side of a PIVECS link.

    ``side``: which end this is; it recognises ``recv_table`` (default: that side's 1990 table)
    and sends headers from ``send_table`` (default: the other side's). ``link``: any object with
    ``write``/``read_available``/``wait`` (see links.py). ``clock`` (s): default the link's.
    ``inter_byte_timeout`` (s) goes to the :class:`Parser`. ``wake_slack`` (s, in the
    endpoint's clock): how late this reader's thread may run after its wait ends; the
    silence a wait observes counts only up to its wake-up minus this (see :meth:`wait`).
    0 for a reader with a thread of its own (the vehicle process); the station passes an
    allowance for the UI thread it shares the interpreter with.
    """

    def __init__(
        self,
        side: Side | str,
        link,
        *,
        recv_table: MessageTable | None = None,
        send_table: MessageTable | None = None,
        clock: Callable[[], float] | None = None,
        inter_byte_timeout: float = DEFAULT_INTER_BYTE_TIMEOUT,
        wake_slack: float = 0.0,
    ) -> None:
        try:
            self.side = Side(side)
        except ValueError:
            raise ValueError(f"side must be 'vehicle' or 'station', got {side!r}") from None
        self.recv_table = table_for(self.side) if recv_table is None else recv_table
        self.send_table = table_for(self.side.peer) if send_table is None else send_table
        if self.recv_table.side is not self.side or self.send_table.side is not self.side.peer:
            raise ValueError(f"the {self.side.value} receives its own table and sends the peer's")
        if not wake_slack >= 0:
            raise ValueError(f"wake_slack must be >= 0 s, got {wake_slack!r}")
        self.wake_slack = float(wake_slack)
        self.link = link
        self.clock = clock or getattr(link, "clock", None) or time.monotonic
        self.parser = Parser(self.recv_table, inter_byte_timeout, self.clock)
        self.stats = LinkStats()
        self.message_count = 0  # the 1990 CurrMsg / MsgNum: good messages received so far
        # clock time each request was last sent, by name (a watch's re-request included)
        self.last_requested: dict[str, float] = {}
        self._handlers: list[Handler | None] = [None] * 256
        self._watches: list[Watch] = []
        self._answer_watches: dict[int, list[Watch]] = {}
        self._lookup = self.recv_table.by_header
        self._unread = b""  # bytes :meth:`wait` read while looking at the line, for poll
        self._silent_until: float | None = None  # when a wait on a silent line woke (clock s)
        if "COMTEST" in self.recv_table and "COMAOK" in self.send_table:
            self.on("COMTEST", lambda msg: self.send("COMAOK"))

    # --- registry ---------------------------------------------------------------------
    def _recv_spec(self, name: str) -> MessageSpec:
        if name not in self.recv_table:
            raise ValueError(f"{name!r} is not a message the {self.side.value} recognises ({self.recv_table.title}: {', '.join(self.recv_table.by_name)})")
        return self.recv_table[name]

    def _send_spec(self, name: str) -> MessageSpec:
        if name not in self.send_table:
            raise ValueError(f"{name!r} is not a message the {self.side.peer.value} recognises ({self.send_table.title}: {', '.join(self.send_table.by_name)})")
        return self.send_table[name]

    def on(self, name: str, handler: Handler | None) -> None:
        """Run ``handler(msg)`` for each received ``name`` (replaces any earlier; None removes)."""
        self._handlers[self._recv_spec(name).header] = handler

    def on_request(self, name: str, provider: Callable[[], Any]) -> None:
        """Answer each received request ``name`` with its ``answers`` message carrying ``provider()``.

        A provider returning ``None`` sends nothing for that request.
        """
        spec = self._recv_spec(name)
        if spec.answers is None:
            raise ValueError(f"{name} is not a request (it has no 'answers' entry)")
        answer = self._send_spec(spec.answers)

        def answer_request(msg: Message) -> None:
            value = provider()
            if value is not None:
                self.send(answer.name, value)

        self.on(name, answer_request)

    # --- sending ------------------------------------------------------------------------
    def send_frame(self, frame: bytes) -> None:
        """Write raw bytes (counted as bytes sent; messages counted only via ``send``)."""
        self.link.write(frame)
        self.stats.bytes_tx += len(frame)
        self.stats.last_sent = self.clock()

    def send(self, name: str, value: Any = None) -> None:
        """Send message ``name`` of the peer's table carrying ``value`` (ValueError if it doesn't fit)."""
        spec = self._send_spec(name)
        frame = spec.encode(value)
        self.send_frame(frame)
        self.stats.messages_tx += 1
        self.stats.tx_by_name[name] += 1

    def request(self, name: str) -> None:
        """``pvRequest``: send the header of ``name`` with no data; the peer runs that handler."""
        spec = self._send_spec(name)
        if spec.length:
            raise ValueError(f"{name} carries {spec.length} data bytes; a request is a header without data")
        self.send(name)
        self.stats.requests += 1
        self.last_requested[name] = self.clock()

    def watch(
        self,
        request: str,
        *,
        enabled: Callable[[], bool] | None = None,
        wlen: int = WLEN,
        timeout: float | None = DEFAULT_REQUEST_TIMEOUT,
        initial: bool = True,
    ) -> Watch:
        """Keep polling the peer with ``request`` (a request of the peer's table, e.g. ``TXSPANEL``).

        On each :meth:`poll`, while ``enabled()`` (default always), the request is sent again
        when more than ``wlen`` messages have arrived, or more than ``timeout`` s (None: never)
        have passed, since it was last sent or its answer last arrived. ``initial``: send the
        first request on the next poll instead of waiting.
        """
        spec = self._send_spec(request)
        if spec.answers is None:
            raise ValueError(f"{request} is not a request (it has no 'answers' entry)")
        if not isinstance(wlen, int) or wlen < 0:
            raise ValueError(f"wlen must be an int >= 0 messages, got {wlen!r}")
        if timeout is not None and not timeout > 0:
            raise ValueError(f"timeout must be > 0 s or None, got {timeout!r}")
        answer = self._recv_spec(spec.answers)
        start = -math.inf if initial else self.message_count
        w = Watch(spec, answer, enabled, wlen, timeout, start, self.clock())
        self._watches.append(w)
        self._answer_watches.setdefault(answer.header, []).append(w)
        return w

    def unwatch(self, watch: Watch) -> None:
        self._watches.remove(watch)
        self._answer_watches[watch.answer.header].remove(watch)

    # --- receiving ----------------------------------------------------------------------
    def wait(self, timeout: float) -> None:
        """Block up to ``timeout`` s until bytes may be readable (the link's ``wait``).

        While a partial message is pending the wait also observes the line for the parser: it
        looks first (bytes already there are kept for :meth:`poll` and it does not wait), and
        when it waited on a silent line it notes when it woke, less ``wake_slack``: the moment
        until which the next :meth:`poll` knows the line was silent. The wait ends when bytes
        arrive, but the thread may run only later (scheduler, another thread holding the
        GIL); without the slack, bytes that arrived in time would be judged a stall.
        """
        if not timeout > 0 or self._unread:
            return
        if self.parser.pending:
            self._unread = self.link.read_available()
            if self._unread:
                return  # arrived at some unknown time, maybe in time: no silence observed
        self.link.wait(timeout)
        if self.parser.pending:
            self._silent_until = self.clock() - self.wake_slack

    def poll(self, timeout: float = 0.0) -> list[Message]:
        """Read what the link has (waiting up to ``timeout`` s for it), run handlers, service watches.

        Returns the messages received, in order.
        """
        self.wait(timeout)
        data = self.link.read_available()
        if self._unread:  # what wait found on the line comes first
            data, self._unread = self._unread + data, b""
        now = self.clock()
        # A partial message is dropped only when the line is known to have been silent for
        # longer than the inter-byte timeout. Read time is not arrival time (a UI thread or a
        # loaded box can read late), so new bytes are no proof of a stall; what is proof is a
        # read that finds nothing (silent until now), or a wait that began on a silent line
        # and woke up after the deadline (silent until it woke: a reader blocked in the wait,
        # such as the vehicle loop, wakes when bytes arrive, so its wake-up less wake_slack is
        # taken as their arrival and they start afresh; without this, noise followed by a
        # message more than the timeout later was read as one message). A reader that comes
        # late to bytes already waiting never counts as having waited (see wait).
        silent_until = now if not data else self._silent_until
        self._silent_until = None
        if silent_until is not None:
            self.parser.expire(silent_until)
        frames = self.parser.feed_frames(data, now, arrival_time=False) if data else []
        msgs: list[Message] = []
        st = self.stats
        for frame in frames:
            spec = self._lookup[frame[0]]
            self.message_count += 1
            msg = Message(spec, frame, now)
            msgs.append(msg)
            st.rx_by_name[spec.name] += 1
            st.last_heard = now
            for w in self._answer_watches.get(frame[0], ()):
                w.last_count = self.message_count
                w.last_time = now
            handler = self._handlers[frame[0]]
            if handler is None:
                st.unhandled += 1
            else:
                handler(msg)
        ps = self.parser.stats
        st.messages_rx = ps.messages
        st.bytes_rx = ps.bytes_in
        st.bad = ps.bad
        st.dropped = ps.dropped
        st.dropped_bytes = ps.dropped_bytes
        self._service(now)
        return msgs

    def _service(self, now: float) -> None:
        for w in self._watches:
            if w.enabled is not None and not w.enabled():
                continue
            if self.message_count - w.last_count > w.wlen or (w.timeout is not None and now - w.last_time > w.timeout):
                self.request(w.request.name)
                self.stats.re_requests += 1
                w.last_count = self.message_count
                w.last_time = now

    def poll_until(self, condition: Callable[[], bool], timeout: float, step: float = 0.01) -> bool:
        """Poll until ``condition()`` is true or ``timeout`` s (of this endpoint's clock) pass."""
        end = self.clock() + timeout
        while True:
            if condition():
                return True
            now = self.clock()
            if now >= end:
                return False
            self.poll(min(step, end - now))

    def close(self) -> None:
        self.link.close()

"""PIVECS stream parser: bytes in, messages out, for one side's table (SPEC §4).

The wire has no framing beyond the header byte, so the parser resynchronises the way the 1990
library's BadMsg placeholder implies: a byte that is not a header this side recognises (with
that data length) is one bad message, skipped, and parsing resumes at the next byte. A
recognised header whose data bytes stop arriving for longer than ``inter_byte_timeout`` is
dropped (header and the data that did arrive) and counted; the next byte starts afresh.

Speed: one compiled regular expression per table tokenises a whole chunk in C (a token is a
complete message, a single unrecognised byte, or a partial message at the end of the chunk);
lookup and filtering run through ``map``/``compress``, so Python code runs per chunk,
not per byte or per message (``feed_frames``). ``feed`` never raises on any input.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from itertools import compress
from operator import itemgetter
from typing import Callable

from .tables import MessageSpec, MessageTable

_FIRST = itemgetter(0)

DEFAULT_INTER_BYTE_TIMEOUT = 0.1  # s; ≈ 87 byte times at 9600 8O1 (the 1990 value is not in the thesis)


class Message:
    """One received (or encoded) message: its table entry and its wire frame.

    ``time`` is the clock reading (s) when the chunk holding its last byte was fed.
    """

    __slots__ = ("spec", "frame", "time")

    def __init__(self, spec: MessageSpec, frame: bytes, time: float = 0.0) -> None:
        self.spec = spec
        self.frame = frame
        self.time = time

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def number(self) -> int:
        return self.spec.number

    @property
    def header(self) -> int:
        return self.frame[0]

    @property
    def data(self) -> bytes:
        """The data bytes (without the header)."""
        return self.frame[1:]

    @property
    def value(self):
        """The decoded payload (see the entry's codec); ``None`` for no-data messages."""
        return self.spec.codec.decode(self.frame[1:])

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Message) and self.spec is other.spec and self.frame == other.frame

    def __hash__(self) -> int:
        return hash(self.frame)

    def __repr__(self) -> str:
        return f"Message({self.name}, {self.frame.hex(' ')})"


@dataclass
class ParserStats:
    """Byte accounting: ``bytes_in == message_bytes + bad + dropped_bytes + pending`` always.

    ``bad`` counts bad messages, each exactly one skipped byte; ``dropped`` counts stalled
    partial messages, ``dropped_bytes`` their bytes; ``pending`` is a partial message still
    waiting for data.
    """

    bytes_in: int = 0
    messages: int = 0
    message_bytes: int = 0
    bad: int = 0
    dropped: int = 0
    dropped_bytes: int = 0
    pending: int = 0

    def accounted(self) -> bool:
        """True when every byte fed is in exactly one of the categories."""
        return self.bytes_in == self.message_bytes + self.bad + self.dropped_bytes + self.pending


def _class(headers: list[int]) -> bytes:
    return b"[" + b"".join(re.escape(bytes((h,))) for h in sorted(headers)) + b"]"


def token_pattern(table: MessageTable) -> re.Pattern[bytes]:
    """Regex whose ``findall`` splits a buffer into complete messages, partial tail, or single bytes."""
    by_length: dict[int, list[int]] = {}
    for spec in table:
        by_length.setdefault(spec.length, []).append(spec.header)
    complete = [_class(hs) + (b".{%d}" % n if n else b"") for n, hs in sorted(by_length.items(), reverse=True)]
    partial = [_class(hs) + b".{0,%d}\\Z" % (n - 1) for n, hs in sorted(by_length.items(), reverse=True) if n]
    return re.compile(b"|".join([*complete, *partial, b"."]), re.DOTALL)


class Parser:
    """Stream parser for the side whose table is ``table`` (what that side recognises).

    ``inter_byte_timeout`` (s): longest silence inside a message before it is dropped.
    ``clock``: seconds, monotonic; used when ``feed``/``expire`` are not given ``now``.
    """

    def __init__(
        self,
        table: MessageTable,
        inter_byte_timeout: float = DEFAULT_INTER_BYTE_TIMEOUT,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if not inter_byte_timeout > 0:
            raise ValueError(f"inter_byte_timeout must be > 0 s, got {inter_byte_timeout!r}")
        self.table = table
        self.inter_byte_timeout = float(inter_byte_timeout)
        self.clock = clock
        self.stats = ParserStats()
        self._findall = token_pattern(table).findall
        self._lookup = table.by_header
        # frame size per header byte, 0 for an unrecognised header (the 1990 BADMSG placeholder)
        self._sizes = [spec.size if spec else 0 for spec in table.by_header]
        self._pending = b""
        self._last_byte = 0.0

    def expire(self, now: float | None = None) -> bool:
        """Drop a partial message whose data stalled past the timeout; True if one was dropped."""
        if self._pending:
            if now is None:
                now = self.clock()
            if now - self._last_byte > self.inter_byte_timeout:
                st = self.stats
                st.dropped += 1
                st.dropped_bytes += len(self._pending)
                st.pending = 0
                self._pending = b""
                return True
        return False

    def feed_frames(
        self, chunk: bytes, now: float | None = None, *, arrival_time: bool = True
    ) -> list[bytes]:
        """Parse ``chunk`` (any split of the stream); return the wire frame of each completed message.

        ``arrival_time``: whether ``now`` is when the chunk's bytes arrived. A reader that only
        knows when it read (a serial port's buffer) passes False: a late read is then no proof
        of a stall, so a partial message is dropped only by :meth:`expire`, called when the
        reader knows the line was silent (see :meth:`Endpoint.poll`).

        A frame is header + data; its entry is ``table.by_header[frame[0]]``. This is the fast
        path: tokenising, lookup and filtering all run in C (``findall``, ``map``, ``compress``)
        and only ``bytes`` objects are made, which the cyclic garbage collector never scans.
        """
        if now is None:
            now = self.clock()
        if self._pending and arrival_time:
            self.expire(now)
        if not isinstance(chunk, (bytes, bytearray, memoryview)) or not chunk:
            return []  # nothing (bytes-like) arrived
        if type(chunk) is not bytes:
            chunk = bytes(chunk)
        st = self.stats
        st.bytes_in += len(chunk)
        buf = self._pending + chunk if self._pending else chunk
        self._last_byte = now
        tokens = self._findall(buf)
        sizes = self._sizes
        last = tokens[-1]
        pending = b""
        if sizes[last[0]] and len(last) != sizes[last[0]]:
            pending = tokens.pop()  # only the last token can be partial (the end-anchored branches)
        self._pending = pending
        st.pending = len(pending)
        kinds = list(map(sizes.__getitem__, map(_FIRST, tokens)))
        bad = kinds.count(0)
        if bad:
            tokens = list(compress(tokens, kinds))
            st.bad += bad
        st.messages += len(tokens)
        st.message_bytes += len(buf) - len(pending) - bad
        return tokens

    def feed(self, chunk: bytes, now: float | None = None) -> list[Message]:
        """Parse ``chunk``; return the completed messages as :class:`Message` objects."""
        if now is None:
            now = self.clock()
        lookup = self._lookup
        return [Message(lookup[frame[0]], frame, now) for frame in self.feed_frames(chunk, now)]

    @property
    def pending(self) -> bytes:
        """Bytes of a partial message waiting for the rest of its data."""
        return self._pending

    def flush(self) -> None:
        """Drop a partial message now, counted as dropped (e.g. after reopening the port)."""
        if self._pending:
            self._last_byte = float("-inf")
            self.expire(0.0)

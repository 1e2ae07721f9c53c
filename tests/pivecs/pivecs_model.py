"""Byte-at-a-time reference model of the PIVECS parser rules (SPEC §4), for the tests.

Written independently of astro.pivecs.parser (which tokenises with a regex) so that the two
can be compared on any input.
"""

TIMEOUT = 0.1  # s, inter-byte timeout used by the parser tests


class ModelParser:
    """The SPEC §4 rules, one byte at a time.

    ``state()`` is ``(frames, bad, dropped, dropped_bytes, pending)``; ``starts[i]`` is the
    stream offset of ``frames[i]``'s header.
    """

    def __init__(self, table, timeout=TIMEOUT):
        self.size = {s.header: s.size for s in table}
        self.timeout = timeout
        self.buf = bytearray()
        self.last = None
        self.pos = self.start = 0
        self.frames, self.starts = [], []
        self.bad = self.dropped = self.dropped_bytes = 0

    def feed(self, chunk, now):
        if self.buf and now - self.last > self.timeout:
            self.dropped += 1
            self.dropped_bytes += len(self.buf)
            self.buf.clear()
        if chunk:
            self.last = now
        for byte in chunk:
            pos = self.pos
            self.pos += 1
            if self.buf:
                self.buf.append(byte)
            elif byte in self.size:
                self.buf = bytearray([byte])
                self.start = pos
            else:
                self.bad += 1
                continue
            if len(self.buf) == self.size[self.buf[0]]:
                self.frames.append(bytes(self.buf))
                self.starts.append(self.start)
                self.buf = bytearray()

    def state(self):
        return self.frames, self.bad, self.dropped, self.dropped_bytes, len(self.buf)

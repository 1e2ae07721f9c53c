"""A scripted 1990-style station (WPVSECS.C / SECSMSGS.C behaviour) speaking raw PIVECS bytes.

No astro.pivecs code on purpose: the bytes are the ones SPEC §4 and the listings define, so the
flight software is tested against the wire format itself.
"""

import math
import time

# What the vehicle sends (the station's table, PVSECS.MSG): header -> data length.
LENGTHS = {0x00: 0, 0x08: 0, 0x10: 0, 0x18: 0, 0x50: 0, 0x58: 0, 0x60: 0, 0x68: 0, 0x70: 0,
           0x78: 0, 0x80: 0, 0x88: 0, 0xB1: 1, 0xBF: 7, 0xC6: 6, 0xCA: 2,
           0x4D: 5}  # 0x4D: RXMOTORS, the vehicle's extension (asked for only by this script)


def decode_gauges(d):
    return (((d[0] & 0xF0) << 4) | d[1], ((d[2] & 0xF0) << 4) | d[3],
            ((d[5] & 0xF0) << 4) | d[4], ((d[5] & 0x0F) << 8) | d[6])


def decode_gyros(d):
    return tuple(((d[i] & 0xF0) << 4) | d[i + 1] for i in (0, 2, 4))


def motors_of(w):
    """8 signed levels (LSX USX LPX UPX LY UY SZ PZ) from the five EngageMotors words."""
    mags = (w[2] & 15, w[2] >> 4, w[1] & 15, w[1] >> 4, w[0] & 15, w[0] >> 4, w[3] & 15, w[3] >> 4)
    return tuple(-m if w[4] >> i & 1 else m for i, m in enumerate(mags))


def roll_of(g):
    """Eq. (5) on gauge counts: roll = atan2(g1 - g2, g4 - g3), degrees."""
    return math.degrees(math.atan2(g[0] - g[1], g[3] - g[2]))


class Secs1990:
    """Answers TXSPANEL/TXTHC/TXRHC, polls TXSTATS, runs the dump like RX_Count/RX_PGauge."""

    def __init__(self, port):
        self.port = port  # a pyserial port, timeout 0
        self.panel = 0x00
        self.thc = self.rhc = (0x80, 0x80, 0x80)
        self.buf = bytearray()
        self.stats = 0
        self.status_history = []
        self.count = None
        self.gauges = []
        self.gyros = []
        self.live_gauges = None
        self.silent = False
        self.panel_answers = True  # False: ignore TXSPANEL (a station that lost its panel)
        self.received = 0
        self.last_rx_wall = None
        self.dump_done = False
        self._last_stats_req = 0
        self.motor_words = None

    def send(self, data):
        if not self.silent:
            self.port.write(bytes(data))

    def euler(self, roll, pitch):
        self.send((0xC4, abs(roll), abs(pitch), int(roll < 0), int(pitch < 0)))

    def set_panel(self, panel):
        self.panel = panel
        self.send((0xB1, panel))  # TX_SPanel on a switch change

    def poll(self, duration):
        """Read and answer for ``duration`` wall seconds."""
        end = time.monotonic() + duration
        while True:
            self._read()
            if time.monotonic() >= end:
                return
            time.sleep(0.002)

    def _read(self):
        chunk = self.port.read(4096)
        if chunk:
            self.buf += chunk
            self.last_rx_wall = time.monotonic()
        while self.buf:
            h = self.buf[0]
            if h not in LENGTHS:
                del self.buf[0]
                continue
            n = LENGTHS[h]
            if len(self.buf) < 1 + n:
                return
            data = bytes(self.buf[1:1 + n])
            del self.buf[:1 + n]
            self.received += 1
            self._handle(h, data)
        if not (self.stats & 1) and self.received - self._last_stats_req > 5:
            self._last_stats_req = self.received  # WLEN poll of TXSTATS
            self.send(b"\x68")

    def _handle(self, h, data):
        if self.silent and h != 0x4D:
            return
        if h == 0x60:
            if self.panel_answers:
                self.send((0xB1, self.panel))
        elif h == 0x50:
            self.send((0xA3, *self.thc))
        elif h == 0x58:
            self.send((0xAB, *self.rhc))
        elif h == 0xB1:
            changed = self.stats ^ data[0]
            self.stats = data[0]
            self.status_history.append(data[0])
            if changed & 1 and not data[0] & 1 and self.count is not None:
                self.dump_done = True
        elif h == 0xCA:  # RX_Count: ask for the first sample
            self.count = (data[0] << 8) | data[1]
            self.send(b"\x70\x78")
        elif h == 0xBF:
            g = decode_gauges(data)
            if self.stats & 1 and self.count is not None and not self.dump_done:
                self.gauges.append(g)
                self.send(b"\x70")
            else:
                self.live_gauges = g
        elif h == 0x4D:
            self.motor_words = data
        elif h == 0xC6:
            if self.stats & 1 and self.count is not None and not self.dump_done:
                self.gyros.append(decode_gyros(data))
                self.send(b"\x78")

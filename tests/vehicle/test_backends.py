"""Backends: the simulator pacing, and the hardware seam exercised with a fake board."""

import pytest

from astro.vehicle.backends import (BoardBackend, NullBackend, PortIOBoard, SensorFrame,
                                    SimBackend, check_motors, port_words)

from .fakeplant import FakePlant


def test_sim_backend_steps_the_plant_to_each_read_time_holding_the_command():
    plant = FakePlant()
    b = SimBackend(plant, max_dt=0.05)
    b.set_power(True)
    b.write((1, 2, 3, 4, 5, 6, 7, 8))
    f = b.read(0.4)
    assert isinstance(f, SensorFrame) and len(f.gauges) == 4 and len(f.gyros) == 3
    # 0.4 s in 8 sub-steps of 0.05 s, each with the written command
    assert len(plant.steps) == 8
    assert all(m == (1, 2, 3, 4, 5, 6, 7, 8) for m, _ in plant.steps)
    assert sum(dt for _, dt in plant.steps) == pytest.approx(0.4)
    # reading again at the same time does not advance the world
    assert b.read(0.4) == f and len(plant.steps) == 8


def test_sim_backend_pushes_nothing_while_main_power_is_off():
    plant = FakePlant()
    b = SimBackend(plant)
    b.write((15,) * 8)
    b.read(0.1)
    assert all(m == (0,) * 8 for m, _ in plant.steps)


def test_sim_backend_passes_leak_bits():
    b = SimBackend(FakePlant(leaks=0x08))
    assert b.read(0.1).leaks == 0x08


@pytest.mark.parametrize("bad, msg", [((0,) * 7, "8 values"), ((0,) * 7 + (16,), r"motors\[7\] = 16"),
                                      ((0,) * 7 + (1.5,), r"motors\[7\]")])
def test_thruster_commands_are_validated(bad, msg):
    with pytest.raises(ValueError, match=msg):
        check_motors(bad)


def test_port_words_are_engage_motors_with_direction_bits():
    # LSX=1 USX=-2 LPX=3 UPX=4 LY=-5 UY=6 SZ=7 PZ=-15
    w = port_words((1, -2, 3, 4, -5, 6, 7, -15))
    assert w == (0x65, 0x43, 0x21, 0xF7, 0b10010010)


class FakePorts:
    """The 1990 I/O board as registers: three 8255s and an AD363 converter on port 3."""

    def __init__(self, counts, leaks=0):
        self.counts = counts  # 7 channels, 12-bit
        self.leaks = leaks
        self.writes = []
        self.pc = 0
        self.converting = None
        self.busy_polls = 0
        self.power = False

    def outp(self, addr, value):
        self.writes.append((addr, value))
        if addr == 0x30A:  # PORT3C: channel select (+ power bit 7)
            self.pc = value
        elif addr == 0x30B and value == 0x09:  # PC4 high: start conversion
            self.converting = self.pc & 0x07
            self.busy_polls = 2
        elif addr == 0x30B and value in (0x0E, 0x0F):  # PC7 set/reset: main power relay
            self.power = bool(value & 1)

    def inp(self, addr):
        if addr == 0x309:  # PORT3B: busy bit 0, leaks 1-3; after conversion high 8 bits
            if self.busy_polls:
                self.busy_polls -= 1
                return 0x01
            v = self.counts[self.converting]
            return (v >> 4) & 0xFE if self._reading_hi() else self.leaks
        if addr == 0x308:  # PORT3A: low nibble
            return self.counts[self.converting] & 0x0F
        raise AssertionError(hex(addr))

    def _reading_hi(self):
        return self.converting is not None


def test_port_io_board_reads_the_seven_channels_through_the_ad363_handshake():
    # counts with bit 4 clear so the listing's hi<<4 + lo reassembles them exactly
    counts = [0x800, 0x80F, 0xA0A, 0xFE5, 0x120, 0x7EF, 0x0C3]
    ports = FakePorts(counts)
    board = PortIOBoard(ports.outp, ports.inp)
    assert (0x303, 0x80) in ports.writes and (0x30B, 0x92) in ports.writes  # AstroInit
    b = BoardBackend(board)
    f = b.read(0.0)
    assert f.gauges == tuple(c & 0xFEF for c in counts[:4])
    assert f.gyros == tuple(c & 0xFEF for c in counts[4:])


def test_port_io_board_drives_power_ports_and_iris():
    ports = FakePorts([2048] * 7)
    b = BoardBackend(PortIOBoard(ports.outp, ports.inp))
    b.set_power(True)
    assert ports.power
    b.read(0.0)
    assert all(v & 0x80 for a, v in ports.writes if a == 0x30A)  # selecting keeps power on
    ports.writes.clear()
    b.write((1, -2, 3, 4, -5, 6, 7, -15))
    assert ports.writes == [(0x300, 0x65), (0x301, 0x43), (0x302, 0x21), (0x304, 0xF7),
                            (0x306, 0b10010010)]
    b.set_iris(0x1C)
    assert ports.writes[-1] == (0x305, 0x0C)
    b.close()
    assert not ports.power and ports.writes[-6:-1][-1] == (0x306, 0)


class FlakyBoard:
    def __init__(self):
        self.n = 0

    def read_adc(self, ch):
        self.n += 1
        if self.n == 9:
            raise TimeoutError("busy")
        return 1000 + ch

    def read_leaks(self):
        return 0xFF

    def write_ports(self, words):
        self.words = words

    def set_power(self, on):
        pass

    def set_iris(self, n):
        pass


def test_a_failing_channel_repeats_its_last_count_and_is_counted():
    b = BoardBackend(FlakyBoard())
    assert b.read(0.0).gauges == (1000, 1001, 1002, 1003)
    f = b.read(0.4)  # the 9th conversion (channel 1) fails
    assert f.gauges == (1000, 1001, 1002, 1003) and b.read_errors == 1
    assert f.leaks == 0x0E  # only the leak bits


def test_a_stuck_converter_is_a_timeout_not_a_hang():
    class Busy(FakePorts):
        def inp(self, addr):
            return 0x01

    board = PortIOBoard(Busy([0] * 7).outp, Busy([0] * 7).inp, busy_limit=5)
    with pytest.raises(TimeoutError, match="channel 0"):
        board.read_adc(0)


def test_null_backend_is_a_level_vehicle_at_rest():
    b = NullBackend()
    assert b.read(1.0).gauges == (2048,) * 4
    b.write((0,) * 8)
    assert b.motors == (0,) * 8


class _PortBoard:
    def __init__(self, adc):
        self.adc, self.writes = list(adc), []

    def read_adc(self, ch):
        return self.adc[ch]

    def read_leaks(self):
        return 0

    def write_ports(self, words):
        self.writes.append(tuple(words))

    def set_power(self, on):
        pass

    def set_iris(self, n):
        pass


def test_a_reversal_zero_step_carries_the_new_direction_bits_to_the_board():
    # GIVEN a board-driven vehicle with power and D feedback, the roll gyro reading a roll
    # rate one way (the D term drives the roll thrusters one way)
    from .harness import Harness
    h = Harness()
    board = _PortBoard([2048] * 4 + [2548, 2048, 2048])
    h.v.backend = BoardBackend(board)
    h.send(b"\xB1\xA0")
    h.cycle()
    # WHEN the rate reverses, so the roll thrusters reverse
    board.adc[4] = 1548
    h.cycle()
    out = h.v.out
    assert out.reversal and any(m < 0 for m in out.motors) and any(m > 0 for m in out.motors)
    # THEN FireMotors' zero step goes out with the NEW signs (EngageMotors(TmpMotors, signs)),
    # exactly the core's zero-step words, and then the command's own words
    assert board.writes[-2:] == [out.zero_step_ports, out.port_words]
    assert board.writes[-2][4] == out.signs and out.signs != 0


def test_port_words_take_the_direction_byte_given_and_refuse_a_bad_one():
    assert port_words((0,) * 8, 0x90) == (0, 0, 0, 0, 0x90)
    assert port_words((1, -2, 3, 4, -5, 6, 7, -15), None)[4] == 0x92
    for bad in (256, -1, True, 1.0):
        with pytest.raises(ValueError, match="signs"):
            port_words((0,) * 8, bad)


class _CountsBoard(_PortBoard):
    """A board whose channels can fail (``fail``: channels raising TimeoutError) and whose leak
    port can fail (``leak_fail``)."""

    def __init__(self, adc, leaks=0):
        super().__init__(adc)
        self.leaks, self.fail, self.leak_fail = leaks, set(), False

    def read_adc(self, ch):
        if ch in self.fail:
            raise TimeoutError(f"A/D channel {ch} busy")
        return self.adc[ch]

    def read_leaks(self):
        if self.leak_fail:
            raise OSError("port 3B")
        return self.leaks


@pytest.mark.parametrize("raw, clamped", [(5000, 4095), (4096, 4095), (-1, 0)])
def test_a_count_outside_12_bits_is_clamped_logged_and_counted_not_masked(raw, clamped):
    # GIVEN a board whose gauge 1 reads outside 0..4095 (masking made 5000 read as 904)
    from .harness import board_vehicle
    v, _, cycle, _ = board_vehicle(_CountsBoard([raw] + [2048] * 6))
    # WHEN the vehicle runs a cycle
    cycle()
    # THEN the controller got the clamped count, and it is a logged, counted range fault
    assert v.frame.gauges[0] == raw  # the backend passes the count on as the board gave it
    assert v.sensors.check(1.0, (raw,) + (2048,) * 6)[0] == clamped
    assert v.snapshot()["sensor_faults"] >= 1
    assert any(f"SENSOR gauge1 count {raw} outside 0..4095, clamped" in ln for ln in v.log.lines())


def test_a_channel_that_always_fails_is_a_sensor_fault_and_its_errors_are_in_the_snapshot():
    # GIVEN a board whose converter channel 0 times out on every read (it never read)
    from .harness import board_vehicle
    board = _CountsBoard([2100] * 4 + [2048] * 3)
    board.fail = {0}
    v, _, cycle, _ = board_vehicle(board)
    # WHEN the vehicle runs 30 cycles
    for _ in range(30):
        cycle()
    s = v.snapshot()
    # THEN the failing channel is a sensor fault, logged, and the read errors are visible
    assert s["sensor_faults"] >= 1 and s["read_errors"] == v.backend.read_errors >= 30
    lines = [ln for ln in v.log.lines() if " SENSOR gauge1 " in ln]
    assert lines and "read failed" in lines[0] and "no good count yet" in lines[0]


def test_a_run_of_failed_reads_after_good_ones_is_a_sensor_fault_once_per_run():
    # GIVEN a board whose gyro_yaw channel reads, then fails stuck_cycles times in a row
    from .harness import board_vehicle
    board = _CountsBoard([2048] * 7)
    v, _, cycle, _ = board_vehicle(board)
    cycle()
    board.fail = {6}
    n = v.config.vehicle.stuck_cycles
    for _ in range(n - 1):
        cycle()
    # THEN fewer failures than that are only counted by the backend
    assert v.snapshot()["sensor_faults"] == 0 and v.snapshot()["read_errors"] == n - 1
    # WHEN one more fails THEN it is one fault, logged with the count held
    cycle()
    cycle()
    assert v.sensors.counts.read_failed[6] == 1
    assert any("SENSOR gyro_yaw read failed" in ln and "holding the last good count 2048" in ln
               for ln in v.log.lines())


def test_a_failed_leak_read_keeps_the_last_good_leak_bits_and_is_logged():
    # GIVEN a control-box leak reported, WHEN one read of the leak port fails
    from .harness import board_vehicle
    board = _CountsBoard([2048] * 7, leaks=0x04)
    v, _, cycle, wire = board_vehicle(board)
    cycle()
    assert wire() == b"\xB1\x04"
    board.leak_fail = True
    cycle()
    board.leak_fail = False
    cycle()
    # THEN no false all-clear goes out or into the log, and the error is logged and counted
    assert wire() == b"" and v.status_byte() & 0x0E == 0x04
    assert [ln for ln in v.log.lines() if " LEAK " in ln][-1].endswith("new: control box")
    assert len([ln for ln in v.log.lines() if " LEAK " in ln]) == 1
    assert any("SENSOR leak_port read failed" in ln for ln in v.log.lines())
    assert v.snapshot()["sensor_faults"] == 1 and v.snapshot()["read_errors"] == 1


def test_a_backend_without_direction_lines_gets_plain_writes():
    # GIVEN a backend that only implements write WHEN written with signs THEN write(motors)
    b = NullBackend()
    b.write_with_signs((0, -3, 0, 0, 0, 0, 0, 0), 0x02)
    assert b.motors == (0, -3, 0, 0, 0, 0, 0, 0)

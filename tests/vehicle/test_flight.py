"""The flight software on a board (BoardBackend over a recording fake board): what reaches the
port words when thrust stops and comes back, and how a failing board is reported."""

import pytest

from astro.vehicle.extensions import motors_from_words

from .harness import board_vehicle


class RecordingBoard:
    """Records every port write; ``write_fail`` makes write_ports raise OSError."""

    def __init__(self, adc=(2048,) * 7):
        self.adc = list(adc)
        self.writes = []
        self.power = []
        self.write_fail = False

    def read_adc(self, ch):
        return self.adc[ch]

    def read_leaks(self):
        return 0

    def write_ports(self, words):
        if self.write_fail:
            raise OSError("port write failed")
        self.writes.append(tuple(words))

    def set_power(self, on):
        self.power.append(on)

    def set_iris(self, n):
        pass


def direction_switched_under_thrust(writes):
    """The writes (index, motor) in which a motor's direction bit changed while that write
    gave it a non-zero magnitude (FireMotors switches a direction only at magnitude 0)."""
    bad = []
    for k in range(1, len(writes)):
        before, now = writes[k - 1][4], writes[k][4]
        levels = motors_from_words(writes[k])
        for i in range(8):
            if (before ^ now) >> i & 1 and levels[i] != 0:
                bad.append((k, i))
    return bad


def _full_reverse_x(send, cycle):
    # power on, THC full -x: four thrusters reversed at full magnitude
    send(b"\xB1\x80")
    send(b"\xA3\x00\x80\x80")
    cycle()


def test_power_off_and_on_keeps_the_direction_lines_so_they_never_switch_under_thrust():
    # GIVEN thrusters firing reversed at full magnitude
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board)
    _full_reverse_x(send, cycle)
    assert board.writes[-1] == (0, 0xFF, 0xFF, 0, 0x0F)
    # WHEN main power goes off for a cycle and comes back
    send(b"\xB1\x00")
    cycle()
    send(b"\xB1\x80")
    cycle()
    # THEN the zeros written while off kept the direction bits the core believes in, so no
    # write changes a direction bit of a thruster it drives
    assert board.writes[-1] == (0, 0xFF, 0xFF, 0, 0x0F)
    assert all(w[4] == 0x0F for w in board.writes)
    assert direction_switched_under_thrust(board.writes) == []


def test_a_link_failsafe_and_the_panel_that_clears_it_never_switch_a_direction_under_thrust():
    # GIVEN thrusters firing reversed, then the station silent past the link timeout
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board, link_timeout=1.0)
    _full_reverse_x(send, cycle)
    cycle()
    cycle()
    cycle()
    assert v.watchdog.tripped and v.motors == (0,) * 8
    # WHEN a fresh panel clears it, the hand controller still at -x
    send(b"\xB1\x80")
    cycle()
    # THEN thrust comes back at the directions the board already has
    assert not v.watchdog.tripped and board.writes[-1] == (0, 0xFF, 0xFF, 0, 0x0F)
    assert direction_switched_under_thrust(board.writes) == []
    # AND WHEN it then pushes +x THEN the reversal goes through a zero step
    send(b"\xA3\xFF\x80\x80")
    cycle()
    assert v.motors != (0,) * 8 and board.writes[-1][4] != 0x0F
    assert direction_switched_under_thrust(board.writes) == []


def test_a_dump_and_thrust_after_it_never_switch_a_direction_under_thrust():
    # GIVEN data taken with the thrusters reversed, then TKDATA off (dump: power off)
    board = RecordingBoard()
    v, send, cycle, wire = board_vehicle(board)
    send(b"\xB1\x81")
    send(b"\xA3\x00\x80\x80")
    cycle()
    cycle()
    send(b"\xB1\x80")
    assert v.data.dumping
    cycle()
    while v.data.dumping:  # the station reads every sample
        send(b"\x70\x78")
        cycle()
    # WHEN the panel, power still on, comes back after the dump
    send(b"\xB1\x80")
    send(b"\xA3\x00\x80\x80")
    cycle()
    # THEN thrust is back at the same directions, and none switched under thrust
    assert board.writes[-1] == (0, 0xFF, 0xFF, 0, 0x0F)
    assert direction_switched_under_thrust(board.writes) == []


def test_a_failing_thruster_write_is_logged_as_such_rate_limited_with_a_count():
    # GIVEN thrusters firing, WHEN the board's port writes start failing
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board)
    _full_reverse_x(send, cycle)
    board.write_fail = True
    for _ in range(10):
        cycle()
    s = v.snapshot()
    # THEN the log says the write failed and the thrusters' state is unknown, once for the
    # run (not every cycle), and the snapshot does not claim zeros reached the board
    errors = [ln for ln in v.log.lines() if " ERROR " in ln]
    assert len(errors) == 1
    assert "thruster write failed: OSError: port write failed" in errors[0]
    assert "state unknown" in errors[0] and "thrusters zero" not in errors[0]
    assert s["motors_known"] is False and s["write_errors"] == 10
    assert s["motors"] == (-15, -15, -15, -15, 0, 0, 0, 0)  # the last command that got there
    # WHEN writes work again THEN that is logged once with the count, and the state is known
    board.write_fail = False
    cycle()
    assert v.log.lines()[-1].endswith("thruster write ok again after 10 failed")
    assert v.snapshot()["motors_known"] is True


def test_failed_writes_are_logged_again_after_ten_seconds_with_the_count():
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board)
    _full_reverse_x(send, cycle)
    board.write_fail = True
    for _ in range(30):  # 12 s of cycles
        cycle()
    errors = [ln for ln in v.log.lines() if "thruster write failed" in ln]
    # (the second about 10 s after the first: 26 or 27 failures in, as float sums fall)
    assert len(errors) == 2
    assert "(26 failed in a row" in errors[1] or "(27 failed in a row" in errors[1]


def test_shutdn_while_taking_data_logs_the_panel_it_really_becomes():
    # GIVEN power on and data being taken
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board)
    send(b"\xB1\x81")
    cycle()
    # WHEN SHUTDN arrives
    send(b"\x10")
    # THEN the SWITCH line names the panel as snapshot() shows it: all off, power off
    s = v.snapshot()
    assert s["panel"] == 0 and s["power"] is False and s["dumping"]
    switch = [ln for ln in v.log.lines() if " SWITCH " in ln][-1]
    assert switch.split(" ", 3)[3] == "0x00 all off (was 0x81; SHUTDN ends the run)"


@pytest.mark.parametrize("panel", [b"\xB1\x80", b"\xB1\xC0"])
def test_shutdn_without_data_taking_logs_the_panel_change_too(panel):
    board = RecordingBoard()
    v, send, cycle, _ = board_vehicle(board)
    send(panel)
    send(b"\x10")
    switch = [ln for ln in v.log.lines() if " SWITCH " in ln][-1]
    assert switch.endswith(f"0x00 all off (was 0x{panel[1]:02X}; SHUTDN)")
    assert v.snapshot()["panel"] == 0 and not v.snapshot()["power"]

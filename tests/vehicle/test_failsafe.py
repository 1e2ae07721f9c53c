"""Failsafes: link watchdog, leak edges, implausible sensor readings."""

import pytest

from astro.vehicle.failsafe import LEAKS_FAILED, LeakMonitor, LinkWatchdog, SensorMonitor


def test_watchdog_trips_after_the_timeout_and_only_a_panel_clears_it():
    w = LinkWatchdog(1.0)
    w.heard(10.0)
    assert w.check(10.99) is None and not w.tripped
    assert w.deadline() == pytest.approx(11.0)
    # WHEN the station stays silent for 1 s  THEN it trips, once
    assert w.check(11.0) == "trip" and w.tripped and w.trips == 1
    assert w.check(11.5) is None
    # a hand-controller message alone does not clear it
    w.heard(11.6)
    assert w.tripped
    # while tripped it asks again every timeout
    assert w.check(12.0) == "poll"
    # a switch panel message does
    assert w.panel(12.1) is True and not w.tripped
    assert w.panel(12.2) is False


def test_watchdog_refuses_a_bad_timeout():
    with pytest.raises(ValueError, match="link timeout"):
        LinkWatchdog(0)


def test_leak_monitor_reports_edges():
    m = LeakMonitor()
    assert m.update(0x04) == (0x04, 0)
    assert m.update(0x04) == (0, 0)
    assert m.update(0x0C | 0x01) == (0x08, 0)  # bit 0 is not a leak bit
    assert m.update(0x08) == (0, 0x04)
    assert LeakMonitor.names(0x0E) == "camera box, control box, battery box"


def _monitor(**kw):
    lines = []
    args = dict(stuck_cycles=3, max_gauge_rate=300.0, max_gyro_step=1500, log=lines.append,
                log_every=0.0, max_gauge_step=60)
    args.update(kw)
    return SensorMonitor(**args), lines


def test_a_channel_at_the_rail_for_n_readings_is_stuck_once_per_episode():
    m, lines = _monitor()
    ok = [2048] * 7
    for i in range(6):
        m.check(0.4 * i, [2048, 2048, 2048, 2048, 4095, 2048, 2048])
    assert m.counts.stuck == [0, 0, 0, 0, 1, 0, 0]
    assert any("gyro_roll stuck at 4095" in ln for ln in lines)
    m.check(3.0, ok)
    for i in range(3):
        m.check(3.4 + 0.4 * i, [0, 2048, 2048, 2048, 2048, 2048, 2048])
    assert m.counts.stuck[0] == 1
    assert m.counts.jumps[0] == 1  # 2048 -> 0 in 0.4 s is also an impossible jump


def test_jumps_are_judged_against_elapsed_time_for_gauges_and_per_reading_for_gyros():
    m, _ = _monitor()
    m.check(0.0, [2000, 2000, 2000, 2000, 2048, 2048, 2048])
    # 0.4 s later a gauge may move 60 + 300*0.4 = 180 counts
    m.check(0.4, [2179, 2000, 2000, 2000, 2048, 2048, 2048])
    assert m.counts.jumps == [0] * 7
    m.check(0.8, [2179, 2400, 2000, 2000, 2048, 2048, 3700])
    assert m.counts.jumps == [0, 1, 0, 0, 0, 0, 1]


def test_bad_values_are_clamped_counted_and_never_raise():
    m, lines = _monitor()
    out = m.check(0.0, [5000, -3, "x", 2048, 2048, None, 2048])
    assert out[:2] == [4095, 0]
    assert all(0 <= v <= 4095 for v in out)
    assert m.counts.out_of_range[:3] == [1, 1, 1] and m.counts.out_of_range[5] == 1
    assert m.counts.total() >= 4
    assert len(lines) >= 4


def test_logging_is_rate_limited_per_channel_but_counting_is_not():
    m, lines = _monitor(log_every=10.0)
    for i in range(20):
        m.check(0.1 * i, [2048, 2048, 2048, 2048, 2048 + (1600 if i % 2 else 0), 2048, 2048])
    assert m.counts.jumps[4] == 19
    assert len(lines) == 1


def test_a_channel_that_never_read_is_a_fault_at_once_and_logged_again_later():
    # GIVEN a monitor WHEN channel 0 fails from the first reading on (bit 0 of failed)
    m, lines = _monitor(log_every=10.0)
    for i in range(40):
        m.check(0.4 * i, [2048] * 7, failed=0x01)
    # THEN it is one fault (one episode), logged at once and again every log_every seconds
    assert m.counts.read_failed[0] == 1 and m.counts.total() == 1
    assert [ln for ln in lines if "gauge1 read failed" in ln and "no good count yet" in ln]
    assert len(lines) == 2


def test_a_run_of_failed_reads_is_a_fault_once_it_lasts_stuck_cycles():
    m, lines = _monitor()
    m.check(0.0, [2048] * 7)
    for i in range(1, m.stuck_cycles):
        m.check(0.4 * i, [2048] * 7, failed=0x40)
    assert m.counts.read_failed[6] == 0 and lines == []
    m.check(99.0, [2048] * 7, failed=0x40)
    assert m.counts.read_failed[6] == 1 and "gyro_yaw read failed" in lines[-1]
    # a good reading ends the episode; the next run is a new one
    m.check(100.0, [2048] * 7)
    for i in range(m.stuck_cycles):
        m.check(101.0 + i, [2048] * 7, failed=0x40)
    assert m.counts.read_failed[6] == 2


def test_every_failed_leak_port_read_is_counted():
    m, lines = _monitor()
    m.check(0.0, [2048] * 7, failed=LEAKS_FAILED)
    m.check(0.4, [2048] * 7, failed=LEAKS_FAILED)
    assert m.counts.read_failed[7] == 2 and "SENSOR leak_port read failed" in lines[0]

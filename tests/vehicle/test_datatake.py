"""Data taking buffer and dump cursors (WPVASTRO.C data acquisition, ASTROMSG.C TX_PGauge)."""

import pytest

from astro.vehicle.datatake import DataTaker


def test_records_past_the_1990_limit_of_1000():
    d = DataTaker()
    d.start(1.0)
    for i in range(1500):
        assert d.record((i % 4096, 1, 2, 3), (4, 5, 6))
    assert d.count == 1500


def test_dump_sends_each_sample_once_with_independent_cursors_then_finishes():
    d = DataTaker()
    d.start(0.0)
    for i in range(3):
        d.record((10 + i, 20, 30, 40), (50 + i, 60, 70))
    assert d.stop(1.2) == 3 and d.dumping and d.duration == pytest.approx(1.2)
    assert d.next_gauges() == (10, 20, 30, 40)
    assert d.next_gauges() == (11, 20, 30, 40)
    assert d.next_gyros() == (50, 60, 70)
    assert not d.finished()
    assert d.next_gauges() == (12, 20, 30, 40)
    assert d.next_gauges() is None  # past the end
    assert d.next_gyros() == (51, 60, 70) and d.next_gyros() == (52, 60, 70)
    assert d.finished()
    d.end_dump()
    assert not d.dumping


def test_values_are_clamped_to_12_bits_and_capacity_drops_are_counted():
    d = DataTaker(max_samples=2)
    d.start(0.0)
    assert d.record((-5, 5000, 1, 2), (3, 4, 5))
    assert d.samples[0][:2] == (0, 4095)
    assert d.record((1, 1, 1, 1), (1, 1, 1))
    assert not d.record((1, 1, 1, 1), (1, 1, 1))
    assert d.count == 2 and d.dropped == 1


def test_a_new_run_starts_from_zero_and_nothing_is_recorded_when_off():
    d = DataTaker()
    assert not d.record((1, 1, 1, 1), (1, 1, 1))
    d.start(0.0)
    d.record((1, 1, 1, 1), (1, 1, 1))
    d.stop(0.4)
    d.end_dump()
    d.start(1.0)
    assert d.count == 0 and d.runs == 2


def test_zero_samples_dump_is_finished_at_once():
    d = DataTaker()
    d.start(0.0)
    d.stop(0.0)
    assert d.finished() and d.next_gauges() is None


def test_capacity_is_bounded_by_rxcount():
    with pytest.raises(ValueError, match="max_samples"):
        DataTaker(70000)

"""What a saved Output or Controller state may hold is what cycles can leave (docs/controller.md
§7): each adjusted gauge in RdAtoD's own range, the zeros as the captures make them, the hold
depth their truncated mean. The ends are reached (so nothing real is refused) and nothing
beyond them loads, in both implementations alike."""

import pickle

import numpy as np
import pytest

import astro.reference as reference
import astro_core
from astro.reference import state

RESET, PG1, PG4, PG23 = 0x10, 0x08, 0x04, 0x02
FLY = 0xEC  # power, P, D, depth, I
IMPLS = (astro_core, reference)

#: Zero-reset captures that drive every zero to an end: (panel, raw gauges, raw gyros), in turn.
#: PGADJ1 and PGADJ23 both read gauge 2, so each end takes captures at two resets.
HIGH = ((RESET | PG1, [0, 4095, 0, 0], [4095, 4095, 4095]),      # pgadj[0] = 4095; gyroadj (2048, 2047, 2048)
        (RESET | PG23, [0, 0, 4095, 0], [4095, 4095, 4095]),     # pgadj[2] = 4095
        (RESET | PG4, [0, 0, 4095, 0], [4095, 4095, 4095]))      # pgadj[1] = 0 − 4095
LOW = ((RESET | PG1, [4095, 0, 0, 0], [0, 0, 0]),    # pgadj[0] = −4095; gyroadj (−2047, −2048, −2047)
       (RESET | PG23, [0, 4095, 0, 0], [0, 0, 0]),   # pgadj[2] = −4095
       (RESET | PG4, [0, 0, 0, 4095], [0, 0, 0]))    # pgadj[1] = 4095


def zeroed(mod, captures):
    c = mod.Controller()
    for panel, gauges, gyros in captures:
        c.set_panel(panel)
        c.step(gauges, gyros)
    return c


@pytest.mark.parametrize("captures, raw, pgauge, zeros, ddepth", [
    (HIGH, 4095, (12285, 8190, 4095, 8190), ((4095, -4095, 4095), (2048, 2047, 2048)), 8190),
    (LOW, 0, (-8190, -4095, 0, -4095), ((-4095, 4095, -4095), (-2047, -2048, -2047)), -4095),
])
def test_given_zeros_at_their_ends_then_the_extreme_outputs_and_states_are_saved_and_loaded(captures, raw, pgauge, zeros, ddepth):
    for mod in IMPLS:
        # GIVEN zeros captured at the extreme counts
        c = zeroed(mod, captures)
        assert (tuple(c.pgadj), tuple(c.gyroadj)) == zeros
        # WHEN it flies on the extreme count, turning depth control on there
        c.set_panel(FLY & ~PG1)
        o = c.step([raw] * 4, [raw] * 3)
        c.set_panel(FLY)
        assert c.hold_depth == ddepth
        o = c.step([raw] * 4, [raw] * 3)
        # THEN the output is at RdAtoD's ends, and it and the state load in both implementations
        assert tuple(o.pgauge) == pgauge
        assert pickle.loads(pickle.dumps(o)) == o
        saved = c.__getstate__()
        assert saved["ddepth"] == ddepth and saved["last_pgauge"] == pgauge
        for other in IMPLS:
            assert other.Output._from_fields(o.to_dict()).to_dict() == o.to_dict()
            d = other.Controller()
            d.__setstate__(saved)
            assert d.__getstate__() == saved


def test_given_random_zero_captures_and_cycles_then_every_output_and_state_is_within_the_saved_ranges():
    # GIVEN 250 random zero resets (any levelling switches, counts biased to the ends), each
    # followed by 1000 random cycles (250 000 in all) and a depth toggle
    rng = np.random.default_rng(20261215)

    def counts(shape):
        v = rng.integers(0, 4096, size=shape)
        ends = rng.random(shape) < 0.3
        return np.where(ends, rng.choice([0, 4095], size=shape), v)

    c = astro_core.Controller()
    lo = np.array([r[0] for r in state.PGAUGE])
    hi = np.array([r[1] for r in state.PGAUGE])
    seen_lo, seen_hi = hi.copy(), lo.copy()
    for _ in range(250):
        c.set_panel(RESET | int(rng.choice([PG1, PG4, PG23, PG1 | PG4, PG1 | PG23, PG4 | PG23, 0x0E])))
        c.step([int(v) for v in counts(4)], [int(v) for v in counts(3)])
        c.set_panel(FLY & ~PG1)
        out = astro_core.step_batch(c, counts((1000, 4)), counts((1000, 3)), fields=("pgauge",))
        pg = out["pgauge"]
        # WHEN the last cycle's output and the state with a fresh hold depth are saved
        c.set_panel(FLY)
        o = c.step([int(v) for v in counts(4)], [int(v) for v in counts(3)])
        saved = c.__getstate__()
        # THEN every gauge is within its range, and the output and state load in both
        assert ((pg >= lo) & (pg <= hi)).all()
        seen_lo, seen_hi = np.minimum(seen_lo, pg.min(axis=0)), np.maximum(seen_hi, pg.max(axis=0))
        for mod in IMPLS:
            assert mod.Output._from_fields(o.to_dict()) is not None
            mod.Controller().__setstate__(saved)
    # AND the captures did wander over most of each range (the test has teeth)
    assert ((seen_hi - seen_lo) >= 0.6 * (hi - lo)).all(), (seen_lo, seen_hi)


@pytest.mark.parametrize("damage", [
    {"pgauge": (2048, 2048, 16000, 2573)},
    {"pgauge": (12286, 2048, 2048, 2048)},
    {"pgauge": (2048, 8191, 2048, 2048)},
    {"pgauge": (2048, 2048, 2048, 8191)},
])
def test_given_a_gauge_no_cycle_gives_then_both_refuse_the_output_alike(damage):
    # GIVEN a real output's fields with one gauge past RdAtoD's range
    fields = dict(astro_core.Controller().step([2048] * 4, [2048] * 3).to_dict(), **damage)
    # WHEN each implementation rebuilds it THEN both refuse it with the same message
    msgs = []
    for mod in IMPLS:
        with pytest.raises(ValueError) as e:
            mod.Output._from_fields(fields)
        msgs.append(str(e.value))
    assert msgs[0] == msgs[1] and 'fields["pgauge"]' in msgs[0], msgs


@pytest.mark.parametrize("damage", [
    {"last_pgauge": (16000,) * 4},
    {"ddepth": 16000},
    {"ddepth": 8191},
    {"gyroadj": (0, 2048, 0)},
    {"gyroadj": (-2048, 0, 0)},
])
def test_given_a_state_entry_no_calls_leave_then_both_refuse_it_alike(damage):
    # GIVEN a controller's state with one counted entry past what cycles leave
    s = dict(astro_core.Controller().__getstate__(), **damage)
    # WHEN each implementation loads it THEN both refuse it with the same message
    msgs = []
    for mod in IMPLS:
        with pytest.raises(ValueError) as e:
            mod.Controller().__setstate__(s)
        msgs.append(str(e.value))
    assert msgs[0] == msgs[1] and f"state.{next(iter(damage))}" in msgs[0], msgs

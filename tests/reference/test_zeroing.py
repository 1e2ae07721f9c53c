"""Zero reset (WPVASTRO.C reset branch, §4.0): gauge levelling PGADJ1/4/23 and gyro zeros."""

import pytest

RESET = 0x10
PGADJ1, PGADJ4, PGADJ23 = 0x08, 0x04, 0x02
BIAS = (37, -12, 25, -40)  # counts: each gauge's own offset
REST = [2048, 2048, 2048]


@pytest.mark.parametrize(
    "bit,roll,pair",
    [(PGADJ1, 0, (0, 1)), (PGADJ4, 90, (3, 2)), (PGADJ23, 45, (1, 2))],
    ids=["PGADJ1-top-level", "PGADJ4-port-side-level", "PGADJ23-45deg-face-level"],
)
def test_zeroing_positions_level_named_pair(impl, counts, bit, roll, pair):
    """GIVEN biased gauges held in the §4.0 position where the pair is at one depth
    WHEN one zero-reset cycle runs with the pair's switch THEN afterwards the pair reads equal."""
    ctl = impl.Controller()
    g = counts(roll, 0, depth_ft=1.0, bias=BIAS)
    before = ctl.step(g, REST).pgauge
    assert before[pair[0]] != before[pair[1]]
    ctl.set_panel(RESET | bit)
    ctl.step(g, REST)
    ctl.set_panel(0)
    after = ctl.step(g, REST).pgauge
    assert after[pair[0]] == after[pair[1]]


def test_three_zeroings_remove_gauge_biases(impl, counts):
    """GIVEN biased gauges that misread the attitude WHEN the three zeroings are done at their
    positions (level, 90° roll, 45° roll) THEN the vehicle at (30°, 20°) reads right: every
    gauge then carries gauge 3's bias, which cancels in the differences."""
    ctl = impl.Controller()
    pose = counts(30, 20, bias=BIAS)
    wrong = ctl.step(pose, REST)
    assert abs(wrong.roll - 30) > 1.0
    for bit, roll in ((PGADJ1, 0), (PGADJ4, 90), (PGADJ23, 45)):
        ctl.set_panel(RESET | bit)
        ctl.step(counts(roll, 0, bias=BIAS), REST)
    assert tuple(ctl.pgadj) == (BIAS[1] - BIAS[0], BIAS[3] - BIAS[2], BIAS[2] - BIAS[1])
    ctl.set_panel(0)
    right = ctl.step(pose, REST)
    assert right.roll == pytest.approx(30, abs=0.15)
    assert right.pitch == pytest.approx(20, abs=0.15)


def test_gyro_rezeroing_makes_captured_rates_read_2048(impl):
    """GIVEN gyros at rest reading (2100, 1990, 2500) WHEN one zero-reset cycle runs THEN the
    offsets are (53, −58, 453) (roll and yaw are flipped, 4095 − raw) and the same raw rates
    then read 2048 on every axis."""
    raw = [2100, 1990, 2500]
    ctl = impl.Controller()
    ctl.set_panel(RESET)
    out = ctl.step([2048] * 4, raw)
    assert tuple(out.gyros) == (4095 - 2100, 1990, 4095 - 2500)  # read with gyroadj = 0
    assert tuple(ctl.gyroadj) == (53, -58, 453)
    ctl.set_panel(0)
    assert tuple(ctl.step([2048] * 4, raw).gyros) == (2048, 2048, 2048)


def test_reset_without_pair_bits_keeps_gauge_adjusts(impl, counts):
    """GIVEN gauge adjusts set by PGADJ1 WHEN a reset cycle runs with no pair bit THEN the
    gauge adjusts are unchanged (only the gyro zeros are recaptured)."""
    ctl = impl.Controller()
    ctl.set_panel(RESET | PGADJ1)
    ctl.step(counts(0, 0, bias=BIAS), REST)
    adj = tuple(ctl.pgadj)
    ctl.set_panel(RESET)
    ctl.step(counts(10, 0), REST)
    assert tuple(ctl.pgadj) == adj == (BIAS[1] - BIAS[0], 0, 0)


def test_gyro_adjust_floor_and_wrap_are_the_listings(impl):
    """GIVEN gyro zeros (53, −58, 453) from a reset at raw (2100, 1990, 2500)
    WHEN raw roll 10 (≤ its zero 53) and raw pitch 4095 (4095 + 58 = 4153) arrive
    THEN roll floors at 0 before the flip and reads 4095, and pitch wraps by & 0xFFF to 57
    (both kept from RdAtoD); raw yaw 0 (≤ 453) also floors at 0 and reads 4095."""
    ctl = impl.Controller()
    ctl.set_panel(RESET)
    ctl.step([2048] * 4, [2100, 1990, 2500])
    ctl.set_panel(0)
    out = ctl.step([2048] * 4, [10, 4095, 0])
    assert tuple(out.gyros) == (4095, 57, 4095)

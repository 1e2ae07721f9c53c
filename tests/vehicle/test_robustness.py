"""The loop never dies of bad data: random station bytes and random sensor values (Hypothesis)."""

from hypothesis import given, settings
from hypothesis import strategies as st

from astro.vehicle.backends import Backend, SensorFrame

from .harness import Harness

counts = st.one_of(st.integers(-10_000, 10_000), st.sampled_from([0, 4095, 2048]))


class ScriptedBackend(Backend):
    def __init__(self):
        self.frames = []
        self.motors = (0,) * 8
        self.power = False

    def read(self, t):
        if self.frames:
            g, y, leaks = self.frames.pop(0)
            return SensorFrame(tuple(g), tuple(y), leaks)
        return SensorFrame((2048,) * 4, (2048,) * 3, 0)

    def write(self, motors):
        assert len(motors) == 8 and all(-15 <= m <= 15 for m in motors)
        self.motors = tuple(motors)

    def set_power(self, on):
        self.power = on


@settings(deadline=None)
@given(st.lists(st.tuples(st.binary(max_size=24),
                          st.tuples(st.lists(counts, min_size=4, max_size=4),
                                    st.lists(counts, min_size=3, max_size=3),
                                    st.integers(0, 255))),
                max_size=12))
def test_random_bytes_and_sensor_values_never_stop_the_loop(steps):
    h = Harness()
    b = ScriptedBackend()
    h.v.backend = b
    for data, frame in steps:
        h.send(data)
        b.frames.append(frame)
        h.cycle()
        # THEN every cycle ran, thrusters stay in range, and nothing raised out of the loop
        assert all(-15 <= m <= 15 for m in h.v.motors)
        assert 0 <= h.v.status_byte() <= 0x0F
    assert h.v.cycles == len(steps)
    assert h.v.controller_errors == 0

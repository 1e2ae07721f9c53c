"""Bad input raises ValueError naming the argument, and leaves the controller unchanged."""

import math

import pytest

LEVEL = [2048, 2048, 1523, 2573]
REST = [2048, 2048, 2048]


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"gauges": [2048, 2048, 2048]}, "gauges"),
        ({"gauges": [2048, 2048, 5000, 2048]}, r"gauges\[2\]"),
        ({"gauges": [2048, -1, 2048, 2048]}, r"gauges\[1\]"),
        ({"gauges": [2048, 2048, 2048, 2048.5]}, r"gauges\[3\]"),
        ({"gyros": [2048, math.nan, 2048]}, r"gyros\[1\]"),
        ({"gyros": [2048, 2048, 2048, 2048]}, "gyros"),
        ({"gyros": [4096, 2048, 2048]}, r"gyros\[0\]"),
        ({"thc": [128, 256, 128]}, r"thc\[1\]"),
        ({"rhc": [128, 128, -1]}, r"rhc\[2\]"),
        ({"rhc": [128, 128, "x"]}, r"rhc\[2\]"),
    ],
)
def test_step_rejects_bad_input(impl, kwargs, name):
    """GIVEN a controller WHEN step gets a wrong length, a count out of range, a float, NaN or a
    string THEN ValueError names the argument, and the state is unchanged."""
    ctl = impl.Controller()
    ctl.set_panel(0x84)
    ctl.set_euler(roll=20, pitch=0)
    ctl.step(LEVEL, REST)
    before = tuple(ctl.esum)
    args = {"gauges": LEVEL, "gyros": REST, "thc": [128] * 3, "rhc": [128] * 3}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        impl.step(ctl, **args)
    assert tuple(ctl.esum) == before


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"p": (8, 300, 8)}, r"p\[1\]"),
        ({"d": (8, 8)}, "d"),
        ({"i": (6, -1)}, r"i\[1\]"),
        ({"depth": (40, 40, 40.5)}, r"depth\[2\]"),
    ],
)
def test_set_gains_rejects_bad_gains(impl, kwargs, name):
    """GIVEN defaults WHEN a gain is out of 0..255, of the wrong count or not an integer THEN
    ValueError names it and no gain changes."""
    ctl = impl.Controller()
    with pytest.raises(ValueError, match=name):
        ctl.set_gains(**{"p": (1, 1, 1), **kwargs})
    g = ctl.gains
    assert tuple(g["p"]) == (8, 8, 8) and tuple(g["d"]) == (8, 8, 10)
    assert tuple(g["i"]) == (6, 7) and tuple(g["depth"]) == (40, 40, 40)


@pytest.mark.parametrize("value", [256, -1, 1.5])
def test_set_panel_rejects_bad_byte(impl, value):
    """GIVEN a controller WHEN the panel byte is outside 0..255 or not an integer THEN
    ValueError names "panel"."""
    with pytest.raises(ValueError, match="panel"):
        impl.Controller().set_panel(value)


@pytest.mark.parametrize(
    "kwargs,name", [({"roll": 1.5, "pitch": 0}, "roll"), ({"roll": 0, "pitch": 300}, "pitch")]
)
def test_set_euler_rejects_bad_angle(impl, kwargs, name):
    """GIVEN a controller WHEN an Euler angle is not an integer in −255..255 THEN ValueError
    names it."""
    with pytest.raises(ValueError, match=name):
        impl.Controller().set_euler(**kwargs)

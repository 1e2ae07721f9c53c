"""bytes are sequences of integers wherever the core reads a sequence of integers: hand
controllers and gains are bytes on the wire (docs/controller.md §8); strings stay refused."""

import pytest

G = [2048, 2048, 1523, 2573]
R = [2048, 2048, 2048]


def powered(mod):
    c = mod.Controller()
    c.set_panel(0xEC)
    c.set_euler(roll=30, pitch=-10)
    return c


def test_step_reads_bytes_as_integers(impl):
    # GIVEN a controller stepped with lists of integers
    want = powered(impl).step([8, 0, 8, 0], [8, 7, 6], thc=[200, 128, 128], rhc=[128, 60, 128])
    for kind in (bytes, bytearray, lambda b: memoryview(bytes(b))):
        # WHEN an identical one is stepped with the same integers as bytes (bytearray, memoryview)
        got = powered(impl).step(kind([8, 0, 8, 0]), kind([8, 7, 6]), thc=kind([200, 128, 128]),
                                 rhc=kind([128, 60, 128]))
        # THEN the outputs are the same
        assert got == want, kind


def test_set_gains_reads_bytes_as_integers(impl):
    # GIVEN a controller and a bank WHEN their gains are set from bytes THEN they are those ints
    c = impl.Controller()
    c.set_gains(p=b"\x08\x09\x0a", d=b"\x01\x02\x03", i=b"\x06\x07", depth=b"\x28\x28\xff")
    assert {k: tuple(v) for k, v in c.gains.items()} == {"p": (8, 9, 10), "d": (1, 2, 3), "i": (6, 7),
                                                        "depth": (40, 40, 255)}
    bank = impl.ControllerBank(2)
    bank.set_gains(p=b"\x01\x02\x03", index=1)
    assert tuple(bank.controller(1).gains["p"]) == (1, 2, 3)


def test_bytes_are_counted_as_values_and_strings_still_refused(impl):
    # GIVEN a controller
    c = impl.Controller()
    # WHEN gauges are 3 bytes THEN they are 3 values, too few
    with pytest.raises(ValueError, match="gauges must have 4 values, got 3"):
        c.step(b"\x08\x00\x08", R)
    # AND a str standing for integers is still refused (its characters are no counts)
    for call, name in ((lambda: c.step("abcd", R), "gauges"), (lambda: c.step(G, R, thc="\x80\x80\x80"), "thc"),
                       (lambda: c.set_gains(p="abc"), "p")):
        with pytest.raises(ValueError, match=name):
            call()

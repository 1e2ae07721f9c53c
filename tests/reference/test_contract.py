"""The Output and state attributes of /tmp/ctlapi.md exist with the documented shapes, and the
method and module-level step agree."""

LEVEL = [2048, 2048, 1523, 2573]
REST = [2048, 2048, 2048]

INT_TUPLES = {"motors": 8, "port_words": 5, "prop": 3, "deriv": 3, "integ": 2, "depth": 3,
              "pgauge": 4, "gyros": 3}
FLOAT_TUPLES = {"k": 3, "esum": 2}


def test_output_fields_have_documented_shapes(impl):
    """GIVEN a cycle with a reversal WHEN its Output is read THEN every field has its type and
    length (docs/controller.md §7)."""
    ctl = impl.Controller()
    ctl.set_panel(0xEC)
    ctl.set_euler(roll=45, pitch=0)
    out = ctl.step(LEVEL, REST)
    for name, n in INT_TUPLES.items():
        v = tuple(getattr(out, name))
        assert len(v) == n and all(isinstance(x, int) for x in v), name
    for name, n in FLOAT_TUPLES.items():
        v = tuple(getattr(out, name))
        assert len(v) == n and all(isinstance(x, float) for x in v), name
    for name in ("roll", "pitch", "theta_e"):
        assert isinstance(getattr(out, name), float), name
    assert isinstance(out.signs, int) and isinstance(out.flips, int)
    assert out.reversal is True and len(tuple(out.zero_step_ports)) == 5
    assert isinstance(ctl.hold_depth, float) and isinstance(ctl.panel, int)
    assert set(ctl.gains) == {"p", "d", "i", "depth"}


def test_method_and_function_agree(impl):
    """GIVEN two identical controllers WHEN one is stepped by method and one by step()
    THEN the outputs are equal field by field."""
    a, b = impl.Controller(), impl.Controller()
    for c in (a, b):
        c.set_panel(0xEC)
        c.set_euler(roll=-30, pitch=20)
    for sample in ([2100, 2000, 1500, 2600], [2300, 1800, 1400, 2500]):
        x = a.step(sample, REST, thc=(200, 128, 60), rhc=(128, 90, 128))
        y = impl.step(b, gauges=sample, gyros=REST, thc=(200, 128, 60), rhc=(128, 90, 128))
        for name in list(INT_TUPLES) + list(FLOAT_TUPLES):
            assert tuple(getattr(x, name)) == tuple(getattr(y, name)), name
        assert (x.roll, x.pitch, x.theta_e, x.signs) == (y.roll, y.pitch, y.theta_e, y.signs)


def test_none_hand_controllers_copy_profile_and_to_dict(impl):
    """GIVEN either implementation WHEN hand controllers are None THEN they read as centred,
    AND copy() is independent, profile names the thesis, to_dict() holds every field."""
    a = impl.Controller()
    a.set_panel(0xEC)
    a.set_euler(roll=45, pitch=0)
    b = a.copy()
    out = impl.step(a, LEVEL, REST, None, None)
    assert out == impl.step(b, LEVEL, REST, [0x80] * 3, [0x80] * 3)
    c = a.copy()
    impl.step(a, LEVEL, REST)
    assert c.esum != a.esum  # the copy did not move with the original
    assert a.profile == "thesis"
    d = out.to_dict()
    assert set(d) >= set(INT_TUPLES) | set(FLOAT_TUPLES) | {"roll", "pitch", "theta_e", "signs"}
    assert tuple(d["motors"]) == tuple(out.motors)

"""Arguments of the wrong type raise ValueError naming the argument, never a bare TypeError,
in the reference as in the core (docs/controller.md §8, §11)."""

import pytest

G = [2048, 2048, 1523, 2573]
R = [2048, 2048, 2048]


class NotIterable:
    def __iter__(self):
        raise TypeError("not iterable after all")


# each: (what to pass, given the implementation; the type name the message ends with)
WRONG_CONTROLLER_SEQUENCES = [
    (lambda mod: None, "NoneType"),
    (lambda mod: 3.5, "float"),
    (lambda mod: "ab", "str"),
    (lambda mod: {}, "dict"),
    (lambda mod: mod.Controller(), "Controller"),
    (lambda mod: NotIterable(), "NotIterable"),
    # a set's order is arbitrary: row j would meet an arbitrary controller
    (lambda mod: {mod.Controller()}, "set"),
    (lambda mod: frozenset({mod.Controller()}), "frozenset"),
]
IDS = ["None", "float", "str", "dict", "one-Controller", "iter-raises-TypeError", "set", "frozenset"]


@pytest.mark.parametrize(("make", "kind"), WRONG_CONTROLLER_SEQUENCES, ids=IDS)
def test_step_bank_names_ctls_of_the_wrong_type(impl, make, kind):
    # GIVEN something that is neither a ControllerBank nor a sequence of Controllers
    # WHEN it is stepped as a bank THEN ValueError names ctls and the type
    with pytest.raises(ValueError, match=f"ctls must be a ControllerBank or a sequence of Controllers, got {kind}$"):
        impl.step_bank(make(impl), [G], [R])


@pytest.mark.parametrize(("make", "kind"), WRONG_CONTROLLER_SEQUENCES[1:], ids=IDS[1:])
def test_controller_bank_names_controllers_of_the_wrong_type(impl, make, kind):
    # GIVEN something that is neither a ControllerBank nor a sequence of Controllers
    # WHEN a bank is built of it THEN ValueError names controllers and the type
    with pytest.raises(ValueError, match=f"controllers must be .*a sequence of Controllers, got {kind}$"):
        impl.ControllerBank(controllers=make(impl))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({}, "n .number of controllers. or controllers is required"),
    ({"n": 2, "controllers": []}, "give n or controllers, not both"),
])
def test_controller_bank_takes_n_or_controllers(impl, kwargs, match):
    with pytest.raises(ValueError, match=match):
        impl.ControllerBank(**kwargs)


def test_bank_controller_needs_an_index(impl):
    # GIVEN a bank WHEN a controller is asked for with index None THEN ValueError names index
    with pytest.raises(ValueError, match="index = None is not an integer"):
        impl.ControllerBank(2).controller(None)


@pytest.mark.parametrize("row", [{1: 2048, 2: 2048, 3: 2048, 4: 2048}, {2048, 2047, 1523, 2573},
                                 b"\x08\x00\x08\x00"], ids=["dict", "set", "bytes"])
def test_a_batch_row_that_numpy_makes_no_integer_row_of_is_refused(impl, row):
    # GIVEN a batch whose second gauges row is a dict (its keys), a set (arbitrary order) or
    # a bytes object (numpy's dtype S), none of which the core's numpy reads as counts
    c = impl.Controller()
    before = c.__getstate__()
    # WHEN stepped THEN ValueError names gauges, and the controller is unchanged
    with pytest.raises(ValueError, match="gauges"):
        impl.step_batch(c, [G, row], [R, R])
    assert c.__getstate__() == before


def test_batch_arguments_are_checked_in_argument_order(impl):
    # GIVEN bad gauges and a bad fields list WHEN stepped THEN gauges, the earlier argument,
    # is named (docs/controller.md §8: checked in argument order)
    with pytest.raises(ValueError, match="gauges"):
        impl.step_batch(impl.Controller(), [[5000] * 4], [R], fields=["nope"])
    with pytest.raises(ValueError, match="gauges"):
        impl.step_bank(impl.ControllerBank(1), [[5000] * 4], [R], fields=["nope"])


def test_bank_commands_check_the_value_before_the_index(impl):
    # GIVEN an empty bank WHEN set_panel gets a bad byte and an index THEN panel is named first
    with pytest.raises(ValueError, match="panel = 500 is outside"):
        impl.ControllerBank(0).set_panel(500, index=0)


def test_a_bank_is_built_from_copies_of_another_bank(impl):
    # GIVEN a bank whose second controller has its own gains
    src = impl.ControllerBank(2)
    src.set_gains(p=(9, 9, 9), index=1)
    # WHEN a bank is built of it THEN it holds copies: same gains, independent afterwards
    copy = impl.ControllerBank(controllers=src)
    assert [copy.controller(j).gains["p"] for j in range(2)] == [(8, 8, 8), (9, 9, 9)]
    copy.set_gains(p=(1, 1, 1))
    assert src.controller(0).gains["p"] == (8, 8, 8)


def test_bank_set_gains_checks_the_gains_before_the_index(impl):
    # GIVEN a bank WHEN both the gains and the index are bad THEN the gains are named (argument order)
    with pytest.raises(ValueError, match=r"p\[0\] = 300"):
        impl.ControllerBank(2).set_gains(p=(300, 0, 0), index=5)


def test_a_dicts_keys_of_controllers_are_a_sequence_in_both(impl):
    # GIVEN controllers as a dict's keys (insertion order, unlike a set)
    a, b = impl.Controller(), impl.Controller()
    b.set_gains(p=(9, 9, 9))
    # WHEN a bank is built of them THEN in that order
    bank = impl.ControllerBank(controllers={a: 0, b: 1}.keys())
    assert [bank.controller(j).gains["p"] for j in range(2)] == [(8, 8, 8), (9, 9, 9)]

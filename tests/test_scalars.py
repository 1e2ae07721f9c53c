"""astro.scalars: the integer check the PIVECS codecs and the reference API's checks share."""

import enum
import warnings

import numpy as np
import pytest

from astro.pivecs import Gauges, STATION_TABLE
from astro.reference import validate
from astro.scalars import as_integer


class Flag(enum.IntFlag):
    A = 4


INTEGERS = [7, np.int16(7), np.uint64(7), Flag.A | 3]
NOT_INTEGERS = [True, np.True_, 7.0, np.float64(7.0), 7.5, float("nan"), "7", None, [7]]


@pytest.mark.parametrize("value", INTEGERS, ids=repr)
def test_ints_and_numpy_integers_are_integers(value):
    # GIVEN an int, a numpy integer scalar or an IntFlag WHEN checked THEN it is that int
    assert as_integer(value) == int(value) and type(as_integer(value)) is int


@pytest.mark.parametrize("value", NOT_INTEGERS, ids=repr)
def test_bools_floats_and_other_kinds_are_not(value):
    # GIVEN a bool (a slip as a count or a byte), a float (whole or not) or no number at all
    # WHEN checked THEN it is no integer, and numpy's bool raises no DeprecationWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert as_integer(value) is None


@pytest.mark.parametrize("value", INTEGERS + NOT_INTEGERS, ids=repr)
def test_the_codec_and_the_reference_checks_read_integers_as_it_does(value):
    # GIVEN any value WHEN a gauge codec encodes it and the reference API checks it
    spec = STATION_TABLE["RXPGAUGE"]
    try:
        encoded = bool(spec.encode(Gauges(value, 0, 0, 0)))
    except ValueError:
        encoded = False
    try:
        checked = validate.integer("x", value) == int(float(value))
    except ValueError:
        checked = False
    # THEN both take exactly its integers, the reference API also whole floats (numpy's
    # rounding gives them) and the codec none (a wire byte is no rounding result)
    assert encoded == (as_integer(value) is not None)
    whole_float = isinstance(value, (float, np.floating)) and float(value).is_integer()
    assert checked == (as_integer(value) is not None or whole_float)

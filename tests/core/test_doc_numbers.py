"""Numbers docs/controller.md quotes from the two implementations are the measured ones."""

import math
import re
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import astro.reference as reference
import astro_core
from astro.reference.panel import euler_to_rad

DOC = " ".join((Path(__file__).parents[2] / "docs" / "controller.md").read_text().split())
PI = 3.14159


def test_given_the_theta_e_example_then_the_doc_quotes_both_values_and_the_exact_one():
    # GIVEN §5.1's example: desired (135°, 0°), gauges (2548, 1548, 2548, 1548)
    got = {}
    for mod in (astro_core, reference):
        c = mod.Controller()
        c.set_euler(135, 0)
        c.set_panel(0xC0)
        got[mod] = c.step([2548, 1548, 2548, 1548], [2048] * 3).theta_e
    # WHEN θe is computed exactly from the same doubles (γd as set_euler builds it, γc =
    # atan2(1000, −1000), βc = 0) and rounded once
    gd, gc = euler_to_rad(135, 0)[0], math.atan2(1000, -1000)
    exact = float(abs(Fraction(gd) - Fraction(gc)) * 180 / Fraction(PI))
    # THEN the reference reads it exactly, the core within 1e-14°, and the doc says both
    assert got[reference] == exact
    assert 0 < abs(got[astro_core] - exact) < 1e-14
    quoted = {float(f"{m}e-4") for m in re.findall(r"(1\.14029718\d+)e-4°", DOC)}
    assert set(got.values()) <= quoted, quoted
    apart = re.search(r"1\.1402971811939014e-4°, ([0-9.]+)e-15° \(", DOC)
    assert apart and float(apart[1]) == pytest.approx(abs(got[astro_core] - exact) * 1e15, abs=0.05)
    assert "6e-18" not in DOC


def test_given_the_batch_dtype_example_then_both_refuse_it_with_the_quoted_message():
    # GIVEN §11's quoted refusal of a dtype that is neither integer nor float
    m = re.search(r"\(`\"(gauges must be an integer array of shape \(N, 4\), got dtype dtype\('([^']+)'\))\"`", DOC)
    assert m, "§11 quotes a dtype refusal"
    gauges = np.full((2, 4), 2048).astype(m[2])
    for mod in (astro_core, reference):
        # WHEN a batch of that dtype is stepped THEN that is the message, word for word
        with pytest.raises(ValueError) as e:
            mod.step_batch(mod.Controller(), gauges, np.full((2, 3), 2048))
        assert str(e.value) == m[1]
    # AND an object array, which both read element by element, is not the example
    obj = np.full((2, 4), 2048).astype(object)
    for mod in (astro_core, reference):
        assert len(mod.step_batch(mod.Controller(), obj, np.full((2, 3), 2048))["motors"]) == 2


@pytest.mark.parametrize("mod", [astro_core, reference])
def test_given_a_2d_memoryview_then_the_message_is_the_one_section_8_quotes(mod):
    # GIVEN §8's quoted refusal WHEN a 2-D memoryview is given as gains THEN both say it
    quoted = "p must be a sequence of 3 integers, got a 2-D memoryview"
    assert f"(`{quoted}`)" in DOC
    with pytest.raises(ValueError, match=f"^{quoted}$"):
        mod.Controller().set_gains(p=memoryview(bytes(6)).cast("B", (2, 3)))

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


def test_given_the_half_turn_example_then_both_give_10_where_a_literal_acos_gives_11():
    # GIVEN §5.1's half-turn example: gauges (1651, 1651, 2247, 2643), desired (180°, −87°),
    # P gains (1, 1, 3), P alone
    g = [1651, 1651, 2247, 2643]
    for mod in (astro_core, reference):
        c = mod.Controller()
        c.set_gains(p=(1, 1, 3))
        c.set_euler(180, -87)
        c.set_panel(0xC0)
        # WHEN one cycle runs THEN the yaw term is 10, from 10.99998572…, as the doc says
        o = c.step(g, [2048] * 3)
        assert o.prop[2] == 10
        assert -o.k[2] * o.theta_e * 3 / 10 == pytest.approx(10.99998572, abs=1e-8)
        assert o.theta_e - 180 == pytest.approx(3.19e-6, abs=5e-9)
    # AND the listing's acos of the closed-form arg (Eq. (14)) lands on 11.000052
    y, x = g[0] - g[1], g[3] - g[2]
    gc = math.atan2(y, x)
    q = (g[2] + g[3]) // 2 - (g[0] + g[1]) // 2
    bc = math.atan2(-q, int(x / math.cos(gc)))
    gd, bd = euler_to_rad(180, -87)
    cdb, cdg = math.cos(bd - bc), math.cos(gd - gc)
    th = math.acos(max(-1.0, min(1.0, (cdb * (1.0 + cdg) + cdg - 1.0) / 2.0)))
    k2 = math.sin(bd - bc) * (math.sin(gd) + math.sin(gc)) / (2.0 * math.sin(th))
    literal = -(k2 * th * 180.0 / PI) * 3 / 10.0
    assert literal == pytest.approx(11.000052, abs=1e-6)
    for quoted in ("10.99998572", "11.000052", "3.19e-6°"):
        assert quoted in DOC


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

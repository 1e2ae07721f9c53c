"""The parameter table's sources and ranges say what the thesis and the listing give
(docs/plant.md "Parameters" and its notes; params.rs is the one source)."""

import re
from pathlib import Path

import pytest

import astro.reference as reference
import astro_core

DOC = Path(__file__).parents[2] / "docs" / "plant.md"
TABLE = {row["name"]: row for row in astro_core.plant_param_table()}


def doc_rows():
    rows = {}
    for line in DOC.read_text().splitlines():
        m = re.match(r"\| `(\w+)` \| [^|]* \| [^|]* \| ([^|]*) \| ([^|]*) \| (.*) \|$", line)
        if m and m[1] in TABLE:
            rows[m[1]] = (m[2].strip(), m[3].strip(), m[4].strip())
    return rows


def test_given_plant_md_then_its_table_is_plant_param_table():
    # GIVEN the parameter table in docs/plant.md WHEN read THEN every row's range, source and
    # meaning are plant_param_table()'s
    rows = doc_rows()
    assert set(rows) == set(TABLE)
    for name, (rng, source, doc) in rows.items():
        row = TABLE[name]
        assert (source, doc) == (row["source"], row["doc"]), name
        if rng == "fixed":
            assert row["min"] == row["max"], name
        else:
            lo, hi = (float(v) for v in rng.split(" – "))
            assert (lo, hi) == (row["min"], row["max"]), name


def full_thrust_counts(mod):
    """The least depth error (counts) at which FDepthCtl, level, with gain 40, gives 15."""
    for e in range(1, 100):
        c = mod.Controller()
        c.set_panel(0x88)  # power, depth control
        c.step([2048] * 4, [2048] * 3)  # the hold depth: 2048
        if c.step([2048 + e] * 4, [2048] * 3).depth[2] == 15:
            return e
    raise AssertionError("no full thrust")


@pytest.mark.parametrize("mod", [astro_core, reference])
def test_given_depth_gain_40_then_gauge_sensitivity_range_keeps_full_thrust_in_the_spec_band(mod):
    # GIVEN the thesis depth gain WHEN the least error that saturates is found
    e = full_thrust_counts(mod)
    # THEN it is 29 counts (trunc(40·28/75) = 14), as plant.md says
    assert e == 29
    doc = " ".join(DOC.read_text().split())
    assert "full thrust at 29 counts = 2.07 ft" in doc and "28 counts = 2.0 ft" not in doc
    # AND the range of gauge_counts_per_ft puts full thrust within SPEC's 1.5–3 ft at both ends,
    # hugging the band (within 1 %), with the default inside
    row = TABLE["gauge_counts_per_ft"]
    assert 1.5 <= e / row["max"] <= 1.5 * 1.01
    assert 3.0 / 1.01 <= e / row["min"] <= 3.0
    assert row["min"] <= row["default"] <= row["max"] and 1.5 <= e / row["default"] <= 3.0


@pytest.mark.parametrize("name, source", [
    ("pool_depth_ft", "assumed"),         # the thesis gives no pool depth (§1.0 names the pools)
    ("water_density", "physical constant"),  # §5.4 says nothing of water
])
def test_given_a_figure_the_thesis_does_not_give_then_the_table_does_not_cite_it(name, source):
    # GIVEN a parameter the thesis has no number for WHEN its row is read THEN it says so
    assert TABLE[name]["source"] == source


def test_given_gyro_zero_counts_then_it_cites_where_the_listing_has_0x800():
    # GIVEN the gyro zero row WHEN read THEN it names the reset branch, AstroInit and FDerFdBk,
    # not RdAtoD (which has no 0x800)
    doc = TABLE["gyro_zero_counts"]["doc"]
    assert "RdAtoD" not in doc
    assert all(w in doc for w in ("gyros[i] - 0x800", "AstroInit", "FDerFdBk"))


def test_given_the_gyro_scale_note_then_it_separates_the_formula_from_the_hardware():
    # GIVEN plant.md's note on the gyro scale WHEN read THEN the hardware's 22.756 counts per
    # °/s (4096/10 V × 5 V/90 °/s) is given beside the formula's 22.876 (±89.5 °/s full scale)
    doc = " ".join(DOC.read_text().split())
    assert f"{4096 / 10 * 5 / 90:.3f}" == "22.756" and "22.756 counts per °/s" in doc
    assert f"{2048 * 0.043714:.1f}" == "89.5" and "±89.5 °/s" in doc
    assert "±5 V for ±90 °/s into a ±5 V converter." not in doc

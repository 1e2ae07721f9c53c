"""Core (astro_core, Rust) against the reference (astro.reference, the oracle): SPEC §3.2.

Identical motors, direction bits, port words and integer terms; angles within 1e-9°;
boundary cases (core_compare) detected, counted and allowed to differ in the P term.
"""

import astro_core
from core_compare import Tally, compare, compare_state
from core_strategies import actions, gains, panels, pitches, raw_samples, rolls
from hypothesis import event, given
from hypothesis import strategies as st

import astro.reference as reference


def fired(panel: int) -> bool:
    """FireMotors runs in zero-reset mode and with main power on (docs/controller.md §3)."""
    return bool(panel & 0x10) or bool(panel & 0x80)


def both():
    return astro_core.Controller(), reference.Controller()


def step_both(core, ref, raw, tally, where):
    g, r, t, h = raw
    oc = core.step(g, r, t, h)
    orf = ref.step(g, r, t, h)
    kind = compare(oc, orf, ref.gains["p"], tally, fired(ref.panel), where)
    if kind:
        event(f"boundary: {kind}" + (" (P differed)" if oc.prop != orf.prop else " (P equal)"))
    compare_state(core, ref, where)
    return oc, orf


@given(
    pre=raw_samples(),
    raw=raw_samples(),
    pre_panel=panels,
    panel=panels,
    roll=rolls,
    pitch=pitches,
    g=gains,
)
def test_single_cycle_any_input(pre, raw, pre_panel, panel, roll, pitch, g):
    # GIVEN both controllers with the same gains, desired angles and one earlier sample
    core, ref = both()
    tally = Tally()
    for c in (core, ref):
        c.set_gains(**g)
        c.set_euler(roll, pitch)
        c.set_panel(pre_panel)
    step_both(core, ref, pre, tally, "pre")
    for c in (core, ref):
        c.set_panel(panel)
    # WHEN one cycle runs on any raw sample THEN the outputs agree (SPEC §3.2)
    step_both(core, ref, raw, tally, f"panel={panel:#04x} euler=({roll},{pitch}) gains={g}")
    assert tally.cycles == 2


@given(st.lists(actions(), min_size=1, max_size=40), gains, rolls, pitches)
def test_random_runs(seq, g, roll, pitch):
    # GIVEN a random run: samples, switch changes (zero reset, depth capture, integral
    # toggles), new desired angles and gains mid-run
    core, ref = both()
    tally = Tally()
    for c in (core, ref):
        c.set_gains(**g)
        c.set_euler(roll, pitch)
    for n, act in enumerate(seq):
        where = f"action {n}: {act}"
        # WHEN each action is applied to both
        if act[0] == "step":
            step_both(core, ref, act[1], tally, where)
        elif act[0] == "panel":
            core.set_panel(act[1])
            ref.set_panel(act[1])
        elif act[0] == "euler":
            core.set_euler(act[1], act[2])
            ref.set_euler(act[1], act[2])
        else:
            core.set_gains(**act[1])
            ref.set_gains(**act[1])
        # THEN state and every cycle's output agree
        compare_state(core, ref, where)


@given(st.lists(st.tuples(st.integers(0, 255), st.integers(0, 255)), min_size=2, max_size=30))
def test_reversal_sequencing_with_rhc_sweeps(rhc_roll_pitch):
    # GIVEN power on with no closed loop, so motors follow the RHC alone
    core, ref = both()
    tally = Tally()
    for c in (core, ref):
        c.set_panel(0x80)
    for n, (r, p) in enumerate(rhc_roll_pitch):
        # WHEN the RHC swings through centre THEN zero steps and flips agree every cycle
        oc, orf = step_both(core, ref, ((2048,) * 4, (2048,) * 3, (128,) * 3, (r, p, 128)), tally, f"cycle {n}")
        assert oc.reversal == (oc.flips != 0)
    assert tally.boundary == 0

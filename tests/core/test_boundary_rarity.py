"""SPEC §3.2 boundary cases are rare: a seeded large sample, core against reference.

Run with ``-s`` to see the counts (they are quoted in benches/README.md and the issue note).
"""

import math
from types import SimpleNamespace

import astro_core
import numpy as np
from core_compare import Tally, boundary_kind, compare, compare_state

import astro.reference as reference
from astro.reference.angle_axis import angle_axis
from astro.reference.gauges import rd_atod
from astro.reference.pid import prop_cmd

PI = 3.14159


def synth_gauges(rng, n):
    """Gauges of vehicles at random attitudes and depths (SPEC §2 geometry), ±3 counts noise."""
    g = rng.uniform(-math.pi, math.pi, n)
    b = rng.uniform(-math.pi / 2, math.pi / 2, n)
    c = rng.uniform(20, 600, n)
    d = rng.uniform(700, 3400, n)
    y, x, q = c * np.cos(b) * np.sin(g), c * np.cos(b) * np.cos(g), -c * np.sin(b)
    raw = np.stack([d - q / 2 + y / 2, d - q / 2 - y / 2, d + q / 2 - x / 2, d + q / 2 + x / 2], axis=1)
    return np.clip(np.rint(raw) + rng.integers(-3, 4, (n, 4)), 0, 4095).astype(np.int64)


def test_p_term_boundaries_are_rare_over_200k_cycles():
    # GIVEN 100 seeded configurations (desired angles, P gains) × 2000 samples, half uniform
    # random counts and half gauges synthesised at random attitudes
    rng = np.random.default_rng(20261214)
    kinds = {"integer": 0, "window": 0, "half_turn": 0}
    differ_at_boundary = 0
    n_total = 0
    for cfg in range(100):
        roll, pitch = int(rng.integers(-180, 181)), int(rng.integers(-90, 91))
        pg = tuple(int(v) for v in rng.integers(0, 256, 3))
        n = 2000
        gauges = rng.integers(0, 4096, (n, 4)) if cfg % 2 == 0 else synth_gauges(rng, n)
        gyros = rng.integers(0, 4096, (n, 3))
        ctl = astro_core.Controller()
        ctl.set_gains(p=pg)
        ctl.set_euler(roll, pitch)
        ctl.set_panel(0xC0)  # power + P only: the term the two derivations compute differently
        out = astro_core.step_batch(ctl, gauges, gyros)
        gd, bd = roll * PI / 180.0, pitch * PI / 180.0
        for j in range(n):
            # WHEN the reference computes the same cycle
            rd = rd_atod(tuple(gauges[j]), tuple(gyros[j]), (0, 0, 0), (0, 0, 0))
            _, thetaed, k = angle_axis(gd, bd, rd.gammac, rd.betac, rd.singc, rd.cosgc)
            prop = prop_cmd(k, thetaed, pg)
            n_total += 1
            core_prop = tuple(int(v) for v in out["prop"][j])
            core_th = float(out["theta_e"][j])
            # THEN θe agrees within 1e-9° on every cycle, knife edges included
            assert abs(core_th - thetaed) <= 1e-9, (cfg, j, core_th, thetaed)
            kind = boundary_kind(SimpleNamespace(theta_e=thetaed, k=k), pg)
            if kind:
                kinds[kind] += 1
                differ_at_boundary += core_prop != prop
                continue
            # THEN away from the knife edges P agrees exactly
            assert core_prop == prop, (cfg, j, roll, pitch, pg, gauges[j], core_prop, prop)
    boundary = sum(kinds.values())
    print(
        f"\nP-term sample: {n_total} cycles, boundary {boundary} {kinds}, "
        f"of which P differed {differ_at_boundary}"
    )
    # AND the boundary cases are rare (SPEC §3.2)
    assert n_total == 200_000
    assert boundary / n_total < 1e-3
    assert differ_at_boundary <= boundary


def test_full_controller_boundaries_are_rare_over_seeded_runs():
    # GIVEN 40 seeded runs of 400 cycles with all terms on, switch changes every 50 cycles
    rng = np.random.default_rng(7)
    tally = Tally()
    panels = [0xEC, 0xEE, 0xE8, 0xE4, 0x1E, 0x80, 0xEC, 0x00]
    for run in range(40):
        core, ref = astro_core.Controller(), reference.Controller()
        g = {
            "p": tuple(int(v) for v in rng.integers(0, 20, 3)),
            "d": tuple(int(v) for v in rng.integers(0, 20, 3)),
            "i": tuple(int(v) for v in rng.integers(0, 20, 2)),
            "depth": tuple(int(v) for v in rng.integers(0, 80, 3)),
        }
        roll, pitch = int(rng.integers(-180, 181)), int(rng.integers(-90, 91))
        for c in (core, ref):
            c.set_gains(**g)
            c.set_euler(roll, pitch)
        gauges = synth_gauges(rng, 400) if run % 2 else rng.integers(0, 4096, (400, 4))
        gyros = rng.integers(1900, 2200, (400, 3))
        rhc = rng.integers(0, 256, (400, 3))
        for t in range(400):
            if t % 50 == 0:
                p = panels[(t // 50 + run) % len(panels)]
                core.set_panel(p)
                ref.set_panel(p)
            args = (tuple(int(v) for v in gauges[t]), tuple(int(v) for v in gyros[t]), (128, 128, 128), tuple(int(v) for v in rhc[t]))
            # WHEN both step THEN they agree (or the cycle is a counted boundary case)
            fired = bool(ref.panel & 0x90)
            compare(core.step(*args), ref.step(*args), ref.gains["p"], tally, fired, f"run {run} t {t}")
            compare_state(core, ref, f"run {run} t {t}")
    print(
        f"\nfull-controller sample: {tally.cycles} cycles, boundary {tally.boundary} "
        f"(integer {tally.integer}, window {tally.window}, half_turn {tally.half_turn}), "
        f"P differed in {tally.differed}; "
        f"k not compared (half turn) {tally.k_skipped}"
    )
    assert tally.cycles == 16_000
    assert tally.boundary / tally.cycles < 1e-3
    assert tally.k_skipped / tally.cycles < 1e-3


def test_level_vehicle_integer_desired_grid():
    # GIVEN the structured worst case: a level vehicle (θe is then an exact integer number of
    # degrees up to rounding, k often exactly ±1) and integer desired angles on a 5° grid
    tally = Tally()
    for roll in range(-180, 181, 5):
        for pitch in range(-90, 91, 5):
            for gain in (7, 8, 10, 13):
                core, ref = astro_core.Controller(), reference.Controller()
                for c in (core, ref):
                    c.set_gains(p=(gain, gain, gain))
                    c.set_euler(roll, pitch)
                    c.set_panel(0xC0)
                # WHEN one P-only cycle runs THEN they agree or it is a counted boundary case
                compare(core.step([2048] * 4, [2048] * 3), ref.step([2048] * 4, [2048] * 3), (gain,) * 3, tally, True, f"{roll} {pitch} {gain}")
    print(
        f"\nlevel-vehicle grid: {tally.cycles} cycles, boundary {tally.boundary} "
        f"(integer {tally.integer}, window {tally.window}, half_turn {tally.half_turn}), P differed in {tally.differed}"
    )
    assert tally.cycles == 73 * 37 * 4
    # even here, where exact integers are common, boundary cases stay under 1 %
    assert tally.boundary / tally.cycles < 0.01


def test_vehicle_at_its_set_point_theta_e_agrees_within_1e9():
    # GIVEN gauges that read exactly the integer desired attitude (legs equal at 45°, zero on
    # an axis), so θe is only the listing's PI = 3.14159 against atan2's π: ≈ 1e-4° or less,
    # or within as much of 180°, where acos's slope turns an ulp of cos θe into ~1e-8°
    tally = Tally()
    for size in (1000, 1414, 1960):  # the legs' length: the rounding differs with it
        for roll in range(-180, 181, 45):
            for pitch in (-45, 0, 45, 90):
                g, b = math.radians(roll), math.radians(pitch)
                y, x, q = size * math.cos(b) * math.sin(g), size * math.cos(b) * math.cos(g), -size * math.sin(b)
                gauges = [min(4095, max(0, round(v))) for v in (2048 - q / 2 + y / 2, 2048 - q / 2 - y / 2, 2048 + q / 2 - x / 2, 2048 + q / 2 + x / 2)]
                for desired in ((roll, pitch), (roll - 180 if roll > 0 else roll + 180, pitch)):
                    core, ref = astro_core.Controller(), reference.Controller()
                    for c in (core, ref):
                        c.set_euler(*desired)
                        c.set_panel(0xC0)
                    # WHEN one P-only cycle runs THEN θe (and the rest) agree under SPEC §3.2
                    compare(core.step(gauges, [2048] * 3), ref.step(gauges, [2048] * 3), (8, 8, 8), tally, True, f"{gauges} {desired}")
    # AND docs/controller.md §5.1's example, where acos alone left them 6.4e-9° apart
    core, ref = astro_core.Controller(), reference.Controller()
    for c in (core, ref):
        c.set_euler(135, 0)
        c.set_panel(0xC0)
    g135 = [2548, 1548, 2548, 1548]
    compare(core.step(g135, [2048] * 3), ref.step(g135, [2048] * 3), (8, 8, 8), tally, True, "docs example")
    assert tally.cycles == 3 * 9 * 4 * 2 + 1

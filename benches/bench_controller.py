"""Controller speed, side by side in one run: astro_core.step(), the batch calls, the reference.

    source .venv/bin/activate && python benches/bench_controller.py           # ≈ 25–40 s
    python benches/bench_controller.py --quick                               # smoke run

Every workload runs the thesis profile with all terms on (panel 0xEC: power, P, D, depth,
integral) on a fixed, seeded set of raw samples, so all libm paths are exercised. Prints the
median of the repeats (per cycle) and the ratios the targets are stated in (issue 2: Rust
cycle ≤ 100 ns, step() ≤ 1 µs and ≥ 10× the reference, batch ≥ 10 M cycles/s).
"""

import os

# numpy's OpenBLAS server threads spin on this 2-core box and steal time from the batch calls
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import platform
import statistics
import sys
import time
import timeit

import astro_core
import numpy as np

import astro.reference as reference
from astro.cli_support import ExitingParser


def make_inputs(n, seed=1990):
    rng = np.random.default_rng(seed)
    gauges = rng.integers(1500, 2600, (n, 4))
    gyros = rng.integers(1900, 2200, (n, 3))
    thc = np.full((n, 3), 128)
    rhc = rng.integers(100, 160, (n, 3))
    return gauges, gyros, thc, rhc


def configured(mod):
    c = mod.Controller()
    c.set_euler(roll=45, pitch=10)
    c.step([2048] * 4, [2048] * 3)
    c.set_panel(0xEC)
    return c


def per_call(stmt_fn, calls, repeat):
    """(wall, cpu) median seconds per call of stmt_fn() over `repeat` timings of `calls` calls.

    CPU time is this thread's (time.thread_time): on a shared, overloaded box it leaves out
    the time the process waited for a core, so it is the steadier of the two figures.
    """
    wall = timeit.repeat(stmt_fn, number=calls, repeat=repeat)
    cpu = timeit.repeat(stmt_fn, number=calls, repeat=repeat, timer=time.thread_time)
    return statistics.median(wall) / calls, statistics.median(cpu) / calls


def main(argv=None):
    ap = ExitingParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small counts, for a smoke run")
    args = ap.parse_args(argv)
    q = args.quick
    repeat = 3 if q else 7
    n_batch = 20_000 if q else 1_000_000
    m_bank = 2_000 if q else 100_000

    g, r, t, h = make_inputs(max(n_batch, m_bank))
    rows = [(tuple(map(int, g[j])), tuple(map(int, r[j])), tuple(map(int, t[j])), tuple(map(int, h[j]))) for j in range(64)]
    lists = [[list(x) for x in row] for row in rows]

    results = {}

    core = configured(astro_core)
    it = iter(range(1 << 62))

    def core_step():
        j = next(it) & 63
        gg, rr, _, _ = lists[j]
        astro_core.step(core, gg, rr)

    def core_step_hc():
        j = next(it) & 63
        gg, rr, tt, hh = rows[j]
        astro_core.step(core, gg, rr, tt, hh)

    def core_method():
        j = next(it) & 63
        gg, rr, tt, hh = rows[j]
        core.step(gg, rr, tt, hh)

    def core_step_read():
        j = next(it) & 63
        gg, rr, _, _ = lists[j]
        o = astro_core.step(core, gg, rr)
        o.motors, o.roll, o.pitch  # noqa: B018  (a typical caller reads these)

    ref = configured(reference)

    def ref_step():
        j = next(it) & 63
        gg, rr, tt, hh = rows[j]
        reference.step(ref, gg, rr, tt, hh)

    calls = 20_000 if q else 200_000
    results["astro_core.step(ctl, gauges, gyros)  [lists]"] = per_call(core_step, calls, repeat)
    results["astro_core.step(ctl, g, r, thc, rhc) [tuples]"] = per_call(core_step_hc, calls, repeat)
    results["ctl.step(g, r, thc, rhc)             [tuples]"] = per_call(core_method, calls, repeat)
    results["step() + read motors, roll, pitch"] = per_call(core_step_read, calls, repeat)
    results["astro.reference.step (pure Python)"] = per_call(ref_step, 2_000 if q else 10_000, repeat)

    ctl_b = configured(astro_core)
    gb, rb, tb, hb = g[:n_batch], r[:n_batch], t[:n_batch], h[:n_batch]
    def per_row(fn, rows):
        w, c = per_call(fn, 1, repeat)
        return w / rows, c / rows

    results[f"step_batch, N={n_batch:,} (per cycle)"] = per_row(lambda: astro_core.step_batch(ctl_b, gb, rb, tb, hb), n_batch)
    results[f"step_batch, no HC arrays, N={n_batch:,}"] = per_row(lambda: astro_core.step_batch(ctl_b, gb, rb), n_batch)
    results[f"step_batch, fields=signs only, N={n_batch:,}"] = per_row(
        lambda: astro_core.step_batch(ctl_b, gb, rb, tb, hb, fields=("signs",)), n_batch
    )
    sel = ("motors", "roll", "pitch")
    results[f"step_batch, fields=motors,roll,pitch, N={n_batch:,}"] = per_row(
        lambda: astro_core.step_batch(ctl_b, gb, rb, tb, hb, fields=sel), n_batch
    )
    bank = astro_core.ControllerBank(m_bank)
    bank.set_euler(45, 10)
    bank.set_panel(0xEC)
    gm, rm, tm, hm = g[:m_bank], r[:m_bank], t[:m_bank], h[:m_bank]
    results[f"step_bank, M={m_bank:,} (per controller)"] = per_row(lambda: astro_core.step_bank(bank, gm, rm, tm, hm), m_bank)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# astro_core controller benchmark  {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(f"# Python {platform.python_version()}, {os.cpu_count()} CPUs, load average {load:.2f}, median of {repeat}")
    print(f"{'workload':52s} {'wall/cycle':>12s} {'CPU/cycle':>12s} {'CPU cycles/s':>14s}")
    for name, (w, c) in results.items():
        print(f"{name:52s} {w * 1e9:9.1f} ns {c * 1e9:9.1f} ns {1 / c:14,.0f}")
    core_w, core_c = results["astro_core.step(ctl, gauges, gyros)  [lists]"]
    ref_w, ref_c = results["astro.reference.step (pure Python)"]
    batch_w, batch_c = results[f"step_batch, N={n_batch:,} (per cycle)"]
    print(f"step() speed-up over the reference: {ref_w / core_w:.0f}x wall, {ref_c / core_c:.0f}x CPU (target >= 10x)")
    print(f"step() per call: {core_w * 1e9:.0f} ns wall, {core_c * 1e9:.0f} ns CPU (target <= 1000 ns)")
    print(f"batch: {1 / batch_w / 1e6:.2f} M cycles/s wall, {1 / batch_c / 1e6:.2f} CPU (target >= 10 M cycles/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

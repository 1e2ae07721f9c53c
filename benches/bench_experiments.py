"""Time the whole chapter 5 programme (issue 7 target: ≤ 60 s, sweeps included).

    python benches/bench_experiments.py [--repeat 3] [--no-report]

Phases timed separately (wall clock, median of --repeat): flying every run (Rust runner,
free flight stepped from Python), judging every target, and writing report.md with every
figure into a temporary directory (what `astro-experiments --out DIR` does).  Also times
one run of each backend on the same scenario, for the ratio.
"""

from __future__ import annotations

import statistics
import tempfile
import time

from astro.cli_support import ExitingParser, at_least
from astro.experiments import backend, report, run, scenarios
from astro.experiments.judge import judge


def main() -> None:
    ap = ExitingParser()
    ap.add_argument("--repeat", type=at_least("--repeat", 1, "a median needs a run"), default=3, help="runs per phase (median)")
    ap.add_argument("--no-report", action="store_true")
    args = ap.parse_args()
    prog = scenarios.load()
    allruns = prog.all_runs()
    params, note = run.resolve_params(None)
    sim_s = sum(s.pre_roll_s + s.record_s + 24.0 for s in allruns)  # + 24 s zeroing each
    fly, jud, rep, total = [], [], [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        runs = run.run_many(allruns, seed=0, params=params)
        t1 = time.perf_counter()
        results = judge(runs)
        t2 = time.perf_counter()
        if not args.no_report:
            with tempfile.TemporaryDirectory() as d:
                report.write(d, prog, runs, results, profile="thesis", seed=0, params_note=note)
        t3 = time.perf_counter()
        fly.append(t1 - t0)
        jud.append(t2 - t1)
        rep.append(t3 - t2)
        total.append(t3 - t0)
    med = statistics.median
    print(f"runs: {len(allruns)} ({sim_s:.0f} s simulated incl. zeroing); params: {note}")
    print(f"fly all runs   median {med(fly):6.2f} s  ({sim_s / med(fly):,.0f}x real time)")
    print(f"judge targets  median {med(jud):6.2f} s  ({len(results)} targets)")
    if not args.no_report:
        print(f"report+figures median {med(rep):6.2f} s")
    print(f"whole programme median {med(total):6.2f} s  (min {min(total):.2f}, max {max(total):.2f})")
    scn = prog.get("regulation_0_0")
    for name, f in (("runner", backend.fly_runner), ("stepped", backend.fly_stepped)):
        ts = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            f(scn, seed=0, params=params)
            ts.append(time.perf_counter() - t0)
        print(f"one run ({scn.name}, {scn.pre_roll_s + scn.record_s:.0f} s + zeroing) "
              f"via {name:<7} median {med(ts) * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()

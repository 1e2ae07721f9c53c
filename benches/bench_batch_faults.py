"""Where step_batch's time goes between "signs only" and all fields: user vs system time and
minor page faults per call (fresh output buffers are page-faulted in by the kernel).

    source .venv/bin/activate && OPENBLAS_NUM_THREADS=1 python benches/bench_batch_faults.py

The 10^6 random rows of bench_controller.py, thesis profile, panel 0xEC; 4 calls each.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import resource
import time

import astro_core
import numpy as np
from astro.cli_support import ExitingParser


def main(n: int = 1_000_000, calls: int = 4) -> None:
    rng = np.random.default_rng(1990)
    g, r = rng.integers(1500, 2600, (n, 4)), rng.integers(1900, 2200, (n, 3))
    t, h = np.full((n, 3), 128), rng.integers(100, 160, (n, 3))
    c = astro_core.Controller()
    c.set_euler(roll=45, pitch=10)
    c.step([2048] * 4, [2048] * 3)
    c.set_panel(0xEC)
    print("fields       wall/row  user/row  sys/row  minor faults/call")
    for label, fields in (("all", None), ("signs only", ("signs",))):
        for _ in range(calls):
            r0, w = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
            out = astro_core.step_batch(c, g, r, t, h, fields=fields)
            w, r1 = time.perf_counter() - w, resource.getrusage(resource.RUSAGE_SELF)
            del out
            print(f"{label:11}  {w / n * 1e9:6.0f} ns {(r1.ru_utime - r0.ru_utime) / n * 1e9:6.0f} ns "
                  f"{(r1.ru_stime - r0.ru_stime) / n * 1e9:6.0f} ns  {r1.ru_minflt - r0.ru_minflt:8d}")


if __name__ == "__main__":
    ExitingParser(description=__doc__.splitlines()[0]).parse_args()  # --help; no options
    main()

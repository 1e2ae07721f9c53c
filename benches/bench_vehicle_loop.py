"""Flight-software loop timing: period and jitter of Vehicle's fixed-rate loop.

Runs the real loop (SimBackend over astro_core.Plant, controller core, a station answering on a
paced memory link) for a few seconds of wall time per case and prints the loop's own
statistics (LoopStats). Usage: python benches/bench_vehicle_loop.py [--seconds S]
"""

import os

import astro_core

from astro.config import defaults
from astro.pivecs import Endpoint, Side, memory_link_pair
from astro.vehicle import EventLog, ScaledClock, SimBackend, Vehicle
from astro.cli_support import ExitingParser


def run(period, scale, wall_s, station=True):
    clock = ScaledClock(scale)
    veh_link, stn_link = memory_link_pair(clock=clock.now, sleep=clock.sleep)
    cfg = defaults().with_values({"vehicle": {"period": period, "time_scale": scale,
                                              "link_timeout": 60.0}})
    v = Vehicle(cfg, veh_link if station else None, SimBackend(astro_core.Plant(seed=0)),
                clock=clock, log=EventLog())
    stn = Endpoint(Side.STATION, stn_link, clock=clock.now)
    stn.on_request("TXSPANEL", lambda: 0xEE)
    v.start()
    t_end = clock.wall() + wall_s
    while clock.wall() < t_end:
        stn.poll(0.002 * scale)
    v.stop()
    return v.loop_stats()


def main():
    ap = ExitingParser()
    ap.add_argument("--seconds", type=float, default=4.0, help="wall seconds per case")
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    print("| period (loop s) | time scale | wall period ms | cycles | mean period ms (wall) | "
          "std ms | p99 late ms | max late ms | mean work ms | skipped |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for period, scale in ((0.40, 1.0), (0.40, 10.0), (0.40, 100.0), (0.02, 1.0), (0.005, 1.0)):
        r = run(period, scale, a.seconds)
        wall = period / scale * 1e3
        print(f"| {period} | {scale:g} | {wall:.2f} | {r.cycles} | {r.mean_period / scale * 1e3:.3f} | "
              f"{r.std_period / scale * 1e3:.3f} | {r.p99_late_ms:.3f} | {r.max_late_ms:.3f} | "
              f"{r.mean_work_ms:.3f} | {r.skipped} |")


if __name__ == "__main__":
    main()

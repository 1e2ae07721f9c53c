"""PIVECS parser throughput on mixed traffic (a benchmark, not a test).

    python benches/bench_pivecs.py            # ≈ 10 s on the project box
    python benches/bench_pivecs.py --quick    # smaller buffers, fewer repeats

Workloads, per side (each side parses with its own table):

* ``mixed``: every message of the side's table in random order, random payloads;
* ``telemetry`` (station only): the 1990 station's inbound mix, gauges and gyros with status
  and count now and then;
* ``noisy``: ``mixed`` with 2 % of the bytes replaced by random bytes.

Each is fed in 4096-byte and in 64-byte chunks to ``Parser.feed_frames`` (frames out, the
path the Endpoint uses) and to ``Parser.feed`` (a ``Message`` object per message). The figure
is the median over the repeats of bytes in / wall time, in MB/s (10⁶ bytes/s).
"""

from __future__ import annotations

import random
import statistics
import sys
import time

from astro.pivecs import STATION_TABLE, VEHICLE_TABLE, Parser
from astro.cli_support import ExitingParser


def traffic(rng: random.Random, table, n_bytes: int, weights=None) -> bytes:
    specs = list(table)
    out, total = [], 0
    while total < n_bytes:
        spec = rng.choices(specs, weights)[0] if weights else rng.choice(specs)
        frame = bytes((spec.header,)) + rng.randbytes(spec.length)
        out.append(frame)
        total += len(frame)
    return b"".join(out)


def corrupt(rng: random.Random, data: bytes, fraction: float) -> bytes:
    buf = bytearray(data)
    for _ in range(int(len(buf) * fraction)):
        buf[rng.randrange(len(buf))] = rng.randrange(256)
    return bytes(buf)


def throughput(table, data: bytes, chunk: int, method: str, repeats: int) -> float:
    pieces = [data[i : i + chunk] for i in range(0, len(data), chunk)]
    rates = []
    for _ in range(repeats):
        parser = Parser(table)
        feed = getattr(parser, method)
        t0 = time.perf_counter()
        for piece in pieces:
            feed(piece, 0.0)
        rates.append(len(data) / (time.perf_counter() - t0) / 1e6)
        assert parser.stats.accounted()
    return statistics.median(rates)


def main(argv=None) -> int:
    ap = ExitingParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small buffers, 3 repeats")
    args = ap.parse_args(argv)
    n_bytes, repeats = (100_000, 3) if args.quick else (500_000, 7)
    rng = random.Random(2026)
    telemetry_w = [3 if s.name in ("RXPGAUGE", "RXGYROS") else 1 if s.name in ("RXSTATS", "RXCOUNT") else 0 for s in STATION_TABLE]
    workloads = [
        ("vehicle", "mixed", VEHICLE_TABLE, traffic(rng, VEHICLE_TABLE, n_bytes)),
        ("vehicle", "noisy", VEHICLE_TABLE, corrupt(rng, traffic(rng, VEHICLE_TABLE, n_bytes), 0.02)),
        ("station", "mixed", STATION_TABLE, traffic(rng, STATION_TABLE, n_bytes)),
        ("station", "telemetry", STATION_TABLE, traffic(rng, STATION_TABLE, n_bytes, telemetry_w)),
        ("station", "noisy", STATION_TABLE, corrupt(rng, traffic(rng, STATION_TABLE, n_bytes), 0.02)),
    ]
    print(f"PIVECS parser, CPython {sys.version.split()[0]}, {n_bytes} bytes per workload, median of {repeats}")
    print(f"{'side':8} {'traffic':10} {'B/msg':>6} {'chunk':>6} {'feed_frames MB/s':>17} {'feed MB/s':>10}")
    for side, name, table, data in workloads:
        counter = Parser(table)
        counter.feed_frames(data, 0.0)
        n_msgs = counter.stats.messages
        for chunk in (4096, 64):
            frames = throughput(table, data, chunk, "feed_frames", repeats)
            msgs = throughput(table, data, chunk, "feed", repeats)
            print(f"{side:8} {name:10} {len(data) / n_msgs:6.2f} {chunk:6d} {frames:17.2f} {msgs:10.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""astro-vehicle's signal handlers take no lock: they set flags the loop acts on."""

import io
import os
import signal
import subprocess
import sys
import textwrap

import pytest

from astro.vehicle import cli

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGUSR1"), reason="POSIX signals")

# The repro of the deadlock: a SIGUSR1 that lands while the main thread is inside an
# EventLog write (holding its lock). Run in a child so a hang is a timeout, not a stuck suite.
_CHILD = textwrap.dedent("""
    import io, os, signal, threading
    from astro.vehicle.eventlog import EventLog
    from astro.vehicle import cli

    class Stream(io.StringIO):
        fired = False
        def write(self, s):
            if not Stream.fired:
                Stream.fired = True
                os.kill(os.getpid(), signal.{sig})  # the operator's kill lands mid-write
                sum(range(1000))                    # the handler runs at the next bytecode
            return super().write(s)

    log = EventLog(Stream())

    class Loop:
        stopped = False
        def stop(self):
            self.stopped = True

    class V:
        loop = Loop()
        def log(self, *a):
            return log(*a)
        def loop_stats(self):
            return type("R", (), {{"line": lambda self: "cycles=1"}})()

    s = cli._Signals()
    s.vehicle = V()
    log("SWITCH", "panel 0x80")
    print("returned", flush=True)
    s.attend()  # the loop's next pass
    print("stopped" if V.loop.stopped else "running", flush=True)
    print(log.stream.getvalue(), flush=True)
    os._exit(0)
""")


@pytest.mark.parametrize("sig", ["SIGUSR1", "SIGTERM", "SIGHUP", "SIGINT"])
def test_a_signal_during_a_log_write_does_not_hang_the_loop(sig):
    # GIVEN a vehicle whose loop is inside an EventLog write
    # WHEN a signal lands there
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    p = subprocess.run([sys.executable, "-c", _CHILD.format(sig=sig)], env=env,
                       capture_output=True, text=True, timeout=20)
    # THEN the write returns (before, SIGUSR1's handler waited forever on the log's lock) ...
    assert p.returncode == 0, p.stderr
    out = p.stdout.splitlines()
    assert out[0] == "returned"
    # ... and the loop's next pass does what the signal asked: a STATS line, or a stop
    if sig == "SIGUSR1":
        assert out[1] == "running"
        assert any(" STATS cycles=1" in ln for ln in out[2:])
    else:
        assert out[1] == "stopped"
        assert not any(" STATS " in ln for ln in out[2:])


def test_the_handlers_only_set_flags_once_a_vehicle_runs():
    # GIVEN signals watching a vehicle (its log and loop would take locks)
    class Loop:
        stopped = False
        cycle = idle = None

        def stop(self):
            raise AssertionError("stop() from a handler")

    class V:
        loop = Loop()

        def log(self, *a):
            raise AssertionError("log() from a handler")

    s = cli._Signals()
    try:
        s.vehicle = V()
        # WHEN the handlers run
        s._stats(signal.SIGUSR1, None)
        s._stop(signal.SIGTERM, None)
        # THEN they only set flags
        assert s.stats_wanted and s.signum == signal.SIGTERM
    finally:
        s.restore()


def test_a_watched_loop_stops_at_its_next_pass_after_a_stop_signal():
    # GIVEN a loop whose cycle and idle are watched
    from astro.vehicle.loop import FixedRateLoop, ScaledClock

    ran = []
    loop = FixedRateLoop(0.01, ScaledClock(1.0), lambda t: ran.append(t),
                         idle=lambda timeout: ran.append("idle"))

    class V:
        def __init__(self):
            self.loop = loop
            self.lines = []

        def log(self, ev, details=""):
            self.lines.append(ev)

        def loop_stats(self):
            return loop.stats.report()

    v = V()
    s = cli._Signals()
    try:
        s.watch(v)
        # WHEN SIGUSR1 and then SIGTERM come before the loop runs
        s._stats(signal.SIGUSR1, None)
        s._stop(signal.SIGTERM, None)
        loop.run(duration=5.0)
    finally:
        s.restore()
    # THEN the loop's first pass writes the STATS line and stops, running no cycle
    assert v.lines == ["STATS"]
    assert ran == []
    assert loop.stopped

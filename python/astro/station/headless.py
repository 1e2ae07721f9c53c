"""`astro-run --headless`: the station without a screen, driven by a script (script.py).

Output, one line each, flushed at once (so a pipe or a test sees it live):

    tlm t=12.40 roll=44.8 pitch=-0.3 depth=2.31 panel=EC status=00 leaks=- data=taking
        samples=0 rx=35.0/s tx=20.1/s bad=0 heard=0.02 link=up
    evt t=12.40 wrote 80 samples to run.dat and run.csv
    cmd t=3.00 line 4: key p 8 8 8
    err t=3.00 line 4: refused: ...

`link` is `waiting` until the vehicle is first heard, then `up`, or `LOST` while nothing is
heard for `link_lost_after` s (StationState.link_state, as the console's link panel).
`t` is station time [s] (loop time, scaled by --time-scale). Telemetry lines come every
`telemetry_interval` seconds of station time, on a fixed grid (a late line does not delay
the next). With no script the station keeps the link
alive (answers, polls) and prints telemetry until stopped (Ctrl-C / SIGTERM).
Exit status: 0 done, 1 a step failed (a refused key or switch, a `wait` that timed out),
a run's data was not saved (no file, the 1990 file without its CSV, or only partial parts
of a run the vehicle split: the event line is also given to `on_data_lost`, which astro-run
prints on stderr), the link failed or the
output was lost.

Output that cannot be written (the reader of a pipe gone, `| head`; a full disk) does not
stop a script: losing the telemetry must not lose a run, so the steps go on with their
output discarded (the data files are written, a `DATA NOT SAVED` line still comes on stderr)
after one line on stderr saying so; the exit status is then 1. With no script, telemetry is
all the runner gives, so it stops as on SIGTERM. A stop signal only sets a flag
(:meth:`HeadlessRunner.request_stop`), acted on at the next poll (:class:`Stopped`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

from astro.cli_support import LosableOutput, OutputError

from .commands import CommandError
from .engine import StationEngine
from .script import Step
from .state import HC_CENTRE, StationState


POLL_WALL_S = 0.02  # a wait looks at the state at least this often (wall seconds)


class Stopped(KeyboardInterrupt):
    """The runner stops at its next poll: a stop signal came (request_stop), or, with no
    script, its output was lost. A KeyboardInterrupt, so it leaves as Ctrl-C always did."""


def telemetry_line(s: StationState, now: float) -> str:
    """One `tlm` line from a state snapshot."""
    if s.attitude:
        r, p, d = s.attitude
        att = f"roll={r:.1f} pitch={p:.1f} depth={d:.2f}"
    else:
        att = "roll=- pitch=- depth=-"
    d = s.dump
    if d is not None and not d.finished:
        data, samples = "dumping", min(len(d.gauges), len(d.gyros))
    elif s.switches & 0x01:
        data, samples = "taking", 0
    else:
        data, samples = "idle", 0
    L = s.link
    heard = "-" if L.last_heard is None else f"{now - L.last_heard:.2f}"
    status = f"{s.status:02X}" if s.status_known else "--"
    return (f"tlm t={now:.2f} {att} panel={s.switches:02X} status={status} "
            f"leaks={','.join(s.leaks()) or '-'} data={data} samples={samples} "
            f"files={s.dumps_done} rx={L.rx_rate:.1f}/s tx={L.tx_rate:.1f}/s bad={L.bad_messages} "
            f"heard={heard} link={s.link_state}")


class HeadlessRunner:
    """Runs script steps against a StationEngine whose link thread is already running."""

    def __init__(self, engine: StationEngine, *, out: TextIO | None = None,
                 telemetry_interval: float = 1.0, sleep: Callable[[float], None] | None = None,
                 on_output_lost: Callable[[OutputError, bool], None] | None = None,
                 on_data_lost: Callable[[str], None] | None = None) -> None:
        self.engine = engine
        # called with each event line saying a run's data was not saved, in whole or in part
        # (DATA NOT SAVED, CSV NOT SAVED: StationState.unsaved_lines), even with output lost
        self.on_data_lost = on_data_lost
        self.unsaved: list[str] = []  # those lines: each makes the run fail (exit status 1)
        # called once when output first fails, with the error and whether the runner goes on
        # (a script does; keeping the link alive without output does not)
        self.on_output_lost = on_output_lost
        self.stop_signal: int | None = None  # set by a signal handler: no lock, no output
        self._keep_alive = False
        # sys.stdout when the runner starts, not when this module was imported (a caller may
        # have redirected it since)
        self.out = sys.stdout if out is None else out
        self._say = LosableOutput(self.out, on_lost=self._lost)
        self.interval = telemetry_interval
        self.clock = engine.clock
        # station seconds per wall second: the runner sleeps in wall time (time.sleep) but
        # its deadlines are station time
        self.scale = getattr(engine, "time_scale", 1.0)
        self._sleep = sleep or (lambda dt: time.sleep(dt))
        self._next_tlm = self.clock()
        self._log_seen = 0
        self._quiet: set[int] = set()  # log lines (numbered as log_total counts) printed as err
        self.failures = 0

    # ---- output ------------------------------------------------------------------------
    @property
    def output_lost(self) -> OutputError | None:
        """The first failure to write output (after it, output is discarded), or None."""
        return self._say.lost

    def _lost(self, e: OutputError) -> None:
        if self.on_output_lost is not None:
            self.on_output_lost(e, not self._keep_alive)

    def _print(self, line: str) -> None:
        self._say(line + "\n")  # once lost, discarded: the steps go on without it

    def request_stop(self, signum: int) -> None:
        """For a signal handler: only a flag, which the next poll acts on (service raises
        :class:`Stopped`). A handler that raised or wrote at once could land inside a lock's
        holder or a line being written."""
        self.stop_signal = signum

    def _events(self, s: StationState, report_unsaved: bool = True) -> None:
        # state.log is a bounded deque: what is new is counted by the total ever added
        new = min(s.log_total - self._log_seen, len(s.log))
        for k, line in enumerate(list(s.log)[len(s.log) - new:], start=s.log_total - new + 1):
            if k not in self._quiet:
                self._print(f"evt t={self.clock():.2f} {line}")
            if k in s.unsaved_lines:
                self.unsaved.append(line)
                if report_unsaved and self.on_data_lost is not None:
                    self.on_data_lost(line)
        self._quiet = {k for k in self._quiet if k > s.log_total}
        self._log_seen = s.log_total

    def print_events(self, report_unsaved: bool = True) -> None:
        """Print the events not yet printed, even after the link failed (the last words).
        `report_unsaved=False`: a caller says the unsaved data among them itself (the line
        `abandon` returns holds it), so `on_data_lost` is not called for them."""
        self._events(self.engine.snapshot(), report_unsaved)

    def service(self) -> StationState:
        """Print new events and, when due, a telemetry line; returns a fresh snapshot."""
        if self.stop_signal is not None or (self._keep_alive and self.output_lost is not None):
            raise Stopped
        if self.engine.error is not None:
            raise RuntimeError(f"link failed: {self.engine.error}")
        s = self.engine.snapshot()
        self._events(s)
        now = self.clock()
        if now >= self._next_tlm:
            self._print(telemetry_line(s, now))
            # the next point of the fixed grid start + k × interval: a line printed late does
            # not push the later ones back (no drift), and a stalled run skips what it missed
            missed = (now - self._next_tlm) // self.interval
            self._next_tlm += (missed + 1) * self.interval
        return s

    def idle(self, seconds: float, until: Callable[[StationState], bool] | None = None) -> bool:
        """Let the link run `seconds` of station time (or until `until(state)`); True if met."""
        end = self.clock() + seconds
        while True:
            s = self.service()
            if until is not None and until(s):
                return True
            now = self.clock()
            if now >= end:
                return until is None
            # wake at the end or the next telemetry line, whichever is first (station time
            # turned into wall time), and at least every POLL_WALL_S for `until`
            due = min(end, self._next_tlm) - now
            self._sleep(min(POLL_WALL_S, max(0.0, due) / self.scale))

    # ---- steps -------------------------------------------------------------------------
    def run(self, steps: list[Step] | None) -> int:
        """Run `steps` (None: keep the link alive until interrupted); returns the exit status."""
        if steps is None:
            self._keep_alive = True
            while True:
                self.idle(3600.0)
        for step in steps:
            if not self.do(step):
                break
        self.service()
        return 1 if self.failures or self.unsaved else 0

    def do(self, step: Step) -> bool:
        """Run one step; False means stop (quit; or a leave key, which script.parse refuses
        up front but steps built in code may still hold)."""
        e, p = self.engine, self.engine.protocol
        words = " ".join(str(a) for a in step.args if a is not None)
        self._print(f"cmd t={self.clock():.2f} line {step.line}: {step.verb} {words}".rstrip())
        if step.verb == "quit":
            return False
        if step.verb == "switch":
            name, how = step.args

            def switch():  # under the engine's lock: the refusal and its log line's number
                p.set_switch(name, None if how == "toggle" else how == "on")
                return p.refused, p.state.log_total

            refused, k = e.call(switch)
            if refused is not None:
                self._quiet.add(k)  # said once, as the step's err line, after what led to it
                self.print_events()
                self._print(f"err t={self.clock():.2f} line {step.line}: {refused}")
                self.failures += 1
        elif step.verb == "key":
            key, text = step.args
            try:
                out = e.call(p.command, key, text)
            except CommandError as err:
                self._print(f"err t={self.clock():.2f} line {step.line}: refused: {err}")
                self.failures += 1
                return True
            if out.quit:
                return False
        elif step.verb in ("thc", "rhc"):
            values = [HC_CENTRE + v for v in step.args]
            e.call(p.set_hand_controllers, **{step.verb: values})
        elif step.verb == "print":
            s = e.snapshot()
            self._print(telemetry_line(s, self.clock()))
        elif step.verb == "wait":
            return self._wait(step)
        return True

    def _wait(self, step: Step) -> bool:
        what = step.args[0]
        if what == "time":
            self.idle(step.args[1])
            return True
        if what == "heard":
            # while the link is lost, until the vehicle is heard again (link restored)
            ok = self.idle(step.args[1], lambda s: s.link.last_heard is not None
                           and s.status_known and not s.link_lost)
        elif what == "dump":
            # the runs ended so far that the vehicle saw (a take-data pulse too brief for it,
            # or with no vehicle heard, is no run: protocol.set_switch), and a dump of this
            # station's own under way (a part the vehicle split off the run still on)
            snap = self.engine.snapshot()
            want, failed = snap.runs_ended, snap.save_failures
            if want == 0 and not snap.own_dump_under_way():
                # only the script ends a run: with none ended, no dump will come for it
                self.print_events()
                self._print(f"evt t={self.clock():.2f} line {step.line}: wait dump: no data run "
                            "has ended (none the vehicle saw), so there is no dump to wait for")
                return True
            # the dump of that run (or a later one), not a count of dumps: a leftover of an
            # earlier station's run is not one this script ended, and an earlier run whose
            # save failed or whose dump the vehicle lost must not make every later wait time out
            ok = self.idle(step.args[1], lambda s: s.save_failures > failed
                           or (s.last_run_dumped >= want and not s.own_dump_under_way()))
            if ok and self.engine.snapshot().save_failures > failed:
                self.failures += 1
                self._print(f"err t={self.clock():.2f} line {step.line}: wait dump failed: "
                            "the data file could not be written")
                return True
        else:
            _, lo, hi, timeout = step.args
            idx = ("roll", "pitch", "depth").index(what)
            ok = self.idle(timeout, lambda s: s.attitude is not None and lo <= s.attitude[idx] <= hi)
        if not ok:
            self.failures += 1
            self._print(f"err t={self.clock():.2f} line {step.line}: wait {what} timed out")
        return True

"""The station's side of PIVECS: SECSMSGS.C handlers and the WPVSECS.C polling loop.

`StationProtocol.attach(endpoint)` registers everything on an `astro.pivecs.Endpoint` of
side STATION (it recognises PVSECS.MSG and sends PVASTRO.MSG headers):

- answers the vehicle's requests TXTHC, TXRHC, TXSPANEL, TXEULER, TXPGAIN, TXRGAIN,
  TXIGAIN, TXDPGAIN with the current values (TX_THC … TX_DpGain);
- polls TXSTATS (not while dumping), TXPGAUGE and TXGYROS with the endpoint's WLEN watch:
  a value not heard within WLEN received messages, or for `resend_after` seconds, is asked
  for again (WPVSECS.C main loop; the time limit keeps a quiet link from stalling);
- gauges are decoded exactly as TX_PGauge packs them (SPEC defect 3, done by the codec);
- take-data switch: on the up edge it remembers and transmits the desired Euler angles, on
  the down edge it zeroes them and transmits (WPVSECS.C "Data Acquisition") and awaits the
  dump, unless the vehicle was never sent the panel with take data on (a pulse between two of
  its panel requests, or no vehicle heard: no run, so no dump); the up edge is refused while
  the vehicle dumps (it ignores the panel then), also just before the station hears that
  dump start, and before the vehicle has been sent the panel with take data off at all (it
  would never see the run end: two runs here, one there);
- at link-up and when the link is heard after a loss the gains, the desired Euler angles
  in force (the last sent) and the camera aperture in force go out; a run or dump during
  which the link was lost is written as partial (a vehicle restarted behind the loss
  recorded or dumped only part of it);
- the dump: RXCOUNT and then the status dumping bit start it (the count heard last before
  that bit is the dump's: an earlier one may be a recording vehicle's live count; the bit
  alone asks for the count with TXCOUNT), each RXPGAUGE / RXGYROS is the
  next stored sample and asks for the one after (RX_PGauge, RX_Gyros), and when the dumping
  bit clears the run is written (datafile.write_run: the 1990 file and a CSV, whose rows
  carry the desired angles in force at each sample, mapped from when each RXEULER was sent
  onto the run's sample clock, ±1 sample: `_run_setpoints`);
- leaving (`abandon`): what is pending is saved or said, then nothing more is handled;
- with no run of its own ended, a dump starts only when announced (RXCOUNT, then the dumping
  bit). One that begins while this station's run is on (switch 8 on, the vehicle sent it,
  and a status since said it was not dumping: `_vehicle_recording`) is that run's, cut by
  the vehicle (a corrupted panel byte, a stray SHUTDN: line noise): written as partial with
  the run's angles, and so is what the vehicle records after it (`Dump.split`; each says so,
  as a line `state.unsaved_lines` marks: not saved as a whole run; so is a dump of a run
  ended here that starts before the vehicle was sent take data off). Any other is a leftover
  (an earlier station's run, or one line noise started), written as `NAME_leftover.dat` and
  not counted by `wait dump`; a dumping bit alone only asks the vehicle for its count.

Message handling itself is `on_message(name, value, now)`, so it can be driven without a link.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from typing import Any

from . import commands, datafile
from .state import DATADUMP, LEAK_BOXES, LEAKS, TKDATA, Dump, Sample, StationState

POLLS = ("TXSTATS", "TXPGAUGE", "TXGYROS")
ANSWERS = ("TXTHC", "TXRHC", "TXSPANEL", "TXEULER", "TXPGAIN", "TXRGAIN", "TXIGAIN", "TXDPGAIN")
GAINS = ("RXPGAIN", "RXRGAIN", "RXIGAIN", "RXDPGAIN")  # sent at link-up and link restored
DATA = ("RXSTATS", "RXPGAUGE", "RXGYROS", "RXCOUNT", "COMAOK", "SHUTDN", "STOP")
UNALIGNED = "cannot be aligned with the run's start"  # a split run's later part's times


def noise(tense: str = "was") -> str:
    """Why the vehicle ended a run itself while switch 8 was on here (a run it split:
    Dump.split): "(switch 8 was still on: line noise?)", or "is" while it still is."""
    return f"(switch 8 {tense} still on: line noise?)"


class StationProtocol:
    """Station message handling and polling over one Endpoint; owns no thread.

    Times are station seconds from `clock` (loop time: scaled by --time-scale when the
    vehicle is simulated faster than real time). `period_s` is the vehicle's sample period
    [s], used for the CSV time column. `attitude(gauges) -> (roll°, pitch°, depth ft)`.
    """

    def __init__(
        self,
        state: StationState,
        *,
        clock: Callable[[], float] = time.monotonic,
        poll: str = "always",
        resend_after: float = 0.5,
        link_lost_after: float = 2.0,
        period_s: float = 0.40,
        data_dir: str = ".",
        file_pattern: str = "astro_%Y%m%d_%H%M%S.dat",
        attitude: Callable | None = None,
        counts_per_foot: float = 14.0,
        depth_zero_counts: float = 2048.0,
        min_answer_interval: float = 0.05,
        raw_gyros: bool = False,
    ) -> None:
        from .units import attitude_fn

        self.state = state
        self.clock = clock
        self.poll = poll
        self.resend_after = resend_after
        self.link_lost_after = link_lost_after
        self.period_s = period_s
        self.raw_gyros = raw_gyros  # the vehicle stores A/D counts ([vehicle] record = "raw")
        self.data_dir = data_dir
        self.file_pattern = file_pattern
        self.attitude = attitude or attitude_fn(counts_per_foot, depth_zero_counts)
        self.endpoint = None
        self.min_answer_interval = min_answer_interval
        self._last_answer: dict[str, tuple[float, Any]] = {}
        self.skipped_answers = 0
        self.started = clock()
        self._dump_activity = float("-inf")
        self._run_euler = (0, 0)  # the desired angles of the run taken now (the last up edge)
        # the run that ended last: (its number as runs_ended counts them, its desired angles,
        # whether the link was lost during it, its set points by sample: datafile.Setpoints);
        # its dump is labelled with these, not with a later run's (a run may start while the
        # vehicle, unheard, still dumps this one)
        # and its part (Dump.part) if the vehicle had split it: what it recorded since, else 0
        self._ended: tuple[int, tuple[int, int], bool, tuple, int] = (0, (0, 0), False, (), 0)
        self._status_at = float("-inf")  # when a status (RXSTATS) was last heard
        self._idle_at = float("-inf")  # when a status without the dumping bit was last heard
        self._restored_at = float("-inf")  # when the link was last heard after a loss
        # the link was lost during the dump: the samples received by then (gauges, gyros);
        # none is asked for until a status says whether the vehicle still dumps (a vehicle
        # restarted behind the loss answers sample requests with live readings)
        self._recheck: tuple[int, int] | None = None
        self._count_known = False
        self._expect_dump = False  # a run ended: the vehicle will announce its count
        # RXCOUNT heard with no dump under way: the dump's count if the vehicle's status then
        # says it is dumping (WPVASTRO.C's main loop announces RXCOUNT, then the dumping
        # bit): of our run if one ended, else a leftover (a run an earlier station left
        # behind); forgotten when a status says it is not (an answer to a TXCOUNT from a
        # vehicle still recording is its live count, not the dump's)
        self._count_heard: int | None = None
        # we asked for that count (TXCOUNT) on finding a dump already under way: its first
        # samples went by before this station heard of it
        self._leftover_asked = False
        self._leftover_joined = False
        self._run_seen = False  # the vehicle was sent the panel with take data on, this run
        # the parts of this run the vehicle ended itself while switch 8 was on, and dumped: it
        # records again only once sent take data on after such a dump (_run_seen again)
        self._run_parts = 0
        self._run_edge: float | None = None  # when it was first sent that panel: sample 0's clock
        self._run_sends: list[tuple[float, tuple[int, int]]] = []  # RXEULER sent, this run
        self._closed = False  # abandon() has run: the station is leaving, nothing more is said
        self._off_sent: float | None = None  # when the vehicle was sent take data off, run ended
        self._run_started: float | None = None  # station time take data went on
        self._gains_sent = False  # the gains went out when the link was first heard
        self._euler_sent = (0, 0)  # the desired Euler angles the vehicle was last sent
        self._run_link_lost = False  # the link was lost while take data was on, this run
        # why the last set_switch was refused (None: it was not), for the headless runner
        self.refused: str | None = None
        self._seen_dumping = False  # the status dumping bit was seen during this dump
        self._outstanding = {"TXPGAUGE": 0, "TXGYROS": 0}
        # a dump request may wait behind a full link; re-ask only after this long [s]
        self.dump_resend_after = max(2.0, 4 * resend_after)
        self.files: list[tuple[str, str | None]] = []  # (1990 file, CSV or None) written so far
        state.note("Don't forget to zero pgauges and gyros!")  # SecsInit's reminder

    # ---- wiring ------------------------------------------------------------------------
    def attach(self, endpoint, *, wlen: int = 5, watch_timeout: float | None = None) -> None:
        """Register handlers, request answers and WLEN watches on a STATION Endpoint.

        `wlen` [messages] is PVSECS.H's WLEN; `watch_timeout` is `resend_after` in the
        endpoint's own clock (wall seconds; differs when the station clock is scaled).
        """
        self.endpoint = endpoint
        wt = self.resend_after if watch_timeout is None else watch_timeout
        for req in ANSWERS:
            endpoint.on_request(req, lambda req=req: self._answer("RX" + req[2:]))
        for name in DATA:
            endpoint.on(name, lambda msg, name=name: self.on_message(name, msg.value, self.clock()))
        endpoint.watch("TXSTATS", enabled=lambda: not self._dump_active(), wlen=wlen, timeout=wt)
        for req in ("TXPGAUGE", "TXGYROS"):
            endpoint.watch(req, enabled=self._live_polls, wlen=wlen, timeout=wt)

    def _answer(self, name: str) -> Any:
        """The answer to a vehicle request, or None (send nothing) for a repeat.

        A request for a value that has not changed since it was answered less than
        `min_answer_interval` ago is not answered again: duplicate request chains on the
        vehicle (each answer re-requested, plus WLEN re-requests) would otherwise multiply
        until the station → vehicle line is full and commands queue for seconds. A changed
        value is always answered at once; the vehicle re-asks a dropped request itself.
        """
        value = self.value_of(name)
        now = self.clock()
        last = self._last_answer.get(name)
        if last is not None and last[1] == value and now - last[0] < self.min_answer_interval:
            self.skipped_answers += 1
            return None
        self._last_answer[name] = (now, value)
        if name == "RXSPANEL" and value & TKDATA:
            # (a vehicle dumping ignores the panel: switch 8 is on during a dump only when the
            # vehicle split the run, and records again from a panel after that dump)
            if not self._dump_active():
                if not self._run_seen:
                    self._run_edge = now  # the vehicle records from its reading of this panel
                self._run_seen = True  # the vehicle has this run's take-data switch
        elif name == "RXSPANEL" and self._expect_dump and self._off_sent is None:
            self._off_sent = now  # the vehicle ends its run and starts the dump on reading this
        elif name == "RXEULER":
            self._euler_went(value)
        return value

    def _euler_went(self, value) -> None:
        """RXEULER `value` is being sent (by `t`, a take-data edge, an answer to TXEULER, or
        the set points at link-up): the angles the vehicle flies from now on, and during a
        run a row of the run's set points (`_run_setpoints`)."""
        value = (int(value[0]), int(value[1]))
        self._euler_sent = value
        if self.state.switches & TKDATA and self._run_started is not None:
            self._run_sends.append((self.clock(), value))

    def _run_setpoints(self) -> tuple[tuple[int, tuple[int, int]], ...]:
        """The run's desired angles by sample (datafile.Setpoints): each RXEULER sent during
        it, from the sample the vehicle recorded first after it.

        The vehicle records one sample a `period_s` from the take-data edge, the first at its
        first cycle after reading the panel (`_run_edge`, when the station sent it), so at an
        unknown phase within a period: a send `d` after the edge lands on sample
        floor(d / period) or the next. It is put on the nearer estimate,
        ceil(d / period − ½) (the phase taken as half a period), so a row may be one sample
        early or late around each change (link delays are the same for both messages)."""
        out: list[tuple[int, tuple[int, int]]] = []
        for t, value in self._run_sends:
            d = t - (self._run_edge if self._run_edge is not None else t)
            k = max(0, math.ceil(d / self.period_s - 0.5)) if self.period_s > 0 else 0
            if out and out[-1][0] == k:
                out[-1] = (k, value)  # two sends before one sample: the later is in force
            elif not out or out[-1][1] != value:
                out.append((k, value))
        return tuple(out)

    def _vehicle_busy_dumping(self, now: float) -> bool:
        """Whether the vehicle is dumping, so ignores the panel: a dump under way here, or its
        status says so, or it was sent take data off for a run whose dump has not started here
        yet. That last until the vehicle has lost that run (`_run_lost`)."""
        if self._dump_active() or self._vehicle_dumping():
            return True
        return self._expect_dump and self._off_sent is not None and not self._run_lost(now)

    def _run_lost(self, now: float) -> bool:
        """The vehicle was sent take data off `dump_resend_after` ago and has begun no dump:
        it lost that run (restarted). Only with the link up and a status heard since the off
        and since the link came back saying it is not dumping: a vehicle not heard may still
        be dumping that run."""
        s = self.state
        return (not s.link_lost and not self._vehicle_dumping()
                and now - self._off_sent > self.dump_resend_after
                and self._status_at > max(self._off_sent, self._restored_at))

    def unanswered(self) -> list[str]:
        """The values the vehicle only gets by asking (the panel; the hand controllers while
        power is on and they are not disabled, when it polls them) that changed since they
        were last answered, or, not yet answered in this station's life, differ from what the
        station started with (the vehicle's own start: panel off, hand controllers centred):
        leaving now would never deliver them. The vehicle asks for the panel every half
        second, so a change made before its first request here is waited for too. With no
        vehicle heard yet there is none to ask, and nothing is waited for."""
        s = self.state
        if s.link.last_heard is None:
            return []
        start = StationState()
        first = {"RXSPANEL": start.switches, "RXTHC": tuple(start.thc),
                 "RXRHC": tuple(start.rhc)}
        names = ["RXSPANEL"]
        if s.switch_on("power") and not s.switch_on("hcoff"):
            names += ["RXTHC", "RXRHC"]
        return [n for n in names
                if self._last_answer.get(n, (None, first[n]))[1] != self.value_of(n)]

    def _live_polls(self) -> bool:
        return not self._dump_active() and (self.poll == "always" or self.state.display)

    def _out(self, name: str, value: Any = None) -> None:
        if self.endpoint is None:
            return
        if value is None and name.startswith("TX"):
            self.endpoint.request(name)
        else:
            self.endpoint.send(name, value)

    def send(self, name: str) -> None:
        """Send vehicle-table message `name` with its value taken from the state."""
        value = self.value_of(name)
        if name == "RXEULER":
            self._euler_went(value)
        self._out(name, value)

    def value_of(self, name: str) -> Any:
        """The value the station sends for `name` (a vehicle-table message)."""
        s = self.state
        g = s.gains
        return {
            "RXTHC": lambda: tuple(s.thc),
            "RXRHC": lambda: tuple(s.rhc),
            "RXSPANEL": lambda: s.switches,
            "RXCAMERA": lambda: s.iris,
            "RXEULER": lambda: tuple(s.euler_des),
            "RXPGAIN": lambda: tuple(g.prop),
            "RXRGAIN": lambda: tuple(g.rate),
            "RXIGAIN": lambda: tuple(g.integral),
            "RXDPGAIN": lambda: tuple(g.depth),
        }[name]()

    # ---- operator actions --------------------------------------------------------------
    def command(self, key: str, text: str | None = None) -> commands.Outcome:
        """Run a Table 2.3.1 command and send what it asks for; CommandError if refused."""
        out = commands.execute(self.state, key, text)
        for name in out.sends:
            self.send(name)
        if out.note:
            self.state.note(out.note)
        return out

    def set_switch(self, name: str, on: bool | None = None) -> int:
        """Set (on=None: toggle) a switch; returns the new panel byte.

        The panel is not pushed: as in 1990 (TX_SPanel is a request handler) it goes out when
        the vehicle asks, which it does continuously. An unasked RXSPANEL would make the
        vehicle's RX_SPanel start one more request chain that never ends.
        A refused change is noted (the operator's message line) and kept in `refused`.
        """
        s = self.state
        self.refused = None
        old = s.switches
        s.set_switch(name, (not s.switch_on(name)) if on is None else on)
        changed = old ^ s.switches
        refusal = None
        if changed & TKDATA and s.switches & TKDATA and self._vehicle_busy_dumping(self.clock()):
            # The vehicle ignores the panel while it dumps, so this would be no run; and
            # resetting the dump (or the run's desired angles, for a dump not yet started
            # here) would cut the run short, shift its time axis or mislabel it. Refuse the
            # up edge instead.
            d = s.dump
            if self._dump_active():
                refusal = (f"refused: take data while the dump is in progress ({len(d.gauges)}/"
                           f"{len(d.gyros)} of {d.announced}); wait for the file")
            else:
                refusal = ("refused: take data while the vehicle is dumping (its dump has not "
                           "started here yet); wait for the file")
        elif changed & TKDATA and s.switches & TKDATA and self._expect_dump and self._off_sent is None:
            # The last run ended here, but the vehicle has not been answered a panel with
            # take data off yet: it would see take data stay on, one run there where the
            # station counts two, and its dump would carry this run's angles.
            lost = " (the link is lost)" if s.link_lost else ""
            refusal = ("refused: take data: the vehicle has not yet been given take data off "
                       f"for the last run{lost}; wait a moment")
        if refusal is not None:
            s.set_switch("data", False)
            self.refused = refusal
            s.note(refusal)
            return s.switches
        if changed & TKDATA and s.switches & TKDATA:
            # up clock pulse: the step is applied when data taking starts (SPEC §6)
            s.display = False  # WPVSECS.C: the optional display is off during acquisition
            if self._expect_dump:
                # past _run_lost (else refused above): a dump from now on is not that run's
                self._expect_dump = False
                s.note(f"the vehicle never dumped run {self._ended[0]} (it may have "
                       "restarted): its data is lost")
            s.dump = None
            self._run_euler = (s.euler_des[0], s.euler_des[1])
            self._run_started = self.clock()
            self._run_seen = False
            self._run_parts = 0
            self._run_edge = None
            self._run_sends = []
            self._run_link_lost = s.link_lost  # a run started with the link lost: lost during it
            self.send("RXEULER")
            s.note(f"taking data at roll {s.euler_des[0]}° pitch {s.euler_des[1]}°")
        elif changed & 0x10 and s.switches & 0x10:
            # SPEC §3: in zero-reset mode three switches pick the gauge pair to level
            s.note("zero reset: depth switch = level gauge 1 to 2, integral = 4 to 3, "
                   "HC off = 2 to 3; gyro zeros recaptured")
        elif changed & TKDATA:
            s.euler_des = [0, 0]  # down clock pulse: back to (0, 0)
            self.send("RXEULER")
            if not self._run_seen:
                # on and off between two of the vehicle's panel requests, or with no vehicle
                # heard: it never had take data on, so it recorded nothing and will dump nothing
                s.note(self._no_run())
                if self._run_parts:
                    # but it did record the parts it split off: the run has ended, and is
                    # dumped once the part under way (if any) is
                    s.runs_ended += 1
                    if self._dump_active() and s.dump.split == "cut":
                        s.dump.run = s.runs_ended
                    else:
                        s.last_run_dumped = max(s.last_run_dumped, s.runs_ended)
                return s.switches
            self._expect_dump = True
            self._off_sent = None
            s.runs_ended += 1
            self._ended = (s.runs_ended, self._run_euler, self._run_link_lost,
                           self._run_setpoints(), self._run_parts + 1 if self._run_parts else 0)
            s.note("data taking stopped; waiting for the dump")
        return s.switches

    def _no_run(self) -> str:
        """Why the run taken now (take data on since `_run_started`) is none: the vehicle
        was never sent the panel with take data on, so it recorded nothing."""
        on_for = self.clock() - self._run_started
        if self._run_parts:
            return (f"the vehicle ended this run early {noise()} and was not given take data "
                    "on again before it went off: it recorded nothing more")
        if self.state.link_lost:
            return (f"take data was on {on_for:.1f} s, but the vehicle was not heard "
                    "(link lost), so it never saw it: no run")
        return "take data was on too briefly for the vehicle to see it: no run"

    def set_hand_controllers(self, thc=None, rhc=None) -> None:
        """New hand-controller bytes (0–255, 0x80 centre), sent when the vehicle asks (TX_THC,
        TX_RHC; the vehicle polls them while main power is on and they are enabled)."""
        s = self.state
        if thc is not None:
            s.thc = [max(0, min(255, int(v))) for v in thc]
        if rhc is not None:
            s.rhc = [max(0, min(255, int(v))) for v in rhc]

    # ---- receiving ---------------------------------------------------------------------
    def on_message(self, name: str, value: Any, now: float) -> None:
        """Handle one data message from the station's table (decoded by the codec). Once
        the station is leaving (`abandon`) nothing more is handled: the shutdown's line is
        the last word, and a vehicle still dumping what was just saved is no news."""
        if self._closed:
            return
        self.heard(now)
        key = name[2:] if name.startswith("RX") else name
        handler = getattr(self, "_rx_" + key.lower(), None)
        if handler is not None:
            handler(value, now)

    def heard(self, now: float) -> None:
        """Any message at all arrived (requests included): the link is alive.

        When the link is first heard, and again when it is heard after a loss, the station's
        gains go out (RXPGAIN, RXRGAIN, RXIGAIN, RXDPGAIN, as if the operator had entered
        them), so the panel never shows gains the vehicle is not flying: a vehicle starts
        from its own configuration's [gains] (AstroInit's Table 5.2.1 by default), and one
        restarted behind a lost link starts from them again. So do the desired Euler angles
        last sent (a restarted vehicle starts from 0 0, even mid-run) and the camera aperture
        (it starts from iris 0; one set while the link was lost never reached it)."""
        s = self.state
        if self._closed:
            return
        if self.endpoint is not None and (not self._gains_sent or s.link_lost):
            self._gains_sent = True
            self._send_setpoints()
        s.link.last_heard = now
        if s.link_lost:
            s.link_lost = False
            self._restored_at = now
            s.note("link restored")
            if self._recheck is not None:
                self._out("TXSTATS")  # still dumping, or restarted? (no sample asked till then)

    def _send_setpoints(self) -> None:
        """The gains, the desired Euler angles last sent and the camera aperture in force
        (what `i` / `d` last set: the panel's), at link-up and when heard after a loss."""
        for name in GAINS:
            self.send(name)
        self._euler_went(self._euler_sent)
        self._out("RXEULER", self._euler_sent)
        self.send("RXCAMERA")
        g = self.state.gains
        self.state.note(f"sent camera aperture {self.state.iris:02X} and gains "
                        f"P {' '.join(map(str, g.prop))}, D {' '.join(map(str, g.rate))}, "
                        f"I {' '.join(map(str, g.integral))}, depth {' '.join(map(str, g.depth))}; "
                        f"Euler angles {' '.join(map(str, self._euler_sent))}")

    def _rx_shutdn(self, value, now) -> None:
        self.state.note("vehicle sent SHUTDN")

    def _rx_stats(self, value, now) -> None:
        s = self.state
        new = int(value)
        changed = (s.status ^ new) if s.status_known else new
        s.status, s.status_known = new, True
        self._status_at = now
        if changed & LEAKS:
            for bit, box in LEAK_BOXES:
                if changed & bit:
                    s.note(f"Water in {box.capitalize()} Box!" if new & bit else f"{box} box dry")
        if new & DATADUMP:
            if self._dump_active():
                if self._recheck is not None:
                    self._recheck = None  # not restarted: the dump goes on
                    self._outstanding = {"TXPGAUGE": 0, "TXGYROS": 0}
                self._ask_next()  # all samples may be in: a vehicle still dumping wants more
            elif self._expect_dump:
                # our run's dump, announced (RXCOUNT, then the dumping bit, as WPVASTRO.C's
                # main loop sends them); None: its RXCOUNT was lost, asked for
                self._start_dump(self._count_heard, now)
            elif self._count_heard is not None:
                # announced, though no run ended here: with this station's run on and the
                # vehicle recording it, the vehicle ended it itself (line noise); else a run
                # this station did not take, kept under its own name
                self._start_dump(self._count_heard, now, own=False, cut=self._vehicle_recording())
            else:
                # no run ended, no count announced: a vehicle dumping says so with RXCOUNT
                # first; ask for it, and start only if a dumping status follows the answer
                # (line noise would otherwise record live answers as a run)
                s.note("status says dumping, but no dump was announced: asking the vehicle")
                self._out("TXCOUNT")
                self._leftover_asked = True
                return
            self._seen_dumping = True
        else:
            self._idle_at = now
            if self._count_heard is not None and not self._expect_dump and not self._dump_active():
                s.note(f"ignored RXCOUNT {self._count_heard}: no data run has ended, and the "
                       "vehicle's status says it is not dumping")
            self._count_heard = None  # the vehicle is not dumping: that count announced no dump
            self._leftover_asked = False
            if self._dump_active() and (self._seen_dumping or self._all_in()
                                        or self._recheck is not None):
                self._finish_dump()

    def _vehicle_recording(self) -> bool:
        """The vehicle records this station's run: switch 8 is on, the vehicle was sent it,
        and a status heard since then said it was not dumping (a dumping vehicle ignores the
        panel: a dump then is an earlier run's, not a part of this one)."""
        return (bool(self.state.switches & TKDATA) and self._run_seen
                and self._run_edge is not None and self._idle_at > self._run_edge)

    def _all_in(self) -> bool:
        d = self.state.dump
        return self._count_known and min(len(d.gauges), len(d.gyros)) >= d.announced

    def _rx_count(self, value, now) -> None:
        """A dump under way takes the count at once (the answer to its TXCOUNT). Otherwise
        the count starts nothing by itself: a dump starts on the dumping bit that follows
        (`_rx_stats`), with the count heard last, so an answer to an earlier TXCOUNT that a
        vehicle still recording gave (its live count) is not taken for the dump's."""
        if self._dump_active():
            self._start_dump(int(value), now)
            return
        if not self._expect_dump:
            # only a run that ended (or a dump in progress) makes the vehicle send a count
            d = self.state.dump
            if d is not None and d.finished and int(value) == d.announced:
                return  # a late answer to our own TXCOUNT for the dump just written
            # kept until a status says whether the vehicle dumps (_rx_stats): said if not
            self._leftover_joined = self._leftover_asked  # (asked again if answered twice)
        self._count_heard = int(value)

    def _start_dump(self, count: int | None, now: float, own: bool = True,
                    cut: bool = False) -> None:
        """RXCOUNT (count known) or the dumping bit (count asked for with TXCOUNT); `own`:
        of the run this station ended (else a leftover, its desired angles unknown); `cut`
        (with own False): of the run still on here, which the vehicle ended itself."""
        s = self.state
        if not self._dump_active():
            if cut:
                # no run number yet: `wait dump` waits for the rest, dumped when switch 8 goes
                # off (that off numbers this part's run if it records no rest: set_switch)
                self._run_parts += 1
                run, euler, lost, setpoints, split, part = (
                    0, self._run_euler, self._run_link_lost, self._run_setpoints(), "cut",
                    self._run_parts)
                self._run_seen, self._run_edge = False, None
            elif own:
                run, euler, lost, setpoints, part = self._ended
                split = "rest" if part else ""
                if self._off_sent is None:
                    # the vehicle was never sent take data off: it ended the run itself
                    split, part = "cut", part or 1
            else:
                run, euler, lost, setpoints, split, part = 0, (0, 0), False, (), "", 0
                if s.switches & TKDATA:
                    # the vehicle, dumping, ignored the panels sent with this run's take data
                    # on: it records this run from the first one after this dump
                    self._run_seen, self._run_edge = False, None
            s.dump = Dump(announced=count or 0, euler=euler, own=own or cut,
                          joined=not own and self._leftover_joined, run=run,
                          link_lost="run" if lost else "", setpoints=setpoints, split=split,
                          part=part)
            self._recheck = None
            self._leftover_asked = self._leftover_joined = False
            if own:
                self._expect_dump = False
            self._count_heard = None
            self._seen_dumping = False
            self._count_known = False
            self._outstanding = {"TXPGAUGE": 0, "TXGYROS": 0}
            later = f" (its times {UNALIGNED})" if part > 1 else ""
            if split == "rest":
                whose = f" of this run recorded after the vehicle ended it early{later}"
            elif split == "cut":
                tense = "is" if s.switches & TKDATA else "was"
                whose = f" of this run, which the vehicle ended early {noise(tense)}{later}"
            elif own:
                whose = ""
            else:
                whose = (" of a run this station did not start (an earlier station's, or one "
                         "line noise started; desired angles unknown, written as 0 0)")
            s.note(f"dump started: {count if count is not None else '?'} samples{whose}")
        self._dump_activity = now
        if count is None:
            if not self._count_known:
                self._out("TXCOUNT")
            return
        s.dump.announced = count
        self._count_known = True
        self._ask_next()

    def _ask_next(self) -> None:
        """The next sample of both streams (each asked only if none is on its way)."""
        self._next_sample("TXPGAUGE")
        self._next_sample("TXGYROS")

    def _next_sample(self, req: str) -> None:
        """Ask for the next stored sample of one stream (RX_Count / RX_PGauge / RX_Gyros).

        One request at a time per stream: an answer already on its way is not asked for
        again, so a slow link does not fetch samples twice.
        """
        d = self.state.dump
        have = len(d.gauges) if req == "TXPGAUGE" else len(d.gyros)
        # With every sample in, keep asking while the vehicle still says it is dumping: the
        # 1990 vehicle ends its dump only after one answer past the last sample on each
        # stream (WPVASTRO.C: p >= count+1 && g >= count+1), and the 1990 station asked for
        # as long as the dumping bit was set (RX_PGauge, RX_Gyros). Extra answers are dropped.
        extra = have >= d.announced
        if self._recheck is not None:
            return  # the link was lost: first whether the vehicle still dumps (_rx_stats)
        if self._count_known and self._outstanding[req] == 0 and (not extra or self._vehicle_dumping()):
            self._outstanding[req] += 1
            self._out(req)
            if extra and req == "TXPGAUGE":
                self._out("TXSTATS")  # and whether that was the last: the status ends it

    def _vehicle_dumping(self) -> bool:
        s = self.state
        return s.status_known and bool(s.status & DATADUMP)

    def _dump_active(self) -> bool:
        d = self.state.dump
        return d is not None and not d.finished

    def _store(self, req: str, rows: list, value: tuple, now: float) -> None:
        d = self.state.dump
        self._outstanding[req] = max(0, self._outstanding[req] - 1)
        self._dump_activity = now
        if not self._count_known or len(rows) < d.announced:
            rows.append(value)  # answers beyond the announced count are ignored
        self._next_sample(req)

    def _rx_pgauge(self, value, now) -> None:
        s = self.state
        g = tuple(int(v) for v in value)
        if self._dump_active():
            self._store("TXPGAUGE", s.dump.gauges, g, now)
            return
        s.gauges = g
        roll, pitch, depth = self.attitude(g)
        s.attitude = (roll, pitch, depth)
        s.history.append(Sample(now, roll, pitch, depth))

    def _rx_gyros(self, value, now) -> None:
        s = self.state
        g = tuple(int(v) for v in value)
        if self._dump_active():
            self._store("TXGYROS", s.dump.gyros, g, now)
            return
        s.gyros = g

    def _finish_dump(self, cut_short: bool = False) -> bool:
        """Write the dump's complete samples; `cut_short`: the station is stopping before
        the vehicle ended it, so it is partial whatever was announced."""
        s = self.state
        d = s.dump
        d.finished = True
        if self._recheck is not None:
            # the link was lost and the vehicle not heard dumping since: what came after the
            # loss may be a restarted vehicle's live readings, not the dump
            del d.gauges[self._recheck[0]:], d.gyros[self._recheck[1]:]
            self._recheck = None
        if d.own:
            s.last_run_dumped = max(s.last_run_dumped, d.run)  # saved or not, that run is over
        rows = d.complete_samples()
        name = s.data_file or datafile.auto_name(self.data_dir, self.file_pattern)
        if not d.own:
            name = datafile.partial_name(name, "leftover")  # never passes for this station's run
        # A dump that ended before its announced count is kept, but under a name that says
        # so: its count line is what it holds, so as `run.dat` it would look like a whole,
        # shorter run.
        # A run during which the link was lost may hold only what a vehicle restarted behind
        # the loss recorded, and its count cannot tell: it is partial whatever it holds.
        # Neither part of a run the vehicle split (Dump.split) is the whole run.
        partial = (cut_short or bool(d.link_lost) or bool(d.split)
                   or (self._count_known and len(rows) < d.announced))
        if partial:
            name = datafile.partial_name(name)
        csv_problem = ""
        try:
            dat, csv_name = datafile.write_run(name, d.euler, rows, self.period_s, self.attitude,
                                               d.setpoints, raw_gyros=self.raw_gyros)
        except datafile.CsvNotWritten as e:
            # the 1990 file is complete on disk: say exactly what was and was not saved
            dat, csv_name = e.dat, None
            csv_problem = f"; CSV NOT SAVED: cannot write {e.csv_name}: {e.strerror or e.cause}"
        except OSError as e:
            s.save_failures += 1
            self._note_unsaved(f"DATA NOT SAVED: cannot write {name}: {e.strerror or e}")
            return False
        self.files.append((dat, csv_name))
        s.last_file = dat
        s.dumps_done += 1
        s.runs_dumped += d.own and d.split != "cut"
        wanted = datafile.file_pair(name)[0]
        renamed = " (name taken: not overwritten)" if os.path.abspath(dat) != os.path.abspath(wanted) else ""
        where = f"{dat} and {csv_name}" if csv_name else f"{dat} (1990 format only)"
        # the file's line: one that says the CSV was not saved, or holds part of a run the
        # vehicle split, is an unsaved run's (not saved as a whole run)
        note = self._note_unsaved if csv_problem or d.split else s.note
        if partial:
            of = f"{d.announced}" if self._count_known else "?"
            if cut_short:
                why = "the station stopped during its dump"
            elif d.link_lost == "dump":
                why = "the link was lost during the dump"
            elif d.split:
                later = f": times count from this part's first sample, which {UNALIGNED}"
                if d.split == "cut":
                    why = f"the vehicle ended this run early {noise()}"
                    if d.joined:
                        why += "; its first samples went by unseen"
                else:
                    why = f"the rest of a run the vehicle ended early {noise()}"
                if d.part > 1:
                    why += later
            elif d.link_lost == "run":
                why = ("the link was lost during the run, so the vehicle may have restarted "
                       "and recorded only part of it")
            elif d.joined:
                why = ("this station found the dump already under way, so its first samples went "
                       "by unseen; times count from the first sample received")
            else:
                why = ("the dump ended before every announced sample arrived (lost on the line, "
                       "or the vehicle ended it early)")
            note(f"wrote a PARTIAL run, {len(rows)} of {of} samples ({why}), to "
                 f"{where}{renamed}{csv_problem}")
            return True
        short = f" (vehicle announced {d.announced})" if len(rows) != d.announced else ""
        note(f"wrote {len(rows)} samples to {where}{short}{renamed}{csv_problem}")
        return True

    def _note_unsaved(self, text: str) -> None:
        """Log a line saying a run's data was not saved (all of it, its CSV, or as a whole
        run: a part of a run the vehicle split), marked so
        (`state.unsaved_lines`): the headless station repeats it on stderr and fails."""
        s = self.state
        s.note(text)
        s.unsaved_lines += (s.log_total,)

    # ---- leaving -----------------------------------------------------------------------
    def unsaved(self) -> str | None:
        """What would be lost if the station stopped now (None: nothing)."""
        s = self.state
        if self._dump_active():
            d = s.dump
            n = len(d.complete_samples())
            if self._count_known and n >= d.announced:
                return None  # every sample is in: abandon() saves it
            total = str(d.announced) if self._count_known else "?"
            return f"dump in progress ({n} of {total} samples received)"
        if s.switches & TKDATA and not self._run_seen:
            return None  # never sent to the vehicle, which recorded nothing: no run (_no_run)
        if s.switches & TKDATA:
            n = ""
            if self._run_started is not None and self.period_s > 0:
                n = f", about {int((self.clock() - self._run_started) / self.period_s)} samples"
            return f"data run in progress (switch 8 on{n}; the vehicle has not dumped it)"
        if self._expect_dump:
            # (a run the vehicle never saw, switch 8 on and off between two of its panel
            # requests, holds no data to lose: set_switch expects no dump for it)
            return "data run ended but its dump has not started"
        return None

    def abandon(self) -> tuple[str | None, bool]:
        """The station is stopping: save a dump whose samples are all in; say what is lost.

        A dump with every announced sample received is written as usual (the vehicle only had
        its end-of-dump status left to send). A dump cut short keeps the samples received,
        written as a partial run (`NAME_partial.dat`, never looking whole); the rest is lost.
        Take data on that the vehicle was never sent is no run, said as when it goes off.
        Afterwards the protocol handles nothing more (`_closed`): the station is leaving, and
        a vehicle still dumping what was just saved, or falling silent, is no news.
        Returns (a line for the operator or None, whether data was lost: a run not saved,
        or saved without its CSV).
        """
        try:
            return self._abandon()
        finally:
            self._closed = True

    def _abandon(self) -> tuple[str | None, bool]:
        lost = self.unsaved()
        if lost is None and self._dump_active():
            before = self.state.unsaved_lines
            self._finish_dump()
            # lost: not written, or written without its CSV
            return self.state.log[-1], self.state.unsaved_lines != before
        if lost is not None and self._dump_active() and self.state.dump.complete_samples():
            saved = self._finish_dump(cut_short=True)
            if saved:
                return f"DATA INCOMPLETE: {lost}; {self.state.log[-1]}", True
            return f"DATA NOT SAVED: {lost}; {self.state.log[-1]}", True
        if lost is not None:
            return f"DATA NOT SAVED: {lost}", True
        if self.state.switches & TKDATA and self._run_started is not None:
            return self._no_run(), False  # (unsaved: not seen by the vehicle)
        return None, False

    # ---- timers ------------------------------------------------------------------------
    def tick(self, now: float | None = None) -> None:
        """Dump re-requests on a stalled dump, link health, link-loss alarm. Call often.
        Nothing once the station is leaving (`abandon`)."""
        if self._closed:
            return
        now = self.clock() if now is None else now
        s = self.state
        if self._dump_active() and now - self._dump_activity > self.dump_resend_after:
            # nothing for a while: assume the request or its answer was lost
            d = s.dump
            self._dump_activity = now
            if self._recheck is not None:
                self._out("TXSTATS")  # whether the vehicle still dumps, before any sample
            elif not self._count_known:
                self._out("TXCOUNT")
            else:
                self._outstanding = {"TXPGAUGE": 0, "TXGYROS": 0}
                self._ask_next()
                if len(d.gauges) >= d.announced and len(d.gyros) >= d.announced:
                    self._out("TXSTATS")  # all in: ask whether the dump is over
        self._update_link(now)
        heard = s.link.last_heard
        since = now - (self.started if heard is None else heard)
        if since > self.link_lost_after and not s.link_lost:
            s.link_lost = True
            s.note(f"LINK LOST: nothing heard for {since:.1f} s")
            if self._dump_active() and not self._all_in():
                # a vehicle restarted meanwhile ends it early (one with every sample sent
                # has only its end-of-dump status left: that dump is whole)
                s.dump.link_lost = "dump"
                self._recheck = (len(s.dump.gauges), len(s.dump.gyros))
            elif s.switches & TKDATA:
                self._run_link_lost = True

    def _update_link(self, now: float) -> None:
        ep = self.endpoint
        st = getattr(ep, "stats", None)
        if st is None:
            return
        link = self.state.link
        rx = getattr(st, "messages_rx", 0)
        tx = getattr(st, "messages_tx", 0)
        prev = getattr(self, "_rate_mark", None)
        if prev is None or now - prev[0] >= 1.0:
            if prev is not None and now > prev[0]:
                link.rx_rate = (rx - prev[1]) / (now - prev[0])
                link.tx_rate = (tx - prev[2]) / (now - prev[0])
            self._rate_mark = (now, rx, tx)
        link.rx_messages, link.tx_messages = rx, tx
        link.bad_messages = getattr(st, "bad", 0) + getattr(st, "dropped", 0)

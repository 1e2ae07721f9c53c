"""`astro-run`: the operator station (SECS).

    astro-run                         console, flying the built-in simulated vehicle
    astro-run --port /dev/ttyUSB0     console on a real link (any pyserial URL)
    astro-run --headless --script run.txt
    astro-run --headless              keep the link alive, print telemetry until Ctrl-C

User errors (bad option, config, script, port) print one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from collections.abc import Sequence

from astro.cli_support import OneLineParser, UsageError, open_link, run_main, write_output

PROG = "astro-run"

EPILOG = """\
keys (console): i/d camera aperture, s uplink display, o alarm sound, a data file name,
e set Euler angles, t transmit them, p/r/j/l proportional/rate/integral/depth gains,
1-8 switches (power P D zero depth I hc-off data), arrows/PgUp/PgDn THC x/y/z,
shift+arrows RHC roll/pitch, ',' '.' RHC yaw, c centre, Esc or Ctrl-Q quit (twice
while a data run or dump is pending).
Script format and files: docs/station.md.
"""


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog=PROG, description="ASTRO operator station (SECS, thesis §2.3). Without "
                "--port it flies the simulated vehicle in this process over a paced "
                "9600-baud in-memory link, in real time.", epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--port", metavar="URL", help="link to a real vehicle (or astro-vehicle): a "
                   "device (/dev/ttyUSB0, COM3) or any pyserial URL (socket://host:port, a TCP client "
                   "that needs a listener at host:port; rfc2217://…); default [link] port, else "
                   "the built-in simulated vehicle")
    p.add_argument("--config", metavar="FILE", help="TOML configuration file ([station], "
                   "[link], [vehicle], [plant], … sections)")
    p.add_argument("--headless", action="store_true", help="no console: run --script, or keep "
                   "the link alive, and print telemetry lines")
    p.add_argument("--script", metavar="FILE", help="headless script of keys, switch changes "
                   "and waits (format: docs/station.md); needs --headless")
    p.add_argument("--time-scale", metavar="K", type=float, help="run K× faster than real "
                   "time, K in 0.01..1000: station timers and, without --port, the simulated "
                   "vehicle; with --port, to match a vehicle simulated K× faster at the far end "
                   "(tests, demos; default [vehicle] time_scale = 1)")
    p.add_argument("--data-dir", metavar="DIR", help="folder for automatically named data files "
                   "(default [station] data_dir)")
    p.add_argument("--vehicle-log", metavar="FILE", help="append the built-in simulated "
                   "vehicle's event log to FILE (default: discarded in the console, stderr when "
                   "headless); refused with a link (--port), whose vehicle logs itself")
    p.add_argument("--print-config", action="store_true", help="print every configuration key "
                   "with its default as TOML and exit")
    return p


def _configure(args):
    from astro import config as cfgmod

    import astro.station.config  # noqa: F401  registers [station]

    try:
        cfg = cfgmod.load(args.config) if args.config else cfgmod.defaults()
        over: dict = {}
        if args.time_scale is not None:  # its range is [vehicle] time_scale's, checked below
            over["vehicle"] = {"time_scale": args.time_scale}
        if args.data_dir is not None:
            over["station"] = {"data_dir": args.data_dir}
        if over:
            cfg = cfg.with_values(over)
    except cfgmod.ConfigError as e:
        raise UsageError(str(e).replace("override: vehicle.time_scale", "--time-scale")) from None
    if not os.path.isdir(cfg.station.data_dir):
        what = "is not a folder" if os.path.exists(cfg.station.data_dir) else "does not exist"
        raise UsageError(f"data folder {cfg.station.data_dir!r} {what}")
    from .datafile import folder_problem, pattern_problem

    problem = folder_problem(cfg.station.data_dir)
    if problem:
        raise UsageError(f"data folder {cfg.station.data_dir!r} {problem}")
    # Checked now, not at dump time: a run whose file cannot be named would be lost.
    problem = pattern_problem(cfg.station.data_dir, cfg.station.file_pattern)
    if problem:
        raise UsageError(f"[station] file_pattern {cfg.station.file_pattern!r} {problem}")
    return cfg


def _tidy_data_folder(cfg) -> list[str]:
    """Restore or remove what a station killed mid-write left in the data folder (leftovers.py);
    each action is one line on stderr, returned too."""
    from .leftovers import DATA_EXTENSIONS, tidy

    ext = os.path.splitext(cfg.station.file_pattern)[1].lower()
    lines = tidy(cfg.station.data_dir, DATA_EXTENSIONS + ((ext,) if ext else ()))
    for line in lines:
        print(f"{PROG}: {line}", file=sys.stderr)
    return lines


def _engine(cfg, link, clock):
    from .engine import StationEngine, gains_from_config

    st = cfg.station
    return StationEngine(
        link, clock=clock.now, time_scale=clock.scale, wlen=st.wlen, gains=gains_from_config(cfg), poll=st.poll, resend_after=st.resend_after,
        link_lost_after=st.link_lost_after, period_s=cfg.vehicle.period, data_dir=st.data_dir,
        file_pattern=st.file_pattern, counts_per_foot=st.counts_per_foot,
        depth_zero_counts=st.depth_zero_counts, min_answer_interval=st.min_answer_interval,
        raw_gyros=cfg.vehicle.record == "raw",
    )


def run(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.print_config:
        from astro import config as cfgmod

        import astro.station.config  # noqa: F401

        write_output(cfgmod.describe())
        return 0
    if args.script and not args.headless:
        raise UsageError("--script needs --headless")
    cfg = _configure(args)
    steps = None
    if args.script:
        from .script import ScriptError, load

        try:
            steps = load(args.script)
        except ScriptError as e:
            raise UsageError(str(e)) from None
    if not args.headless and not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise UsageError("the console needs a terminal; use --headless (with --script FILE) "
                         "when there is none")
    gamepad = None
    if cfg.station.gamepad and args.headless:
        print(f"{PROG}: warning: [station] gamepad = true is not used with --headless (the "
              "script's thc/rhc steps set the hand controllers)", file=sys.stderr)
    elif cfg.station.gamepad:
        from .gamepad import GamepadError, open_gamepad

        try:
            gamepad = open_gamepad(cfg.station)
        except GamepadError as e:
            raise UsageError(str(e)) from None

    from astro.vehicle.loop import ScaledClock

    clock = ScaledClock(cfg.vehicle.time_scale)
    url = args.port or cfg.link.port
    if url and args.vehicle_log:
        # the vehicle at the far end of a link keeps its own log (astro-vehicle --log)
        raise UsageError("--vehicle-log is the built-in simulated vehicle's log, and with a link "
                         f"({url}) there is none; log on the vehicle (astro-vehicle --log FILE)")
    vehicle = None
    log_stream = None
    log_errors: list[OSError] = []

    def log_failed(e: OSError) -> None:  # once, from the vehicle's thread
        log_errors.append(e)
        print(f"{PROG}: error: cannot write the vehicle log: {e.strerror or e}; the run goes "
              "on, the vehicle unrecorded (exit status 1)", file=sys.stderr)

    if url:
        link = open_link(cfg.link, url, clock)
    else:
        from astro.pivecs import memory_link_pair
        from astro.vehicle import EventLog, Vehicle

        veh_link, link = memory_link_pair(baudrate=cfg.link.baud, clock=clock.now, sleep=clock.sleep)
        if args.vehicle_log:
            try:
                log_stream = open(args.vehicle_log, "a", encoding="utf-8", buffering=1)
            except OSError as e:
                raise UsageError(f"cannot open vehicle log {args.vehicle_log}: {e.strerror}") from None
        elif args.headless:
            log_stream = sys.stderr
        try:
            vehicle = Vehicle(cfg, veh_link, clock=clock,
                              log=EventLog(log_stream, on_error=log_failed))
        except (ImportError, ValueError) as e:
            raise UsageError(f"cannot start the simulated vehicle: {e}") from None
        vehicle.start()

    # Only now that every check has passed (port, gamepad too): a refused start changes
    # nothing on disk.
    tidied = _tidy_data_folder(cfg)
    engine = _engine(cfg, link, clock)
    if not args.headless:  # printed on stderr before the screen took over: show them there too
        for line in tidied:
            engine.state.note(line)
    def leave() -> None:
        _deliver_before_leaving(engine, clock, vehicle, cfg.vehicle.period)

    code = 1
    try:
        if args.headless:
            code = _run_headless(engine, steps, cfg, leave)
        else:
            from .console import SecsConsole

            st = cfg.station
            # the console calls leave() itself, while its link thread still runs: a changed
            # panel goes out only when the vehicle next asks for it
            app = SecsConsole(engine, refresh=st.refresh, chart_span=st.chart_span,
                              jog_step=st.jog_step, bell=st.bell, gamepad=gamepad,
                              before_leaving=leave)
            result = app.run()
            line, _lost = app.exit_report
            if line:
                print(f"{PROG}: {line}", file=sys.stderr)
            code = result if isinstance(result, int) else (app.return_code or 0)
    finally:
        engine.stop()
        if vehicle is not None:
            vehicle.stop()
        try:
            link.close()
        except OSError:
            pass
        if log_stream not in (None, sys.stderr):
            try:
                log_stream.close()
            except OSError as e:  # what was still buffered (already said, if it failed before)
                if not log_errors:
                    log_failed(e)
    # the run is not lost, but the vehicle's record of it is
    return max(code, 1) if log_errors else code


def _deliver_before_leaving(engine, clock, vehicle, period: float) -> None:
    """Let what the station has queued for the vehicle reach it before the link closes: a
    gain or switch given just before `quit` or the script's end was otherwise lost. At most
    DRAIN_LIMIT_S for the line, then (in-process vehicle) one vehicle cycle to read it."""
    if engine.error is not None:  # the link failed: nothing more will go out
        return
    from .engine import DRAIN_LIMIT_S

    try:
        engine.drain()
        if vehicle is not None and engine.sent_within(period):
            # the in-process vehicle reads its line once a cycle; at most DRAIN_LIMIT_S of
            # wall time, so a slowed clock (--time-scale 0.01) does not hold the exit
            time.sleep(min(clock.to_wall(period), DRAIN_LIMIT_S))
    except KeyboardInterrupt:  # a second Ctrl-C (console) cuts the wait short
        pass


def _run_headless(engine, steps, cfg, leave) -> int:
    from .headless import HeadlessRunner

    def output_lost(e, goes_on: bool) -> None:
        then = ("the script goes on, its telemetry discarded" if goes_on
                else "stopping, as without a script the telemetry is all it gives")
        print(f"{PROG}: error: {e}; {then} (exit status 1)", file=sys.stderr)

    def data_lost(line: str) -> None:  # on stderr too, as the last words' DATA NOT SAVED
        print(f"{PROG}: {line}", file=sys.stderr)

    runner = HeadlessRunner(engine, telemetry_interval=cfg.station.telemetry_interval,
                            on_output_lost=output_lost, on_data_lost=data_lost)
    # A handler only sets the runner's flag, acted on at its next poll: raising at once could
    # land inside a lock's holder or a line being written
    sigs = [signal.SIGINT, signal.SIGTERM] + ([signal.SIGHUP] if hasattr(signal, "SIGHUP") else [])
    saved = {sig: signal.getsignal(sig) for sig in sigs}
    try:
        for sig in sigs:
            signal.signal(sig, lambda signum, frame: runner.request_stop(signum))
        code = _headless_body(engine, runner, steps, sigs, leave)
        return 1 if runner.output_lost is not None else code
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


def _headless_body(engine, runner, steps, sigs, leave) -> int:
    engine.run_in_thread()
    try:
        code = runner.run(steps)
    except KeyboardInterrupt:  # a stop signal (the runner's Stopped), or Ctrl-C before it
        # a step already failed or a run already not saved is not undone by stopping
        code = 1 if runner.failures or runner.unsaved else 0
    except RuntimeError as e:  # the link failed: nothing more reaches the vehicle
        print(f"{PROG}: error: {e}", file=sys.stderr)
        _last_words(engine, runner, sigs)
        return 1
    # Stopped by a signal, a `quit` or the script's end
    lost = _last_words(engine, runner, sigs, leave)
    # the exit drain may have written a dump without its CSV (runner.unsaved grew meanwhile)
    return 1 if lost or runner.unsaved else code


def _last_words(engine, runner, sigs, leave=None) -> bool:
    """Leaving headless: a run or dump still pending is not lost silently (a dump with every
    sample in is saved; docs/station.md), whichever way the run ended. True if data was lost."""
    for sig in sigs:
        signal.signal(sig, signal.SIG_IGN)  # a signal must not cut the file write short
    if leave is not None:
        leave()  # the commands of the last steps still reach the vehicle
    runner.print_events()  # what came meanwhile (a dump written during leave(), say)
    line, lost = engine.call(engine.protocol.abandon)
    # the file written, if any, as evt lines; what was not saved of it is in `line`
    runner.print_events(report_unsaved=False)
    if line:
        print(f"{PROG}: {line}", file=sys.stderr)
    return lost


def main(argv: Sequence[str] | None = None) -> None:
    run_main(PROG, run, argv)

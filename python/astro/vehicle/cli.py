"""``astro-vehicle``: the flight software on a serial link, flying the simulator.

User errors (a bad option, a missing or invalid config file, a port that will not open) print
one line ``astro-vehicle: error: …`` and exit with status 2; no traceback. SIGINT/SIGTERM/SIGHUP
stop the loop cleanly (thrusters zero, final STATS line), from the moment ``run`` starts: one
that comes while the backend is made or the port is opening ends the start-up there (the
backend, if made, is still closed); SIGUSR1 writes a STATS line within one loop pass (before
the loop runs it does nothing). The handlers only set flags the loop acts on (_Signals). A
log that cannot be written is reported once on stderr and makes the exit status 1.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from typing import Any, Sequence

from astro.cli_support import OneLineParser, UsageError, open_link, run_main, write_output

PROG = "astro-vehicle"

DESCRIPTION = """\
Run ASTRO's flight software (thesis Appendix A: WPVASTRO.C, ASTROMSG.C) on a PIVECS link.
It reads the sensors, runs the controller core every period (0.40 s, the thesis cycle, by
default), drives the thrusters, answers the station's messages and polls its switch panel and
hand controllers. With --plant sim (the default) the vehicle is the astro_core.Plant simulator.
"""

EPILOG = """\
examples:
  astro-vehicle --port /dev/ttyUSB0
  astro-vehicle --port /dev/pts/7 --time-scale 10 --log vehicle.log
  astro-vehicle --port socket://localhost:7000 --config astro.toml --period 0.05
  astro-vehicle --print-config > astro.toml

configuration: one TOML file shared with the station (sections [vehicle], [link],
[controller], [gains], [plant], ...); see docs/config.md or --print-config. Command-line options
override the file. All durations are in loop seconds: with --time-scale K the loop's clock
(period, link watchdog) and the built-in simulator run K times faster than the wall clock; a
--backend board does not (K other than 1 with --backend is warned about, --seed refused).

log: plain lines "<loop s> <wall s> <EVENT> <details>" (START, SWITCH, EULER, GAINS, DATA,
DUMP, FAILSAFE, LEAK, SENSOR, STATS, STOP, ...), to --log FILE (appended) or standard error.

exit status: 0 after a clean stop (SIGINT, SIGTERM, SIGHUP, --duration), 2 on a usage or
configuration error, 1 if the link fails while running, the backend's close fails or the
log cannot be written.
"""


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog=PROG, description=DESCRIPTION, epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--port", metavar="URL",
                   help="the link: a device (/dev/ttyUSB0, /dev/pts/N) or any pyserial URL "
                        "(socket://host:port, rfc2217://host:port, loop://); default [link] port")
    plant = p.add_mutually_exclusive_group()  # usage: [--plant {sim} | --backend MODULE:CALLABLE]
    plant.add_argument("--plant", choices=("sim",),
                       help="what the flight software flies: 'sim' = astro_core.Plant, the "
                            "default (the only plant this program drives; real hardware plugs "
                            "in through --backend or astro.vehicle.backends.Board, see "
                            "docs/vehicle.md)")
    plant.add_argument("--backend", metavar="MODULE:CALLABLE",
                       help="instead of --plant: import MODULE and call CALLABLE(config) for "
                            "an astro.vehicle.backends.Backend — the seam where a real ADC/PWM "
                            "board plugs in (docs/vehicle.md)")
    p.add_argument("--time-scale", metavar="K", type=float,
                   help="run the loop's clock (period, link watchdog, every duration) and the "
                        "built-in simulator K times faster than real time; a --backend board "
                        "does not speed up, so K other than 1 there is warned about (default "
                        "[vehicle] time_scale = 1)")
    p.add_argument("--config", metavar="FILE", help="TOML configuration file")
    p.add_argument("--log", metavar="FILE", help="append the event log to FILE (default stderr)")
    p.add_argument("--period", metavar="S", type=float,
                   help="control period in loop seconds (default [vehicle] period = 0.40; "
                        "0.005 = 200 Hz)")
    p.add_argument("--seed", metavar="N", type=int, help="the built-in simulator's seed (default "
                   "[plant] seed); refused with --backend, which has no use for it")
    p.add_argument("--duration", metavar="S", type=float,
                   help="stop S loop seconds after the loop starts: the cycles that start "
                        "before S run, then it stops at S without waiting for the next "
                        "cycle (default: run until SIGINT/SIGTERM)")
    p.add_argument("--print-config", action="store_true",
                   help="print every configuration key with its default and allowed range "
                        "as a TOML file, and exit")
    return p


def _configure(args: argparse.Namespace):
    from astro import config as cfgmod

    try:
        cfg = cfgmod.load(args.config) if args.config else cfgmod.defaults()
        over: dict[str, dict] = {"vehicle": {}, "plant": {}}
        if args.time_scale is not None:
            over["vehicle"]["time_scale"] = args.time_scale
        if args.period is not None:
            over["vehicle"]["period"] = args.period
        if args.seed is not None:
            over["plant"]["seed"] = args.seed
        cfg = cfg.with_values(over)
    except cfgmod.ConfigError as e:
        msg = str(e).replace("override: vehicle.time_scale", "--time-scale") \
                    .replace("override: vehicle.period", "--period") \
                    .replace("override: plant.seed", "--seed")
        raise UsageError(msg) from None
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration {args.duration} must be a number of seconds > 0")
    return cfg


def _open_log(path: str | None):
    if path is None:
        return sys.stderr
    try:
        return open(path, "a", encoding="utf-8", buffering=1)
    except OSError as e:
        raise UsageError(f"cannot open log file {path}: {e.strerror}") from None


def _check_backend_options(args: argparse.Namespace, cfg) -> None:
    """What --backend makes meaningless: --seed is the built-in simulator's, refused as
    --plant is; a time scale other than 1 only warned about, since a backend may be a
    simulator of the user's (a real board does not run faster)."""
    if args.seed is not None:
        raise UsageError("--seed is the built-in simulator's (--plant sim); not allowed with "
                         "--backend")
    k = cfg.vehicle.time_scale
    if k != 1:
        print(f"{PROG}: warning: time scale {k:g} with --backend runs the loop {k:g}× real "
              "time; right only if the backend simulates the vehicle, not for a real board",
              file=sys.stderr)


def _load_backend(spec: str, cfg):
    import importlib

    from .backends import Backend

    mod_name, sep, attr = spec.partition(":")
    if not sep or not mod_name or not attr:
        raise UsageError(f"--backend {spec!r} must look like MODULE:CALLABLE")
    try:
        module = importlib.import_module(mod_name)
    except ImportError as e:
        raise UsageError(f"--backend: cannot import {mod_name}: {e}") from None
    except Exception as e:  # the module's own fault (SyntaxError, a raising top level, ...)
        raise UsageError(f"--backend: cannot import {mod_name}: {type(e).__name__}: {e}") \
            from None
    try:
        factory = getattr(module, attr)
    except AttributeError:
        raise UsageError(f"--backend: {mod_name} has no {attr}") from None
    try:
        backend = factory(cfg)
    except Exception as e:
        raise UsageError(f"--backend: {spec}(config) failed: {type(e).__name__}: {e}") from None
    if not isinstance(backend, Backend):
        raise UsageError(f"--backend: {spec}(config) returned {type(backend).__name__}, "
                         "not an astro.vehicle.backends.Backend")
    return backend


class _Interrupted(KeyboardInterrupt):
    """A stop signal before the loop runs: ends the start-up where it is (a KeyboardInterrupt,
    so no ``except Exception`` on the way, a backend factory's or pyserial's, swallows it)."""


class _Signals:
    """SIGINT, SIGTERM and SIGHUP stop the vehicle; SIGUSR1 writes a STATS line. Installed
    before anything slow (the backend, the port, the log), so none of them kills the process
    uncleanly: until a vehicle runs, a stop signal raises :class:`_Interrupted`; then it stops
    the loop. A SIGHUP already ignored at start (``nohup``) stays ignored. ``restore()`` puts
    the previous handlers back.

    A handler runs in the main thread between two of its bytecodes, wherever the loop is, so
    once a vehicle runs it takes no lock and writes nothing: it only sets a flag, and
    :meth:`attend` (run by the loop every pass, :meth:`watch`) stops the loop or writes the
    STATS line from ordinary code. Logging from the handler itself waited forever on the
    EventLog lock when the signal landed in a log write (the loop stopped with thrust applied,
    its link watchdog with it); ``Event.set`` takes a lock too (a second signal during the
    first handler's ``set``)."""

    def __init__(self) -> None:
        self.vehicle: Any = None  # the Vehicle, once made
        self.signum: int | None = None  # the stop signal received, if any
        self.stats_wanted = False  # a SIGUSR1 not yet answered
        self._saved: dict[int, Any] = {}
        names = ["SIGINT", "SIGTERM"]
        if hasattr(signal, "SIGHUP") and signal.getsignal(signal.SIGHUP) != signal.SIG_IGN:
            names.append("SIGHUP")
        for name in names:
            self._install(getattr(signal, name), self._stop)
        if hasattr(signal, "SIGUSR1"):
            self._install(signal.SIGUSR1, self._stats)

    def _install(self, signum: int, handler) -> None:
        try:
            self._saved[signum] = signal.signal(signum, handler)
        except ValueError:  # not the main thread (run() called from a thread): no handlers
            pass

    def _stop(self, signum, frame) -> None:
        self.signum = signum  # a plain store: no lock, nothing that can wait
        if self.vehicle is None:
            raise _Interrupted

    def _stats(self, signum, frame) -> None:
        if self.vehicle is not None:
            self.stats_wanted = True

    def watch(self, vehicle) -> None:
        """From now on signals act on ``vehicle``: its loop calls :meth:`attend` before each
        cycle and each wait, so a flag set by a handler is acted on within one pass (at most
        a period); a stop that came before the loop starts stops it at its first pass."""
        vehicle.loop.on_pass = self.attend
        self.vehicle = vehicle

    def attend(self) -> None:
        """Act on what the handlers flagged, from the loop's own code (locks are safe here)."""
        v = self.vehicle
        if v is None:
            return
        if self.stats_wanted:
            self.stats_wanted = False
            v.log("STATS", v.loop_stats().line())
        if self.signum is not None and not v.loop.stopped:
            v.loop.stop()

    def restore(self) -> None:
        for signum, handler in self._saved.items():
            try:
                signal.signal(signum, handler)
            except (ValueError, TypeError):
                pass


def run(argv: Sequence[str] | None = None) -> int:
    signals = _Signals()
    try:
        return _run(argv, signals)
    except _Interrupted:
        name = signal.Signals(signals.signum).name if signals.signum else "a signal"
        print(f"{PROG}: stopped by {name} before the loop started", file=sys.stderr)
        return 0
    finally:
        signals.restore()


def _run(argv: Sequence[str] | None, signals: _Signals) -> int:
    args = build_parser().parse_args(argv)
    if args.print_config:
        from astro import config as cfgmod

        write_output(cfgmod.describe())
        return 0
    cfg = _configure(args)
    url = args.port or cfg.link.port
    if not url:
        raise UsageError("no link: give --port URL (or [link] port in the config file)")

    from .backends import SimBackend
    from .loop import ScaledClock

    clock = ScaledClock(cfg.vehicle.time_scale)
    if args.backend:
        _check_backend_options(args, cfg)
    backend = _load_backend(args.backend, cfg) if args.backend else None
    if backend is None:
        try:
            backend = SimBackend.from_config(cfg.plant, cfg.vehicle.period)
        except (ImportError, AttributeError, ValueError, TypeError) as e:
            raise UsageError(f"cannot start the simulator (--plant sim): {e}") from None
    code = 1
    try:
        code = _fly(args, cfg, url, clock, backend, signals)
    finally:
        closed = _close_backend(backend)
    # a board whose close failed may not have released its thrusters and power: say so in
    # the exit status too
    return code if closed else max(code, 1)


def _close_backend(backend) -> bool:
    """Backend.close() on every way out, after the vehicle has zeroed the thrusters and
    switched main power off; a backend without ``close`` has nothing to release. False if
    close raised (reported on stderr)."""
    close = getattr(backend, "close", None)
    if not callable(close):
        return True
    try:
        close()
    except Exception as e:
        print(f"{PROG}: error: backend close failed: {type(e).__name__}: {e}", file=sys.stderr)
        return False
    return True


def _log_failed(e: OSError) -> None:
    print(f"{PROG}: error: cannot write the log: {e.strerror or e}; the run goes on "
          "unrecorded (exit status 1)", file=sys.stderr)


def _fly(args, cfg, url, clock, backend, signals: _Signals) -> int:
    """Open the link and the log, then run the vehicle until it stops (exit status)."""
    from .eventlog import EventLog
    from .flight import Vehicle

    link = open_link(cfg.link, url, clock)
    try:
        stream = _open_log(args.log)
        log = EventLog(stream, on_error=_log_failed)
        vehicle = Vehicle(cfg, link, backend, clock=clock, log=log)
        # from here a stop signal stops the loop (a hang-up too: the ssh session to the
        # vehicle computer dropped), thrusters to zero and power off
        signals.watch(vehicle)
        log("START", f"link {url}" + (f", config {cfg.source}" if cfg.source else "")
            + f", pid {os.getpid()}")
        code = 0
        try:
            # in the loop itself, not a timer started before it: a timer's stop was seen only
            # at the next cycle deadline (up to a period late) and counted from before the loop
            vehicle.run(duration=args.duration)
        except OSError as e:
            log("ERROR", f"link failed: {e}")
            print(f"{PROG}: error: link failed: {e}", file=sys.stderr)
            code = 1
        if vehicle.discarded and args.log is not None:
            # said on stderr too, as the other warnings are (with no --log the log is stderr)
            print(f"{PROG}: warning: {vehicle.discarded}", file=sys.stderr)
        # the run is not lost, but its record is
        return max(code, 1) if log.write_error is not None else code
    finally:
        try:
            link.close()
        except OSError:
            pass


def main(argv: Sequence[str] | None = None) -> None:
    run_main(PROG, run, argv)

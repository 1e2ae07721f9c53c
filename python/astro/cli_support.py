"""What the command-line programs share: one-line user errors, output any terminal can
take, program output that fails in one line, and opening the configured link.

A user's mistake (a bad flag, a bad configuration value, a port that does not open) is
reported as one line and exit status 2, never as a traceback. Program output (a printed
config, a list, decoded messages) goes through :func:`write_output`: a reader that closed
the pipe (``| head``, ``| true``) ends the program quietly with status 0, as
examples/fly_recorded.py does; any other failure (``> /dev/full``, a closed stdout ``>&-``)
is one line ``prog: error: cannot write …`` and status 1.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence


class UsageError(Exception):
    """A mistake of the user's: reported as one line, exit status 2."""


class _ExactOptions(argparse.ArgumentParser):
    """Options only as documented: no prefixes (``--per`` for ``--period``), which a later
    option could make mean something else or ambiguous in a script written today."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def _print_message(self, message, file=None):
        # argparse drops a failed write of --help or --version (exit 0 with nothing shown);
        # stdout's text goes through write_output so that failure is reported as any other
        # program output's is. Other streams keep argparse's behaviour.
        if file is not None and file is not sys.stdout:
            return super()._print_message(message, file)
        if message:
            try:
                write_output(message)
            except OutputError as e:
                sys.exit(output_failed(self.prog, e))


class OneLineParser(_ExactOptions):
    """An argument parser whose errors are :class:`UsageError` (one line, no usage dump)."""

    def error(self, message: str):
        raise UsageError(message)


class ExitingParser(_ExactOptions):
    """An argument parser whose errors print one line and exit with status 2 (no usage
    dump), for a ``main`` that returns its status so a test can call it; subcommand parsers
    are of this class too."""

    def error(self, message: str):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def at_least(flag: str, minimum: int, why: str) -> Callable[[str], int]:
    """An argparse ``type``: an integer >= ``minimum``, else one line naming ``flag``
    (``--budget must be >= 0 (evaluations per stage), got -1``)."""

    def parse(s: str) -> int:
        try:
            v = int(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} must be an integer, got {s!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"{flag} must be >= {minimum} ({why}), got {v}")
        return v

    return parse


def tolerant_output(*streams) -> None:
    """Let ``streams`` (default stdout and stderr) print what their encoding cannot show.

    A stream that raises on an unencodable character (``errors="strict"``, e.g. stdout under
    ``PYTHONIOENCODING=ascii`` or a latin-1 terminal) is switched to ``errors="replace"``, so
    an en dash prints as ``?`` instead of ending the program with a traceback after its work
    is done.  A stream that already has a lenient handler (stderr's ``backslashreplace``) or
    cannot be reconfigured (not a text file) is left as it is.
    """
    for stream in streams or (sys.stdout, sys.stderr):
        if getattr(stream, "errors", None) == "strict" and hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="replace")


class OutputError(Exception):
    """Program output could not be written: ``broken_pipe`` when the reader went away."""

    def __init__(self, message: str, broken_pipe: bool = False):
        super().__init__(message)
        self.broken_pipe = broken_pipe


def output_problem(e: BaseException) -> str:
    """What went wrong writing output, in a few words (``No space left on device``)."""
    if isinstance(e, OSError):
        return e.strerror or str(e)
    return str(e) or type(e).__name__


def write_output(text: str, stream=None) -> None:
    """Write ``text`` to ``stream`` (default: stdout, looked up now) and flush it.

    :class:`OutputError` if it cannot: stdout closed (None), a closed pipe (``broken_pipe``),
    a full disk or any other OSError, a closed file (ValueError)."""
    out = sys.stdout if stream is None else stream
    if out is None:
        raise OutputError("cannot write to standard output: it is closed")
    try:
        out.write(text)
        out.flush()
    except BrokenPipeError:
        raise OutputError("cannot write to standard output: the reader closed the pipe",
                          broken_pipe=True) from None
    except (OSError, ValueError) as e:
        raise OutputError(f"cannot write to standard output: {output_problem(e)}") from None


def discard_stdout() -> None:
    """Point stdout's file descriptor at the null device, so what is still buffered does not
    fail again (``Exception ignored … BrokenPipeError``) when Python exits."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # None, closed, or not a real file
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except OSError:
        pass


class LosableOutput:
    """Program output that may be lost without losing the program's work: each call writes
    through :func:`write_output` (to ``stream``, default stdout looked up at each call) until
    one fails; from then on output is dropped and the first failure kept (``lost``, also
    passed once to ``on_lost``), so a fit still writes its result file, astro-plot still
    saves every figure and a headless script still does its data work. ``status(prog)``:
    None while nothing was lost, else what :func:`output_failed` returns for it."""

    def __init__(self, stream=None, on_lost: Callable[[OutputError], None] | None = None) -> None:
        self.stream = stream
        self.on_lost = on_lost
        self.lost: OutputError | None = None

    def __call__(self, text: str) -> None:
        if self.lost is None:
            try:
                write_output(text, self.stream)
            except OutputError as e:
                self.lost = e
                if self.on_lost is not None:
                    self.on_lost(e)

    def status(self, prog: str) -> int | None:
        return None if self.lost is None else output_failed(prog, self.lost)


def output_failed(prog: str, e: OutputError) -> int:
    """The exit status for an :class:`OutputError`: 0 and nothing said for a closed pipe
    (the reader has what it wanted), else one line on stderr and 1."""
    discard_stdout()
    if e.broken_pipe:
        return 0
    if sys.stderr is not None:
        try:
            print(f"{prog}: error: {e}", file=sys.stderr)
        except (OSError, ValueError):
            pass
    return 1


def run_main(prog: str, run: Callable[[Sequence[str] | None], int],
             argv: Sequence[str] | None = None) -> None:
    """Run a program's ``run(argv)`` and exit: 2 with one line for a UsageError, 0 on Ctrl-C,
    an :class:`OutputError` as :func:`output_failed` says. Output that the terminal's
    encoding cannot show is replaced (``tolerant_output``)."""
    tolerant_output()
    try:
        code = run(argv)
    except UsageError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        code = 2
    except OutputError as e:
        code = output_failed(prog, e)
    except KeyboardInterrupt:
        code = 0
    sys.exit(code)


def open_link(link_cfg, url: str, clock):
    """Open ``url`` (any pyserial URL) with the ``[link]`` settings, paced if ``pace`` is set.

    ``clock`` is the program's (scaled) clock: ``clock.now()`` and ``clock.scale``.
    """
    import serial

    from astro.pivecs import open_serial
    from astro.pivecs.links import LinkError
    from astro.vehicle.pacing import PacedLink

    parity = {"none": serial.PARITY_NONE, "odd": serial.PARITY_ODD,
              "even": serial.PARITY_EVEN}[link_cfg.parity]
    try:
        link = open_serial(url, baudrate=link_cfg.baud, parity=parity,
                           stopbits=link_cfg.stopbits, clock=clock.now)
    except (LinkError, ValueError) as e:
        raise UsageError(str(e)) from None
    if link_cfg.pace:
        bits = 1 + 8 + (0 if parity == serial.PARITY_NONE else 1) + link_cfg.stopbits
        link = PacedLink(link, link_cfg.baud, bits, clock=clock.now,
                         wall_per_clock=1.0 / clock.scale)
    return link

"""The headless script format (`astro-run --headless --script FILE`; docs/station.md).

One step per line; `#` starts a comment. Times are station seconds (scaled by --time-scale).

    switch NAME on|off|toggle     NAME: power p d zero depth i hcoff data
    key K [VALUES...]             a Table 2.3.1 key with its input: key e 45 0, key p 8 8 8,
                                  key a run1.dat, key t, key s, key i (not esc: write quit);
                                  key a takes one word: script names hold no spaces
    thc X Y Z                     translational hand controller, offsets from centre −128…127
    rhc ROLL PITCH YAW            rotational hand controller, offsets from centre −128…127
    wait SECONDS                  let the link run
    wait heard [TIMEOUT]          until the vehicle has answered (default 30 s)
    wait dump [TIMEOUT]           until the dump of the last data run this script ended is
                                  written to disk (default 300 s; a leftover dump of an
                                  earlier station's run does not count)
    wait roll|pitch|depth LO HI [TIMEOUT]
                                  until that quantity (°, °, ft) is within LO…HI (default 60 s)
    print                         print a telemetry line now
    quit                          stop here (the end of the script does the same)

Every line is checked before anything runs: a mistake is reported with its line number.
A key that leaves the station (esc, ctrl-q) is such a mistake: it would end the script
silently, with exit status 0, skipping every step after it; `quit` says so plainly.
"""

from __future__ import annotations

from dataclasses import dataclass

from astro.scalars import shortened

from .commands import (COMMANDS, CommandError, decimal_number, parse_file_name, parse_values,
                       whole_number)
from .state import SWITCH_BITS


class ScriptError(ValueError):
    """A script line that cannot be run; the message names the file, line and problem."""


@dataclass(frozen=True)
class Step:
    line: int
    verb: str  # switch key thc rhc wait print quit
    args: tuple = ()


VERBS = ("switch", "key", "thc", "rhc", "wait", "print", "quit")
QUANTITIES = ("roll", "pitch", "depth")
DEFAULT_TIMEOUTS = {"heard": 30.0, "dump": 300.0, "roll": 60.0, "pitch": 60.0, "depth": 60.0}
# The console's leave keys (Esc, Ctrl-Q) as a script might spell them: refused up front, since
# in a script they would end the run silently (exit 0) and skip the rest of it.
LEAVE_KEYS = ("esc", "escape", "ctrl-q", "ctrl+q", "^q")


def _num(tok: str, what: str) -> float:
    """A time or bound: a decimal number in ASCII (commands.decimal_number)."""
    return decimal_number(tok, what)


def _timeout(toks: list[str], at: int, what: str) -> float:
    """The optional TIMEOUT at toks[at] (else the default for `what`), checked as `wait
    SECONDS` is: a negative one would only fail at run time, after the steps before it ran."""
    if len(toks) <= at:
        return DEFAULT_TIMEOUTS[what]
    t = _num(toks[at], "timeout")
    if t < 0:
        raise ValueError(f"wait {what} timeout {t:g} is negative")
    return t


def _offsets(toks: list[str], names: tuple[str, ...]) -> tuple[int, ...]:
    if len(toks) != 3:
        raise ValueError(f"needs 3 offsets ({' '.join(names)}), got {len(toks)}")
    out = []
    for n, t in zip(names, toks):
        v = whole_number(t, n)
        if not -128 <= v <= 127:
            raise ValueError(f"{n} {shortened(str(v))} is outside −128…127")
        out.append(v)
    return tuple(out)


def _parse_line(verb: str, toks: list[str]) -> tuple:
    if verb == "switch":
        if len(toks) != 2:
            raise ValueError("usage: switch NAME on|off|toggle")
        name, how = toks[0].lower(), toks[1].lower()
        if name not in SWITCH_BITS:
            raise ValueError(f"unknown switch {name!r}; switches are {', '.join(SWITCH_BITS)}")
        if how not in ("on", "off", "toggle"):
            raise ValueError(f"switch state {how!r} must be on, off or toggle")
        return (name, how)
    if verb == "key":
        if not toks:
            raise ValueError("usage: key K [VALUES...]")
        if toks[0].lower() in LEAVE_KEYS:
            raise ValueError(f"key {toks[0]} would leave the station and skip the rest of the "
                             "script; write quit to stop here")
        k = toks[0]
        cmd = COMMANDS.get(k)
        if cmd is None:
            raise ValueError(f"unknown key {toks[0]!r}; keys are {' '.join('idsoaetprjl')} "
                             "(write quit to stop)")
        rest = " ".join(toks[1:])
        try:
            if cmd.takes_name:
                if len(toks) > 2:
                    # words are split on white space (no quoting): `key a run.dat extra` would
                    # silently name "run.dat extra"; a name with spaces is typed at the console
                    raise ValueError(f"key {k} takes one file name, got {len(toks) - 1} words "
                                     f"({rest!r}); a script name cannot hold spaces (type it "
                                     "at the console's a prompt)")
                return (k, parse_file_name(rest))
            if cmd.fields:
                parse_values(cmd, rest)
                return (k, rest)
        except CommandError as e:
            raise ValueError(str(e)) from None
        if toks[1:]:
            raise ValueError(f"key {k} takes no values")
        return (k, None)
    if verb in ("thc", "rhc"):
        names = ("x", "y", "z") if verb == "thc" else ("roll", "pitch", "yaw")
        return _offsets(toks, names)
    if verb == "wait":
        if not toks:
            raise ValueError("usage: wait SECONDS | wait heard|dump [TIMEOUT] | wait roll|pitch|depth LO HI [TIMEOUT]")
        what = toks[0].lower()
        if what in ("heard", "dump"):
            if len(toks) > 2:
                raise ValueError(f"usage: wait {what} [TIMEOUT]")
            return (what, _timeout(toks, 1, what))
        if what in QUANTITIES:
            if len(toks) not in (3, 4):
                raise ValueError(f"usage: wait {what} LO HI [TIMEOUT]")
            lo, hi = _num(toks[1], "low bound"), _num(toks[2], "high bound")
            if lo > hi:
                raise ValueError(f"low bound {lo:g} is above high bound {hi:g}")
            return (what, lo, hi, _timeout(toks, 3, what))
        if len(toks) != 1:
            raise ValueError("usage: wait SECONDS")
        s = _num(toks[0], "wait")
        if s < 0:
            raise ValueError(f"wait {s:g} is negative")
        return ("time", s)
    if toks:
        raise ValueError(f"{verb} takes no arguments")
    return ()


def parse(text: str, source: str = "<script>") -> list[Step]:
    """All steps of a script; raises ScriptError naming `source` and the line."""
    steps = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        toks = line.split()
        verb = toks[0].lower()
        if verb not in VERBS:
            raise ScriptError(f"{source}:{n}: unknown step {toks[0]!r}; steps are {', '.join(VERBS)}")
        try:
            args = _parse_line(verb, toks[1:])
        except ValueError as e:
            raise ScriptError(f"{source}:{n}: {e}") from None
        steps.append(Step(n, verb, args))
    return steps


def load(path: str) -> list[Step]:
    """Parse the script file at `path`; a missing or non-UTF-8 file is a ScriptError too.
    A byte-order mark at the start (Windows Notepad writes one) is dropped (utf-8-sig)."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read()
    except OSError as e:
        raise ScriptError(f"cannot read script {path}: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise ScriptError(f"cannot read script {path}: not UTF-8 text") from None
    return parse(text, path)

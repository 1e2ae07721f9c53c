"""Keyboard commands of Table 2.3.1 (WPVSECS.C main loop, SECSFUNS.C In*Gain).

A command either acts at once (i d s o t ESC) or asks for values (a e p r j l). Input is
validated before anything changes: gains 0–255, roll −180…180°, pitch −90…90°, whole
numbers only, in ASCII (`whole_number`; a script's times: `decimal_number`). SPEC defect 1: the listing binds `r` twice; here `t` transmits the Euler
angles and `r` sets the rate gains, as Table 2.3.1 says.

`execute` returns the names of the messages (from the vehicle's table, PVASTRO.MSG) that
must now be sent; `protocol` builds their bytes from the state.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

from astro.scalars import shortened

from .state import IRIS_MAX, TKDATA, StationState


class CommandError(ValueError):
    """Operator input that was refused; the message says what was wrong."""


@dataclass(frozen=True)
class Field:
    """One value a command asks for: name, inclusive range, unit."""

    name: str
    lo: int
    hi: int
    unit: str = ""


_GAIN = (0, 255)


def _gains(*names: str) -> tuple[Field, ...]:
    return tuple(Field(n, *_GAIN) for n in names)


@dataclass(frozen=True)
class Command:
    key: str
    text: str  # Table 2.3.1 wording
    fields: tuple[Field, ...] = ()
    takes_name: bool = False  # `a`: a file name instead of numbers

    @property
    def prompt(self) -> str:
        if self.takes_name:
            return "Output filename"
        parts = [f"{f.name} {f.lo}…{f.hi}{f.unit}" for f in self.fields]
        return f"{self.text}: " + ", ".join(parts)

    @property
    def needs_input(self) -> bool:
        return self.takes_name or bool(self.fields)


ESC = "escape"

COMMANDS: dict[str, Command] = {
    c.key: c
    for c in (
        Command("i", "Increment camera light aperture (darker)"),
        Command("d", "Decrement camera light aperture (lighter)"),
        Command("s", "Show command and uplink data display"),
        Command("o", "Leak sensor on/off beep toggle"),
        Command("a", "Acquire (input) data file name", takes_name=True),
        Command(
            "e",
            "Set Euler angles",
            (Field("roll", -180, 180, "°"), Field("pitch", -90, 90, "°")),
        ),
        Command("t", "Transmit Euler angles"),
        Command("p", "Set proportional gains", _gains("roll", "pitch", "yaw")),
        Command("r", "Set rate (derivative) gains", _gains("roll", "pitch", "yaw")),
        Command("j", "Set integral (j) gains", _gains("roll", "pitch")),
        Command("l", "Set depth (level) gains", _gains("x", "y", "z")),
        Command(ESC, "Leave the station"),
    )
}


@dataclass
class Outcome:
    """What a command did: messages to send (vehicle-table names) and a note for the operator."""

    sends: tuple[str, ...] = ()
    note: str = ""
    quit: bool = False


# The operator's numbers, ASCII only: int() and float() would also take digit groups (`1_0`),
# other scripts' digits (`٣`, `３`) and, for float, exponents and inf / nan.
_WHOLE = re.compile(r"[+-]?[0-9]+")
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)")


def whole_number(tok: str, name: str) -> int:
    """`tok` as a whole number, `[+-]?[0-9]+` in ASCII; CommandError naming `name` if not.
    Every place that reads the operator's whole numbers (the prompts, a script's key values
    and hand-controller offsets) uses this one."""
    if not _WHOLE.fullmatch(tok):
        raise CommandError(f"{name} {shortened(tok)!r} is not a whole number")
    try:
        return int(tok)
    except ValueError:  # more digits than int() converts (4300 by default)
        raise CommandError(f"{name} {shortened(tok)} has too many digits") from None


def decimal_number(tok: str, name: str) -> float:
    """`tok` as a decimal number (`2`, `2.5`, `.5`, `-10`; ASCII, no exponent, no inf or
    nan, not so long it overflows to inf: 400 nines); CommandError naming `name` if not. A
    script's times and bounds use this one."""
    if not _DECIMAL.fullmatch(tok):
        raise CommandError(f"{name} {shortened(tok)!r} is not a number")
    value = float(tok)
    if not math.isfinite(value):
        raise CommandError(f"{name} {shortened(tok)!r} is too large")
    return value


def parse_values(cmd: Command, text: str) -> tuple[int, ...]:
    """Parse `text` ("8 8 10" or "8,8,10") into the command's validated integers."""
    tokens = text.replace(",", " ").split()
    names = " ".join(f.name for f in cmd.fields)
    if len(tokens) != len(cmd.fields):
        raise CommandError(
            f"'{cmd.key}' needs {len(cmd.fields)} whole numbers ({names}), got {len(tokens)}"
        )
    values = []
    for f, tok in zip(cmd.fields, tokens):
        v = whole_number(tok, f.name)
        if not f.lo <= v <= f.hi:
            raise CommandError(f"{f.name} {shortened(str(v))} is outside {f.lo}…{f.hi}{f.unit}")
        values.append(v)
    return tuple(values)


def parse_file_name(text: str) -> str:
    """Validate a data file name from `a`: not empty, not a directory, a name before its
    extension and not hidden (datafile.stem_problem), its folder exists and takes new files,
    and files of that name can be created there (datafile.name_problem: not too long)."""
    name = text.strip()
    if not name:
        raise CommandError("file name is empty")
    if "\x00" in name:
        raise CommandError("file name contains a NUL byte")
    if os.path.isdir(name):
        raise CommandError(f"{name!r} is a directory, not a file name")
    from .datafile import folder_problem, name_problem, stem_problem

    problem = stem_problem(name)
    if problem:
        raise CommandError(f"file name {name!r} {problem}")
    folder = os.path.dirname(name) or "."
    if not os.path.isdir(folder):
        raise CommandError(f"folder {folder!r} does not exist")
    problem = folder_problem(folder)
    if problem:
        raise CommandError(f"folder {folder!r} {problem}")
    problem = name_problem(name)
    if problem:
        raise CommandError(f"file name {name!r} {problem}")
    return name


def execute(state: StationState, key: str, text: str | None = None) -> Outcome:
    """Run command `key` on `state`; `text` holds the typed values for a e p r j l.

    Raises CommandError (nothing changed) for an unknown key, missing or invalid input.
    """
    cmd = COMMANDS.get(key)
    if cmd is None:
        raise CommandError(f"unknown command key {key!r}; keys are {' '.join(COMMANDS)}")
    if cmd.needs_input and text is None:
        raise CommandError(f"'{key}' needs input: {cmd.prompt}")

    if key == ESC:
        state.quit = True
        return Outcome(note="leaving", quit=True)
    if key in ("i", "d"):
        step = 1 if key == "i" else -1
        state.iris = max(0, min(IRIS_MAX, state.iris + step))
        return Outcome(("RXCAMERA",), f"camera aperture {state.iris:02X}")
    if key == "s":
        if state.switches & TKDATA and not state.display:
            # WPVSECS.C turns the display off again on every pass while TKDATA is set (the
            # thesis: the optional displays were turned off during data acquisition)
            return Outcome(note="uplink display stays off while taking data (switch 8 on; "
                                "as in 1990, for speed)")
        state.display = not state.display
        return Outcome(note=f"uplink display {'on' if state.display else 'off'}")
    if key == "o":
        state.alarm_sound = not state.alarm_sound
        return Outcome(note=f"alarm sound {'on' if state.alarm_sound else 'muted'}")
    if key == "t":
        r, p = state.euler_des
        return Outcome(("RXEULER",), f"sent Euler angles roll {r}° pitch {p}°")
    if key == "a":
        name = parse_file_name(text or "")
        state.data_file = name
        from . import datafile

        pair = datafile.file_pair(name)
        taken = [f for f in pair if datafile.taken(f)]  # a dangling symlink too
        warn = (f" ({' and '.join(taken)} exist{'s' if len(taken) == 1 else ''}: a new name will "
                "be picked, never overwritten)") if taken else ""
        # the pair the dump writes: `a out.csv` writes out.dat and out.csv
        return Outcome(note=f"data files {pair[0]} and {pair[1]}{warn}")

    values = parse_values(cmd, text or "")
    g = state.gains
    if key == "e":
        state.euler_des = list(values)
        return Outcome(note=f"Euler angles set to roll {values[0]}° pitch {values[1]}° (t transmits)")
    target, msg, label = {
        "p": (g.prop, "RXPGAIN", "proportional"),
        "r": (g.rate, "RXRGAIN", "rate"),
        "j": (g.integral, "RXIGAIN", "integral"),
        "l": (g.depth, "RXDPGAIN", "depth"),
    }[key]
    target[:] = values
    return Outcome((msg,), f"{label} gains {' '.join(map(str, values))} sent")

"""One TOML configuration file for vehicle and station: a tiny schema mechanism.

A configuration is a set of *sections* (TOML tables), each a list of :class:`Key` s with a
type, a default, an allowed range or set of choices, a unit and a help line. Sections are
registered, not hard-wired: this module registers the shared ones (``[vehicle]``, ``[link]``,
``[controller]``, ``[gains]``, ``[plant]``); another part of the system adds its own by calling
:func:`register` from its own module, e.g. ``astro/station/config.py``::

    from astro.config import Key, Section, register
    register(Section("station", "Operator station (SECS).", [
        Key("refresh", float, 0.2, "display refresh period", unit="s", range=(0.01, 10.0)),
    ]))

A TOML file may name a section nobody has imported yet: :func:`load` then imports
``astro.<section>.config`` (if it exists) so that its ``register`` call runs, and only then
reports an unknown section. Nothing in this file needs editing to add a section.

Every value is validated on load; errors are :class:`ConfigError` (a ``ValueError``) naming
the file, the ``section.key`` and the allowed range, e.g.
``vehicle.period = 0.0001 is outside 0.004..10.0 (s)``.
"""

from __future__ import annotations

import difflib
import importlib
import math
import re
from astro.scalars import shortened
from astro.toml_compat import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

__all__ = ["ConfigError", "Key", "Section", "Config", "register", "sections", "load", "defaults",
           "describe"]


class ConfigError(ValueError):
    """A configuration file or value is wrong; the message names the key and what is allowed."""


# Each type in words: (with its article, plural, "any …" form). Errors read "must be an
# integer", "a list of 3 numbers", "must be true or false" — never "a integer".
_TYPE_WORDS = {
    int: ("an integer", "integers", "any integer"),
    float: ("a number", "numbers", "any number"),
    bool: ("true or false", "true/false values", "true or false"),
    str: ("a string", "strings", "any string"),
}


@dataclass(frozen=True)
class Key:
    """One configuration key.

    ``type`` is ``int``, ``float``, ``bool`` or ``str``; ``length`` > 0 makes the key a list of
    exactly that many values of ``type`` (e.g. three gains). ``range`` is an inclusive
    ``(low, high)`` for numbers (applied to every element of a list); ``choices`` a tuple of
    allowed strings. ``unit`` is shown in help and in errors.
    """

    name: str
    type: type
    default: Any
    help: str
    unit: str = ""
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    length: int = 0

    def __post_init__(self) -> None:
        if self.type not in _TYPE_WORDS:
            raise TypeError(f"Key {self.name}: type must be int, float, bool or str")
        # The default must pass the key's own rules: a schema error is a programming error.
        object.__setattr__(self, "default", self.check(self.default, f"<default>.{self.name}"))

    def describe_allowed(self) -> str:
        """The allowed values in words, e.g. ``0..255`` or ``one of 'core', 'reference'``."""
        unit = f" ({self.unit})" if self.unit else ""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.range:
            lo, hi = self.range
            return f"{_fmt(lo)}..{_fmt(hi)}{unit}"
        return f"{_TYPE_WORDS[self.type][2]}{unit}"

    def check(self, value: Any, where: str) -> Any:
        """Return ``value`` converted to the key's type, or raise :class:`ConfigError`."""
        if self.length:
            if not isinstance(value, (list, tuple)) or len(value) != self.length:
                raise ConfigError(f"{where} = {value!r} must be a list of {self.length} "
                                  f"{_TYPE_WORDS[self.type][1]}, each {self.describe_allowed()}")
            return tuple(self._check_one(v, f"{where}[{i}]") for i, v in enumerate(value))
        return self._check_one(value, where)

    def _check_one(self, value: Any, where: str) -> Any:
        t = self.type
        ok = (isinstance(value, bool) if t is bool else
              isinstance(value, int) and not isinstance(value, bool) if t is int else
              isinstance(value, (int, float)) and not isinstance(value, bool) if t is float else
              isinstance(value, str))
        if not ok:
            want, allowed = _TYPE_WORDS[t][0], self.describe_allowed()
            # "an integer in 1..255 (messages)", "a string, one of 'odd', …", "true or false"
            extra = (f", {allowed}" if self.choices else f" in {allowed}" if self.range else
                     "" if allowed == _TYPE_WORDS[t][2] else f" ({allowed})")
            raise ConfigError(f"{where} = {value!r} must be {want}{extra}")
        given = _shown(value)
        if t is float:
            try:
                value = float(value)
            except OverflowError:  # an integer of hundreds of digits: beyond any float
                value = math.inf if value > 0 else -math.inf
                if self.range is not None:
                    raise ConfigError(f"{where} = {given} is outside {self.describe_allowed()}") \
                        from None
            if not math.isfinite(value):
                raise ConfigError(f"{where} = {given} must be a finite number "
                                  f"({self.describe_allowed()})")
        if self.range is not None and not self.range[0] <= value <= self.range[1]:
            raise ConfigError(f"{where} = {given} is outside {self.describe_allowed()}")
        if self.choices is not None and value not in self.choices:
            raise ConfigError(f"{where} = {value!r} is not {self.describe_allowed()}")
        return value


SHOWN_DIGITS = 20  # a longer number is shown cut, so the error stays one readable line


def _shown(value: Any) -> str:
    """`value` as an error shows it: an integer of more than SHOWN_DIGITS digits cut, with …"""
    text = repr(value)
    return shortened(text, SHOWN_DIGITS) if isinstance(value, int) else text


def _fmt(x: float) -> str:
    return repr(x) if isinstance(x, float) else str(x)


@dataclass(frozen=True)
class Section:
    """A TOML table: its name, a one-line description and its keys."""

    name: str
    help: str
    keys: list[Key] = field(default_factory=list)

    def key(self, name: str) -> Key:
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)


_REGISTRY: dict[str, Section] = {}


def register(section: Section, *, replace: bool = False) -> Section:
    """Add a section to the schema. Registering the same name twice is an error unless
    ``replace`` (a module reloaded in tests); returns the section for convenience."""
    if section.name in _REGISTRY and not replace and _REGISTRY[section.name] is not section:
        raise ValueError(f"configuration section [{section.name}] is already registered")
    names = [k.name for k in section.keys]
    if len(set(names)) != len(names):
        raise ValueError(f"section [{section.name}] has duplicate keys")
    _REGISTRY[section.name] = section
    return section


def sections() -> dict[str, Section]:
    """The registered sections, by name (a copy)."""
    return dict(_REGISTRY)


class Config:
    """Validated configuration values: ``cfg.vehicle.period`` or ``cfg["vehicle"]["period"]``.

    Every registered section is present, with defaults for keys the file did not set.
    ``cfg.source`` is the file it came from (or ``None``).
    """

    def __init__(self, values: Mapping[str, Mapping[str, Any]], source: str | None = None):
        self._values = {s: dict(v) for s, v in values.items()}
        self.source = source

    def __getitem__(self, section: str) -> dict[str, Any]:
        if section not in self._values:
            _ensure_section(section)
            self._values[section] = {k.name: k.default for k in _REGISTRY[section].keys}
        return self._values[section]

    def __getattr__(self, section: str) -> Any:
        if section.startswith("_"):
            raise AttributeError(section)
        try:
            return _Namespace(self[section])
        except ConfigError as e:
            raise AttributeError(str(e)) from None

    def with_values(self, overrides: Mapping[str, Mapping[str, Any]]) -> "Config":
        """A copy with some values replaced, validated as if they came from a file."""
        merged = {s: dict(v) for s, v in self._values.items()}
        for s, kv in overrides.items():
            sec = _ensure_section(s)
            if not isinstance(kv, Mapping):
                raise ConfigError(f"override: [{s}] must be a table of keys, got {kv!r}")
            for k, v in kv.items():
                merged.setdefault(s, {})[k] = _check_key(sec, k, v, "override")
        return Config(merged, self.source)

    def as_dict(self) -> dict[str, dict[str, Any]]:
        return {s: dict(v) for s, v in self._values.items()}


class _Namespace:
    def __init__(self, d: dict[str, Any]):
        self.__dict__.update(d)

    def __repr__(self) -> str:
        return f"<{', '.join(f'{k}={v!r}' for k, v in self.__dict__.items())}>"


#: Sections registered by another module (astro.X.config), imported when every section is
#: wanted: one file serves astro-run and astro-vehicle alike, so each program's
#: --print-config and its unknown-section hints list them all.
PROVIDED_ELSEWHERE = ("station",)


def _register_all() -> None:
    for name in PROVIDED_ELSEWHERE:
        _ensure_section(name)


def _ensure_section(name: str) -> Section:
    if name not in _REGISTRY and name.isidentifier():
        # Convention: section [X] is provided by astro.X.config; importing it registers it
        # (only a plain name: ".x" or "a..b" is no package, just an unknown section).
        try:
            importlib.import_module(f"astro.{name}.config")
        except ModuleNotFoundError as e:
            if e.name not in (f"astro.{name}", f"astro.{name}.config"):
                raise
    if name not in _REGISTRY:
        if name not in PROVIDED_ELSEWHERE:
            _register_all()  # the hint and the list name every section
        near = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        hint = f" (did you mean [{near[0]}]?)" if near else ""
        raise ConfigError(f"unknown section [{_shown_name(name)}]{hint}; known sections: "
                          + ", ".join(f"[{s}]" for s in sorted(_REGISTRY)))
    return _REGISTRY[name]


def _shown_name(name: str) -> str:
    """A section or key name from a file as an error shows it: a plain name as it is, any
    other (a newline, a quote, a space, 300 characters) escaped as a repr and shortened, so
    the error stays one line as it does for values."""
    if re.fullmatch(r"[A-Za-z0-9_.-]{1,40}", name):
        return name
    return shortened(repr(name), 60)


def _check_key(sec: Section, key: str, value: Any, origin: str) -> Any:
    try:
        k = sec.key(key)
    except KeyError:
        near = difflib.get_close_matches(key, [k.name for k in sec.keys], n=1)
        hint = f" (did you mean {sec.name}.{near[0]}?)" if near else ""
        raise ConfigError(f"{origin}: unknown key {sec.name}.{_shown_name(key)}{hint}; "
                          f"[{sec.name}] has: "
                          + ", ".join(k.name for k in sec.keys)) from None
    try:
        return k.check(value, f"{sec.name}.{key}")
    except ConfigError as e:
        raise ConfigError(f"{origin}: {e}") from None


def defaults() -> Config:
    """Every registered section at its defaults."""
    return Config({s.name: {k.name: k.default for k in s.keys} for s in _REGISTRY.values()})


def load(path: str | Path | None = None, *, text: str | None = None) -> Config:
    """Read and validate a TOML file (or TOML ``text``); missing keys take their defaults.

    Raises :class:`ConfigError` for a missing/unreadable file, bad TOML, an unknown section
    or key, or a value of the wrong type or outside its range — always naming the key.
    """
    origin = str(path) if path is not None else "<text>"
    if text is None:
        if path is None:
            return defaults()
        try:
            # utf-8-sig: a byte-order mark at the start (Windows Notepad writes one) is dropped
            text = Path(path).read_text(encoding="utf-8-sig")
        except FileNotFoundError:
            raise ConfigError(f"configuration file {origin} does not exist") from None
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError(f"cannot read configuration file {origin}: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{origin}: not valid TOML: {e}") from None
    values: dict[str, dict[str, Any]] = {}
    for sname, table in data.items():
        if not isinstance(table, dict):
            raise ConfigError(f"{origin}: top-level key {sname!r} must be a [section] table")
        try:
            sec = _ensure_section(sname)
        except ConfigError as e:
            raise ConfigError(f"{origin}: {e}") from None
        values[sname] = {k: _check_key(sec, k, v, origin) for k, v in table.items()}
    cfg = defaults()
    merged = cfg.as_dict()
    for s, kv in values.items():
        merged.setdefault(s, {k.name: k.default for k in _REGISTRY[s].keys}).update(kv)
    return Config(merged, origin if path is not None else None)


def describe(names: Iterable[str] | None = None) -> str:
    """A commented TOML file of every key at its default (``astro-vehicle --print-config``)."""
    lines: list[str] = []
    _register_all()
    for s in (names or sorted(_REGISTRY)):
        sec = _ensure_section(s)
        lines.append(f"# {sec.help}")
        lines.append(f"[{sec.name}]")
        for k in sec.keys:
            lines.append(f"# {k.help}; {k.describe_allowed()}")
            lines.append(f"{k.name} = {_toml_value(k.default)}")
        lines.append("")
    return "\n".join(lines)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(v)


# ---------------------------------------------------------------------------------------------
# Shared sections (owned by the flight-software area).

BYTE = (0, 255)

register(Section("vehicle", "Flight software on the vehicle (WPVASTRO.C main loop).", [
    Key("period", float, 0.40, "control-loop period; the thesis cycle is 0.40 s (§4.0); "
        "0.005 s is 200 Hz", unit="s", range=(0.004, 10.0)),
    Key("time_scale", float, 1.0, "loop time runs this many times faster than real time: on "
        "the vehicle the loop's clock (period, link watchdog) and the built-in simulator (a "
        "--backend board does not speed up: warned about); on the station its timers, to match "
        "a sped-up simulated vehicle at the far end", unit="x", range=(0.01, 1000.0)),
    Key("wlen", int, 5, "re-request what has not been heard within this many received "
        "messages (WLEN, PVASTRO.H)", unit="messages", range=(1, 255)),
    Key("chain_requests", bool, True, "ask again for the panel / hand controllers as soon as "
        "each answer arrives (RX_SPanel, RX_THC, RX_RHC in 1990); false = only the WLEN policy"),
    Key("request_interval", float, 0.06, "chained requests of one kind are at least this far "
        "apart, so the duplicate chains that unsolicited answers start merge into one (above "
        "the station's min_answer_interval, so our station answers them; one left unanswered is "
        "asked again, a few times, each wait twice the last); "
        "0 = as soon as each answer arrives (1990)", unit="s", range=(0.0, 10.0)),
    Key("link_timeout", float, 1.0, "no message from the station for this long: all "
        "thrusters zero until a fresh switch-panel message", unit="s", range=(0.05, 60.0)),
    Key("record", str, "adjusted", "what data taking stores: 'adjusted' = the 1990 pgauge[] "
        "and gyros[] (zeroed, roll/yaw flipped), 'raw' = A/D counts", choices=("adjusted", "raw")),
    Key("max_samples", int, 65535, "data-taking capacity; RXCOUNT carries 16 bits so 65535 is "
        "the most one dump can announce", unit="samples", range=(1, 65535)),
    Key("status_interval", float, 0.40, "while dumping, RXSTATS is sent this often (the 1990 "
        "loop sent it every cycle)", unit="s", range=(0.01, 10.0)),
    Key("stats_interval", float, 60.0, "loop period/jitter statistics go to the log this "
        "often; 0 = only at exit", unit="s", range=(0.0, 86400.0)),
    Key("stuck_cycles", int, 25, "a gauge or gyro at 0 or 4095 for this many cycles in a row "
        "is reported as stuck", unit="cycles", range=(1, 100000)),
    Key("max_gauge_rate", float, 300.0, "gauge jump test: a gauge may change by "
        "max_gauge_step + max_gauge_rate × (time since the last reading); more is an impossible "
        "jump (depth gain 40 gives full thrust at ≈ 28 counts ≈ 2 ft, so ≈ 14 counts/ft)",
        unit="counts/s", range=(0.0, 1e7)),
    Key("max_gauge_step", int, 60, "allowance for noise and spikes in the gauge jump test",
        unit="counts", range=(0, 4095)),
    Key("max_gyro_step", int, 1500, "a gyro changing by more than this between two readings "
        "is an impossible jump (≈ 65 °/s)", unit="counts", range=(1, 4095)),
]))

register(Section("link", "The serial link between station and vehicle (SPEC §4).", [
    Key("port", str, "", "pyserial URL or device of the link, e.g. /dev/ttyUSB0, "
        "socket://host:port, loop://; empty = given on the command line"),
    Key("baud", int, 9600, "line speed (the 1990 fibre-optic link ran at 9600)", unit="baud",
        range=(50, 4_000_000)),
    Key("parity", str, "odd", "parity bit (8-O-1 in 1990)", choices=("none", "odd", "even")),
    Key("stopbits", int, 1, "stop bits", range=(1, 2)),
    Key("pace", bool, True, "limit sending to the line speed even on links that do not "
        "(pseudo-terminals, sockets), so a simulation sees 1990 timing"),
]))

register(Section("controller", "Flight-software arithmetic (SPEC §3).", [
    Key("profile", str, "thesis", "which controller: 'thesis' reproduces the 1990 arithmetic",
        choices=("thesis",)),
    Key("implementation", str, "core", "'core' = Rust astro_core, 'reference' = the pure-Python "
        "transliteration", choices=("core", "reference")),
]))

register(Section("gains", "Initial controller gains (Table 5.2.1); the station may change them.", [
    Key("p", int, [8, 8, 8], "proportional gains roll, pitch, yaw", range=BYTE, length=3),
    Key("d", int, [8, 8, 10], "rate (derivative) gains roll, pitch, yaw", range=BYTE, length=3),
    Key("i", int, [6, 7], "integral gains roll, pitch", range=BYTE, length=2),
    Key("depth", int, [40, 40, 40], "depth gains x, y, z", range=BYTE, length=3),
]))

register(Section("plant", "The simulated vehicle (astro_core.Plant) used when no vehicle is attached.", [
    Key("seed", int, 0, "random seed of sensor noise and disturbances (Plant(seed=...) takes "
        "0..2**64-1; a TOML integer stops at 2**63-1)", range=(0, 2**63 - 1)),
    Key("actuation_delay", float, 0.0, "thruster commands take effect this fraction of the "
        "control period after the sensors are read: 0 = at once (our loop), 0.75 = the 1990 "
        "vehicle, whose 8088 spent most of each cycle computing", unit="periods",
        range=(0.0, 1.0)),
    Key("leak_camera_at", float, -1.0, "simulated time at which the camera box starts to "
        "leak; negative = never", unit="s", range=(-1.0, 1e9)),
    Key("leak_control_at", float, -1.0, "same for the control box", unit="s", range=(-1.0, 1e9)),
    Key("leak_battery_at", float, -1.0, "same for the battery box", unit="s", range=(-1.0, 1e9)),
]))

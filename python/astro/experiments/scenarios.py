"""The chapter 5 test programme (SPEC §6) loaded from ``scenarios.toml`` and validated.

Scenarios are data: this module only reads, checks and expands them (sweeps become one
scenario per gain value).  Nothing here runs a simulation.  Units: seconds, degrees,
newtons, newton-metres, feet, raw hand-controller bytes (0..255, 0x80 centre).
"""

from __future__ import annotations

import difflib
import functools
import hashlib
import re
from astro.toml_compat import read_toml
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

DEFAULT_FILE = Path(__file__).with_name("scenarios.toml")

#: SPEC §3 switch-panel bits by name.
PANEL_BITS = {
    "power": 0x80,
    "p": 0x40,
    "d": 0x20,
    "zero_reset": 0x10,
    "depth": 0x08,
    "integral": 0x04,
    "hc_off": 0x02,
    "take_data": 0x01,
}

GROUPS = (
    "error_analysis", "pd", "integral", "step", "regulation",
    "disturbance", "free_flight", "depth",
)

_SCENARIO_KEYS = {
    "name", "group", "figure", "depth_figure", "title", "panel", "p", "d", "i", "depth",
    "desired", "desired_before", "start_attitude", "start_yaw", "start_x", "start_depth_ft",
    "cycle_s", "pre_roll_s", "record_s", "events", "hold", "thc", "yaw_correction",
    "sensor_figure", "error_figure",
}  # (no "sweep": only the loader sets a run's sweep, on a [[sweep]]'s members)
#: [defaults] keys every scenario falls back on: the file must give each one.
_REQUIRED_DEFAULTS = (
    "cycle_s", "pre_roll_s", "record_s", "desired_before", "panel", "p", "d", "i", "depth",
    "start_depth_ft",
)
#: [defaults] may set any scenario key but a name (it is merged into every scenario).
_DEFAULT_KEYS = _SCENARIO_KEYS - {"name"}
#: The file's top-level tables and arrays of tables.
_TOP_LEVEL = {"defaults": "[defaults]", "scenario": "[[scenario]]", "sweep": "[[sweep]]"}
_EVENT_KEYS = {"t_s", "kind", "duration_s", "torque_nm", "force_n", "frame"}
_HOLD_KEYS = {"roll", "pitch", "at"}
_SWEEP_KEYS = {"name", "base", "figure", "title", "gain", "values"}
#: |start_x| limit (m) the loader accepts; the backend checks it against the pool's length.
START_X_LIMIT_M = 30.0


class ScenarioError(ValueError):
    """A scenario file entry is malformed; the message names the entry and the key."""


@dataclass(frozen=True)
class Event:
    """A diver's push: constant force (N) and torque (N·m) from ``t_s`` for ``duration_s``."""

    t_s: float
    kind: str
    duration_s: float
    force_n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    torque_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame: str = "body"  # "body" or "pool"


@dataclass(frozen=True)
class Hold:
    """Vehicle held still at an attitude (deg), e.g. weighted down on the bottom (§5.4)."""

    roll: float
    pitch: float
    at: str = "bottom"  # "bottom" or "depth" (held at start_depth_ft)


@dataclass(frozen=True)
class YawOperator:
    """The free-flight operator's yaw stick: levels (of 15) per deg of heading lost and per
    °/s of turn, capped at ``max_levels``."""

    levels_per_deg: float
    levels_per_dps: float
    max_levels: int


@dataclass(frozen=True)
class Scenario:
    """One data-taking run as the thesis ran it.  t = 0 is the take-data up-clock."""

    name: str
    group: str
    figure: str
    title: str
    panel: int  # SPEC §3 switch byte during the run (take_data implied while recording)
    p: tuple[int, int, int]
    d: tuple[int, int, int]
    i: tuple[int, int]
    depth: tuple[int, int, int]
    desired: tuple[int, int]  # deg [roll, pitch] from t = 0
    desired_before: tuple[int, int]  # deg, during the pre-roll
    start_attitude: tuple[float, float]  # deg, plant's attitude when the pre-roll begins
    start_depth_ft: float
    cycle_s: float
    pre_roll_s: float
    record_s: float
    events: tuple[Event, ...] = ()
    hold: Hold | None = None
    thc: tuple[tuple[float, int, int, int], ...] = ()  # (t_s, x, y, z) steps
    yaw_correction: YawOperator | None = None  # operator's yaw-only corrections (§5.2)
    depth_figure: str | None = None
    sensor_figure: str | None = None  # raw-sensor PNG of a power-off run (Figs. 5.4.1, 5.4.3-5)
    error_figure: str | None = None  # error angle φe PNG (Fig. 5.1.2)
    start_yaw: float = 0.0  # deg, heading in the pool when the pre-roll begins (0: along x)
    start_x: float = 0.0  # m, pool x (along the length, 0 = centre) when zeroing, pre-roll begin
    sweep: str | None = None  # name of the sweep this member belongs to
    sweep_value: int | None = None

    @property
    def n_cycles(self) -> int:
        """Recorded control cycles (samples in the data file)."""
        return int(round(self.record_s / self.cycle_s))

    @property
    def powered(self) -> bool:
        return bool(self.panel & PANEL_BITS["power"])

    @property
    def depth_hold(self) -> bool:
        return bool(self.panel & PANEL_BITS["depth"])


@dataclass(frozen=True)
class Sweep:
    """A gain swept over ``values`` on every axis of ``gain`` ("p", "d" or "i")."""

    name: str
    base: str
    figure: str
    title: str
    gain: str
    values: tuple[int, ...]
    members: tuple[Scenario, ...] = field(default=())


@dataclass(frozen=True)
class Programme:
    scenarios: tuple[Scenario, ...]
    sweeps: tuple[Sweep, ...]
    #: the file it was loaded from (``load``; None from ``from_dict``) and the SHA-256 of
    #: that file's bytes, hex: what a report names so that a user's programme is never
    #: mistaken for the thesis's
    source: Path | None = field(default=None, compare=False)
    sha256: str | None = field(default=None, compare=False)

    def get(self, name: str) -> Scenario:
        for s in self.all_runs():
            if s.name == name:
                return s
        raise KeyError(name)

    def all_runs(self) -> tuple[Scenario, ...]:
        """Every run of the programme: the scenarios, then every sweep member."""
        return self.scenarios + tuple(m for sw in self.sweeps for m in sw.members)

    def names(self) -> list[str]:
        return [s.name for s in self.scenarios] + [sw.name for sw in self.sweeps]

    @property
    def is_thesis(self) -> bool:
        """The thesis programme: the built-in file's bytes (wherever this copy was read
        from), or a programme built in code (``from_dict``: no file to be another's)."""
        return self.source is None or self.sha256 == thesis().sha256


def figure_label(figure: str) -> str:
    """"Fig. 5.2.2" for a thesis figure number (a label starting with a digit); the text
    itself for anything else: a section ("§5.1"), a user's own label ("my 30° step")."""
    return f"Fig. {figure}" if figure[:1].isdigit() else figure


def _fail(where: str, msg: str) -> ScenarioError:
    return ScenarioError(f"{where}: {msg}")


def _unknown(names, known, form=str) -> str:
    """``'cylce_s' (did you mean 'cycle_s'?)``, for each of ``names`` not in ``known``;
    ``form`` writes a name as the file spells it (e.g. ``[[sweep]]``)."""
    out = []
    for name in sorted(names):
        near = difflib.get_close_matches(name, sorted(known), n=1)
        out.append(form(name) + (f" (did you mean {form(near[0])}?)" if near else ""))
    return ", ".join(out)


def _list(where, key, v, what) -> list:
    if not isinstance(v, list):
        raise _fail(where, f"{key} must be a list of {what}, got {v!r}")
    return v


def _table(where, key, v, what) -> dict:
    if not isinstance(v, dict):
        raise _fail(where, f"{key} must be a table {what}, got {v!r}")
    return v


def _text(where, key, v) -> str:
    if not isinstance(v, str) or not v:
        raise _fail(where, f"{key} must be a non-empty string, got {v!r}")
    return v


#: A scenario or sweep name is part of file names (figures/NAME.png, NAME_sensors.png): a
#: letter or digit, then letters, digits, "_" or "-", at most 64 characters in all.
NAME_FORM = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,63}")
NAME_FORM_TEXT = "a letter or digit, then letters, digits, '_' or '-' (at most 64 characters)"


def _name(where, v) -> str:
    """A scenario's or sweep's ``name``: a string of NAME_FORM, else ScenarioError."""
    if not isinstance(v, str) or not NAME_FORM.fullmatch(v):
        raise _fail(where, f"name must be {NAME_FORM_TEXT}, got {v!r}")
    return v


def _ints(where, key, v, n, lo, hi, first=0) -> tuple[int, ...]:
    """A list of ``n`` integers in lo..hi (``n`` None: any non-zero length); ``first`` is
    the index in ``key`` of ``v[0]`` (``v`` a tail of that list), for the messages."""
    if not isinstance(v, list) or (len(v) != n if n is not None else not v):
        what = f"{n} integers" if n is not None else "integers"
        raise _fail(where, f"{key} must be a list of {what}, got {v!r}")
    for k, x in enumerate(v):
        if isinstance(x, bool) or not isinstance(x, int) or not lo <= x <= hi:
            raise _fail(where, f"{key}[{first + k}] = {x!r} must be an integer in {lo}..{hi}")
    return tuple(v)


def _num(where, key, v, lo, hi) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
        raise _fail(where, f"{key} = {v!r} must be a number in {lo}..{hi}")
    return float(v)


def _vec3(where, key, v) -> tuple[float, float, float]:
    if not isinstance(v, list) or len(v) != 3:
        raise _fail(where, f"{key} must be a list of 3 numbers, got {v!r}")
    return tuple(_num(where, f"{key}[{k}]", x, -1e4, 1e4) for k, x in enumerate(v))


def _angles(where, key, v) -> tuple[int, int]:
    roll, pitch = _ints(where, key, v, 2, -180, 180)
    if not -90 <= pitch <= 90:
        raise _fail(where, f"{key}[1] = {pitch} (pitch) must be in -90..90")
    return roll, pitch


def _panel(where, v) -> int:
    if not isinstance(v, list):
        raise _fail(where, f"panel must be a list of switch names, got {v!r}")
    byte = 0
    for name in v:
        if name not in PANEL_BITS:
            raise _fail(where, f"panel switch {name!r} unknown (known: {', '.join(PANEL_BITS)})")
        byte |= PANEL_BITS[name]
    return byte


def _event(where, k, e, record_s) -> Event:
    w = f"{where} events[{k}]"
    if not isinstance(e, dict):
        raise _fail(w, f"must be a push table {{ t_s, kind, duration_s, ... }}, got {e!r}")
    unknown = set(e) - _EVENT_KEYS
    if unknown:
        raise _fail(w, f"unknown key(s) {sorted(unknown)}")
    if e.get("kind") != "push":
        raise _fail(w, f"kind = {e.get('kind')!r}; only 'push' is defined")
    t = _num(w, "t_s", e.get("t_s"), 0.0, record_s)
    dur = _num(w, "duration_s", e.get("duration_s"), 1e-3, record_s)
    frame = e.get("frame", "body")
    if frame not in ("body", "pool"):
        raise _fail(w, f"frame = {frame!r} must be 'body' or 'pool'")
    force = _vec3(w, "force_n", e.get("force_n", [0.0, 0.0, 0.0]))
    torque = _vec3(w, "torque_nm", e.get("torque_nm", [0.0, 0.0, 0.0]))
    if not any(force) and not any(torque):
        raise _fail(w, "a push needs a non-zero force_n or torque_nm")
    return Event(t, "push", dur, force, torque, frame)


def _scenario(raw: dict[str, Any], defaults: dict[str, Any]) -> Scenario:
    if not isinstance(raw, dict):
        raise ScenarioError(f"a [[scenario]] entry must be a table, got {raw!r}")
    where = f"scenario {raw.get('name', '?')!r}"
    unknown = set(raw) - _SCENARIO_KEYS
    if unknown:
        raise _fail(where, f"unknown key(s) {sorted(unknown)}")
    c = {**defaults, **raw}
    for key in ("name", "group", "figure", "title", "desired"):
        if key not in c:
            raise _fail(where, f"missing key {key!r}")
    name = _name(where, c["name"])
    if c["group"] not in GROUPS:
        raise _fail(where, f"group = {c['group']!r} unknown (known: {', '.join(GROUPS)})")
    record_s = _num(where, "record_s", c["record_s"], 1.0, 3600.0)
    cycle_s = _num(where, "cycle_s", c["cycle_s"], 0.005, 2.0)
    desired = _angles(where, "desired", c["desired"])
    before = _angles(where, "desired_before", c["desired_before"])
    start = c.get("start_attitude", list(before))
    if not isinstance(start, list) or len(start) != 2:
        raise _fail(where, f"start_attitude must be [roll, pitch] in degrees, got {start!r}")
    start_att = tuple(_num(where, f"start_attitude[{k}]", x, -180, 180) for k, x in enumerate(start))
    raw_events = _list(where, "events", c.get("events", []), "push tables")
    events = tuple(_event(where, k, e, record_s) for k, e in enumerate(raw_events))
    hold = None
    if "hold" in c:
        h = _table(where, "hold", c["hold"],
                   "{ roll = deg, pitch = deg, at = 'bottom' | 'depth' }")
        unknown = set(h) - _HOLD_KEYS
        if unknown:
            raise _fail(where, f"hold: unknown key(s) {sorted(unknown)}")
        at = h.get("at", "bottom")
        if at not in ("bottom", "depth"):
            raise _fail(where, f"hold.at = {at!r} must be 'bottom' or 'depth'")
        hold = Hold(_num(where, "hold.roll", h.get("roll"), -180, 180),
                    _num(where, "hold.pitch", h.get("pitch"), -90, 90), at)
    thc = []
    last_t = -1.0
    for k, row in enumerate(_list(where, "thc", c.get("thc", []), "[t_s, x, y, z] rows")):
        if not isinstance(row, list) or len(row) != 4:
            raise _fail(where, f"thc[{k}] must be [t_s, x, y, z]")
        t = _num(where, f"thc[{k}][0]", row[0], 0.0, record_s)
        if t < last_t:
            raise _fail(where, f"thc[{k}] time {t} goes backwards")
        last_t = t
        thc.append((t, *_ints(where, f"thc[{k}]", row[1:], 3, 0, 255, first=1)))
    yaw = c.get("yaw_correction")
    if yaw is not None:
        if not isinstance(yaw, dict) or set(yaw) != {"levels_per_deg", "levels_per_dps", "max_levels"}:
            raise _fail(where, "yaw_correction must be a table with levels_per_deg, "
                               "levels_per_dps and max_levels")
        yaw = YawOperator(_num(where, "yaw_correction.levels_per_deg", yaw["levels_per_deg"], 0, 15),
                          _num(where, "yaw_correction.levels_per_dps", yaw["levels_per_dps"], 0, 15),
                          int(_num(where, "yaw_correction.max_levels", yaw["max_levels"], 0, 15)))
    return Scenario(
        name=name, group=c["group"], figure=_text(where, "figure", c["figure"]),
        title=_text(where, "title", c["title"]),
        panel=_panel(where, c["panel"]),
        p=_ints(where, "p", c["p"], 3, 0, 255), d=_ints(where, "d", c["d"], 3, 0, 255),
        i=_ints(where, "i", c["i"], 2, 0, 255), depth=_ints(where, "depth", c["depth"], 3, 0, 255),
        desired=desired, desired_before=before, start_attitude=start_att,
        start_depth_ft=_num(where, "start_depth_ft", c["start_depth_ft"], 0.5, 40.0),
        cycle_s=cycle_s, pre_roll_s=_num(where, "pre_roll_s", c["pre_roll_s"], 0.0, 600.0),
        record_s=record_s, events=events, hold=hold, thc=tuple(thc), yaw_correction=yaw,
        depth_figure=_optional_text(where, c, "depth_figure"),
        sensor_figure=_optional_text(where, c, "sensor_figure"),
        error_figure=_optional_text(where, c, "error_figure"),
        start_yaw=_num(where, "start_yaw", c.get("start_yaw", 0.0), -180, 180),
        start_x=_num(where, "start_x", c.get("start_x", 0.0), -START_X_LIMIT_M, START_X_LIMIT_M),
    )


def _optional_text(where, c, key) -> str | None:
    return None if c.get(key) is None else _text(where, key, c[key])


def _sweep(raw: dict[str, Any], by_name: dict[str, Scenario]) -> Sweep:
    if not isinstance(raw, dict):
        raise ScenarioError(f"a [[sweep]] entry must be a table, got {raw!r}")
    where = f"sweep {raw.get('name', '?')!r}"
    unknown = set(raw) - _SWEEP_KEYS
    if unknown:
        raise _fail(where, f"unknown key(s) {sorted(unknown)}")
    for key in ("name", "base", "figure", "title", "gain", "values"):
        if key not in raw:
            raise _fail(where, f"missing key {key!r}")
    _name(where, raw["name"])  # its members' names (NAME_VALUE) are file names too
    if not isinstance(raw["base"], str) or raw["base"] not in by_name:
        raise _fail(where, f"base = {raw['base']!r} is not a scenario")
    gain = raw["gain"]
    if gain not in ("p", "d", "i"):
        raise _fail(where, f"gain = {gain!r} must be 'p', 'd' or 'i'")
    values = _ints(where, "values", raw["values"], None, 0, 255)
    figure = _text(where, "figure", raw["figure"])
    title = _text(where, "title", raw["title"])
    base = by_name[raw["base"]]
    width = 2 if gain == "i" else 3

    def member(v: int) -> Scenario:
        gains = (v,) * width
        # A member flown with its base's gains is the base's thesis figure; any other is the
        # sweep's section: the thesis shows no figure for it.
        own = {} if gains == getattr(base, gain) else dict(
            figure=figure, depth_figure=None, sensor_figure=None, error_figure=None)
        return replace(base, name=f"{raw['name']}_{v}", **{gain: gains},
                       title=f"{title} — {gain.upper()} = {v}",
                       sweep=raw["name"], sweep_value=v, **own)

    members = tuple(member(v) for v in values)
    return Sweep(raw["name"], raw["base"], figure, title, gain, values, members)


@functools.cache
def thesis() -> Programme:
    """The thesis programme, the built-in file, loaded once."""
    return load(DEFAULT_FILE)


def load(path: str | Path = DEFAULT_FILE) -> Programme:
    """Read and validate a scenario file; raises ScenarioError, one line starting with the
    file's path: a missing or unreadable file, one that is not UTF-8 text, bad TOML (with
    its line and column), or the bad entry and key (``from_dict``'s message).  The
    Programme returned carries the path and the SHA-256 of the bytes read."""
    path = Path(path)
    try:
        data, doc = read_toml(path, "scenario file")
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    try:
        prog = from_dict(doc)
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    return replace(prog, source=path, sha256=hashlib.sha256(data).hexdigest())


#: A run's fields that only label it (in the report), not how it is flown.
_LABELS = dict(group="", title="", figure="", depth_figure=None, sensor_figure=None,
               error_figure=None, sweep=None, sweep_value=None)


def flown_alike(a: Scenario, b: Scenario) -> bool:
    """Whether two runs are flown the same: equal in every field but their labels (group,
    title, figures, the sweep they are listed under); the name too, which seeds the run."""
    return replace(a, **_LABELS) == replace(b, **_LABELS)


def runs_flown_alike(prog: Programme, ref: Programme) -> set[str]:
    """The names of ``prog``'s runs that ``ref`` has, flown alike (``flown_alike``): the
    runs a SPEC §5 target may be judged on when ``ref`` is the thesis programme."""
    theirs = {s.name: s for s in ref.all_runs()}
    return {s.name for s in prog.all_runs()
            if s.name in theirs and flown_alike(s, theirs[s.name])}


def _top_level_form(name, doc) -> str:
    v = doc.get(name)
    if name in _TOP_LEVEL:
        return _TOP_LEVEL[name]
    return f"[[{name}]]" if isinstance(v, list) else f"[{name}]" if isinstance(v, dict) else name


def from_dict(doc: dict[str, Any]) -> Programme:
    unknown = set(doc) - set(_TOP_LEVEL)
    if unknown:
        raise ScenarioError("unknown top-level table(s) or key(s) "
                            + _unknown(unknown, _TOP_LEVEL, lambda n: _top_level_form(n, doc))
                            + f" (known: {', '.join(_TOP_LEVEL.values())})")
    defaults = doc.get("defaults", {})
    if not isinstance(defaults, dict):
        raise ScenarioError(f"[defaults] must be a table, got {defaults!r}")
    unknown = set(defaults) - _DEFAULT_KEYS
    if unknown:
        raise ScenarioError(f"[defaults]: unknown key(s) {_unknown(unknown, _DEFAULT_KEYS, repr)}")
    missing = [k for k in _REQUIRED_DEFAULTS if k not in defaults]
    if missing:
        raise ScenarioError(f"[defaults]: missing key(s) {', '.join(map(repr, missing))} "
                            "(every scenario falls back on them)")
    for key in ("scenario", "sweep"):
        if not isinstance(doc.get(key, []), list):
            raise ScenarioError(f"{key} must be an array of tables ([[{key}]]), got {doc[key]!r}")
    scenarios = tuple(_scenario(raw, defaults) for raw in doc.get("scenario", []))
    if not scenarios:
        raise ScenarioError("no [[scenario]]: a programme needs at least one run")
    by_name: dict[str, Scenario] = {}
    for s in scenarios:
        if s.name in by_name:
            raise ScenarioError(f"scenario {s.name!r} is defined twice")
        by_name[s.name] = s
    sweeps = tuple(_sweep(raw, by_name) for raw in doc.get("sweep", []))
    names = set(by_name)
    for sw in sweeps:
        for m in sw.members:
            if m.name in names or sw.name in names:
                raise ScenarioError(f"sweep {sw.name!r}: name {m.name!r} clashes")
            names.add(m.name)
    return Programme(scenarios, sweeps)

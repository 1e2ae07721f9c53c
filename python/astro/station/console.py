"""The operator console (textual): Fig. 2.3.3's displays plus what the video told the operator.

Panels: the Fig. 2.3.3 status (leaks by box, data status and sample counter, camera
aperture, P/D/I/depth gains, desired Euler angles, data file name); the optional `s`
display (hand controllers, switch byte, gyro rates in °/s with the station's formulas,
gauge counts); roll, pitch and depth from the uplinked gauges; link health; strip charts;
the eight switches. Keys are Table 2.3.1's plus switch toggles 1–8 and jog keys (see
BINDINGS and docs/station.md); none of the switch and jog keys acts while the input line
is open (check_action). At the bottom: the input line, the last two messages (each whole,
wrapped: fit_messages) and the key footer (short labels when the full ones do not fit:
ConsoleFooter). Leak and link-loss alarms turn red and ring the bell until muted with `o`.

All station logic lives in StationEngine / StationProtocol; this module only shows the
state and turns keys into engine calls.
"""

from __future__ import annotations

import io
import time
from collections.abc import Callable

from rich.console import Console
from rich.text import Text
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.css.query import NoMatches
from textual.widgets import Footer, Input, Sparkline, Static, Switch
from textual.widgets._footer import FooterKey  # (not exported; textual is pinned below 9)

from .commands import COMMANDS, CommandError
from .engine import StationEngine
from .state import HC_CENTRE, SWITCHES, TKDATA, StationState, gyro_rates_dps

# Jog keys: (key, hand controller, axis index, direction, label)
JOGS = (
    ("up", "thc", 0, +1, "THC x+"),
    ("down", "thc", 0, -1, "THC x−"),
    ("left", "thc", 1, +1, "THC y+ (port)"),
    ("right", "thc", 1, -1, "THC y−"),
    ("pageup", "thc", 2, +1, "THC z+ (up)"),
    ("pagedown", "thc", 2, -1, "THC z−"),
    ("shift+right", "rhc", 0, +1, "RHC roll+"),
    ("shift+left", "rhc", 0, -1, "RHC roll−"),
    ("shift+down", "rhc", 1, +1, "RHC pitch+ (nose down)"),
    ("shift+up", "rhc", 1, -1, "RHC pitch−"),
    ("comma", "rhc", 2, +1, "RHC yaw+"),
    ("full_stop", "rhc", 2, -1, "RHC yaw−"),
)
SHORT = ("Power", "P", "D", "Zero", "Depth", "I", "HC off", "Data")  # switch labels on screen
# columns a switch and its label need: the Switch widget (10) and "7 HC off" (8), 1 spare
SWITCH_CELL = 10 + max(len(f"{n + 1} {label}") for n, label in enumerate(SHORT)) + 1
# Actions that fly the vehicle or set a switch: none acts while the input line is open
# (only what is typed goes into it; Up or PgUp there must not jog the hand controller)
FLYING_ACTIONS = frozenset({"jog", "centre", "toggle"})
SAY_HOLD = 4.0  # s a direct reply to a key (jog, refusal, warning) stays on the message line
MESSAGE_ROWS = 6  # at most this many rows for the last two messages (they wrap, then are cut)
# Footer labels when the full ones do not fit (80 columns): the status panel's own words
FOOTER_SHORT = {"a": "File", "e": "Euler", "t": "Send Euler", "p": "Prop", "r": "Rate",
                "j": "Intgrl", "l": "Depth", "escape": "Quit"}
BELL_EVERY = 2.0  # s between bells while an alarm stands (the 1990 loop beeped every pass)


# Every row of the three panels fits PANEL_COLUMNS, the columns inside a panel's border and
# padding at 80 (a third of the screen), so none wraps: a value that would not fit beside its
# label goes on a row of its own under it (gyros, gauges, the data status's details).
PANEL_COLUMNS = 22


def _fmt_gains(values) -> str:
    # 0..255 in three columns: a label and three gains fit PANEL_COLUMNS
    return " ".join(f"{v:3d}" for v in values)


def status_text(s: StationState, pending: str | None = None) -> str:
    """The Fig. 2.3.3 panel as text; `pending` is what quitting now would lose
    (StationProtocol.unsaved), for the data status."""
    leaks = s.leaks()
    lines = []
    for box in ("control", "camera", "battery"):
        mark = "[b white on red] WATER! [/]" if box in leaks else "[green]dry[/]"
        lines.append(f"{box.capitalize():8s} box  {mark}")
    lines.append("")
    lines.append(f"Data      {data_status(s, pending)}")
    lines.append(f"Aperture  {s.iris:02X}")
    # roll and pitch on lines of their own: together they wrap at 80 columns
    lines.append(f"Roll des  {s.euler_des[0]:4d}°")
    lines.append(f"Pitch des {s.euler_des[1]:4d}°")
    g = s.gains
    lines.append(f"Prop      {_fmt_gains(g.prop)}")
    lines.append(f"Rate      {_fmt_gains(g.rate)}")
    lines.append(f"Intgrl    {_fmt_gains(g.integral)}")
    lines.append(f"Depth     {_fmt_gains(g.depth)}")
    lines.append(f"File      {s.data_file or '(automatic)'}")
    if s.last_file:
        lines.append(f"Last file {s.last_file}")
    return "\n".join(lines)


def data_status(s: StationState, pending: str | None = None) -> str:
    """Data taking / dump status with the sample counters (RX_PGauge p, RX_Gyros g): the
    state, and on a row of its own below the details. `pending` is what quitting now would
    lose (StationProtocol.unsaved, the quit warning's words; None: nothing), so the panel
    names the same pending states the quit warning does: a dump in progress, a run in
    progress, a run ended whose dump has not started (link lost, or not yet begun)."""
    d = s.dump
    if d is not None and not d.finished:
        return f"[b yellow]DUMPING[/]\n{len(d.gauges)}/{len(d.gyros)} of {d.announced}"
    if s.switches & TKDATA:
        if pending is None:  # the vehicle never saw it: no run yet, nothing to lose (unsaved)
            return "[b yellow]TAKING DATA[/]\nnot seen by vehicle"
        return "[b yellow]TAKING DATA[/]"
    if pending is not None:  # neither dumping nor taking data: a run ended, its dump not begun
        return "[b yellow]RUN ENDED[/]\nwaiting for the dump"
    if s.dumps_done:
        n = len(d.complete_samples()) if d is not None else 0
        return f"idle\nlast run {n} samples"
    return "idle"


def uplink_text(s: StationState) -> str:
    """The optional `s` display: THC, RHC, switches, gyros (°/s), gauges (counts)."""
    if not s.display:
        return "[dim]uplink display off (s)[/]"
    # (each row within PANEL_COLUMNS: the gyro rates and the four gauges under their labels)
    thc = " ".join(f"{v - HC_CENTRE:4d}" for v in s.thc)
    rhc = " ".join(f"{v - HC_CENTRE:4d}" for v in s.rhc)
    gyro = " ".join(f"{r:6.2f}" for r in gyro_rates_dps(s.gyros)) if s.gyros else "—"
    gauges = " ".join(f"{v:4d}" for v in s.gauges) if s.gauges else "—"
    return (f"THC:  {thc}\nRHC:  {rhc}\nSwitches: {s.switches:02X}\n"
            f"Gyros (°/s):\n{gyro}\nPGauges:\n{gauges}")


def attitude_text(s: StationState, now: float) -> str:
    """Roll, pitch, depth from the uplinked gauges, and link health."""
    if s.attitude:
        r, p, d = s.attitude
        att = f"Roll  {r:7.1f}°\nPitch {p:7.1f}°\nDepth {d:7.2f} ft"
    else:
        att = "Roll      —\nPitch     —\nDepth     —"
    L = s.link
    heard = "never" if L.last_heard is None else f"{now - L.last_heard:5.1f} s ago"
    state = {"LOST": "[b white on red] LINK LOST [/]", "waiting": "[yellow]waiting[/]",
             "up": "[green]up[/]"}[s.link_state]
    # (each row within PANEL_COLUMNS: bad messages and time since heard on rows of their own)
    return (f"{att}\n\nLink  {state}\nrx {L.rx_rate:5.1f}/s tx {L.tx_rate:5.1f}/s\n"
            f"bad   {L.bad_messages}\nheard {heard}")


_WRAP_CONSOLE = Console(file=io.StringIO())  # rich wraps with it (no output)


def fit_messages(messages: list[Text], width: int, rows: int = MESSAGE_ROWS) -> Text:
    """The message lines: `messages` oldest first, each starting on a line of its own and
    wrapped at word boundaries to `width`. When all of them need more than `rows` rows the
    newest is kept whole and the older ones get the rows left, cut with their last row
    ending in `…`, or left out if none is left (a dump's file names in a long data folder
    must stay readable: the operator needs them more than the line before). Only a newest
    message longer than `rows` rows on its own is cut."""
    width = max(width, 2)
    wrapped = [list(m.wrap(_WRAP_CONSOLE, width)) or [Text("")] for m in messages]
    for lines in wrapped:
        for line in lines:
            line.rstrip()  # the space a line broke at
    out: list[Text] = []
    budget = rows
    for i in reversed(range(len(wrapped))):  # newest first
        lines = wrapped[i]
        keep = min(len(lines), budget)
        if keep <= 0:
            break
        if keep < len(lines):
            last = lines[keep - 1].copy()
            if last.cell_len >= width:
                last.truncate(width - 1)
            last.append("…")
            lines = [*lines[: keep - 1], last]
        out = lines + out
        budget -= keep
        if budget <= 0:
            break
    return Text("\n").join(out)


class ConsoleFooter(Footer):
    """The key footer, always showing every command key it lists: the full labels when they
    fit (with Textual's ^p palette key), else FOOTER_SHORT's (80 columns; the palette key
    is then left off if it does not fit too: Ctrl-P still opens it). In the input line Esc
    reads "Cancel"."""

    def compose(self) -> ComposeResult:
        keys = list(super().compose())
        if getattr(self.app, "_prompt_key", None) is not None:
            for k in keys:
                if isinstance(k, FooterKey) and k.key == "escape":
                    k.description = "Cancel"

        def width(ks) -> int:  # FooterKey: " key " + "description " (+2 for the palette's)
            return sum(len(k.key_display) + 3 + len(k.description)
                       + (2 if k.has_class("-command-palette") else 0) for k in ks)

        room = self.app.size.width
        if width(keys) > room:
            for k in keys:
                if isinstance(k, FooterKey) and k.key in FOOTER_SHORT and k.description != "Cancel":
                    k.tooltip = k.tooltip or k.description
                    k.description = FOOTER_SHORT[k.key]
            if width(keys) > room:
                keys = [k for k in keys if not k.has_class("-command-palette")]
        yield from keys


class PanelSwitch(Switch, can_focus=False):
    """A switch toggled by its key (1–8) or a click, never by the focus: Tab cannot move the
    focus out of the input line onto a switch, nor space or Enter toggle one left focused."""


class SecsConsole(App):
    """`astro-run` without --headless. `engine` must already be built; the app starts its thread."""

    TITLE = "ASTRO — SECS control station"
    AUTO_FOCUS = None  # focusing the first switch would scroll the panels off a small screen
    CSS = """
    Screen { layout: vertical; overflow: hidden; }
    #main { height: 1fr; overflow-y: auto; scrollbar-size-vertical: 1; }
    #top { height: auto; }
    .panel { border: round $accent; padding: 0 1; height: auto; width: 1fr; }
    #switches { layout: grid; grid-size: 4; grid-rows: 3; height: auto; }
    .sw { width: 1fr; height: 3; }
    .sw Static { width: auto; padding: 1 0 0 0; }
    .chart-row { height: 5; }
    .chart-label { width: 24; padding: 2 1 0 0; }
    Sparkline { width: 1fr; height: 5; }
    #prompt { display: none; height: 3; }
    #prompt.shown { display: block; }
    #message { height: auto; min-height: 2; max-height: %d; padding: 0 1; }
    .alarm { background: $error; }
    """ % MESSAGE_ROWS
    BINDINGS = [
        *[Binding(k, f"command('{k}')", COMMANDS[k].text.split(" (")[0], show=k in "eptrjla")
          for k in "idsoaetprjl"],
        Binding("escape", "escape", "Quit"),
        # Textual's own quit key, overridden: in the input line it cancels, as Esc does
        # (priority, so the Input widget cannot swallow it)
        Binding("ctrl+q", "escape", "Quit", show=False, priority=True),
        *[Binding(str(n + 1), f"toggle({n})", SWITCHES[n][2], show=False) for n in range(8)],
        *[Binding(k, f"jog('{hc}', {axis}, {d})", label, show=False) for k, hc, axis, d, label in JOGS],
        Binding("c", "centre", "Centre HCs", show=False),
    ]

    def __init__(self, engine: StationEngine, *, refresh: float = 0.2, chart_span: float = 60.0,
                 jog_step: int = 16, bell: bool = True, gamepad=None,
                 before_leaving: Callable[[], None] | None = None) -> None:
        super().__init__()
        self.engine = engine
        # called on leaving while the link thread still runs: the last commands go out
        self.before_leaving = before_leaving
        self.refresh_period = refresh
        self.chart_span = chart_span
        self.jog_step = jog_step
        self.bell_enabled = bell
        self.gamepad = gamepad
        self._prompt_key: str | None = None
        self._quit_armed: str | None = None  # the pending data a first quit warned about
        self._left = False
        self._said_until = 0.0  # wall time until which a _say message stays on screen
        self._messages: list[Text] = []  # what the message lines show (refit on resize)
        self.exit_report: tuple[str | None, bool] = (None, False)  # set on leaving (cli prints)
        self._syncing = False
        self._last_bell = float("-inf")

    # ---- layout ------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        # Panels, switches and charts share what the input line, the message lines and the
        # footer leave (those three always stay on screen; the rest scrolls in a small terminal).
        with Vertical(id="main"):
            with Horizontal(id="top"):
                yield Static(id="status", classes="panel")
                yield Static(id="attitude", classes="panel")
                yield Static(id="uplink", classes="panel")
            with Horizontal(id="switches"):
                for n, (bit, name, label) in enumerate(SWITCHES):
                    with Horizontal(classes="sw"):
                        yield PanelSwitch(False, id=f"sw-{name}")
                        yield Static(f"{n + 1} {SHORT[n]}")
            for q, unit in (("roll", "°"), ("pitch", "°"), ("depth", "ft")):
                with Horizontal(classes="chart-row"):
                    yield Static(id=f"label-{q}", classes="chart-label")
                    yield Sparkline([0.0], id=f"chart-{q}")
        yield Input(id="prompt", disabled=True)
        yield Static(id="message")
        yield ConsoleFooter()

    def on_resize(self, event) -> None:
        self._lay_out_switches(event.size.width)
        self._show_messages(self._messages)
        try:
            self.query_one(ConsoleFooter).refresh(recompose=True)  # labels for the new width
        except NoMatches:
            pass

    def _lay_out_switches(self, width: int) -> None:
        """One row of eight switches when each gets SWITCH_CELL columns, else two of four
        (80 columns: 8 × 10 would hide every label under the next switch)."""
        try:
            row = self.query_one("#switches")
        except NoMatches:
            return
        row.styles.grid_size_columns = 8 if width >= 8 * SWITCH_CELL else 4

    def on_mount(self) -> None:
        self._lay_out_switches(self.size.width)
        self._install_signals()
        self.engine.run_in_thread()
        self.set_interval(self.refresh_period, self.refresh_view)
        self.refresh_view()

    def on_unmount(self) -> None:
        self.engine.stop()

    # ---- view --------------------------------------------------------------------------
    def refresh_view(self) -> None:
        try:
            self._refresh_view()
        except NoMatches:
            pass  # the screen is being built or torn down: nothing to update yet

    def _refresh_view(self) -> None:
        if self.engine.error is not None:
            self.leave(failed=f"link failed: {self.engine.error}")
            return
        if self.gamepad is not None:
            thc, rhc = self.gamepad.read()
            self.engine.call(self.engine.protocol.set_hand_controllers, thc, rhc)
        # the state and what quitting now would lose (the quit warning's words, which the
        # data status follows), taken together so the two agree
        p = self.engine.protocol
        s, pending = self.engine.call(lambda: (p.state.snapshot(), p.unsaved()))
        now = self.engine.clock()
        status = self.query_one("#status", Static)
        status.update(status_text(s, pending))
        status.set_class(bool(s.leaks()), "alarm")
        att = self.query_one("#attitude", Static)
        att.update(attitude_text(s, now))
        att.set_class(s.link_lost, "alarm")
        self.query_one("#uplink", Static).update(uplink_text(s))
        self._syncing = True
        try:
            for bit, name, _ in SWITCHES:
                sw = self.query_one(f"#sw-{name}", Switch)
                if sw.value != bool(s.switches & bit):
                    with sw.prevent(Switch.Changed):
                        sw.value = bool(s.switches & bit)
        finally:
            self._syncing = False
        recent = [h for h in s.history if h.t >= now - self.chart_span]
        for q, unit in (("roll", "°"), ("pitch", "°"), ("depth", "ft")):
            data = [getattr(h, q) for h in recent] or [0.0]
            self.query_one(f"#chart-{q}", Sparkline).data = data
            rng = f"{min(data):.1f}…{max(data):.1f}" if recent else "—"
            self.query_one(f"#label-{q}", Static).update(f"{q:5s} {rng} {unit}")
        if self._quit_armed is not None and pending is None:
            self._quit_armed = None  # the run was saved: the next quit needs no confirmation
        if not self._prompt_key and time.monotonic() >= self._said_until:
            self._show_messages([Text(line) for line in list(s.log)[-2:]])
        alarm = bool(s.leaks()) or s.link_lost
        if alarm and s.alarm_sound and self.bell_enabled and now - self._last_bell >= BELL_EVERY:
            self._last_bell = now
            self.bell()

    def _say(self, text: str, error: bool = False) -> None:
        """Show `text` on the message line and keep it there for SAY_HOLD seconds."""
        self._said_until = time.monotonic() + SAY_HOLD
        self._show_messages([Text(text, style="bold red" if error else "")])

    def _show_messages(self, messages: list[Text]) -> None:
        """Put `messages` (oldest first) on the message lines, each whole if they fit in
        MESSAGE_ROWS rows (plain text: a `[` in a file name is not markup)."""
        self._messages = messages
        try:
            box = self.query_one("#message", Static)
        except NoMatches:
            return
        box.update(fit_messages(messages, self.size.width - 2))  # padding 0 1

    # ---- actions -----------------------------------------------------------------------
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """While the input line is open no key flies the vehicle or sets a switch (the arrow
        and page keys, which the Input does not take, would otherwise jog the THC). The
        command keys type into it (the Input takes them first, so the footer leaves them
        off); should one reach the app there all the same, it does nothing."""
        if self._prompt_key is not None:
            if action in FLYING_ACTIONS:
                return False
            if action == "command":
                return None
        return True

    def action_command(self, key: str) -> None:
        cmd = COMMANDS[key]
        if cmd.needs_input:
            self._open_prompt(key)
            return
        self._run(key, None)

    def _open_prompt(self, key: str) -> None:
        cmd = COMMANDS[key]
        s = self.engine.snapshot()
        g = s.gains
        current = {"e": s.euler_des, "p": g.prop, "r": g.rate, "j": g.integral, "l": g.depth}.get(key)
        box = self.query_one("#prompt", Input)
        box.placeholder = cmd.prompt
        box.border_title = cmd.prompt
        box.value = " ".join(map(str, current)) if current is not None else (s.data_file or "")
        box.disabled = False
        box.add_class("shown")
        self._prompt_key = key
        self.refresh_bindings()  # the footer: Esc "Cancel"
        self._say(f"{cmd.prompt} — Enter to send, Esc to cancel")
        box.focus()

    def _close_prompt(self) -> None:
        box = self.query_one("#prompt", Input)
        box.remove_class("shown")
        box.disabled = True
        self._prompt_key = None
        self.refresh_bindings()
        self.set_focus(None)

    def on_input_submitted(self, event: Input.Submitted) -> None:
        key = self._prompt_key
        if key is None:
            return
        if self._run(key, event.value):
            self._close_prompt()

    def _run(self, key: str, text: str | None) -> bool:
        try:
            out = self.engine.call(self.engine.protocol.command, key, text)
        except CommandError as e:
            self._say(f"refused: {e}", error=True)
            return False
        self._say(out.note)
        self.refresh_view()
        return True

    def action_escape(self) -> None:
        if self._prompt_key is not None:
            self._close_prompt()
            self._say("cancelled")
            return
        self.request_quit()

    async def action_quit(self) -> None:
        """Textual's quit action (Ctrl-Q, the command palette): the same rule as Esc — in the
        input line it cancels; a pending run or dump is not lost silently."""
        self.action_escape()

    def request_quit(self) -> None:
        """Quit, unless a data run or dump is pending and this is the first try (then warn)."""
        pending = self.engine.call(self.engine.protocol.unsaved)
        if pending is not None and self._quit_armed is None:
            self._quit_armed = pending
            s = self.engine.snapshot()
            todo = "switch 8 off and let the dump finish" if s.switches & TKDATA else "let the dump finish"
            self._say(f"{pending}: {todo}; Esc again to discard it", error=True)
            return
        self.leave()

    def leave(self, signalled: bool = False, failed: str | None = None) -> None:
        """Stop now: save a dump that is all in, keep the line saying what was lost.

        Exit status 1 when a signal stopped the station with data lost, or when the link
        failed (`failed`: the message shown on leaving; the DATA NOT SAVED line, if any, is
        in `exit_report` as for every other way of leaving); 0 otherwise (an operator who
        pressed Esc twice chose to discard)."""
        if self._left:
            return
        self._left = True
        p = self.engine.protocol
        if failed is None and self.before_leaving is not None:
            self.before_leaving()  # (a failed link takes nothing more)
        self.exit_report = self.engine.call(p.abandon)
        self.engine.call(p.command, "escape")
        if failed is not None:
            self.exit(message=failed, return_code=1)
            return
        self.exit(return_code=1 if signalled and self.exit_report[1] else 0)

    def _install_signals(self) -> None:
        """SIGTERM / SIGHUP leave at once (terminal restored); SIGINT counts as a quit key."""
        import asyncio
        import signal

        try:
            loop = asyncio.get_running_loop()
            loop.add_signal_handler(signal.SIGINT, self.request_quit)
            for sig in (signal.SIGTERM, signal.SIGHUP):
                loop.add_signal_handler(sig, self.leave, True)
        except (NotImplementedError, RuntimeError, ValueError, AttributeError):
            pass  # no loop signal handlers here (Windows, or not the main thread)

    def action_toggle(self, n: int) -> None:
        name = SWITCHES[n][1]
        self.engine.call(self.engine.protocol.set_switch, name)
        self.refresh_view()

    def on_switch_changed(self, event: Switch.Changed) -> None:
        if self._syncing or event.switch.id is None:
            return
        name = event.switch.id.removeprefix("sw-")
        self.engine.call(self.engine.protocol.set_switch, name, event.value)

    def action_jog(self, hc: str, axis: int, direction: int) -> None:
        s = self.engine.snapshot()
        values = list(getattr(s, hc))
        values[axis] = max(0, min(255, values[axis] + direction * self.jog_step))
        p = self.engine.protocol
        self.engine.call(p.set_hand_controllers, **{hc: values})
        self._say(f"{hc.upper()} {' '.join(f'{v - HC_CENTRE:+d}' for v in values)}")

    def action_centre(self) -> None:
        p = self.engine.protocol
        self.engine.call(p.set_hand_controllers, [HC_CENTRE] * 3, [HC_CENTRE] * 3)
        self._say("hand controllers centred")

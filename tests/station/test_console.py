"""Console keys with textual's Pilot: each command sends the right bytes; bad input is refused."""

import asyncio
import time

import pytest

from astro.pivecs import Side, Status, memory_link_pair
from astro.pivecs.dispatcher import Endpoint
from astro.station.console import SecsConsole
from astro.station.engine import StationEngine
from astro.station.state import SWITCHES


def make(tmp_path, bell=False):
    veh_link, stn_link = memory_link_pair(baudrate=1_000_000)  # fast line: short test
    engine = StationEngine(stn_link, clock=time.monotonic, data_dir=str(tmp_path))
    veh = Endpoint(Side.VEHICLE, veh_link)
    frames = []
    for spec in veh.recv_table:
        if spec.name != "COMTEST":
            veh.on(spec.name, lambda m: frames.append(m.frame))
    return SecsConsole(engine, refresh=0.1, bell=bell), veh, frames


async def pump(pilot, veh, seconds=0.15):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        veh.poll()
        await pilot.pause(0.02)


async def take_data(pilot, veh):
    """Switch 8 on, and the vehicle asks for the panel (as the real one does continuously),
    so it sees the run: a run pending. (One it never saw is no run, and nothing pending.)"""
    await pilot.press("8")
    await pump(pilot, veh, 0.05)
    veh.request("TXSPANEL")


def sent(frames, header):
    return [f for f in frames if f[0] == header]


async def last_sent(pilot, veh, frames, header, timeout=10.0):
    """The last frame with `header` the vehicle got, pumping until one came or it is as
    expected (the station's thread may be late on a loaded box; a generous deadline, not
    a fixed pump, keeps the test from flaking)."""
    end = time.monotonic() + timeout
    while not sent(frames, header) and time.monotonic() < end:
        veh.poll()
        await pilot.pause(0.02)
    got = sent(frames, header)
    return got[-1] if got else None


async def settled_last(pilot, veh, frames, header, want, timeout=10.0):
    """Pump until the last `header` frame equals `want` or the deadline passes; returns it."""
    end = time.monotonic() + timeout
    while True:
        got = await last_sent(pilot, veh, frames, header, timeout)
        if got == want or time.monotonic() >= end:
            return got
        veh.poll()
        await pilot.pause(0.02)


async def _keys(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("i")
        assert await settled_last(pilot, veh, frames, 0xB9, bytes.fromhex("B901")) == bytes.fromhex("B901")  # RXCAMERA iris 1
        await pilot.press("d")
        assert await settled_last(pilot, veh, frames, 0xB9, bytes.fromhex("B900")) == bytes.fromhex("B900")

        # e opens a prompt; typed values are stored, t transmits (defect 1)
        await pilot.press("e")
        app.query_one("#prompt").value = ""
        await pilot.press(*"-30 45", "enter")
        await pump(pilot, veh)
        assert not sent(frames, 0xC4)
        await pilot.press("t")
        want = bytes.fromhex("C41E2D0100")  # SPEC §4 vector
        assert await settled_last(pilot, veh, frames, 0xC4, want) == want

        for key, text, frame in (
            ("p", "9 9 9", "CB090909"),
            ("r", "7 8 11", "D307080B"),
            ("j", "5 6", "DA0506"),
            ("l", "30 31 32", "E31E1F20"),
        ):
            await pilot.press(key)
            app.query_one("#prompt").value = text  # typing is exercised above with `e`
            await pilot.press("enter")
            want = bytes.fromhex(frame)
            assert await settled_last(pilot, veh, frames, want[0], want) == want, key

        # switches 1 (power), 2 (P), 3 (D), 5 (depth), 6 (I): the SPEC's B1 EC
        for n in "12356":
            await pilot.press(n)
        veh.request("TXSPANEL")  # the panel goes out when the vehicle asks (TX_SPanel)
        assert await last_sent(pilot, veh, frames, 0xB1) == bytes.fromhex("B1EC")
        assert app.query_one("#sw-power").value is True

        # a names the data file, s shows the uplink display
        await pilot.press("a")
        app.query_one("#prompt").value = str(tmp_path / "run7.dat")
        await pilot.press("enter")
        await pilot.press("s")
        await pump(pilot, veh, 0.3)
        assert app.engine.state.data_file == str(tmp_path / "run7.dat")
        assert "THC:" in str(app.query_one("#uplink").render())

        # jog: THC x up one step of 16 from centre
        await pilot.press("up")
        veh.request("TXTHC")
        assert await last_sent(pilot, veh, frames, 0xA3) == bytes((0xA3, 0x90, 0x80, 0x80))


async def _invalid(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("p")
        app.query_one("#prompt").value = "300 8 8"
        await pilot.press("enter")
        await pump(pilot, veh, 0.2)
        message = str(app.query_one("#message").render())
        assert "refused" in message and "outside 0…255" in message
        assert not sent(frames, 0xCB)
        assert app.engine.state.gains.prop == [8, 8, 8]
        assert "shown" in app.query_one("#prompt").classes  # still open to correct
        await pilot.press("escape")  # cancels the prompt, does not quit
        await pump(pilot, veh, 0.1)
        assert app.is_running and "shown" not in app.query_one("#prompt").classes
        await pilot.press("e")
        app.query_one("#prompt").value = "0 95"
        await pilot.press("enter")
        await pump(pilot, veh, 0.1)
        assert "pitch 95 is outside" in str(app.query_one("#message").render())


async def _digit_groups_and_foreign_digits(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        for typed, field in (("1_0 2 3", "roll '1_0'"), ("\u0663 2 3", "roll '\u0663'")):
            # WHEN a gain is typed at the p prompt with a digit group or an Arabic-Indic digit
            await pilot.press("p")
            app.query_one("#prompt").value = typed
            await pilot.press("enter")
            await pump(pilot, veh, 0.2)
            # THEN it is refused naming the field, nothing is sent, the gains stay
            message = str(app.query_one("#message").render())
            assert f"refused: {field} is not a whole number" in message
            assert not sent(frames, 0xCB)
            assert app.engine.state.gains.prop == [8, 8, 8]
            await pilot.press("escape")


def test_the_prompt_takes_only_ascii_whole_numbers(tmp_path):
    # GIVEN a console
    asyncio.run(_digit_groups_and_foreign_digits(tmp_path))


async def _leak(tmp_path):
    app, veh, frames = make(tmp_path, bell=True)
    bells = []
    app.bell = lambda: bells.append(1)
    veh.on_request("TXSTATS", lambda: Status.CAMERA_LEAK)
    async with app.run_test() as pilot:
        await pump(pilot, veh, 0.8)
        status = app.query_one("#status")
        text = str(status.render())
        assert "WATER!" in text and "alarm" in status.classes
        assert app.engine.state.leaks() == ["camera"]
        assert bells  # the alarm rings
        await pilot.press("o")
        await pump(pilot, veh, 0.1)
        assert app.engine.state.alarm_sound is False
        bells.clear()
        await pump(pilot, veh, 0.5)
        assert not bells  # muted


def test_keys_send_the_right_bytes(tmp_path):
    asyncio.run(_keys(tmp_path))


def test_invalid_input_is_refused_with_a_message(tmp_path):
    asyncio.run(_invalid(tmp_path))


def test_leak_status_shows_the_alarm(tmp_path, monkeypatch):
    monkeypatch.setattr("astro.station.console.BELL_EVERY", 0.1)
    asyncio.run(_leak(tmp_path))


async def _quit_during_run(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await take_data(pilot, veh)  # take data on: a run is pending
        await pump(pilot, veh)
        # WHEN the operator presses Esc (or Ctrl-Q) once
        await pilot.press("escape")
        await pump(pilot, veh, 0.4)  # past a refresh: the warning must stay on screen
        msg = str(app.query_one("#message").render())
        # THEN the station does not quit and says what would be lost
        assert app.is_running
        assert "data run in progress" in msg and "Esc again" in msg
        await pilot.press("ctrl+q")
        await pump(pilot, veh)
    # AND the second quit confirms: the app leaves with the line saying what was not saved
    assert not app.is_running
    line, lost = app.exit_report
    assert lost and line.startswith("DATA NOT SAVED: data run in progress")
    assert list(tmp_path.iterdir()) == []


def test_quit_during_a_data_run_warns_first_then_confirms(tmp_path):
    # GIVEN a console with take data on
    asyncio.run(_quit_during_run(tmp_path))


async def _quit_idle(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("escape")
        await pump(pilot, veh)
    assert not app.is_running and app.exit_report == (None, False)


def test_quit_with_nothing_pending_is_immediate(tmp_path):
    # GIVEN an idle console WHEN Esc THEN it quits at once with nothing to report
    asyncio.run(_quit_idle(tmp_path))


async def _small_terminal(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pump(pilot, veh)
        screen = app.screen.region
        # WHEN the operator presses e THEN the input line is on screen
        await pilot.press("e")
        await pump(pilot, veh)
        prompt = app.query_one("#prompt")
        assert prompt.display and screen.contains_region(prompt.region)
        # AND WHEN the input is refused THEN the message saying so is on screen too
        prompt.value = "300 0"
        await pilot.press("enter")
        await pump(pilot, veh, 0.3)
        msg = app.query_one("#message")
        assert screen.contains_region(msg.region) and msg.region.height >= 1
        assert "refused: roll 300" in str(msg.render())
        # AND the status panel still starts at the top (nothing scrolled it away)
        assert app.query_one("#status").region.y <= 1


def test_input_and_messages_stay_visible_in_an_80x24_terminal(tmp_path):
    # GIVEN the console in an 80×24 terminal
    asyncio.run(_small_terminal(tmp_path))


async def _jog(tmp_path):
    app, veh, frames = make(tmp_path)  # refresh every 0.1 s
    async with app.run_test() as pilot:
        await pump(pilot, veh)
        # WHEN a jog key is pressed and several refreshes pass
        await pilot.press("up")
        await pump(pilot, veh, 0.6)
        # THEN its feedback is still on the message line
        assert "THC +16 +0 +0" in str(app.query_one("#message").render())


def test_jog_feedback_survives_the_next_refresh(tmp_path):
    # GIVEN a console
    asyncio.run(_jog(tmp_path))


async def _quit_right_after_a_switch(tmp_path, got):
    import threading

    veh_link, stn_link = memory_link_pair(baudrate=1_000_000)
    engine = StationEngine(stn_link, clock=time.monotonic, data_dir=str(tmp_path))
    veh = Endpoint(Side.VEHICLE, veh_link)
    veh.on("RXSPANEL", lambda m: got.append(int(m.value)))
    leaving, stop = threading.Event(), threading.Event()

    def vehicle():  # asks for the panel only once the station is leaving: the worst case
        leaving.wait()
        while not stop.is_set():
            veh.request("TXSPANEL")
            veh.poll(0.05)

    def before_leaving():
        got.append(("link thread alive", engine._thread is not None and engine._thread.is_alive()))
        leaving.set()
        engine.drain()

    t = threading.Thread(target=vehicle, daemon=True)
    t.start()
    app = SecsConsole(engine, refresh=0.1, bell=False, before_leaving=before_leaving)
    async with app.run_test() as pilot:
        await pilot.pause(0.1)
        # WHEN power is switched on and the operator quits at once
        await pilot.press("1", "escape")
        await pilot.pause(0.1)
    stop.set()
    leaving.set()
    t.join(1)
    return app


def test_quitting_right_after_a_switch_still_delivers_it(tmp_path):
    # GIVEN a console whose vehicle asks for the panel only after the quit key
    got = []
    app = asyncio.run(_quit_right_after_a_switch(tmp_path, got))
    # THEN the console waited while its link still ran, and the vehicle got the panel with
    # power on before the link stopped
    assert got[0] == ("link thread alive", True)
    assert not app.is_running and len(got) > 1 and got[-1] & 0x80


async def _ctrl_q_in_prompt(tmp_path, pending):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        if pending:
            await take_data(pilot, veh)  # take data on: a run is pending
        await pilot.press("e")  # the input line is open and has the focus
        await pump(pilot, veh)
        # WHEN the operator presses Ctrl-Q in it
        await pilot.press("ctrl+q")
        await pump(pilot, veh)
        # THEN it cancels the input, as Esc does: the console neither quits nor warns
        assert app.is_running
        assert "shown" not in app.query_one("#prompt").classes
        assert "cancelled" in str(app.query_one("#message").render())
        assert app._quit_armed is None
        # AND outside the input line Ctrl-Q quits (after the warning when a run is pending)
        await pilot.press("ctrl+q")
        await pump(pilot, veh)
        assert app.is_running is pending


def test_ctrl_q_in_the_input_line_cancels_it(tmp_path):
    # GIVEN an idle console with the Euler-angle prompt open
    asyncio.run(_ctrl_q_in_prompt(tmp_path, pending=False))


def test_ctrl_q_in_the_input_line_cancels_it_during_a_data_run(tmp_path):
    # GIVEN a console taking data, with the Euler-angle prompt open
    asyncio.run(_ctrl_q_in_prompt(tmp_path, pending=True))


async def _link_fails_during_run(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await take_data(pilot, veh)  # take data on: a run is pending
        await pump(pilot, veh)

        def broken(*a, **k):
            raise OSError("read from socket://peer failed: socket disconnected")

        # WHEN the link fails (the next read raises in the link thread)
        app.engine.endpoint.poll = broken
        await pump(pilot, veh, 0.5)
    # THEN the console leaves with status 1 and the line saying what was not saved
    assert not app.is_running and app.return_code == 1
    line, lost = app.exit_report
    assert lost and line.startswith("DATA NOT SAVED: data run in progress (switch 8 on")
    assert list(tmp_path.iterdir()) == []


def test_link_failure_during_a_data_run_says_what_was_not_saved(tmp_path):
    # GIVEN a console taking data
    asyncio.run(_link_fails_during_run(tmp_path))


def screen_lines(app) -> list[str]:
    """The screen as rendered, one string per line (textual's compositor)."""
    return [strip.text for strip in app.screen._compositor.render_strips()]


async def _switch_labels(tmp_path):
    from astro.station.console import SHORT

    app, veh, frames = make(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await pump(pilot, veh)
        row = app.query_one("#switches")
        app.query_one("#main").scroll_to_widget(row, animate=False)
        await pump(pilot, veh)
        # WHEN the switch row is read off the screen
        lines = screen_lines(app)
        top, bottom = max(row.region.y, 0), min(row.region.bottom, len(lines))
        text = "\n".join(lines[top:bottom])
        # THEN every switch shows its key and its label
        for n, label in enumerate(SHORT):
            assert f"{n + 1} {label}" in text, text


def test_switch_labels_are_readable_in_an_80x24_terminal(tmp_path):
    # GIVEN the console in an 80×24 terminal
    asyncio.run(_switch_labels(tmp_path))


async def _display_while_taking_data(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("s")
        assert app.engine.state.display is True
        await pilot.press("8")  # take data: the display goes off (WPVSECS.C)
        await pump(pilot, veh)
        assert app.engine.state.display is False
        # WHEN the operator presses s while taking data
        await pilot.press("s")
        await pump(pilot, veh)
        # THEN the display stays off and the message line says why
        assert app.engine.state.display is False
        assert "uplink display off" in str(app.query_one("#uplink").render())
        assert "stays off while taking data" in str(app.query_one("#message").render())
        # AND once data taking is over, s shows it again
        await pilot.press("8", "s")
        await pump(pilot, veh)
        assert app.engine.state.display is True


def test_s_while_taking_data_leaves_the_display_off(tmp_path):
    # GIVEN a console with the uplink display on
    asyncio.run(_display_while_taking_data(tmp_path))


# Every key that flies the vehicle or sets a switch (docs/station.md "Keys"), and Tab
# followed by space (a focused switch toggles on space).
FLYING_KEYS = ("up", "down", "left", "right", "pageup", "pagedown", "home", "end",
               "shift+up", "shift+down", "shift+left", "shift+right", "comma", "full_stop",
               "c", *"12345678", "tab", "space")


async def _flying_keys_in_prompt(tmp_path):
    from astro.station.state import HC_CENTRE

    app, veh, frames = make(tmp_path)
    async with app.run_test() as pilot:
        await pilot.press("p")  # the input line is open and has the focus
        app.query_one("#prompt").value = ""
        # WHEN the operator presses every flying and switch key in it, one after another
        for key in FLYING_KEYS:
            await pilot.press(key)
            s = app.engine.snapshot()
            # THEN (after each: up then down would cancel out) neither hand controller
            # moved and no switch changed
            assert s.thc == [HC_CENTRE] * 3 and s.rhc == [HC_CENTRE] * 3, (key, s.thc, s.rhc)
            assert s.switches == 0, (key, hex(s.switches))
        await pump(pilot, veh, 0.3)
        # AND the line is still open, with the focus, holding what was typed
        assert not any(app.query_one(f"#sw-{name}").value for _, name, _ in SWITCHES)
        assert "shown" in app.query_one("#prompt").classes
        assert app.focused is app.query_one("#prompt")
        assert "12345678" in app.query_one("#prompt").value.replace(" ", "")
        # AND once the line is closed the same keys fly again
        await pilot.press("escape", "up", "1")
        veh.request("TXTHC")
        want = bytes((0xA3, HC_CENTRE + 16, HC_CENTRE, HC_CENTRE))
        assert await settled_last(pilot, veh, frames, 0xA3, want) == want
        assert app.engine.snapshot().switches & SWITCHES[0][0]


def test_flying_keys_do_nothing_while_the_input_line_is_open(tmp_path):
    # GIVEN a console with the proportional-gain prompt open
    asyncio.run(_flying_keys_in_prompt(tmp_path))


async def until(pilot, veh, condition, timeout=10.0):
    """Pump until condition() holds or the deadline passes; returns its last value."""
    end = time.monotonic() + timeout
    while not (ok := condition()) and time.monotonic() < end:
        veh.poll()
        await pilot.pause(0.02)
    return ok


def squeeze(text: str) -> str:
    """`text` without white space (where a message wrapped does not matter)."""
    return "".join(text.split())


def message_rows(app) -> str:
    box = app.query_one("#message").region
    return "\n".join(screen_lines(app)[box.y:box.bottom])


async def _long_messages(tmp_path):
    app, veh, frames = make(tmp_path)
    older = ("zero reset: depth switch = level gauge 1 to 2, integral = 4 to 3, HC off = 2 to 3;"
             " gyro zeros recaptured")
    newer = ("wrote 64 samples to /home/astro/runs/astro_20261215_110625 [run 7].dat and"
             " /home/astro/runs/astro_20261215_110625 [run 7].csv")
    app.engine.protocol.link_lost_after = 1e9  # no LINK LOST line after them on a slow box
    async with app.run_test(size=(80, 24)) as pilot:
        await pump(pilot, veh)
        # WHEN two messages longer than the screen is wide come, one after the other
        app.engine.call(app.engine.state.note, older)
        app.engine.call(app.engine.state.note, newer)
        # THEN both are on the message lines whole, oldest first, the brackets as typed
        want = squeeze(older + newer)
        assert await until(pilot, veh, lambda: want in squeeze(message_rows(app))), message_rows(app)
        assert app.screen.region.contains_region(app.query_one("#message").region)
        # AND the panels still start at the top, the footer still on the last row
        assert app.query_one("#status").region.y <= 1
        assert app.query_one("Footer").region.y == 23


def test_long_messages_are_readable_whole_in_an_80x24_terminal(tmp_path):
    # GIVEN the console in an 80×24 terminal
    asyncio.run(_long_messages(tmp_path))


def test_messages_too_long_for_the_rows_keep_the_newest_whole():
    from rich.text import Text

    from astro.station.console import fit_messages

    # GIVEN an older message of five rows' words and a newer one of two, at 20 columns
    older, newer = " ".join(["older"] * 20), "newest message that wraps"
    # WHEN they are fitted to four rows
    rows = fit_messages([Text(older), Text(newer)], 20, rows=4).plain.split("\n")
    # THEN the newest is whole on the last rows, the older cut to the rest ending in …
    assert len(rows) == 4 and all(len(r) <= 20 for r in rows), rows
    assert squeeze(" ".join(rows[2:])) == squeeze(newer)
    assert rows[0].startswith("older") and rows[1].endswith("…")
    # AND when they fit, each starts on its own row and nothing is cut
    rows = fit_messages([Text("short one"), Text(newer)], 20, rows=4).plain.split("\n")
    assert rows == ["short one", "newest message that", "wraps"]
    # AND when the newest alone fills the rows (a dump's names in a long folder), it is
    # whole and the older one is left out rather than cutting it
    longest = " ".join(["newest"] * 11)  # four rows at 20 columns
    rows = fit_messages([Text("older line"), Text(longest)], 20, rows=4).plain.split("\n")
    assert squeeze(" ".join(rows)) == squeeze(longest) and "older" not in " ".join(rows)


async def _footer(tmp_path, size):
    app, veh, frames = make(tmp_path)
    keys = ("a", "e", "t", "p", "r", "j", "l", "esc")
    async with app.run_test(size=size) as pilot:
        def footer() -> str:
            return screen_lines(app)[-1]

        # WHEN the key footer is read off the last row
        # THEN every command key it lists is there with its label
        shown = lambda: all(f" {k} " in f" {footer()}" for k in keys) and "Quit" in footer()
        assert await until(pilot, veh, shown), footer()
        # AND in the input line Esc reads "Cancel"; once it is closed, "Quit" again
        await pilot.press("e")
        assert await until(pilot, veh, lambda: "esc Cancel" in footer()), footer()
        await pilot.press("escape")
        assert await until(pilot, veh, lambda: "esc Quit" in footer()), footer()
        return footer()


def test_the_footer_shows_every_command_key_in_an_80x24_terminal(tmp_path):
    # GIVEN the console in an 80×24 terminal
    row = asyncio.run(_footer(tmp_path, (80, 24)))
    assert "r Rate" in row and "l Depth" in row  # the short labels


def test_the_footer_keeps_its_full_labels_in_a_wide_terminal(tmp_path):
    # GIVEN the console in a 160-column terminal
    row = asyncio.run(_footer(tmp_path, (160, 40)))
    # THEN the labels are the full ones, and the palette key is there
    assert "p Set proportional gains" in row and "^p palette" in row


def panel_rows(app, selector: str) -> list[str]:
    """The rows a panel shows on screen, inside its border and padding."""
    box = app.query_one(selector).content_region
    return [line[box.x:box.right].rstrip() for line in screen_lines(app)[box.y:box.bottom]]


def wrapped_rows(app, selector: str) -> int:
    """How many more rows a panel shows than its text has lines (0: none wrapped)."""
    text = app.query_one(selector).render()
    lines = str(text.plain if hasattr(text, "plain") else text).split("\n")
    return len([r for r in panel_rows(app, selector)]) - len(lines)


def in_row(row: str, values: list[str]) -> bool:
    """Whether `values` stand one after the other on `row` (one row: none wrapped away)."""
    words = row.split()
    return any(words[i:i + len(values)] == values for i in range(len(words)))


async def _panel_rows_fit(tmp_path, size):
    app, veh, frames = make(tmp_path)
    # the widest values each row can show: gauges 4095, gyro counts 0 (−89.67 … −90.22 °/s),
    # hand controllers at 0 (−128 from centre), a long time since last heard
    veh.on_request("TXPGAUGE", lambda: (4095, 4095, 4095, 4095))
    veh.on_request("TXGYROS", lambda: (0, 0, 0))
    async with app.run_test(size=size) as pilot:
        app.engine.call(app.engine.protocol.set_hand_controllers, [0] * 3, [0] * 3)
        await pilot.press("s")
        s = app.engine.state
        assert await until(pilot, veh, lambda: s.gauges is not None and s.gyros is not None)
        await pump(pilot, veh, 0.4)  # past a refresh
        # WHEN the three panels are read off the screen
        uplink = panel_rows(app, "#uplink")
        middle = panel_rows(app, "#attitude")
        # THEN each triple (and the four gauges) is whole on one row, with its label
        rows = "\n".join(uplink)
        assert any(r.startswith("THC:") and in_row(r, ["-128"] * 3) for r in uplink), rows
        assert any(r.startswith("RHC:") and in_row(r, ["-128"] * 3) for r in uplink), rows
        assert any(in_row(r, ["-89.67", "-89.74", "-90.22"]) for r in uplink), rows
        assert any(in_row(r, ["4095"] * 4) for r in uplink), rows
        assert any("Gyros" in r and "°/s" in r for r in uplink), rows
        # AND the link rows are whole: rx with tx, "heard" with its "s ago"
        rows = "\n".join(middle)
        assert any("rx" in r and "/s" in r and "tx" in r for r in middle), rows
        assert any("heard" in r and r.endswith("s ago") for r in middle), rows
        # AND no row of any panel wrapped onto a second line
        for panel in ("#status", "#attitude", "#uplink"):
            assert wrapped_rows(app, panel) == 0, (panel, panel_rows(app, panel))


@pytest.mark.parametrize("size", [(80, 24), (120, 40), (200, 50)])
def test_panel_rows_are_whole_in_80_120_and_200_columns(tmp_path, size):
    # GIVEN the console with the uplink display on, in a terminal of `size`
    asyncio.run(_panel_rows_fit(tmp_path, size))


async def _waiting_for_dump(tmp_path):
    app, veh, frames = make(tmp_path)
    async with app.run_test(size=(80, 24)) as pilot:
        await take_data(pilot, veh)  # a run the vehicle saw
        await pump(pilot, veh)
        assert "TAKING DATA" in str(app.query_one("#status").render())
        # WHEN switch 8 goes off and the vehicle has not started its dump (here: it never
        # says it is dumping, as when the link is lost)
        await pilot.press("8")
        await pump(pilot, veh, 0.4)
        status = "\n".join(panel_rows(app, "#status"))
        # THEN the status panel says the run waits for its dump, not that data is idle
        assert app.engine.call(app.engine.protocol.unsaved) == (
            "data run ended but its dump has not started")
        assert "RUN ENDED" in status and "waiting for the dump" in status, status
        assert "idle" not in status, status
        # AND it fits the 80-column panel (no row wrapped)
        assert wrapped_rows(app, "#status") == 0, status
        # AND the quit warning says the same
        await pilot.press("escape")
        await pump(pilot, veh, 0.3)
        assert "data run ended but its dump has not started" in str(app.query_one("#message").render())
        assert app.is_running


def test_the_status_panel_shows_a_run_waiting_for_its_dump(tmp_path):
    # GIVEN a console whose data run ended (switch 8 off) before its dump began
    asyncio.run(_waiting_for_dump(tmp_path))


def test_the_data_status_names_each_pending_state():
    from astro.station.console import data_status
    from astro.station.state import TKDATA, Dump, StationState

    # GIVEN a station in each data state
    s = StationState()
    # WHEN nothing is pending THEN idle
    assert data_status(s) == "idle"
    # WHEN a run ended and its dump has not started (the quit warning's pending state)
    pending = "data run ended but its dump has not started"
    assert "waiting for the dump" in data_status(s, pending)
    # WHEN an earlier dump was written and a later run waits: not "idle (last run …)"
    s.dumps_done, s.dump = 1, Dump(announced=2, gauges=[(1,) * 4] * 2, gyros=[(1,) * 3] * 2, finished=True)
    assert "idle" not in data_status(s, pending) and "waiting for the dump" in data_status(s, pending)
    assert "idle" in data_status(s) and "last run 2 samples" in data_status(s)
    # WHEN taking data the vehicle has seen, or one it has not yet (nothing to lose)
    s.switches = TKDATA
    assert "TAKING DATA" in data_status(s, "data run in progress (switch 8 on)")
    assert "TAKING DATA" in data_status(s) and "not seen" in data_status(s)
    # WHEN dumping THEN the counters, gauges/gyros of the announced count
    s.switches, s.dump = 0, Dump(announced=9, gauges=[(1,) * 4] * 3, gyros=[(1,) * 3] * 2)
    assert "DUMPING" in data_status(s, "dump in progress") and "3/2 of 9" in data_status(s, "x")


def test_every_panel_row_fits_the_columns_a_panel_has_at_80():
    from rich.text import Text

    from astro.station.console import PANEL_COLUMNS, attitude_text, status_text, uplink_text
    from astro.station.state import TKDATA, Dump, StationState

    # GIVEN a station whose every value is at its widest: leaks in every box, gains 255,
    # angles at their limits, hand controllers at 0, gyro counts 0, gauges 4095, a dump of
    # 65535 samples, a long time since last heard, a lost link
    s = StationState(status=0x0E, iris=15, euler_des=[-180, -90], display=True, link_lost=True,
                     thc=[0] * 3, rhc=[0] * 3, gyros=(0, 0, 0), gauges=(4095,) * 4,
                     attitude=(-179.9, -89.9, 999.99), switches=0xFF, dumps_done=1)
    s.gains.prop = s.gains.rate = s.gains.depth = [255] * 3
    s.gains.integral = [255] * 2
    s.link.rx_rate = s.link.tx_rate = 999.9
    s.link.bad_messages, s.link.last_heard = 99999, 0.0
    gauges, gyros = [(4095,) * 4] * 65535, [(0,) * 3] * 65535
    texts = {"uplink": uplink_text(s), "attitude": attitude_text(s, 99999.0)}
    # WHEN the data status is in each of its states
    for dump, switches, pending in (
        (Dump(announced=65535, gauges=gauges, gyros=gyros), 0, "dump in progress"),
        (None, TKDATA, "data run in progress"), (None, TKDATA, None),
        (None, 0, "data run ended but its dump has not started"),
        (Dump(announced=65535, gauges=gauges, gyros=gyros, finished=True), 0, None),
        (None, 0, None),
    ):
        s.dump, s.switches = dump, switches
        texts[f"status {switches} {pending}"] = status_text(s, pending)
    # THEN every row fits the columns inside a panel at 80 (a long file name aside)
    for what, text in texts.items():
        for row in Text.from_markup(text).plain.split("\n"):
            assert len(row) <= PANEL_COLUMNS, (what, row)


def test_the_link_panel_says_waiting_not_up_before_anything_is_heard():
    from rich.text import Text

    from astro.station.console import attitude_text
    from astro.station.state import StationState

    def link_row(s, now):
        rows = Text.from_markup(attitude_text(s, now)).plain.split("\n")
        return next(r for r in rows if r.startswith("Link"))

    # GIVEN a station that has heard nothing from the vehicle (no vehicle on the port)
    s = StationState()
    # WHEN the panel is drawn THEN the link state is `waiting`, never `up`
    assert link_row(s, 0.5) == "Link  waiting"
    # AND once the vehicle is heard it is up, and after a loss LINK LOST
    s.link.last_heard = 0.4
    assert link_row(s, 0.5) == "Link  up"
    s.link_lost = True
    assert "LINK LOST" in link_row(s, 3.0)

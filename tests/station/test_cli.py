"""astro-run: user errors are one line and exit status 2; --help is complete."""

import os
import subprocess
import sys

import pytest

from astro.station import cli
from astro.station.gamepad import GamepadError, axis_to_byte, map_axes, open_gamepad


def run(args, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(args)
    err = capsys.readouterr().err
    return info.value.code, err


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--script", "x.txt"], "--script needs --headless"),
        (["--headless", "--time-scale", "-1"], "--time-scale"),
        (["--headless", "--config", "/nonexistent.toml"], "does not exist"),
        (["--headless", "--data-dir", "/nonexistent"], "data folder"),
        (["--bogus"], "unrecognized arguments"),
        (["--headless", "--port", "/dev/nonexistent-tty"], "cannot open serial link"),
    ],
)
def test_user_errors_are_one_line_exit_2(args, needle, capsys):
    code, err = run(args, capsys)
    assert code == 2
    assert needle in err and err.startswith("astro-run: error:")
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_bad_config_value_and_script_line(tmp_path, capsys):
    cfg = tmp_path / "a.toml"
    cfg.write_text("[station]\nwlen = 0\n")
    code, err = run(["--headless", "--config", str(cfg)], capsys)
    assert code == 2 and "station.wlen" in err
    script = tmp_path / "s.txt"
    script.write_text("switch power on\nkey p 8 8 300\n")
    code, err = run(["--headless", "--script", str(script)], capsys)
    assert code == 2 and f"{script}:2:" in err and "outside 0…255" in err


def test_key_esc_in_a_script_is_one_line_exit_2_before_anything_runs(tmp_path, capsys):
    # GIVEN a script with `key esc` before more steps
    script = tmp_path / "s.txt"
    script.write_text("wait heard 20\nkey esc\nswitch power on\n")
    # WHEN astro-run checks it THEN exit 2, one line naming FILE:LINE and saying to write quit
    code, err = run(["--headless", "--script", str(script)], capsys)
    assert code == 2 and f"{script}:2:" in err and "write quit" in err
    assert len(err.strip().splitlines()) == 1


def test_console_without_a_terminal_says_use_headless():
    proc = subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()"],
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "needs a terminal" in proc.stderr and "--headless" in proc.stderr


def test_help_names_every_option(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--help"])
    out = capsys.readouterr().out
    assert info.value.code == 0
    for opt in ("--port", "--config", "--headless", "--script", "--time-scale", "--data-dir"):
        assert opt in out


def test_gamepad_mapping_and_missing_pygame(monkeypatch):
    assert axis_to_byte(0.0) == 128 and axis_to_byte(1.0) == 255 and axis_to_byte(-1.0) == 1
    assert axis_to_byte(0.05, deadzone=0.08) == 128
    assert axis_to_byte(1.0, invert=True) == 1
    thc, rhc = map_axes([0.5, -1.0, 0.0], axes=(1, 0, -1, 2, 7, 0), invert=(False,) * 6,
                        deadzone=0.0)
    assert thc == [1, 192, 128] and rhc == [128, 128, 192]
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame -> ImportError
    with pytest.raises(GamepadError, match=r"python3 -m pip install '\.\[gamepad\]' in the clone"):
        open_gamepad(object())


def _headless_signalled(tmp_path, script_text, when, sig):
    """Run a headless station on `script_text` (×4, data in tmp_path), send it `sig` once a
    stdout line contains `when`; (the process, its (stdout rest, stderr))."""
    script = tmp_path / "s.txt"
    script.write_text(script_text)
    proc = subprocess.Popen([sys.executable, "-c", "from astro.station import cli; cli.main()",
                             "--headless", "--script", str(script), "--time-scale", "4",
                             "--data-dir", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    try:
        for line in proc.stdout:
            if when in line:
                break
        proc.send_signal(sig)
        return proc, proc.communicate(timeout=30)
    finally:
        proc.kill()


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_headless_signal_during_a_run_says_what_was_not_saved(tmp_path, sig):
    # GIVEN a headless station in the middle of a data run
    import signal as signal_mod

    # WHEN it is signalled once the run has started
    proc, (out, err) = _headless_signalled(
        tmp_path, "wait heard 20\nswitch power on\nswitch data on\nwait 1000\n",
        "taking data at", getattr(signal_mod, sig))
    # THEN it exits 1 with one clear line naming the run that was not saved, no traceback
    assert proc.returncode == 1
    assert "astro-run: DATA NOT SAVED: data run in progress" in err
    assert "Traceback" not in err
    assert not list(tmp_path.glob("*.dat"))


@pytest.mark.parametrize("fails", [True, False])
def test_headless_signal_after_a_failed_step_keeps_the_failure(tmp_path, fails):
    # GIVEN a headless script whose second step times out (or, as a control, waits on)
    import signal as signal_mod

    step = "wait roll 80 90 0.4" if fails else "wait 0.4"
    # WHEN the station is stopped by SIGTERM in the long wait, past the step that failed
    proc, _ = _headless_signalled(tmp_path, f"wait heard 20\n{step}\nswitch power on\nwait 1000\n",
                                  "line 3: switch power on", signal_mod.SIGTERM)
    # THEN a failed step still makes the exit status 1 ("1 if any step failed"); else 0
    assert proc.returncode == (1 if fails else 0)


def test_non_utf8_script_is_one_line_exit_2(tmp_path, capsys):
    # GIVEN a script file that is not UTF-8 text
    script = tmp_path / "s.txt"
    script.write_bytes(b"switch power on\n\xff\xfe wait 1\n")
    # WHEN astro-run is given it THEN one line, exit 2, no traceback
    code, err = run(["--headless", "--script", str(script)], capsys)
    assert code == 2
    assert err.strip() == f"astro-run: error: cannot read script {script}: not UTF-8 text"


def test_unwritable_data_folder_is_refused_at_start(capsys):
    # GIVEN a data folder that takes no new files (sysfs refuses even root)
    # WHEN astro-run starts with it THEN one line, exit 2, before any run
    code, err = run(["--headless", "--data-dir", "/sys"], capsys)
    assert code == 2
    assert err.strip() == "astro-run: error: data folder '/sys' is not writable (Permission denied)"


@pytest.mark.parametrize(
    "pattern,needle",
    [
        ("sub/run_%H.dat", "whose folder '{d}/sub' does not exist"),
        ("", "which has no file name before its extension"),
        (".dat", "which has no file name before its extension"),
        (".run_%H.dat", "which starts with '.' (a hidden file)"),
        ("/sys/run_%H.dat", "whose folder '/sys' is not writable"),
    ],
)
def test_a_file_pattern_that_cannot_name_a_file_is_refused_at_start(tmp_path, capsys, pattern, needle):
    # GIVEN a [station] file_pattern naming a missing folder or no proper file name
    cfg = tmp_path / "a.toml"
    cfg.write_text(f'[station]\nfile_pattern = "{pattern}"\n')
    # WHEN astro-run starts THEN one line naming the key and what is wrong, exit 2, no run
    # (a missing script stops a start-up that lets the pattern through, instead of a run)
    code, err = run(["--headless", "--config", str(cfg), "--data-dir", str(tmp_path),
                     "--script", str(tmp_path / "none.txt")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith(f"astro-run: error: [station] file_pattern '{pattern}' expands to ")
    assert needle.format(d=tmp_path) in err


@pytest.mark.parametrize("encoding", ["ascii"])
def test_a_terminal_that_cannot_show_a_degree_sign_gets_the_line_anyway(tmp_path, encoding):
    # GIVEN a headless script whose telemetry has "°"
    script = tmp_path / "s.txt"
    script.write_text("wait heard 20\nkey e 30 0\nkey t\nwait 1\nquit\n")
    env = dict(os.environ, PYTHONIOENCODING=encoding)
    # WHEN it runs with stdout in an encoding without those characters
    proc = subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()",
                           "--headless", "--script", str(script), "--time-scale", "4",
                           "--data-dir", str(tmp_path)],
                          capture_output=True, encoding=encoding, cwd=tmp_path, env=env, timeout=60)
    # THEN it finishes normally, the characters shown as "?" where they cannot be
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    assert "roll 30" in proc.stdout


def test_headless_link_failure_during_a_run_says_what_was_not_saved(tmp_path, capsys):
    # GIVEN a headless station on a socket:// link whose peer, a vehicle asking for the
    # panel (TXSPANEL, 0x60) as the real one does continuously, so that it sees take data go
    # on, hangs up after 0.5 s; and a script that starts a data run at once
    import socket
    import threading
    import time

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    port = srv.getsockname()[1]

    def peer():
        conn, _ = srv.accept()
        for _ in range(10):
            conn.sendall(b"\x60")
            time.sleep(0.05)
        conn.close()
        srv.close()

    threading.Thread(target=peer, daemon=True).start()
    script = tmp_path / "s.txt"
    script.write_text("switch power on\nswitch data on\nwait 30\n")
    # WHEN the link fails during the run
    code, err = run(["--headless", "--script", str(script), "--port", f"socket://127.0.0.1:{port}",
                     "--data-dir", str(tmp_path)], capsys)
    # THEN it exits 1 naming the link failure and then the run that was not saved
    assert code == 1
    assert "astro-run: error: link failed" in err
    assert "astro-run: DATA NOT SAVED: data run in progress (switch 8 on" in err
    assert "Traceback" not in err
    assert not list(tmp_path.glob("*.dat"))


def test_a_file_pattern_too_long_for_its_dump_is_refused_at_start(tmp_path, capsys):
    # GIVEN a file_pattern of 240 characters: a legal Linux name, but its dump writes
    # `.NAME.XXXXXXXX.tmp` first (and may number or tag it), more than 255 characters
    cfg = tmp_path / "a.toml"
    cfg.write_text(f'[station]\nfile_pattern = "{"b" * 240}.dat"\n')
    script = tmp_path / "s.txt"
    script.write_text("wait 0\n")
    # WHEN astro-run starts THEN it is refused now, one line, exit 2 (not lost at dump time)
    code, err = run(["--headless", "--config", str(cfg), "--data-dir", str(tmp_path),
                     "--script", str(script)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith("astro-run: error: [station] file_pattern ")
    assert "is too long" in err and "File name too long" in err


def test_a_vehicle_log_with_a_link_is_refused(tmp_path, capsys):
    # GIVEN --vehicle-log, which is the built-in vehicle's log, and a link (no such vehicle)
    script = tmp_path / "s.txt"
    script.write_text("wait 0\n")
    log = tmp_path / "vl.txt"
    # WHEN astro-run starts THEN one line, exit 2, and no log file is made
    code, err = run(["--headless", "--script", str(script), "--port", "loop://",
                     "--vehicle-log", str(log), "--data-dir", str(tmp_path)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith("astro-run: error: --vehicle-log is the built-in simulated vehicle's")
    assert not log.exists()


@pytest.mark.parametrize("k", ["0", "-3", "0.005"])
def test_a_time_scale_out_of_range_names_the_range(k, capsys):
    # GIVEN a --time-scale of zero, negative or too small
    # WHEN astro-run starts THEN the one line gives the allowed range, whatever the value
    code, err = run(["--headless", "--time-scale", k], capsys)
    assert code == 2
    assert err.strip() == f"astro-run: error: --time-scale = {float(k)} is outside 0.01..1000.0 (x)"


def test_a_huge_integer_for_a_number_key_is_a_one_line_range_error(tmp_path, capsys):
    # GIVEN a float key set to an integer of 401 digits (beyond any float)
    cfg = tmp_path / "big.toml"
    cfg.write_text("[vehicle]\nperiod = 1" + "0" * 400 + "\n")
    # WHEN astro-run reads it THEN one line, the value cut short, exit 2, no traceback
    code, err = run(["--headless", "--config", str(cfg)], capsys)
    assert code == 2
    assert err.strip() == (f"astro-run: error: {cfg}: vehicle.period = 1{'0' * 19}… is "
                           "outside 0.004..10.0 (s)")


def test_a_config_file_and_a_script_may_start_with_a_byte_order_mark(tmp_path):
    # GIVEN a config file and a script saved by Windows Notepad (UTF-8 with a BOM)
    cfg = tmp_path / "a.toml"
    cfg.write_bytes(b"\xef\xbb\xbf[station]\ntelemetry_interval = 0.25\n")
    script = tmp_path / "s.txt"
    script.write_bytes(b"\xef\xbb\xbfwait 0.5\nprint\n")
    # WHEN astro-run runs them THEN both are read as if the mark were not there
    proc = subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()",
                           "--headless", "--script", str(script), "--config", str(cfg),
                           "--time-scale", "4", "--data-dir", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "cmd t=" in proc.stdout and "line 1: wait time 0.5" in proc.stdout


def _headless(tmp_path, script_text, *extra, stdout):
    script = tmp_path / "s.txt"
    script.write_text(script_text)
    (tmp_path / "dr").mkdir(exist_ok=True)
    cfg = tmp_path / "c.toml"
    cfg.write_text('[station]\ndata_dir = "dr"\nfile_pattern = "bp.dat"\n')
    return subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()",
                           "--headless", "--script", str(script), "--config", str(cfg),
                           "--time-scale", "20", *extra],
                          stdout=stdout, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                          timeout=120)


DUMP_SCRIPT = ("wait heard 20\nswitch power on\nswitch data on\nwait 3\nswitch data off\n"
               "wait dump 60\nquit\n")


def _closed_pipe():
    import os as os_mod

    r, w = os_mod.pipe()
    os_mod.close(r)  # `| head` that has gone
    return w


@pytest.mark.parametrize("where", ["closed pipe", "full disk"])
def test_headless_telemetry_lost_does_not_lose_the_run(tmp_path, where):
    # GIVEN a script that takes a data run and waits for its dump
    if where == "full disk" and not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    out = _closed_pipe() if where == "closed pipe" else open("/dev/full", "w")
    try:
        # WHEN its stdout cannot be written from the first line on
        proc = _headless(tmp_path, DUMP_SCRIPT, stdout=out)
    finally:
        os.close(out) if isinstance(out, int) else out.close()
    # THEN the script still runs to its end and the run is saved ...
    assert sorted(p.name for p in (tmp_path / "dr").iterdir()) == ["bp.csv", "bp.dat"]
    # ... one line says the output was lost and that the script went on, no traceback, exit 1
    err = [ln for ln in proc.stderr.splitlines() if ln.startswith("astro-run")]
    assert err == [ln for ln in err if "cannot write to standard output" in ln] and len(err) == 1
    assert "the script goes on" in err[0]
    assert "Traceback" not in proc.stderr
    assert proc.returncode == 1


def test_headless_output_lost_during_a_run_still_says_data_not_saved(tmp_path):
    # GIVEN a script that ends (quit) in the middle of a data run, its stdout a closed pipe
    out = _closed_pipe()
    try:
        proc = _headless(tmp_path, "wait heard 20\nswitch power on\nswitch data on\nwait 2\n"
                         "quit\n", stdout=out)
    finally:
        os.close(out)
    # THEN the DATA NOT SAVED line still comes on stderr, exit 1
    assert "astro-run: DATA NOT SAVED: data run in progress" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.returncode == 1


def test_headless_without_a_script_stops_when_its_output_is_lost(tmp_path):
    # GIVEN a headless station keeping the link alive (no script), stdout a closed pipe
    out = _closed_pipe()
    try:
        proc = subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()",
                               "--headless", "--time-scale", "20", "--data-dir", str(tmp_path)],
                              stdout=out, stderr=subprocess.PIPE, text=True, timeout=60)
    finally:
        os.close(out)
    # THEN it stops (it has nothing else to give), one line says so, exit 1
    assert proc.returncode == 1
    assert "cannot write to standard output" in proc.stderr and "stopping" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_a_vehicle_log_that_cannot_be_written_is_one_line_and_exit_1(tmp_path):
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    # GIVEN --vehicle-log on a full disk  WHEN the script runs
    proc = _headless(tmp_path, DUMP_SCRIPT, "--vehicle-log", "/dev/full",
                     stdout=subprocess.DEVNULL)
    # THEN the run is saved, one line names the log, no traceback (was: at log close), exit 1
    assert (tmp_path / "dr" / "bp.dat").exists()
    assert proc.stderr.count("cannot write the vehicle log: No space left on device") == 1
    assert "Traceback" not in proc.stderr and proc.returncode == 1


@pytest.mark.parametrize("pattern,needle", [
    ("r%n%t.dat", "expands to a name with the control character '\\n'"),
    ("r\\tx.dat", "contains the control character '\\t'"),
    ("run_%Q.dat", "has '%Q', which is no strftime code"),
    ("run_%H%", "has '%', which is no strftime code"),
])
def test_a_file_pattern_with_control_characters_or_unknown_codes_is_refused(
        tmp_path, capsys, pattern, needle):
    # GIVEN a [station] file_pattern giving control characters, or a % code strftime lacks
    cfg = tmp_path / "a.toml"
    cfg.write_text(f'[station]\nfile_pattern = "{pattern}"\n')
    # WHEN astro-run starts  THEN one line naming the key, exit 2, nothing written
    code, err = run(["--headless", "--config", str(cfg), "--data-dir", str(tmp_path),
                     "--script", str(tmp_path / "none.txt")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert err.startswith("astro-run: error: [station] file_pattern ")
    assert needle in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.toml"]


@pytest.mark.parametrize("pattern", ["r%%Q.dat", "run_%-d_%Ey.dat", "astro_%Y%m%d_%H%M%S.dat"])
def test_a_file_pattern_of_known_codes_and_literal_percent_is_accepted(pattern):
    # GIVEN patterns of real strftime codes (with glibc's flags) or %%  THEN no problem
    from astro.station.datafile import pattern_problem

    assert pattern_problem(".", pattern) is None


def test_headless_with_gamepad_true_warns_in_one_line_that_it_is_not_used(tmp_path, capsys,
                                                                          monkeypatch):
    # GIVEN [station] gamepad = true and no pygame
    monkeypatch.setitem(sys.modules, "pygame", None)
    cfg = tmp_path / "g.toml"
    cfg.write_text("[station]\ngamepad = true\n")
    script = tmp_path / "s.txt"
    script.write_text("quit\n")
    # WHEN astro-run runs headless
    code, err = run(["--headless", "--config", str(cfg), "--script", str(script),
                     "--data-dir", str(tmp_path), "--time-scale", "20"], capsys)
    # THEN it says once that the gamepad is not used (before: silently ignored), and runs
    warn = [ln for ln in err.splitlines() if "gamepad" in ln]
    assert warn == ["astro-run: warning: [station] gamepad = true is not used with --headless "
                    "(the script's thc/rhc steps set the hand controllers)"]
    assert code == 0


def _full_disk_for(monkeypatch, *suffixes):
    """Writes of data files ending in one of `suffixes` fail as on a full disk (ENOSPC)."""
    import errno

    from astro.station import datafile

    real = datafile.write_new

    def full(path, text):
        if str(path).endswith(suffixes):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(path, text)

    monkeypatch.setattr(datafile, "write_new", full)


def _headless_in_process(tmp_path, capsys, script_text):
    script = tmp_path / "s.txt"
    script.write_text(script_text)
    (tmp_path / "dr").mkdir(exist_ok=True)
    cfg = tmp_path / "c.toml"
    cfg.write_text(f'[station]\ndata_dir = "{tmp_path / "dr"}"\nfile_pattern = "bp.dat"\n')
    with pytest.raises(SystemExit) as info:
        cli.main(["--headless", "--script", str(script), "--config", str(cfg),
                  "--time-scale", "20"])
    out, err = capsys.readouterr()
    return info.value.code, out, err


def test_headless_run_whose_csv_was_not_saved_says_so_on_stderr_and_exits_1(tmp_path, capsys,
                                                                           monkeypatch):
    # GIVEN a disk that takes the 1990 file but has no room left for the CSV
    _full_disk_for(monkeypatch, ".csv")
    # WHEN a script takes a data run and waits for its dump
    code, out, err = _headless_in_process(tmp_path, capsys, DUMP_SCRIPT)
    # THEN the 1990 file is kept and the event says exactly what was saved ...
    assert sorted(p.name for p in (tmp_path / "dr").iterdir()) == ["bp.dat"]
    assert "(1990 format only); CSV NOT SAVED: cannot write" in out
    # ... the same one line comes on stderr, prefixed as the quit case's, and the run failed
    said = [ln for ln in err.splitlines() if "NOT SAVED" in ln]
    assert len(said) == 1 and said[0].startswith("astro-run: wrote ")
    assert "(1990 format only); CSV NOT SAVED: cannot write" in said[0]
    assert "No space left on device" in said[0]
    assert "Traceback" not in err
    assert code == 1


def test_headless_run_with_nothing_saved_says_data_not_saved_on_stderr_and_exits_1(
        tmp_path, capsys, monkeypatch):
    # GIVEN a disk with no room for any data file
    _full_disk_for(monkeypatch, ".dat", ".csv")
    # WHEN a script takes a data run and waits for its dump
    code, out, err = _headless_in_process(tmp_path, capsys, DUMP_SCRIPT)
    # THEN no file, the event on stdout, and one astro-run: DATA NOT SAVED line on stderr
    assert not list((tmp_path / "dr").iterdir())
    assert "evt t=" in out and "DATA NOT SAVED: cannot write" in out
    said = [ln for ln in err.splitlines() if "NOT SAVED" in ln]
    assert len(said) == 1 and said[0].startswith("astro-run: DATA NOT SAVED: cannot write ")
    assert said[0].endswith("No space left on device")
    assert code == 1


def test_headless_run_whose_csv_fails_without_wait_dump_still_exits_1(tmp_path, capsys,
                                                                     monkeypatch):
    # GIVEN a disk with no room for the CSV, and a script that only waits long enough for the
    # dump (no `wait dump` step, which could fail on its own)
    _full_disk_for(monkeypatch, ".csv")
    code, out, err = _headless_in_process(
        tmp_path, capsys, "wait heard 20\nswitch power on\nswitch data on\nwait 3\n"
        "switch data off\nwait 30\n")
    # THEN the dump was written (1990 only) while the script ran, said on stderr, exit 1
    assert "(1990 format only); CSV NOT SAVED" in out
    assert sum("astro-run: " in ln and "CSV NOT SAVED" in ln for ln in err.splitlines()) == 1
    assert code == 1

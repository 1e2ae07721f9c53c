"""astro-vehicle command line: help, user errors (one line, exit 2), config dump, backend seam."""

import subprocess
import sys

import pytest

from astro import config as cfgmod
from astro.vehicle import cli
from astro.vehicle.backends import NullBackend


def run_main(argv, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    out, err = capsys.readouterr()
    return e.value.code, out, err


def test_help_documents_every_option_and_exits_0(capsys):
    code, out, _ = run_main(["--help"], capsys)
    assert code == 0
    for opt in ("--port", "--plant", "--time-scale", "--config", "--log", "--period",
                "--backend", "--duration", "--print-config", "exit status", "pyserial"):
        assert opt in out


@pytest.mark.parametrize("argv, words", [
    ([], "no link: give --port"),
    (["--port", "loop://", "--time-scale", "0"], "--time-scale = 0.0 is outside 0.01..1000.0"),
    (["--port", "loop://", "--period", "0.001"], "--period = 0.001 is outside 0.004..10.0 (s)"),
    (["--port", "loop://", "--config", "/nonexistent/astro.toml"], "does not exist"),
    (["--port", "loop://", "--frobnicate"], "unrecognized arguments: --frobnicate"),
    (["--port", "loop://", "--time-scale", "fast"], "invalid float value: 'fast'"),
    (["--port", "loop://", "--plant", "real"], "invalid choice: 'real'"),
    (["--port", "loop://", "--duration", "-1"], "--duration -1.0 must be"),
    (["--port", "loop://", "--backend", "nocolon"], "must look like MODULE:CALLABLE"),
    (["--port", "loop://", "--backend", "no_such_mod_xyz:f"], "cannot import no_such_mod_xyz"),
    (["--port", "/dev/no-such-tty-xyz", "--backend", "tests.vehicle.test_cli:null_backend"],
     "cannot open serial link"),
    (["--port", "loop://?x", "--duration", "0.1"], "cannot open serial link 'loop://?x'"),
])
def test_user_errors_are_one_line_and_exit_2(argv, words, capsys):
    code, out, err = run_main(argv, capsys)
    assert code == 2
    assert words in err
    assert err.count("\n") == 1 and err.startswith("astro-vehicle: error: ")
    assert "Traceback" not in err


def test_a_bad_config_file_names_the_key(tmp_path, capsys):
    f = tmp_path / "astro.toml"
    f.write_text("[vehicle]\nlink_timeout = 0\n", encoding="utf-8")
    code, _, err = run_main(["--port", "loop://", "--config", str(f)], capsys)
    assert code == 2 and "vehicle.link_timeout = 0 is outside 0.05..60.0 (s)" in err


def test_print_config_is_a_loadable_file(capsys):
    code, out, _ = run_main(["--print-config"], capsys)
    assert code == 0
    assert cfgmod.load(text=out).as_dict() == cfgmod.defaults().as_dict()


def null_backend(config):
    return NullBackend()


def not_a_backend(config):
    return object()


def test_backend_factory_must_return_a_backend(capsys):
    code, _, err = run_main(["--port", "loop://", "--backend",
                             "tests.vehicle.test_cli:not_a_backend"], capsys)
    assert code == 2 and "not an astro.vehicle.backends.Backend" in err


def test_a_backend_module_that_does_not_compile_is_a_one_line_error(tmp_path, monkeypatch,
                                                                   capsys):
    # GIVEN a backend module with a syntax error
    (tmp_path / "astro_badmod_syntax.py").write_text("syntax error here(\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    # WHEN it is plugged in
    code, _, err = run_main(["--port", "loop://", "--backend", "astro_badmod_syntax:make"],
                            capsys)
    # THEN one line naming the module and the error, exit 2
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("astro-vehicle: error: --backend: cannot import astro_badmod_syntax: "
                          "SyntaxError: ")
    assert "(astro_badmod_syntax.py, line 1)" in err


def test_plant_sim_and_a_backend_are_alternatives(capsys):
    # GIVEN both (the usage shows [--plant sim | --backend ...]), WHEN started
    code, _, err = run_main(["--port", "loop://", "--plant", "sim", "--backend",
                             "tests.vehicle.test_cli:null_backend", "--duration", "0.1",
                             "--time-scale", "20"], capsys)
    # THEN refused in one line, exit 2 (--plant sim was silently ignored)
    assert code == 2 and err.count("\n") == 1
    assert "--backend: not allowed with argument --plant" in err


CALLS = []  # every ClosingBackend call, in order


class ClosingBackend(NullBackend):
    def write(self, motors):
        CALLS.append(("write", tuple(motors)))

    def set_power(self, on):
        CALLS.append(("set_power", on))

    def close(self):
        CALLS.append(("close",))


def closing_backend(config):
    return ClosingBackend()


@pytest.mark.parametrize("port, status, last_calls", [
    ("loop://", 0, [("write", (0,) * 8), ("set_power", False), ("close",)]),
    ("/dev/no-such-tty-xyz", 2, [("close",)]),
])
def test_the_backend_is_closed_on_the_way_out_after_thrusters_zero_and_power_off(
        port, status, last_calls, tmp_path, capsys):
    import importlib

    # the module --backend imports (pytest may hold this file under another name)
    calls = importlib.import_module("tests.vehicle.test_cli").CALLS
    calls.clear()
    # GIVEN a plugged-in backend, WHEN the program ends (a run's end, or a port that fails)
    code, _, _ = run_main(["--port", port, "--backend", "tests.vehicle.test_cli:closing_backend",
                           "--time-scale", "20", "--duration", "0.5",
                           "--log", str(tmp_path / "v.log")], capsys)
    # THEN Backend.close() is the last call, once, after thrusters zero and main power off
    assert code == status
    assert calls[-len(last_calls):] == last_calls and calls.count(("close",)) == 1


def test_runs_for_a_duration_on_a_loop_link_with_a_plugged_in_backend(tmp_path):
    # GIVEN a board plugged in through --backend, WHEN run for 2 simulated s at 20x
    log = tmp_path / "v.log"
    r = subprocess.run([sys.executable, "-m", "astro.vehicle", "--port", "loop://",
                        "--backend", "tests.vehicle.test_cli:null_backend",
                        "--time-scale", "20", "--duration", "2", "--log", str(log)],
                       capture_output=True, text=True, timeout=60)
    # THEN it exits 0 after ~5 cycles and logs start, the failsafe (nobody answers), stats, stop
    assert r.returncode == 0, r.stderr
    text = log.read_text()
    assert " START " in text and " STOP after " in text and " STATS cycles=" in text
    assert "FAILSAFE link silent" in text
    cycles = int(text.split(" STOP after ")[1].split()[0])
    assert 4 <= cycles <= 6


def _started_vehicle(log, **popen):
    """An astro-vehicle process on loop:// (a null board, 20x), once its log says START;
    returns (process, deadline for the rest of the test). ``popen``: more Popen arguments."""
    import time

    p = subprocess.Popen([sys.executable, "-m", "astro.vehicle", "--port", "loop://",
                          "--backend", "tests.vehicle.test_cli:null_backend",
                          "--time-scale", "20", "--log", str(log)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, **popen)
    end = time.monotonic() + 30
    while not (log.exists() and " START link " in log.read_text()):
        if p.poll() is not None or time.monotonic() > end:
            p.kill()
            raise AssertionError(p.stderr.read())
        time.sleep(0.05)
    return p, end


def test_sigusr1_writes_loop_statistics_and_sigterm_stops_cleanly(tmp_path):
    import signal
    import time

    log = tmp_path / "v.log"
    p, end = _started_vehicle(log)
    try:
        time.sleep(0.2)
        p.send_signal(signal.SIGUSR1)
        while log.read_text().count(" STATS ") < 1:
            assert time.monotonic() < end
            time.sleep(0.05)
        p.send_signal(signal.SIGTERM)
        assert p.wait(10) == 0
    finally:
        if p.poll() is None:
            p.kill()
    text = log.read_text()
    assert text.count(" STATS cycles=") == 2  # on request, and at exit
    assert " STOP after " in text


class FailingClose(NullBackend):
    def close(self):
        raise OSError(5, "board did not answer")


def failing_close_backend(config):
    return FailingClose()


def test_a_backend_whose_close_fails_gives_exit_1(tmp_path, capsys):
    # GIVEN a board whose close() raises WHEN a run ends THEN it is reported and the status is 1
    code, _, err = run_main(["--port", "loop://", "--backend", "tests.vehicle.test_cli:failing_close_backend",
                             "--time-scale", "20", "--duration", "0.5", "--log", str(tmp_path / "v.log")], capsys)
    assert code == 1 and "backend close failed: OSError" in err


@pytest.mark.skipif(not hasattr(__import__("signal"), "SIGHUP"), reason="no SIGHUP here")
def test_a_hang_up_stops_the_vehicle_cleanly(tmp_path):
    # GIVEN a running vehicle (its ssh session, say)
    import signal

    log = tmp_path / "v.log"
    p, _ = _started_vehicle(log)
    try:
        # WHEN it is hung up on THEN it stops as on SIGTERM: exit 0, STOP logged (not killed)
        p.send_signal(signal.SIGHUP)
        assert p.wait(10) == 0
    finally:
        if p.poll() is None:
            p.kill()
    assert " STOP after " in log.read_text()


@pytest.mark.skipif(not hasattr(__import__("signal"), "SIGHUP"), reason="no SIGHUP here")
def test_under_nohup_a_hang_up_is_ignored(tmp_path):
    # GIVEN a vehicle started with SIGHUP ignored, as `nohup astro-vehicle …` starts it
    import signal
    import time

    log = tmp_path / "v.log"
    p, _ = _started_vehicle(log, preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    try:
        # WHEN hung up on THEN it keeps flying (the user asked to survive the logout)
        p.send_signal(signal.SIGHUP)
        time.sleep(1.0)
        assert p.poll() is None and " STOP after " not in log.read_text()
        # AND SIGTERM still stops it cleanly
        p.send_signal(signal.SIGTERM)
        assert p.wait(10) == 0
    finally:
        if p.poll() is None:
            p.kill()


def test_a_seed_with_a_backend_is_refused(capsys):
    # GIVEN --seed, which only the built-in simulator uses, and a plugged-in backend
    # WHEN started THEN refused in one line, exit 2, as --plant with --backend is
    code, _, err = run_main(["--port", "loop://", "--backend", "tests.vehicle.test_cli:null_backend",
                             "--seed", "3", "--duration", "0.1"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("astro-vehicle: error: --seed is the built-in simulator's")


def test_a_time_scale_with_a_backend_is_warned_about_in_one_line(tmp_path, capsys):
    # GIVEN a backend (maybe a real board, which does not speed up) and --time-scale 20
    log = tmp_path / "v.log"
    # WHEN run THEN it runs (a backend may be a simulator), with one warning line on stderr
    code, _, err = run_main(["--port", "loop://", "--backend", "tests.vehicle.test_cli:null_backend",
                             "--time-scale", "20", "--duration", "0.5", "--log", str(log)], capsys)
    assert code == 0
    assert err.count("\n") == 1
    assert err.startswith("astro-vehicle: warning: time scale 20 with --backend")
    assert " STOP after " in log.read_text()
    # AND at time scale 1 nothing is said
    code, _, err = run_main(["--port", "loop://", "--backend", "tests.vehicle.test_cli:null_backend",
                             "--duration", "0.1", "--log", str(log)], capsys)
    assert code == 0 and err == ""


def test_help_says_what_the_time_scale_scales(capsys):
    # GIVEN --help and the [vehicle] time_scale key's help WHEN read THEN both say that a
    # backend board does not speed up, and the key's that it scales the station's timers too
    _, out, _ = run_main(["--help"], capsys)
    assert "built-in simulator K times faster" in " ".join(out.split())
    help_ = cfgmod.sections()["vehicle"].key("time_scale").help
    assert "--backend board does not speed up" in help_ and "station its timers" in help_
    assert "(simulator only)" not in help_


@pytest.mark.skipif(not __import__("os").path.exists("/dev/full"), reason="no /dev/full here")
def test_a_log_that_cannot_be_written_is_reported_once_and_exits_1(capsys):
    # GIVEN a log file on a full disk WHEN a run ends
    code, _, err = run_main(["--port", "loop://", "--backend", "tests.vehicle.test_cli:null_backend",
                             "--duration", "0.5", "--log", "/dev/full"],
                            capsys)
    # THEN the failure was said once on stderr, and the status says the record is lost
    assert code == 1
    assert err.count("cannot write the log: No space left on device") == 1
    assert err.count("\n") == 1 and "Traceback" not in err


class FileClosingBackend(NullBackend):
    """Appends "closed" to $ASTRO_TEST_CLOSED when closed (for a program in another process)."""

    def close(self):
        import os

        with open(os.environ["ASTRO_TEST_CLOSED"], "a", encoding="utf-8") as f:
            f.write("closed\n")


def file_closing_backend(config):
    return FileClosingBackend()


@pytest.mark.parametrize("signame", ["SIGTERM", "SIGHUP", "SIGINT", "SIGUSR1"])
def test_a_signal_while_the_port_is_still_opening_stops_cleanly(signame, tmp_path):
    # GIVEN a vehicle whose port is still opening (an RFC 2217 server that never answers)
    import os
    import signal
    import socket
    import time

    if not hasattr(signal, signame):
        pytest.skip(f"no {signame} here")
    closed = tmp_path / "closed.txt"
    with socket.socket() as srv:
        srv.bind(("127.0.0.1", 0))
        srv.listen(1)
        srv.settimeout(30)
        port = srv.getsockname()[1]
        p = subprocess.Popen([sys.executable, "-m", "astro.vehicle",
                              "--port", f"rfc2217://127.0.0.1:{port}",
                              "--backend", "tests.vehicle.test_cli:file_closing_backend",
                              "--duration", "30"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                             env=dict(os.environ, ASTRO_TEST_CLOSED=str(closed)))
        try:
            conn, _ = srv.accept()
            time.sleep(0.3)
            # WHEN a signal comes
            p.send_signal(getattr(signal, signame))
            if signame == "SIGUSR1":
                # THEN SIGUSR1 does not kill it (it has no loop to report on yet) ...
                time.sleep(0.5)
                assert p.poll() is None, p.stderr.read()
                p.send_signal(signal.SIGTERM)
            # THEN it stops cleanly (exit 0, one line, no traceback) and the backend is closed
            err = p.communicate(timeout=20)[1]
            conn.close()
        finally:
            if p.poll() is None:
                p.kill()
    stop = "SIGTERM" if signame == "SIGUSR1" else signame
    assert p.returncode == 0, err
    assert err.strip() == f"astro-vehicle: stopped by {stop} before the loop started"
    assert closed.read_text().split() == ["closed"]


def test_the_first_cycle_does_not_hold_the_loop_past_the_link_timeout(tmp_path):
    # GIVEN the built-in simulator at 10x with no station WHEN it runs 3 simulated s
    log = tmp_path / "v.log"
    r = subprocess.run([sys.executable, "-m", "astro.vehicle", "--port", "loop://",
                        "--time-scale", "10", "--duration", "3", "--log", str(log)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    # THEN the failsafe trips as documented, about 1.00 s after START (the first Plant.step's
    # numpy import, 0.2-0.4 s of wall time, 2-4 s at 10x, used to land in the first cycle:
    # 2.14 s); the margin is for a loaded machine (0.1 s here is 10 ms of wall time)
    fs = [ln for ln in log.read_text().splitlines() if " FAILSAFE link silent " in ln]
    assert fs
    assert float(fs[0].split(" FAILSAFE link silent ")[1].split()[0]) < 1.8


def test_the_simulator_backend_is_ready_before_the_loop_starts():
    # GIVEN a fresh process WHEN the built-in simulator's backend is made
    code = ("import sys, time; from astro.config import defaults; "
            "from astro.vehicle.backends import SimBackend; "
            "b = SimBackend.from_config(defaults().plant); ready = 'numpy' in sys.modules; "
            "t = time.monotonic(); b.read(0.4); print(ready, time.monotonic() - t)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    # THEN numpy (which the core imports on its first float argument) is already loaded, and
    # the first read takes no import
    loaded, first_read = r.stdout.split()
    assert loaded == "True" and float(first_read) < 0.1, r.stderr


def test_a_run_never_dumped_is_reported_on_stderr_when_the_vehicle_stops(tmp_path,
                                                                         monkeypatch, capsys):
    from astro.pivecs import memory_link_pair

    # GIVEN a station that has switched take data on (a memory link in place of the port)
    def open_link(link_cfg, url, clock):
        veh, stn = memory_link_pair(clock=clock.now, sleep=clock.sleep)
        stn.write(b"\xB1\x81")
        return veh

    monkeypatch.setattr(cli, "open_link", open_link)
    log = tmp_path / "v.log"
    # WHEN the vehicle stops (--duration) before take data goes off
    code, _, err = run_main(["--port", "mem://", "--time-scale", "10", "--duration", "2",
                             "--log", str(log)], capsys)
    # THEN exit 0, and the lost samples are said in the log and in one line on stderr
    assert code == 0
    text = log.read_text()
    assert " DATA run of " in text and "samples discarded (never dumped)" in text
    lines = [ln for ln in err.splitlines() if "discarded" in ln]
    assert len(lines) == 1 and lines[0].startswith("astro-vehicle: warning: run of ")

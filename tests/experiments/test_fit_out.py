"""fit --write --out: what is already at --out is checked before any search; only a fitted
set fit writes is replaced (its header kept) unless --force, and never a non-regular file."""

import os
import stat
from pathlib import Path

import pytest

from astro.experiments import fit, run

PROG = "python -m astro.experiments.fit: error: "
PARAMS = {f.name: (f.lo + f.hi) / 2 for _, fr in fit.STAGES.values() for f in fr}
CONFIG = ('# Flight-software arithmetic (SPEC §3).\n[controller]\nprofile = "thesis"\n'
          "[gains]\np = [8, 8, 8]\n")


def _argv(out, *extra):
    return ["--stage", "sensors", "--budget", "0", "--seeds", "0", "--from-defaults",
            "--write", "--out", str(out), *extra]


def _no_search(monkeypatch):
    monkeypatch.setattr(fit, "fit", lambda *a, **k: pytest.fail("the search ran"))
    monkeypatch.setattr(fit, "print_table", lambda *a, **k: pytest.fail("the table ran"))


def _quick_search(monkeypatch):
    monkeypatch.setattr(fit, "fit", lambda *a, **k: (PARAMS, {"sensors": 0.0}))
    monkeypatch.setattr(fit, "print_table", lambda *a, **k: True)
    monkeypatch.setattr(run, "plant_defaults", lambda: {})


def _refused(capsys, out, *words):
    captured = capsys.readouterr()
    err = captured.err
    assert err.startswith(PROG) and err.count("\n") == 1, err
    assert f"--out {out}" in err and all(w in err for w in words), err
    assert "Traceback" not in err and captured.out == ""
    return err


FITTED_HEADERLESS = "[params]\ngauge_noise_common = { value = 1.0 }\n"


@pytest.mark.parametrize("name, content, why", [
    ("astro.toml", CONFIG, "no [params] table"),
    ("notes.txt", "my notes: thrust 28 N looked better\n", "not valid TOML"),
    ("latin1.toml", "# caf\xe9\n".encode("latin-1"), "not UTF-8 text"),
    ("other.toml", FITTED_HEADERLESS, "not the header fit writes"),
    ("empty.toml", "", "no [params] table"),
])
def test_an_out_that_is_not_a_fitted_set_is_refused_before_the_search(
        fake_core, tmp_path, monkeypatch, capsys, name, content, why):
    # GIVEN an existing file at --out that fit did not write, and a search that must not start
    out = tmp_path / name
    (out.write_bytes if isinstance(content, bytes) else out.write_text)(
        *((content,) if isinstance(content, bytes) else (content, "utf-8")))
    before = out.read_bytes()
    _no_search(monkeypatch)
    # WHEN fit --write --out names it, without --force
    assert fit.main(_argv(out)) == 2
    # THEN one line naming the file, why it is not a fitted set, and --force; the file stays
    _refused(capsys, out, why, "--force")
    assert out.read_bytes() == before


def test_force_replaces_a_file_that_is_not_a_fitted_set_whole(fake_core, tmp_path,
                                                               monkeypatch, capsys):
    # GIVEN a user's config at --out and a search that returns at once
    out = tmp_path / "astro.toml"
    out.write_text(CONFIG, encoding="utf-8")
    _quick_search(monkeypatch)
    # WHEN fit --write --out --force runs
    assert fit.main(_argv(out, "--force")) == 0
    # THEN the file is a fitted set, with none of the config's lines kept as "history"
    text = out.read_text(encoding="utf-8")
    assert run.load_params(out) == pytest.approx(PARAMS)
    assert "Flight-software" not in text and fit.KEPT_LINE not in text
    assert text.startswith(fit._HEADER_TEMPLATE[0] + "\n")


def test_an_existing_fitted_set_is_replaced_without_force_keeping_its_header(
        fake_core, tmp_path, monkeypatch, capsys):
    # GIVEN a fitted set fit wrote, with a hand-written history line, and a quick search
    out = tmp_path / "fitted.toml"
    out.write_text("# History: by hand\n" + fit.to_toml(PARAMS, {}, (0,), {}, "--budget 0"),
                   encoding="utf-8")
    _quick_search(monkeypatch)
    for extra in ([], ["--force"]):
        # WHEN fit --write --out names it (with or without --force)
        assert fit.main(_argv(out, *extra)) == 0
        # THEN it is replaced and its history kept (--force does not drop a fitted header)
        head = out.read_text(encoding="utf-8").partition("[params]")[0]
        assert head.count("# History: by hand") == 1 and head.count(fit.KEPT_LINE) == 1


def test_the_committed_fitted_set_is_recognised_as_one():
    # GIVEN the committed fitted_params.toml (what --write without --out replaces)
    # WHEN it is checked as an --out THEN its text is kept, nothing refused
    assert fit.replaced_text(run.FITTED_FILE, force=False) == \
        run.FITTED_FILE.read_text(encoding="utf-8")


def _fitted(path):
    path.write_text(fit.to_toml(PARAMS, {}, (0,), {}, "--budget 0"), encoding="utf-8")
    return path


@pytest.mark.parametrize("kind, said", [
    ("dangling symlink", "is a symbolic link"), ("symlink to a fitted set", "is a symbolic link"),
    ("FIFO", "is a FIFO (named pipe)"), ("character device", "is a character device"),
    ("socket", "is a socket")])
def test_an_out_that_is_not_a_regular_file_is_refused_even_with_force(
        fake_core, tmp_path, monkeypatch, capsys, kind, said):
    # GIVEN something at --out that is not a regular file, and a search that must not start
    out = tmp_path / "out.toml"
    if kind == "dangling symlink":
        out.symlink_to(tmp_path / "nowhere.toml")
    elif kind == "symlink to a fitted set":
        out.symlink_to(_fitted(tmp_path / "real.toml"))
    elif kind == "FIFO":
        os.mkfifo(out)
    elif kind == "character device":
        if os.geteuid() != 0:
            pytest.skip("making a device node needs root")
        os.mknod(out, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # like /dev/null
    else:
        import socket

        sock = socket.socket(socket.AF_UNIX)
        try:
            sock.bind(str(out))
        except OSError as exc:  # e.g. a path too long for AF_UNIX
            pytest.skip(f"no socket here: {exc}")
        finally:
            sock.close()
    mode = os.lstat(out).st_mode
    _no_search(monkeypatch)
    for extra in ([], ["--force"]):
        # WHEN fit --write --out names it THEN one line naming it and what it is, exit 2
        assert fit.main(_argv(out, *extra)) == 2
        _refused(capsys, out, said + ", not a regular file")
        # AND it is still there, untouched
        assert os.lstat(out).st_mode == mode


def test_an_out_that_cannot_be_read_is_refused_before_the_search(fake_core, tmp_path,
                                                                 monkeypatch, capsys):
    # GIVEN an existing --out whose read fails (as a mode-600 file of another user does)
    out = _fitted(tmp_path / "theirs.toml")
    before = out.read_bytes()
    real_text, real_bytes = Path.read_text, Path.read_bytes

    def refused(real):
        def read(self, *a, **k):
            if Path(self) == out:
                raise PermissionError(13, "Permission denied", str(self))
            return real(self, *a, **k)
        return read

    monkeypatch.setattr(Path, "read_text", refused(real_text))
    monkeypatch.setattr(Path, "read_bytes", refused(real_bytes))
    _no_search(monkeypatch)
    for extra in ([], ["--force"]):
        # WHEN fit --write --out names it THEN one line naming it and the reason, exit 2,
        # before any search (not a traceback after it); --force does not skip the check
        assert fit.main(_argv(out, *extra)) == 2
        _refused(capsys, out, "cannot read it", "Permission denied")
    monkeypatch.undo()
    assert out.read_bytes() == before


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                    reason="needs root to run as another user")
def test_an_out_of_another_user_is_refused_in_one_line():
    # GIVEN a fitted set another user (root, mode 600) owns, in a folder anyone may write
    import shutil
    import subprocess
    import sys
    import tempfile

    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("no setpriv")
    folder = Path(tempfile.mkdtemp(prefix="fit_out_"))  # in /tmp: nobody can reach it
    try:
        os.chmod(folder, 0o777)
        out = _fitted(folder / "theirs.toml")
        os.chmod(out, 0o600)
        before = out.read_bytes()
        # WHEN nobody runs fit --write --out on it, with a search that would crash
        src = str(Path(fit.__file__).resolve().parents[2])
        # the caller's environment (a shared-library Python needs its LD_LIBRARY_PATH), with
        # nobody's home and the source tree first
        env = dict(os.environ, PYTHONPATH=src, HOME=str(folder))
        proc = subprocess.run(
            [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups", sys.executable,
             "-c", "import sys; from astro.experiments import fit; fit.fit = None; "
                   "sys.exit(fit.main(sys.argv[1:]))", *_argv(out)],
            capture_output=True, text=True, env=env, cwd=str(folder), timeout=120)
        if proc.returncode not in (0, 1, 2) or "ModuleNotFoundError" in proc.stderr \
                or "ImportError" in proc.stderr:
            # nobody cannot start this interpreter (one under /root, mode 700, a shared
            # libpython there) or import astro: the patched-read test above covers the check
            pytest.skip(f"cannot run this Python as nobody: {proc.stderr[-200:]}")
        # THEN exit 2, one line naming the file and why, and the file is untouched
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and f"--out {out}: cannot read it" in proc.stderr
        assert out.read_bytes() == before
    finally:
        shutil.rmtree(folder)


def test_force_without_write_is_refused_in_one_line(capsys, monkeypatch):
    # GIVEN a search that must not start
    _no_search(monkeypatch)
    # WHEN --force is given without --write (it would be ignored) THEN one line, exit 2
    with pytest.raises(SystemExit) as exc:
        fit.main(["--force", "--check", "--seeds", "0"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1
    assert "--force lets --write replace its --out; give --write too" in err


def test_a_full_disk_at_the_write_is_named_and_exit_1_not_a_usage_error(
        fake_core, tmp_path, monkeypatch, capsys):
    # GIVEN a fit whose result cannot be written (the disk is full)
    import errno

    from astro.experiments import figures

    _quick_search(monkeypatch)

    def full(*a, **k):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(figures, "write_text_atomic", full)
    out = tmp_path / "new.toml"
    # WHEN fit --write runs  THEN one line naming the file and the reason, exit 1 (a write
    # failure is no user error, as in astro-experiments and astro-plot), nothing left
    assert fit.main(_argv(out)) == 1
    err = capsys.readouterr().err
    assert err == f"{PROG}cannot write {out}: No space left on device\n"
    assert not out.exists()

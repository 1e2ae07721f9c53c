"""astro.atomic: the one temp-file + fsync + rename writer behind the station's data files
and the experiments' figures and reports."""

import os
import stat

import pytest

from astro import atomic
from astro.experiments import figures
from astro.station import datafile


def test_no_replace_refuses_an_existing_file_and_leaves_no_temp(tmp_path):
    # GIVEN a file that exists
    p = tmp_path / "x.dat"
    p.write_text("precious")
    # WHEN a no-replace write targets it THEN FileExistsError, the file and folder unchanged
    with pytest.raises(FileExistsError):
        atomic.write_atomic(p, lambda fh: fh.write("new"), replace=False)
    assert p.read_text() == "precious" and os.listdir(tmp_path) == ["x.dat"]


def test_replace_replaces_and_leaves_no_temp(tmp_path):
    # GIVEN a file that exists WHEN a replacing write targets it THEN it holds the new text
    p = tmp_path / "r.md"
    p.write_text("old")
    atomic.write_atomic(p, lambda fh: fh.write("new"), encoding="utf-8", replace=True)
    assert p.read_text() == "new" and os.listdir(tmp_path) == ["r.md"]


def test_a_failing_fill_leaves_nothing(tmp_path):
    # GIVEN a writer whose content fails half way WHEN written THEN no file, no temp file
    def fill(fh):
        fh.write("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        atomic.write_atomic(tmp_path / "f.dat", fill)
    assert os.listdir(tmp_path) == []


def test_each_writer_keeps_its_semantics(tmp_path):
    # GIVEN the three writers built on write_atomic
    # WHEN each writes a file
    datafile.write_new(tmp_path / "d.dat", "1\n")
    figures.write_text_atomic(tmp_path / "t.md", "a")
    figures.write_text_atomic(tmp_path / "t.md", "b", force=True)
    # THEN a data file gets open()'s mode, a report is replaced only with force
    assert stat.S_IMODE(os.stat(tmp_path / "d.dat").st_mode) == atomic.NEW_FILE_MODE
    assert (tmp_path / "t.md").read_text() == "b"
    with pytest.raises(FileExistsError):
        figures.write_text_atomic(tmp_path / "t.md", "c")
    with pytest.raises(FileExistsError):
        datafile.write_new(tmp_path / "d.dat", "2\n")
    assert sorted(os.listdir(tmp_path)) == ["d.dat", "t.md"]


def _aged(path, age_s):
    """Make ``path`` look ``age_s`` seconds old."""
    t = os.path.getmtime(path) - age_s
    os.utime(path, (t, t), follow_symlinks=False)


def test_a_stale_temporary_of_the_file_to_write_is_removed_a_live_one_kept(tmp_path):
    # GIVEN what a writer killed before its rename leaves (an old `.NAME.XXXXXXXX.tmp`),
    # a live temporary of the same name (a concurrent writer), another file's old temporary,
    # and an old hidden file of another shape
    stale = tmp_path / ".img10.png.oefcubc2.tmp"
    live = tmp_path / ".img10.png.a1b2c3d4.tmp"
    other = tmp_path / ".img11.png.oefcubc2.tmp"
    odd = tmp_path / ".img10.png.toolongname.tmp"
    for p in (stale, live, other, odd):
        p.write_bytes(b"\x89PNG half")
    for p in (stale, other, odd):
        _aged(p, atomic.STALE_TEMP_AGE_S + 5)
    # WHEN the writer of img10.png tidies before writing
    removed = atomic.remove_stale_temps(tmp_path / "img10.png")
    # THEN only the stale temporary of img10.png is gone, and it is the one reported
    assert removed == [str(stale)]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        p.name for p in (live, other, odd))


def test_stale_temp_removal_leaves_links_folders_and_a_missing_folder_alone(tmp_path):
    # GIVEN an old symbolic link and an old folder shaped like a temporary of r.md
    target = tmp_path / "keep.txt"
    target.write_text("mine")
    link = tmp_path / ".r.md.abcdefgh.tmp"
    link.symlink_to(target)
    folder = tmp_path / ".r.md.zyxwvuts.tmp"
    folder.mkdir()
    _aged(link, 600)
    _aged(folder, 600)
    # WHEN r.md's writer tidies THEN neither is touched (only regular files of ours are)
    assert atomic.remove_stale_temps(tmp_path / "r.md") == []
    assert link.is_symlink() and folder.is_dir() and target.read_text() == "mine"
    # AND a folder that does not exist is no error: nothing to tidy
    assert atomic.remove_stale_temps(tmp_path / "nowhere" / "r.md") == []


def test_a_write_failure_names_the_file_not_its_temporary(tmp_path):
    # GIVEN a write that fails as a full disk does, inside write_failure_named
    p = tmp_path / "img.png"

    def fill(fh):
        raise OSError(28, "No space left on device")

    # WHEN written THEN WriteFailed (an OSError) names the file meant and the reason
    with pytest.raises(atomic.WriteFailed) as info:
        with atomic.write_failure_named(p):
            atomic.write_atomic(p, fill, binary=True)
    assert str(info.value) == f"cannot write {p}: No space left on device"
    assert isinstance(info.value, OSError) and info.value.errno == 28
    assert os.listdir(tmp_path) == []
    # AND "exists" refusals are not write failures: they pass through as they are
    p.write_bytes(b"x")
    with pytest.raises(FileExistsError, match="exists"):
        with atomic.write_failure_named(p):
            figures.write_text_atomic(p, "new")

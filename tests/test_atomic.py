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

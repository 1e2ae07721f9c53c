"""Start-up tidying of the temporary files a killed station left in the data folder."""

import os
import subprocess
import sys
import time

import pytest

from astro.atomic import NEW_FILE_MODE
from astro.station import datafile, leftovers

ROWS = [(k, k, k, k, 2048, 2048, 2048) for k in range(5)]
OLD = time.time() - 3600  # an hour ago: long dead


def flat(gauges):
    return (0.0, 0.0, 0.0)


def leftover(folder, name, text, mtime=OLD):
    """A temporary file as write_new names it, for `name`, aged to `mtime`."""
    p = folder / f".{name}.ab12cd_9.tmp"
    p.write_text(text)
    os.utime(p, (mtime, mtime))
    return p


def test_a_complete_1990_leftover_is_restored_under_its_name(tmp_path):
    # GIVEN the complete temp file of k.dat, whose link never happened
    tmp = leftover(tmp_path, "k.dat", datafile.format_1990((45, 0), ROWS))
    # WHEN the folder is tidied
    lines = leftovers.tidy(str(tmp_path))
    # THEN k.dat holds the run, the temp file is gone, one line says so
    assert datafile.read_1990(tmp_path / "k.dat").rows == ROWS
    assert sorted(os.listdir(tmp_path)) == ["k.dat"]
    assert lines == [f"restored {tmp_path / 'k.dat'} from {tmp}, the complete leftover of an "
                     "interrupted write"]


@pytest.mark.parametrize("cut", [10, -3, -1])  # mid-run, mid-number, the last newline
def test_an_incomplete_1990_leftover_is_removed(tmp_path, cut):
    # GIVEN the temp file of k.dat cut short by a kill during the write
    text = datafile.format_1990((45, 0), ROWS)
    tmp = leftover(tmp_path, "k.dat", text[:cut])
    # WHEN the folder is tidied THEN it is removed with one line, k.dat not made
    lines = leftovers.tidy(str(tmp_path))
    assert os.listdir(tmp_path) == []
    assert lines == [f"removed {tmp}: an incomplete leftover of an interrupted write"]


def test_a_csv_leftover_is_restored_only_if_it_matches_its_1990_twin(tmp_path):
    # GIVEN k.dat written, the complete temp file of k.csv; and j.dat with a CSV one row short
    datafile.write_new(tmp_path / "k.dat", datafile.format_1990((0, 0), ROWS))
    full = datafile.format_csv((0, 0), ROWS, 0.4, flat)
    leftover(tmp_path, "k.csv", full)
    datafile.write_new(tmp_path / "j.dat", datafile.format_1990((0, 0), ROWS))
    short = leftover(tmp_path, "j.csv", "".join(full.splitlines(keepends=True)[:-1]))
    # WHEN the folder is tidied
    lines = leftovers.tidy(str(tmp_path))
    # THEN k.csv is restored whole, j's short CSV removed
    assert (tmp_path / "k.csv").read_text() == full
    assert sorted(os.listdir(tmp_path)) == ["j.dat", "k.csv", "k.dat"]
    assert f"removed {short}: an incomplete leftover of an interrupted write" in lines
    assert len(lines) == 2


def test_a_csv_leftover_is_judged_after_its_1990_twin_is_restored(tmp_path):
    # GIVEN both temp files of a run killed before either link
    leftover(tmp_path, "k.dat", datafile.format_1990((0, 0), ROWS))
    leftover(tmp_path, "k.csv", datafile.format_csv((0, 0), ROWS, 0.4, flat))
    # WHEN tidied THEN both files are restored
    assert len(leftovers.tidy(str(tmp_path))) == 2
    assert sorted(os.listdir(tmp_path)) == ["k.csv", "k.dat"]


@pytest.mark.parametrize("twin", ["RUN.DAT", "RUN.txt"])
def test_a_csv_leftover_is_judged_by_a_twin_of_any_extension(tmp_path, twin):
    # GIVEN a run named by key a as RUN.DAT or RUN.txt (the CSV beside it is RUN.csv)
    datafile.write_new(tmp_path / twin, datafile.format_1990((0, 0), ROWS))
    full = datafile.format_csv((0, 0), ROWS, 0.4, flat)
    leftover(tmp_path, "RUN.csv", full)
    # WHEN tidied THEN the complete CSV is restored, not removed as incomplete
    lines = leftovers.tidy(str(tmp_path))
    assert (tmp_path / "RUN.csv").read_text() == full and len(lines) == 1


def test_a_csv_leftover_without_its_1990_twin_is_left_alone(tmp_path):
    # GIVEN a complete CSV leftover whose 1990 file was moved away
    tmp = leftover(tmp_path, "k.csv", datafile.format_csv((0, 0), ROWS, 0.4, flat))
    # WHEN tidied THEN it is kept where it is (its rows cannot be counted), and said so
    lines = leftovers.tidy(str(tmp_path))
    assert tmp.exists() and len(lines) == 1 and lines[0].startswith(f"left {tmp} alone")


def test_young_leftovers_and_other_files_are_not_touched(tmp_path):
    # GIVEN a leftover written a moment ago (a writer may be at work) and files not ours
    young = leftover(tmp_path, "k.dat", "partial", mtime=time.time() - 5)
    others = [leftover(tmp_path, "fig.png", "x"), tmp_path / ".k.dat.short.tmp",
              tmp_path / "notes.tmp", tmp_path / ".k.dat.ab12cd_9.tmp.bak"]
    for p in others[1:]:
        p.write_text("mine")
        os.utime(p, (OLD, OLD))
    before = sorted(os.listdir(tmp_path))
    # WHEN tidied THEN nothing is said or changed
    assert leftovers.tidy(str(tmp_path)) == []
    assert sorted(os.listdir(tmp_path)) == before and young.read_text() == "partial"


def test_a_complete_leftover_whose_name_holds_another_file_is_left_alone(tmp_path):
    # GIVEN the complete temp file of k.dat, and a different k.dat written since
    datafile.write_new(tmp_path / "k.dat", datafile.format_1990((1, 1), ROWS[:1]))
    tmp = leftover(tmp_path, "k.dat", datafile.format_1990((45, 0), ROWS))
    # WHEN tidied THEN neither is changed (removing the leftover would lose a run)
    lines = leftovers.tidy(str(tmp_path))
    assert len(datafile.read_1990(tmp_path / "k.dat").rows) == 1 and tmp.exists()
    assert lines == [f"left {tmp} alone: it holds a complete file for {tmp_path / 'k.dat'}, but "
                     f"{tmp_path / 'k.dat'} is another file (rename the leftover to keep it)"]


def _killed_writer(folder, where):
    """Run write_run on k.dat in a child SIGKILLed at `where` (astro.atomic's link_new: before
    the link; fsync_dir: after it; "replace": where there are no hard links (os.link fails
    with EPERM, as on vfat), between the exclusive create reserving k.dat and the replace of
    that reservation), as a crash would."""
    kill = "lambda *a: os.kill(os.getpid(), signal.SIGKILL)"
    if where == "replace":
        how = ("def no_links(*a):\n"
               "    raise PermissionError(errno.EPERM, 'Operation not permitted')\n"
               f"os.link, os.replace = no_links, {kill}\n")
    else:
        how = f"setattr(atomic, {where!r}, {kill})\n"
    code = (
        "import errno, os, signal\n"
        "from astro import atomic\n"
        "from astro.station import datafile\n"
        + how +
        "rows = [(k, k, k, k, 2048, 2048, 2048) for k in range(5)]\n"
        f"datafile.write_run({str(folder / 'k.dat')!r}, (45, 0), rows, 0.4, lambda g: (0.0, 0.0, 0.0))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -9
    for p in folder.iterdir():
        os.utime(p, (OLD, OLD))
    return [p for p in folder.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("where,verb", [("link_new", "restored"), ("fsync_dir", "removed"),
                                       ("replace", "restored")])
def test_astro_run_tidies_what_a_killed_station_left(tmp_path, where, verb):
    # GIVEN a station killed just before (or just after) linking k.dat onto its name, or,
    # without hard links, after reserving k.dat (an empty file) but before replacing it
    (tmp, ) = _killed_writer(tmp_path, where)
    script = tmp_path / "quit.txt"
    script.write_text("quit\n")
    # WHEN astro-run starts on that data folder
    proc = subprocess.run([sys.executable, "-c", "from astro.station import cli; cli.main()",
                           "--headless", "--script", str(script), "--data-dir", str(tmp_path),
                           "--time-scale", "10", "--vehicle-log", os.devnull],
                          capture_output=True, text=True, timeout=60)
    # THEN k.dat is there, complete, the leftover is gone, and one line said what was done
    assert proc.returncode == 0, proc.stderr
    assert datafile.read_1990(tmp_path / "k.dat").rows == ROWS
    assert sorted(os.listdir(tmp_path)) == ["k.dat", "quit.txt"]
    assert proc.stderr.splitlines() == [proc.stderr.splitlines()[0]]
    assert proc.stderr.startswith(f"astro-run: {verb} ") and str(tmp) in proc.stderr


def test_a_csv_leftover_is_judged_by_the_dat_twin_before_other_files_of_its_stem(tmp_path):
    # GIVEN run.dat (5 rows), an older run.bak (4 rows) and the complete 5-row CSV leftover
    datafile.write_new(tmp_path / "run.dat", datafile.format_1990((0, 0), ROWS))
    datafile.write_new(tmp_path / "run.bak", datafile.format_1990((0, 0), ROWS[:4]))
    full = datafile.format_csv((0, 0), ROWS, 0.4, flat)
    leftover(tmp_path, "run.csv", full)
    # WHEN tidied THEN it is restored against run.dat, not removed against run.bak
    leftovers.tidy(str(tmp_path))
    assert (tmp_path / "run.csv").read_text() == full


def test_a_cut_short_csv_leftover_is_removed_even_without_a_twin(tmp_path):
    full = datafile.format_csv((0, 0), ROWS, 0.4, flat)
    tmp = leftover(tmp_path, "k.csv", full[:-5])  # the last line cut mid-number
    lines = leftovers.tidy(str(tmp_path))
    assert not tmp.exists() and lines == [f"removed {tmp}: an incomplete leftover of an interrupted write"]


def test_without_hard_links_a_killed_write_leaves_an_empty_reservation_the_sweep_fills(tmp_path):
    # GIVEN a station without hard links killed between reserving k.dat and replacing it
    (tmp, ) = _killed_writer(tmp_path, "replace")
    # THEN the reservation is empty, with a data file's mode (open()'s), not os.open's 0o777
    st = os.stat(tmp_path / "k.dat")
    assert st.st_size == 0 and st.st_mode & 0o777 == NEW_FILE_MODE
    # WHEN the folder is tidied THEN the complete leftover takes the name, and one line says so
    lines = leftovers.tidy(str(tmp_path))
    assert datafile.read_1990(tmp_path / "k.dat").rows == ROWS and not tmp.exists()
    assert os.stat(tmp_path / "k.dat").st_mode & 0o777 == NEW_FILE_MODE
    assert lines == [f"restored {tmp_path / 'k.dat'} from {tmp}, the complete leftover of an "
                     f"interrupted write (replacing the empty file it had reserved "
                     f"{tmp_path / 'k.dat'} with)"]


def test_a_young_empty_file_under_the_name_is_left_alone(tmp_path):
    # GIVEN a complete old leftover of k.dat, and an empty k.dat made just now (the
    # reservation of a writer that may still be at work)
    tmp = leftover(tmp_path, "k.dat", datafile.format_1990((45, 0), ROWS))
    (tmp_path / "k.dat").write_text("")
    # WHEN tidied THEN neither is touched
    lines = leftovers.tidy(str(tmp_path))
    assert tmp.exists() and (tmp_path / "k.dat").read_text() == ""
    assert lines[0].startswith(f"left {tmp} alone")


def test_a_csv_leftover_with_more_rows_than_its_1990_twin_is_left_alone(tmp_path):
    # GIVEN g.dat, a complete run of 5 samples, and an old CSV leftover of g.csv with 7
    # whole rows (another run's CSV: more rows than the twin holds, so not cut short)
    datafile.write_new(tmp_path / "g.dat", datafile.format_1990((0, 0), ROWS))
    more = ROWS + [(9, 9, 9, 9, 2048, 2048, 2048)] * 2
    tmp = leftover(tmp_path, "g.csv", datafile.format_csv((0, 0), more, 0.4, flat))
    # WHEN the folder is tidied
    lines = leftovers.tidy(str(tmp_path))
    # THEN it is not removed as incomplete: left where it is, and one line says so
    assert tmp.exists() and not (tmp_path / "g.csv").exists()
    assert len(lines) == 1
    assert lines[0].startswith(f"left {tmp} alone") and "rename it to keep it" in lines[0]
    assert "7 rows" in lines[0] and "5 samples" in lines[0]

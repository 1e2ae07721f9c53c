"""Data files: the 1990 layout, the CSV, never overwriting, atomic writes."""

import csv
import os
import re
import subprocess
import sys
import time

import pytest

from astro.station import datafile

ROWS = [(2048, 2049, 2100, 4095, 2048, 0, 4095), (1, 2, 3, 4, 5, 6, 7)]


def flat(gauges):
    return (float(gauges[0]), 0.0, 1.5)


def test_1990_layout_is_byte_exact():
    text = datafile.format_1990((45, -3), ROWS)
    assert text == (
        "  45\t  -3\n   2\n"
        "2048\t2049\t2100\t4095\t2048\t   0\t4095\n"
        "   1\t   2\t   3\t   4\t   5\t   6\t   7\n"
    )
    lines = text.splitlines()
    assert [int(v) for v in lines[0].split()] == [45, -3] and int(lines[1]) == len(ROWS)
    assert all(len(line.split("\t")) == 7 for line in lines[2:])
    run = datafile.parse_1990(text)
    assert run.euler == (45, -3) and run.rows == ROWS


def test_a_file_as_the_1990_station_wrote_it_still_reads():
    # WPVSECS.C's own bytes: a blank first line and a tab after every count
    text = "\n  45\t  -3\n   2\n" + "".join("".join("%4d\t" % v for v in r) + "\n" for r in ROWS)
    run = datafile.parse_1990(text)
    assert run.euler == (45, -3) and run.rows == ROWS


def test_parse_refuses_truncated_file():
    text = datafile.format_1990((0, 0), ROWS)
    with pytest.raises(ValueError, match="announces 2 samples"):
        datafile.parse_1990(text[: text.rindex("4")])


def test_a_file_of_appended_runs_is_read_by_read_1990_runs(tmp_path):
    # GIVEN a file the 1990 SECS appended two runs to (WPVSECS.C until `a` named a new one)
    path = tmp_path / "two.dat"
    path.write_text(datafile.format_1990((45, 0), ROWS) + datafile.format_1990((0, -30), ROWS[:1]))
    # WHEN read THEN read_1990 refuses it, naming the way to read it, and read_1990_runs
    # gives both runs in order
    with pytest.raises(ValueError, match=r"holds 2 runs.*read_1990_runs"):
        datafile.read_1990(path)
    runs = datafile.read_1990_runs(path)
    assert [(r.euler, r.rows) for r in runs] == [((45, 0), ROWS), ((0, -30), ROWS[:1])]


def test_write_run_writes_both_files(tmp_path):
    dat, csv_name = datafile.write_run(str(tmp_path / "run1.dat"), (45, 0), ROWS, 0.4, flat)
    assert dat.endswith("run1.dat") and csv_name.endswith("run1.csv")
    assert datafile.read_1990(dat).rows == ROWS
    with open(csv_name, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    assert rows[1]["time_s"] == "0.400"
    assert rows[0]["gauge4_counts"] == "4095"
    assert rows[0]["roll_deg"] == "2048.000"
    # station formula: -89.668 + 0.043714 * 2048
    assert float(rows[0]["roll_rate_dps"]) == pytest.approx(-89.668 + 0.043714 * 2048, abs=1e-3)
    assert list(rows[0])[:2] == ["sample", "time_s"]


def test_existing_file_is_never_overwritten(tmp_path):
    target = tmp_path / "run.dat"
    target.write_text("precious")
    dat, csv_name = datafile.write_run(str(target), (0, 0), ROWS, 0.4, flat)
    assert target.read_text() == "precious"
    assert dat == str(tmp_path / "run_1.dat") and csv_name == str(tmp_path / "run_1.csv")
    dat2, _ = datafile.write_run(str(target), (0, 0), ROWS, 0.4, flat)
    assert dat2 == str(tmp_path / "run_2.dat")


def test_csv_sibling_blocks_the_name_too(tmp_path):
    (tmp_path / "run.csv").write_text("precious")
    dat, csv_name = datafile.write_run(str(tmp_path / "run"), (0, 0), ROWS, 0.4, flat)
    assert (tmp_path / "run.csv").read_text() == "precious"
    assert dat == str(tmp_path / "run_1.dat")


def test_write_new_refuses_existing_and_leaves_no_temp(tmp_path):
    p = tmp_path / "x.dat"
    datafile.write_new(p, "one")
    with pytest.raises(FileExistsError):
        datafile.write_new(p, "two")
    assert p.read_text() == "one"
    assert os.listdir(tmp_path) == ["x.dat"]


def test_file_is_complete_when_killed_right_after(tmp_path):
    # GIVEN a process that writes a run and is SIGKILLed the instant write_run returns
    code = (
        "import os, signal, sys\n"
        "from astro.station import datafile\n"
        "rows = [(k, k, k, k, 2048, 2048, 2048) for k in range(500)]\n"
        f"datafile.write_run({str(tmp_path / 'k.dat')!r}, (45, 0), rows, 0.4, lambda g: (0.0, 0.0, 0.0))\n"
        "os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -9
    # THEN both files are complete and readable, and no temp file remains
    run = datafile.read_1990(tmp_path / "k.dat")
    assert len(run.rows) == 500
    with open(tmp_path / "k.csv") as fh:
        assert len(fh.read().splitlines()) == 501
    assert sorted(os.listdir(tmp_path)) == ["k.csv", "k.dat"]


@pytest.mark.parametrize("link_at", ["run.csv", "run.dat"])
def test_a_dangling_symlink_takes_its_name_and_the_run_goes_to_the_next(tmp_path, link_at):
    # GIVEN a symbolic link to nowhere under the run's 1990 or CSV name (os.path.exists says
    # False for it, but no file can be created there)
    (tmp_path / link_at).symlink_to(tmp_path / "nowhere" / "q")
    # WHEN the run is written
    dat, csv_name = datafile.write_run(str(tmp_path / "run.dat"), (0, 0), ROWS, 0.4, flat)
    # THEN it goes to run_1.dat / run_1.csv, complete, and the link is left as it was
    assert (dat, csv_name) == (str(tmp_path / "run_1.dat"), str(tmp_path / "run_1.csv"))
    assert datafile.read_1990(dat).rows == ROWS
    assert os.path.islink(tmp_path / link_at) and not os.path.exists(tmp_path / link_at)


@pytest.mark.parametrize("value", [9999, -5, 10**20])
def test_a_count_outside_12_bits_is_refused_naming_run_sample_line_and_value(tmp_path, value):
    # GIVEN a one-run file whose second sample holds a count no 12-bit channel gives
    rows = [ROWS[0], (1, 2, value, 4, 5, 6, 7)]
    path = tmp_path / "bad.dat"
    path.write_text(datafile.format_1990((0, 0), rows))
    # WHEN read THEN a ValueError names the run, the sample, its line and the value
    want = f"1990 data file run 1 sample 2 (line 4): count {value} is outside 0..4095"
    with pytest.raises(ValueError, match=re.escape(want)):
        datafile.read_1990(path)
    # AND in a file of several runs, the run it is in
    path.write_text(datafile.format_1990((0, 0), ROWS) + datafile.format_1990((0, 0), rows))
    with pytest.raises(ValueError, match=re.escape("run 2 sample 2 (line 8): count")):
        datafile.read_1990_runs(path)


def test_past_every_numbered_name_a_run_is_still_saved_under_a_name_no_longer_than_probed(tmp_path):
    # GIVEN run.dat and every numbered name up to the most name_problem probes are taken
    for n in ["", *(f"_{k}" for k in range(1, datafile.MOST_NUMBERED + 1))]:
        (tmp_path / f"run{n}.dat").touch()
    # WHEN a run is written under that name
    dat, csv_name = datafile.write_run(str(tmp_path / "run.dat"), (0, 0), [(2048,) * 7], 0.4,
                                       lambda g: (0.0, 0.0, 0.0))
    # THEN it is saved, under a new name no longer than the longest numbered one (the one
    # name_problem probes), never a longer, unprobed one
    assert os.path.dirname(dat) == str(tmp_path) and re.fullmatch(r"run_[0-9a-z]{3}\.dat", os.path.basename(dat))
    assert csv_name == dat[:-4] + ".csv"
    assert datafile.read_1990(dat).rows == [(2048,) * 7]
    assert not (tmp_path / f"run_{datafile.MOST_NUMBERED + 1}.dat").exists()


def test_a_file_pattern_is_probed_at_its_widest_month_name(tmp_path, monkeypatch):
    # GIVEN today is in May (the shortest month name), and the longest plain name the
    # folder's file system takes for a run
    real = time.strftime
    monkeypatch.setattr(time, "strftime",
                        lambda fmt, t=None: real(fmt, (2026, 5, 1, 12, 0, 0, 4, 121, 0) if t is None else t))
    k = max(k for k in range(150, 256)
            if datafile.name_problem(str(tmp_path / ("b" * k + ".dat"))) is None)
    # WHEN a pattern with %B is checked whose May name fits but whose September one
    # ("September", 9 characters) is one character too long
    too_long = datafile.pattern_problem(str(tmp_path), "b" * (k - 8) + "%B.dat")
    fits = datafile.pattern_problem(str(tmp_path), "b" * (k - 9) + "%B.dat")
    # THEN it is refused at start-up, naming its widest expansion, not lost in September
    assert too_long is not None and "is too long" in too_long and "September.dat" in too_long
    assert fits is None


def test_csv_rows_carry_the_set_point_in_force_from_their_sample_on(tmp_path):
    # GIVEN a run of 5 samples started at (45, 0), set to (10, -10) from sample 3 on
    rows = [(2048,) * 7] * 5
    dat, csv_name = datafile.write_run(str(tmp_path / "run.dat"), (45, 0), rows, 0.4, flat,
                                       setpoints=((0, (45, 0)), (3, (10, -10))))
    # THEN each CSV row has the angles of its sample, and the 1990 header the run's start
    with open(csv_name) as fh:
        desired = [tuple(r[2:4]) for r in list(csv.reader(fh))[1:]]
    assert desired == [("45", "0")] * 3 + [("10", "-10")] * 2
    assert datafile.read_1990(dat).euler == (45, 0)


def test_a_raw_recording_gets_rate_columns_with_the_body_rates_sign():
    # GIVEN one sample as the vehicle stores it with [vehicle] record = "raw": A/D counts, the
    # roll and yaw counts 229 below 2048 (they fall with a positive body rate, RdAtoD flips
    # them), the pitch count 229 above
    row = (2048, 2048, 2048, 2048, 2048 - 229, 2048 + 229, 2048 - 229)
    level = lambda g: (0.0, 0.0, 0.0)  # noqa: E731 (roll, pitch, depth: not what is tested)
    # WHEN the CSV is made for a raw and for an adjusted recording
    raw = list(csv.DictReader(datafile.format_csv((0, 0), [row], 0.4, level, raw_gyros=True).splitlines()))[0]
    adj = list(csv.DictReader(datafile.format_csv((0, 0), [row], 0.4, level).splitlines()))[0]
    # THEN the raw one reads all three as positive rates of about 10 deg/s (the station's
    # formulas on the flipped counts), where read as adjusted counts roll and yaw are negative
    rates = [float(raw[k]) for k in ("roll_rate_dps", "pitch_rate_dps", "yaw_rate_dps")]
    assert all(9.0 < r < 11.0 for r in rates), rates
    assert float(adj["roll_rate_dps"]) < -9.0 and float(adj["yaw_rate_dps"]) < -9.0
    # AND the stored counts themselves are written as the vehicle sent them
    assert raw["gyro_roll_counts"] == str(2048 - 229)

"""astro-plot on small generated station files (1990 format and CSV)."""

import errno
import math
import os
import time

import numpy as np
import pytest

from astro.experiments import plot_file
from astro.station import datafile
from astro.station.units import attitude_fn

# Gauge counts for a vehicle rolled by atan2(20, 36) ≈ 29.05° (Eq. (5): roll from
# Δp12 over Δp43), pitch 0 (equal pair sums), gyros at their zeros.
ROW = (2020, 2000, 1992, 2028, 2048, 2048, 2048)


def rows(n=25):
    out = []
    for k in range(n):
        dz = k % 3  # the whole vehicle sinks and rises by a few counts
        out.append((ROW[0] + dz, ROW[1] + dz, ROW[2] + dz, ROW[3] + dz, *ROW[4:]))
    return out


@pytest.fixture
def files(tmp_path):
    dat = tmp_path / "run.dat"
    csv_path = tmp_path / "run.csv"
    dat.write_text(datafile.format_1990((30, 0), rows()), encoding="ascii")
    csv_path.write_text(datafile.format_csv((30, 0), rows(), 0.4, attitude_fn(14.0, 0.0)),
                        encoding="ascii")
    return dat, csv_path


def test_1990_and_csv_read_to_the_same_raw_counts(files):
    dat, csv_path = files
    a, b = plot_file.read(dat), plot_file.read(csv_path)
    assert (a.fmt, b.fmt) == ("1990", "csv")
    assert a.desired == b.desired == (30, 0)
    assert np.array_equal(a.raw, np.asarray(rows()))
    assert np.array_equal(a.raw, b.raw)


def test_engineering_units_from_raw_gauges(files):
    data = plot_file.read(files[0])
    roll, pitch, depth = plot_file.engineering(data.raw, counts_per_ft=14.0)
    assert roll == pytest.approx(np.full(len(roll), math.degrees(math.atan2(20, 36))), abs=1e-9)
    assert np.all(pitch == 0.0)  # equal pair sums: no pitch
    # mean count of ROW is 2010, +dz for each sample; the surface reads 2048 by default
    assert depth[:3] == pytest.approx((np.array([2010, 2011, 2012]) - 2048) / 14.0)
    _, _, d0 = plot_file.engineering(data.raw, counts_per_ft=10.0, zero_counts=0.0)
    assert d0[0] == pytest.approx(201.0)


def test_cli_writes_png_and_never_overwrites(files, capsys):
    dat, csv_path = files
    assert plot_file.main([str(dat)]) == 0
    png = dat.parent / "run_dat.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = png.stat().st_mtime_ns
    assert plot_file.main([str(dat)]) == 2
    assert "exists" in capsys.readouterr().err
    assert png.stat().st_mtime_ns == before
    assert plot_file.main([str(dat), "--force"]) == 0
    out = dat.parent / "other.png"
    assert plot_file.main([str(csv_path), "--out", str(out)]) == 0
    assert out.stat().st_size > 1000


def test_a_dangling_symlink_as_the_image_is_refused_without_force(files, tmp_path, capsys):
    # GIVEN the image's name taken by a symbolic link to nothing
    dat, _ = files
    png = dat.parent / "run_dat.png"
    png.symlink_to(tmp_path / "nothere.png")
    # WHEN plotted without --force THEN one line, exit 2, the link left alone
    assert plot_file.main([str(dat)]) == 2
    err = capsys.readouterr().err
    assert f"{png} exists (use --force to replace it)" in err and err.count("\n") == 1
    assert png.is_symlink() and not (tmp_path / "nothere.png").exists()
    # AND with --force it is replaced by the image
    assert plot_file.main([str(dat), "--force"]) == 0
    assert not png.is_symlink() and png.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("text, msg", [
    ("\n  30\t   0\n   3\n1 2 3 4 5 6 7\n", "announces 3 samples"),
    ("\n  30\t   0\n   1\n1 2 x 4 5 6 7\n", "line 4: 'x' is not an integer"),
    ("\n  30\t   0\n   1\n1 2 3 4 5 6 9999\n", "outside 0..4095"),
    ("sample,time_s\n0,0.0\n", "lacks column"),
])
def test_bad_files_are_one_line_errors(tmp_path, capsys, text, msg):
    bad = tmp_path / "bad.dat"
    bad.write_text(text, encoding="ascii")
    assert plot_file.main([str(bad)]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and "Traceback" not in err


def test_missing_file_and_bad_option(tmp_path, capsys):
    assert plot_file.main([str(tmp_path / "nope.dat")]) == 2
    assert "no such file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        plot_file.main([str(tmp_path / "x.dat"), "--period", "-1"])
    assert exc.value.code == 2
    assert "--period must be > 0" in capsys.readouterr().err


def test_a_1990_file_with_appended_runs_plots_each_or_the_one_asked(tmp_path, capsys):
    # GIVEN a file holding two runs back to back, as WPVSECS.C appended them (its blank line
    # before each run's angles included)
    dat = tmp_path / "day.dat"
    dat.write_text("\n" + datafile.format_1990((30, 0), rows(5)) + "\n"
                   + datafile.format_1990((0, 45), rows(8)), encoding="ascii")
    runs = plot_file.read_runs(dat)
    assert [(r.desired, len(r.raw)) for r in runs] == [((30, 0), 5), ((0, 45), 8)]
    # WHEN plotted THEN one PNG per run; --run 2 alone to the plain name; --run 3 refused
    assert plot_file.main([str(dat)]) == 0
    assert (tmp_path / "day_dat_run1.png").exists() and (tmp_path / "day_dat_run2.png").exists()
    assert plot_file.main([str(dat), "--run", "2"]) == 0 and (tmp_path / "day_dat.png").exists()
    capsys.readouterr()
    assert plot_file.main([str(dat), "--run", "3"]) == 2
    err = capsys.readouterr().err
    assert "holds 2 run(s)" in err and err.count("\n") == 1
    # AND the one-run readers say why they refuse it
    with pytest.raises(plot_file.DataFileError, match="holds 2 runs"):
        plot_file.read(dat)
    with pytest.raises(ValueError, match="holds 2 runs, not one"):
        datafile.parse_1990(dat.read_text(encoding="ascii"))


@pytest.mark.parametrize("value", ["1.5", "x", "0", "-1", "inf", "nan"])
def test_run_must_be_a_whole_number(files, capsys, value):
    # GIVEN a file holding one run, and a --run that is no run number
    dat, _ = files
    # WHEN plotted THEN one line saying what --run must be, exit 2, nothing drawn
    with pytest.raises(SystemExit) as exc:  # the parser's own error, as for --period
        plot_file.main([str(dat), "--run", value])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"--run must be a whole number ≥ 1, got {value!r}" in err and err.count("\n") == 1
    assert not (dat.parent / "run_dat.png").exists()


def test_run_2_0_is_run_2(tmp_path):
    # GIVEN a file of two runs WHEN --run 2.0 THEN it is --run 2 (a whole number)
    dat = tmp_path / "day.dat"
    dat.write_text(datafile.format_1990((30, 0), rows(5)) + "\n"
                   + datafile.format_1990((0, 45), rows(8)), encoding="ascii")
    assert plot_file.main([str(dat), "--run", "2.0"]) == 0 and (tmp_path / "day_dat.png").exists()


def test_an_empty_appended_run_is_needed_only_when_it_is_drawn(tmp_path, capsys):
    # GIVEN a day's file whose second (last) run was started and holds no samples
    dat = tmp_path / "day.dat"
    dat.write_text(datafile.format_1990((30, 0), rows(5)) + "\n"
                   + datafile.format_1990((0, 45), []), encoding="ascii")
    assert [len(r.raw) for r in plot_file.read_runs(dat, allow_empty=True)] == [5, 0]
    # WHEN --run 1 is drawn THEN it is, with nothing said about run 2
    assert plot_file.main([str(dat), "--run", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{tmp_path / 'day_dat.png'}\n" and captured.err == ""
    # WHEN --run 2 is asked for THEN one line naming the empty run, exit 2
    assert plot_file.main([str(dat), "--run", "2", "--force"]) == 2
    err = capsys.readouterr().err
    assert f"{dat} run 2 holds no samples" in err and err.count("\n") == 1
    # WHEN every run is drawn THEN run 1 is, and a warning names the empty run 2
    assert plot_file.main([str(dat)]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{tmp_path / 'day_dat_run1.png'}\n"
    assert captured.err == f"astro-plot: warning: {dat} run 2 holds no samples: not drawn\n"
    assert not (tmp_path / "day_dat_run2.png").exists()
    # AND the one-run readers still refuse an empty run
    with pytest.raises(plot_file.DataFileError, match="run 2 holds no samples"):
        plot_file.read_runs(dat)


def test_a_file_whose_only_run_is_empty_is_refused(tmp_path, capsys):
    # GIVEN a 1990 file with one run of no samples WHEN plotted THEN one line, exit 2
    dat = tmp_path / "none.dat"
    dat.write_text(datafile.format_1990((30, 0), []), encoding="ascii")
    assert plot_file.main([str(dat)]) == 2
    err = capsys.readouterr().err
    assert f"{dat} holds no samples" in err and err.count("\n") == 1
    assert not (tmp_path / "none_dat.png").exists()


def test_a_dos_end_of_file_mark_is_read_as_the_end():
    # GIVEN a 1990 file as a DOS editor saved it, ^Z last WHEN read THEN the same run
    text = datafile.format_1990((45, 0), rows(2))
    for tail in ("\x1a", "\x1a\x1a\x1a", "\x1agarbage after the mark"):
        assert datafile.parse_1990_runs(text + tail) == datafile.parse_1990_runs(text)


def test_a_non_integer_is_named_with_its_line_and_a_csv_hint():
    with pytest.raises(ValueError, match=r"line 1: 'sample;g1' is not an integer \(a CSV file needs commas"):
        datafile.parse_1990_runs("sample;g1\n1;2\n")
    with pytest.raises(ValueError, match=r"line 3: '12x' is not an integer$"):
        datafile.parse_1990_runs("0 0\n1\n12x 1 1 1 1 1 1\n")


def test_samples_past_the_announced_count_are_named():
    text = datafile.format_1990((0, 0), rows(2)) + "%4d\t" * 7 % rows(1)[0] + "\n"
    with pytest.raises(ValueError, match="run 1 announces 2 samples but more numbers follow"):
        datafile.parse_1990_runs(text)


def test_a_run_s_dat_and_csv_plot_side_by_side_by_default(files, capsys):
    # GIVEN one run written as name.dat and name.csv (the station writes both)
    dat, csv_path = files
    # WHEN both are plotted with the default output name
    assert plot_file.main([str(dat)]) == 0
    assert plot_file.main([str(csv_path)]) == 0
    # THEN each has its own PNG, named with its format
    assert (dat.parent / "run_dat.png").exists() and (dat.parent / "run_csv.png").exists()
    assert plot_file.default_png(dat.parent / "notes") == dat.parent / "notes.png"


def test_csv_times_come_from_its_time_s_column(tmp_path):
    # GIVEN a CSV the station wrote at a 50 Hz cycle (time_s = k × 0.02)
    path = tmp_path / "fast.csv"
    path.write_text(datafile.format_csv((0, 0), rows(6), 0.02, attitude_fn(14.0, 0.0)),
                    encoding="ascii")
    data = plot_file.read(path)
    # THEN its times are the file's, not index × 0.40 s; --period still overrides them
    assert plot_file.sample_times(data) == pytest.approx(np.arange(6) * 0.02)
    assert plot_file.sample_times(data, 0.4) == pytest.approx(np.arange(6) * 0.4)
    # AND a 1990 file, which has no times, is index × the thesis's 0.40 s
    dat = tmp_path / "fast.dat"
    dat.write_text(datafile.format_1990((0, 0), rows(6)), encoding="ascii")
    assert plot_file.sample_times(plot_file.read(dat)) == pytest.approx(np.arange(6) * 0.4)


def test_csv_without_time_s_falls_back_and_bad_times_are_named(tmp_path, capsys):
    text = datafile.format_csv((0, 0), rows(4), 0.4, attitude_fn(14.0, 0.0))
    header, *lines = text.splitlines()
    cols = header.split(",")
    drop = cols.index("time_s")
    no_time = "\n".join(",".join(v for j, v in enumerate(ln.split(",")) if j != drop)
                         for ln in [header, *lines]) + "\n"
    path = tmp_path / "old.csv"
    path.write_text(no_time, encoding="ascii")
    assert plot_file.sample_times(plot_file.read(path)) == pytest.approx(np.arange(4) * 0.4)
    for bad, msg in (("x", "non-numeric time_s"), ("nan", "not a finite time"),
                     ("-5", "not a finite time")):
        row = lines[2].split(",")
        row[drop] = bad
        path.write_text("\n".join([header, lines[0], lines[1], ",".join(row)]) + "\n",
                        encoding="ascii")
        assert plot_file.main([str(path), "--force"]) == 2
        err = capsys.readouterr().err
        assert msg in err and "row 3" in err and err.count("\n") == 1


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_zero_counts_must_be_finite(files, capsys, value):
    with pytest.raises(SystemExit) as exc:
        plot_file.main([str(files[0]), f"--zero-counts={value}"])
    assert exc.value.code == 2
    assert "--zero-counts must be a finite number" in capsys.readouterr().err


def one_line_error(capsys):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("astro-plot: error: ") and "Traceback" not in err
    return err


def test_a_directory_as_file_is_named_a_directory(tmp_path, capsys):
    (tmp_path / "adir").mkdir()
    assert plot_file.main([str(tmp_path / "adir")]) == 2
    err = one_line_error(capsys)
    assert "adir: is a directory, not a data file" in err and "no such file" not in err


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_an_out_that_is_a_directory_is_refused_in_one_line(files, tmp_path, capsys, force):
    dat, _ = files
    (tmp_path / "adir").mkdir()
    assert plot_file.main([str(dat), "--out", str(tmp_path / "adir"), *force]) == 2
    err = one_line_error(capsys)
    assert f"--out {tmp_path / 'adir'}: is a directory" in err and "Errno" not in err
    assert list((tmp_path / "adir").iterdir()) == []  # no stray temporary file left inside
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize("name, magic", [
    ("x.png", b"\x89PNG"), ("x.jpg", b"\xff\xd8\xff"), ("x.JPEG", b"\xff\xd8\xff"),
    ("x.pdf", b"%PDF"), ("x.svg", b"<?xml"),
])
def test_out_is_written_in_the_format_its_suffix_names(files, tmp_path, capsys, name, magic):
    dat, _ = files
    out = tmp_path / name
    assert plot_file.main([str(dat), "--out", str(out)]) == 0
    assert out.read_bytes().startswith(magic)
    assert capsys.readouterr().out == f"{out}\n"


@pytest.mark.parametrize("name, words", [
    ("x.tiff", "'.tiff' is not an image format this tool writes"),
    ("x", "no suffix to name the image format"),
])
def test_out_with_a_suffix_naming_no_format_is_refused(files, tmp_path, capsys, name, words):
    dat, _ = files
    assert plot_file.main([str(dat), "--out", str(tmp_path / name)]) == 2
    err = one_line_error(capsys)
    assert words in err and "(use .png, .jpg, .jpeg, .pdf, .svg)" in err
    assert not (tmp_path / name).exists()


def test_run_on_a_csv_says_it_holds_one_run(files, tmp_path, capsys):
    _, csv_path = files
    # --run 1 is what a CSV holds: drawn, with a warning that --run meant nothing
    assert plot_file.main([str(csv_path), "--run", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{tmp_path / 'run_csv.png'}\n"
    assert captured.err == (f"astro-plot: warning: --run 1 ignored: {csv_path} is a CSV file, "
                            "which holds one run\n")
    # --run 2 cannot be: an error saying why, and nothing drawn
    assert plot_file.main([str(csv_path), "--run", "2", "--force"]) == 2
    err = one_line_error(capsys)
    assert f"--run 2: {csv_path} is a CSV file, which holds one run" in err


@pytest.mark.parametrize("name", [".", "/"])
def test_a_nameless_directory_as_file_is_one_line(name, capsys):
    # GIVEN "." or "/" (no name to put a PNG beside) WHEN plotted THEN one line, exit 2
    assert plot_file.main([name]) == 2
    err = capsys.readouterr().err
    assert "is a directory, not a data file" in err and "Traceback" not in err


def test_a_csv_with_a_utf8_bom_plots_like_one_without(files, tmp_path, capsys):
    # GIVEN the station's CSV saved again by Excel as "CSV UTF-8": a byte-order mark first
    _, csv_path = files
    bom = tmp_path / "excel.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + csv_path.read_bytes())
    # WHEN read and plotted THEN the same run as the original, and its PNG
    a, b = plot_file.read(bom), plot_file.read(csv_path)
    assert (a.fmt, a.desired) == ("csv", (30, 0)) and np.array_equal(a.raw, b.raw)
    assert np.array_equal(a.t, b.t)
    assert plot_file.main([str(bom)]) == 0
    assert (tmp_path / "excel_csv.png").exists()
    # AND a file that is not ASCII text after the mark is still refused as such
    (tmp_path / "bin.csv").write_bytes(b"\xef\xbb\xbf\x89PNG\r\n")
    assert plot_file.main([str(tmp_path / "bin.csv")]) == 2
    assert "is not a text data file" in one_line_error(capsys)


@pytest.mark.parametrize("name, text, msg", [
    ("empty.csv", "", "empty.csv is empty (a CSV needs its header row and samples)"),
    ("blank.csv", "\n\n", "blank.csv is empty (a CSV needs its header row and samples)"),
    ("empty.dat", "", "empty.dat is empty"),
])
def test_an_empty_file_is_said_to_be_empty(tmp_path, capsys, name, text, msg):
    # GIVEN an empty file WHEN plotted THEN one line saying it is empty, not that a 1990
    # file is too short
    (tmp_path / name).write_text(text, encoding="ascii")
    assert plot_file.main([str(tmp_path / name)]) == 2
    err = one_line_error(capsys)
    assert msg in err and "1990" not in err


def test_a_csv_named_so_is_read_as_a_csv_even_without_commas(tmp_path, capsys):
    # GIVEN a .csv with one column and no "sample" header WHEN plotted THEN the CSV's
    # missing columns are named, not a 1990 parse error
    (tmp_path / "one.csv").write_text("x\n1\n2\n", encoding="ascii")
    assert plot_file.main([str(tmp_path / "one.csv")]) == 2
    assert "CSV lacks column(s) gauge1_counts" in one_line_error(capsys)


@pytest.mark.parametrize("cut, words", [(-3, "too few fields: 14, the header has 17"),
                                        (None, "too many fields: 19, the header has 17")])
def test_a_csv_row_with_too_few_or_too_many_fields_names_its_line(files, tmp_path, capsys,
                                                                  cut, words):
    # GIVEN the station's CSV with its third sample (line 4) cut short or run long
    _, csv_path = files
    lines = csv_path.read_text(encoding="ascii").splitlines()
    fields = lines[3].split(",")
    lines[3] = ",".join(fields[:cut] if cut else fields + ["1", "2"])
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="ascii")
    # WHEN plotted THEN one line naming the line and its field count, nothing drawn
    assert plot_file.main([str(bad)]) == 2
    err = one_line_error(capsys)
    assert f"CSV line 4 (row 3) has {words}" in err and "non-integer" not in err
    assert not (tmp_path / "bad_csv.png").exists()


@pytest.mark.parametrize("angle", ["inf", "1e400", "1e20", "45.5", "abc", ""])
def test_a_csv_desired_angle_that_is_no_wire_angle_is_named(files, tmp_path, capsys, angle):
    # GIVEN the station's CSV with its first row's desired roll replaced
    _, csv_path = files
    lines = csv_path.read_text(encoding="ascii").splitlines()
    fields = lines[1].split(",")
    fields[2] = angle
    lines[1] = ",".join(fields)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="ascii")
    # WHEN plotted THEN one line naming the file, the row and the column, nothing drawn
    assert plot_file.main([str(bad)]) == 2
    err = one_line_error(capsys)
    assert f"bad.csv: CSV line 2 (row 1): desired_roll_deg = {angle!r} is not a whole number" in err
    assert not (tmp_path / "bad_csv.png").exists()


@pytest.mark.parametrize("fmt", ["1990", "csv"])
def test_a_count_beyond_64_bits_is_out_of_range_in_one_line(files, tmp_path, capsys, fmt):
    # GIVEN a data file whose first gauge count is 10**20 (no int64 holds it)
    src = files[0] if fmt == "1990" else files[1]
    text = src.read_text(encoding="ascii").replace(str(ROW[0]), str(10**20), 1)
    bad = tmp_path / f"big.{'dat' if fmt == '1990' else 'csv'}"
    bad.write_text(text, encoding="ascii")
    # WHEN plotted THEN a one-line range error with the file: for a CSV the one every
    # out-of-range count gets, for a 1990 file the reader's, naming the run, sample and line
    assert plot_file.main([str(bad)]) == 2
    want = ("1990 data file run 1 sample 1 (line 3): count 100000000000000000000 is outside "
            "0..4095" if fmt == "1990" else "raw counts outside 0..4095")
    assert f"{bad.name}: {want}" in one_line_error(capsys)


def test_a_1990_file_error_names_the_file(tmp_path, capsys):
    # GIVEN a 1990 file announcing two samples and holding one and a part
    bad = tmp_path / "trunc.dat"
    bad.write_text("  45\t   0\n   2\n1\t2\t3\t4\t5\t6\t7\n1 2\n", encoding="ascii")
    # WHEN plotted THEN the message starts with the file's name, as every other one does
    assert plot_file.main([str(bad)]) == 2
    assert f"error: {bad}: 1990 data file run 1 announces 2 samples" in one_line_error(capsys)


def _stepped_csv(tmp_path):
    # a run at (0, 0) whose operator sent (45, 0) with `e` + `t` from sample 6 on
    path = tmp_path / "step.csv"
    path.write_text(datafile.format_csv((0, 0), rows(12), 0.4, attitude_fn(14.0, 0.0),
                                        setpoints=((0, (0, 0)), (6, (45, 0)))), encoding="ascii")
    return path


def test_a_csv_keeps_the_desired_angles_of_every_row(tmp_path):
    # GIVEN a station CSV whose set point steps from (0, 0) to (45, 0) at sample 6
    data = plot_file.read(_stepped_csv(tmp_path))
    # WHEN read THEN each sample has the angles in force at it, and the run's start stays
    assert data.desired == (0, 0)
    per = plot_file.desired_per_sample(data)
    assert per.shape == (12, 2)
    assert per[:6].tolist() == [[0, 0]] * 6 and per[6:].tolist() == [[45, 0]] * 6
    # AND a 1990 file, whose header holds one set point, has it on every sample
    dat = tmp_path / "one.dat"
    dat.write_text(datafile.format_1990((30, 0), rows(4)), encoding="ascii")
    assert plot_file.desired_per_sample(plot_file.read(dat)).tolist() == [[30, 0]] * 4


def test_a_stepped_set_point_is_drawn_stepped_and_named_in_the_title(tmp_path):
    # GIVEN the stepped CSV
    data = plot_file.read(_stepped_csv(tmp_path))
    # WHEN plotted
    t = plot_file.sample_times(data)
    fig = plot_file.plot(data, plot_file.title(data, "step.csv", t), None, 14.0)
    # THEN the roll axes' desired line is a step: 0 until 2.4 s, 45 from there on
    roll_ax = fig.axes[0]
    line = next(ln for ln in roll_ax.get_lines() if ln.get_label() == "desired")
    assert line.get_drawstyle() == "steps-post"
    assert list(line.get_ydata()) == [0.0] * 6 + [45.0] * 6
    # AND the ±5° band follows it: 40..50 over the last samples, -5..5 over the first
    band = next(c for c in roll_ax.collections if c.get_label().startswith("±"))
    ys = np.concatenate([p.vertices[:, 1] for p in band.get_paths()])
    assert ys.max() == pytest.approx(50.0) and ys.min() == pytest.approx(-5.0)
    # AND the title names both set points and when the second began
    title = fig._suptitle.get_text()
    assert "desired 0°, 0°" in title and "45°, 0° from 2.4 s" in title, title


def test_the_cli_titles_a_stepped_run_with_both_set_points(tmp_path, capsys, monkeypatch):
    # GIVEN the stepped CSV WHEN astro-plot draws it THEN the title it used names the step
    seen = []
    real = plot_file.plot
    monkeypatch.setattr(plot_file, "plot", lambda data, title, *a, **k: seen.append(title)
                        or real(data, title, *a, **k))
    assert plot_file.main([str(_stepped_csv(tmp_path))]) == 0
    assert len(seen) == 1 and "45°, 0° from 2.4 s" in seen[0] and "12 samples, csv" in seen[0]


def test_a_later_row_s_desired_angle_is_checked_too(files, tmp_path, capsys):
    # GIVEN the station's CSV with its fourth row's desired pitch made no wire angle
    _, csv_path = files
    lines = csv_path.read_text(encoding="ascii").splitlines()
    fields = lines[4].split(",")
    fields[3] = "300"
    lines[4] = ",".join(fields)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="ascii")
    # WHEN plotted THEN one line naming that row and column
    assert plot_file.main([str(bad)]) == 2
    assert "bad.csv: CSV line 5 (row 4): desired_pitch_deg = '300' is not a whole number" \
        in one_line_error(capsys)


def test_a_file_that_cannot_be_read_is_named(tmp_path, capsys, monkeypatch):
    # GIVEN a data file whose read fails with an I/O error (as /proc/self/mem does)
    src = tmp_path / "run.dat"
    src.write_text(datafile.format_1990((30, 0), rows(3)), encoding="ascii")
    real = plot_file.Path.read_bytes

    def failing(self):
        if self == src:
            raise OSError(5, "Input/output error")
        return real(self)

    monkeypatch.setattr(plot_file.Path, "read_bytes", failing)
    # WHEN plotted THEN one line naming the file and the error, exit 2, nothing drawn
    assert plot_file.main([str(src)]) == 2
    err = one_line_error(capsys)
    assert f"error: cannot read {src}: Input/output error" in err, err
    assert not (tmp_path / "run_dat.png").exists()


def test_an_image_that_cannot_be_written_is_named_exit_1(files, tmp_path, capsys, monkeypatch):
    # GIVEN a disk that is full when the image is written
    from astro.experiments import figures
    _, csv_path = files
    real = figures.write_atomic

    def full(path, fill, **kw):
        def no_room(fh):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(path, no_room, **kw)

    monkeypatch.setattr(figures, "write_atomic", full)
    img = tmp_path / "img10.png"
    # WHEN plotted THEN exit 1 (no usage error) and one line naming the image and the reason
    assert plot_file.main([str(csv_path), "--out", str(img)]) == 1
    err = one_line_error(capsys)
    assert err == f"astro-plot: error: cannot write {img}: No space left on device\n", err
    # AND neither the image nor a temporary file is left
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.dat"]


def test_an_image_in_a_folder_that_refuses_files_is_named_not_its_temporary(
        files, capsys, monkeypatch):
    # GIVEN a folder where no file can be created (read-only: the temporary's creation fails,
    # naming the hidden temporary, as mkstemp's PermissionError does)
    from astro import atomic
    _, csv_path = files

    def refused(dir=None, prefix="", suffix="", **kw):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES),
                              os.path.join(dir, prefix + "71kb8zdq" + suffix))

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refused)
    png = csv_path.parent / "run_csv.png"
    # WHEN plotted THEN the one line names the image asked for, not the temporary
    assert plot_file.main([str(csv_path)]) == 1
    err = one_line_error(capsys)
    assert err == f"astro-plot: error: cannot write {png}: Permission denied\n", err
    assert ".tmp" not in err


def test_a_stale_temporary_of_the_image_is_removed_a_live_one_kept(files, capsys):
    # GIVEN the image's temporaries: one a SIGKILLed run left long ago, one a concurrent
    # astro-plot is writing now
    from astro import atomic
    _, csv_path = files
    stale = csv_path.parent / ".img10.png.oefcubc2.tmp"
    live = csv_path.parent / ".img10.png.k2m4n6p8.tmp"
    for p in (stale, live):
        p.write_bytes(b"\x89PNG half")
    old = time.time() - atomic.STALE_TEMP_AGE_S - 5
    os.utime(stale, (old, old))
    # WHEN the image is plotted THEN it is written, the stale temporary gone, the live kept
    assert plot_file.main([str(csv_path), "--out", str(csv_path.parent / "img10.png")]) == 0
    assert not stale.exists() and live.exists()
    assert (csv_path.parent / "img10.png").read_bytes()[:4] == b"\x89PNG"

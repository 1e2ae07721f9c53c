"""Data files from the dump after each data-taking run (WPVSECS.C, SPEC §4).

Two files per run, written together:
- the 1990 format as SPEC §4 lays it out, with WPVSECS.C's field widths: the desired roll
  and pitch (`%4d\\t%4d`), the sample count (`%4ld`), then one line per sample of seven
  tab-separated raw counts (four gauges, three gyros);
- a CSV with a header row: sample, time, the desired angles in force at that sample, raw
  counts and engineering units.

Rules: an existing file is never overwritten (the next free name `stem_1`, `stem_2`, … is
chosen and reported), and a file appears on disk only complete (temp file, fsync, then a
hard link onto the final name, which also refuses to replace anything).
"""

from __future__ import annotations

import csv
import errno
import io
import os
import random
import re
import string
import tempfile
import time
import unicodedata
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from astro.atomic import NEW_FILE_MODE, taken, temp_name_prefix, write_atomic
from astro.scalars import shortened

from .state import gyro_rates_dps

# seven stored counts: g1, g2, g3, g4, gyro roll, pitch, yaw (0–4095), as the vehicle stored
# them: by default ([vehicle] record = "adjusted") zero-adjusted, roll and yaw flipped (4095 − x)
Row = Sequence[int]
AttitudeFn = Callable[[Sequence[int]], tuple[float, float, float]]  # gauges → roll°, pitch°, depth ft

CSV_COLUMNS = (
    "sample",
    "time_s",
    "desired_roll_deg",
    "desired_pitch_deg",
    "gauge1_counts",
    "gauge2_counts",
    "gauge3_counts",
    "gauge4_counts",
    "gyro_roll_counts",
    "gyro_pitch_counts",
    "gyro_yaw_counts",
    "roll_deg",
    "pitch_deg",
    "depth_ft",
    "roll_rate_dps",
    "pitch_rate_dps",
    "yaw_rate_dps",
)


@dataclass(frozen=True)
class Run:
    """A run as read back from a 1990 file: desired angles [deg] and the stored sample rows
    (see `Row`: by default the roll and yaw gyros are flipped, unlike step()'s A/D counts)."""

    euler: tuple[int, int]
    rows: list[tuple[int, ...]]


def format_1990(euler: Sequence[int], rows: Sequence[Row]) -> str:
    """The 1990 file for one run (SPEC §4, WPVSECS.C's field widths): a line with the desired
    roll and pitch (degrees), a line with the count, then one line of seven counts per sample.

    WPVSECS.C also printed a blank first line and a tab after every count; SPEC §4 fixes the
    layout as three kinds of line, so neither is written (the reader accepts both)."""
    out = ["%4d\t%4d\n" % (euler[0], euler[1]), "%4d\n" % len(rows)]
    for row in rows:
        if len(row) != 7:
            raise ValueError(f"a sample row has 7 counts, got {len(row)}")
        out.append("\t".join("%4d" % v for v in row) + "\n")
    return "".join(out)


COUNT_MAX = 4095  # a raw count has 12 bits on the wire (gauges and gyros alike)


def _is_header(nums: Sequence[int], i: int) -> bool:
    """Whether nums[i:i+3] can start a run: desired angles on the wire's −255..255, a count."""
    return (len(nums) - i >= 3 and -255 <= nums[i] <= 255 and -255 <= nums[i + 1] <= 255
            and nums[i + 2] >= 0)


def _non_integer(text: str) -> str:
    """Names the first token of a would-be 1990 file that is not an integer, and its line."""
    for n, line in enumerate(text.splitlines(), 1):
        for tok in line.split():
            try:
                int(tok)
            except ValueError:
                hint = (" (a CSV file needs commas between its columns)"
                        if n == 1 and any(c.isalpha() for c in tok) else "")
                return f"1990 data file line {n}: {tok[:40]!r} is not an integer{hint}"
    return "1990 data file holds a non-integer"


def parse_1990_runs(text: str) -> list[Run]:
    """Every run of a 1990-format file, in order; raises ValueError naming what is wrong.

    WPVSECS.C appended each run (desired angles at take-data up, then the count and samples
    after the dump) to the open file until the operator named a new one (`a`), so one file
    may hold several runs back to back."""
    text = text.split("\x1a", 1)[0]  # DOS and CP/M end a text file at its first ^Z
    try:
        # (line.split() after splitlines gives text.split()'s tokens: every line break is
        # whitespace to str.split)
        numbered = [(int(tok), n) for n, line in enumerate(text.splitlines(), 1)
                    for tok in line.split()]
    except ValueError:
        raise ValueError(_non_integer(text)) from None
    nums = [v for v, _ in numbered]
    if len(nums) < 3:
        raise ValueError("1990 data file is too short: needs desired roll, pitch and a count")
    runs: list[Run] = []
    i = 0
    while i < len(nums):
        n = len(runs) + 1
        if not _is_header(nums, i):
            if runs:  # what follows the last run is neither a sample nor a new run
                prev = runs[-1]
                raise ValueError(f"1990 data file run {n - 1} announces {len(prev.rows)} samples "
                                 f"but more numbers follow ({len(nums) - i} after them)")
            raise ValueError("1990 data file does not start with desired roll, pitch and a count")
        count = nums[i + 2]
        body = nums[i + 3 : i + 3 + 7 * count]
        if len(body) < 7 * count or len(body) % 7:
            extra = f" and {len(body) % 7} counts of a partial one" if len(body) % 7 else ""
            raise ValueError(f"1990 data file run {n} announces {count} samples but holds "
                             f"{len(body) // 7}{extra}")
        for k, v in enumerate(body):
            if not 0 <= v <= COUNT_MAX:
                line = numbered[i + 3 + k][1]
                raise ValueError(f"1990 data file run {n} sample {k // 7 + 1} (line {line}): "
                                 f"count {shortened(str(v))} is outside 0..{COUNT_MAX}")
        runs.append(Run((nums[i], nums[i + 1]), [tuple(body[7 * k : 7 * k + 7]) for k in range(count)]))
        i += 3 + 7 * count
    return runs


def parse_1990(text: str) -> Run:
    """Read a one-run 1990-format file back; raises ValueError naming what is wrong."""
    runs = parse_1990_runs(text)
    if len(runs) != 1:
        raise ValueError(f"1990 data file holds {len(runs)} runs, not one (read_1990_runs reads them all)")
    return runs[0]


def read_1990(path: str | os.PathLike) -> Run:
    """Read a one-run 1990-format file written by the station (or by the 1990 SECS)."""
    with open(path, encoding="ascii") as fh:
        return parse_1990(fh.read())


def read_1990_runs(path: str | os.PathLike) -> list[Run]:
    """Every run of a 1990-format file, in order (the 1990 SECS appended runs to one file)."""
    with open(path, encoding="ascii") as fh:
        return parse_1990_runs(fh.read())


# The desired angles during a run: (first sample, (roll, pitch)) in sample order, each in
# force from its sample until the next one's.
Setpoints = Sequence[tuple[int, tuple[int, int]]]


def flipped_raw_gyros(counts: Sequence[int]) -> tuple[int, int, int]:
    """Raw A/D gyro counts as RdAtoD's flip leaves them with no zero offsets: roll and yaw
    0xFFF − count (their raw count falls with positive body rate), pitch as it is."""
    r, p, y = counts
    return 0xFFF - r, p, 0xFFF - y


def format_csv(
    euler: Sequence[int], rows: Sequence[Row], period_s: float, attitude: AttitudeFn,
    setpoints: Setpoints = (), raw_gyros: bool = False,
) -> str:
    """CSV text: one line per sample, time = index × `period_s` [s] (the vehicle's cycle).

    The desired angles of sample k are those of the last `setpoints` entry starting at or
    before k, else `euler` (the run's angles at its start). `raw_gyros`: the rows hold the
    A/D counts (`[vehicle] record = "raw"`), whose roll and yaw fall with a positive rate, so
    the rate columns flip them first as RdAtoD does (0xFFF − count; no zero offsets)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    changes = sorted(setpoints, key=lambda c: c[0])
    desired, i = tuple(euler), 0
    for k, row in enumerate(rows):
        while i < len(changes) and changes[i][0] <= k:
            desired = tuple(changes[i][1])
            i += 1
        roll, pitch, depth = attitude(row[:4])
        rates = gyro_rates_dps(flipped_raw_gyros(row[4:7]) if raw_gyros else row[4:7])
        w.writerow(
            [k, f"{k * period_s:.3f}", desired[0], desired[1], *row]
            + [f"{roll:.3f}", f"{pitch:.3f}", f"{depth:.4f}"]
            + [f"{r:.3f}" for r in rates]
        )
    return buf.getvalue()


def write_new(path: str | os.PathLike, text: str) -> None:
    """Write `text` to `path` atomically; FileExistsError if `path` already exists.

    The file gets the mode open() would give it (mkstemp's 0600 would hide the data from
    the group), and the folder is fsynced so the name survives a power cut too."""
    write_atomic(path, lambda fh: fh.write(text), encoding="ascii", newline="",
                 replace=False, mode=NEW_FILE_MODE, sync_folder=True)


def _probe(folder: str, prefix: str) -> OSError | None:
    """Create and remove a temporary file `prefix…` in `folder`, the way write_new starts;
    the error if it cannot be created."""
    try:
        fd, tmp = tempfile.mkstemp(dir=folder or ".", prefix=prefix, suffix=".tmp")
    except OSError as e:
        return e
    os.close(fd)
    try:
        os.unlink(tmp)
    except OSError:
        pass
    return None


def folder_problem(folder: str) -> str | None:
    """Why data files cannot be written in `folder` (None: they can).

    Probes by creating and removing a temporary file, the way write_new starts."""
    e = _probe(folder, ".astro-probe.")
    return None if e is None else f"is not writable ({e.strerror or e})"


# A dump may write its run under a longer name than the one given: `stem_N` if the name is
# taken (up to this many: free_pair goes no further, so the probe covers every name it may
# choose), tagged `_leftover` and `_partial`; each file first under its temporary name
# `.NAME.XXXXXXXX.tmp`. The longest of them is what a name is probed with.
MOST_NUMBERED = 999


def longest_name(name: str) -> str:
    """The longest file name a run meant for `name` may be written under (no temporary part)."""
    tagged = partial_name(partial_name(name, "leftover"))
    stem, ext = os.path.splitext(tagged)
    return f"{stem}_{MOST_NUMBERED}{max(ext, '.csv', key=len)}"


def name_problem(name: str) -> str | None:
    """Why a run's files cannot be created under `name` in its (writable) folder, e.g. a
    name too long for the file system (None: they can). Probed with a temporary file of
    the longest name its dump may use, so a name passed here is never lost at dump time."""
    longest = longest_name(name)
    e = _probe(os.path.dirname(name), temp_name_prefix(longest))
    if e is None:
        return None
    if e.errno == errno.ENAMETOOLONG:
        longest_tmp = len(temp_name_prefix(longest)) + len("XXXXXXXX.tmp")
        return (f"is too long: its dump may write a temporary file name of {longest_tmp} "
                f"characters ({e.strerror or e}); use a shorter name")
    return f"cannot be created in its folder ({e.strerror or e})"


def stem_problem(name: str) -> str | None:
    """Why `name` cannot name a run's files for want of a proper file name (None: it can).

    It needs a name before its extension (`.dat`, `.csv` or `sub/` would write hidden `.dat` /
    `.csv` files), and must not start with '.': such a file is hidden (`.hidden`, `.run.dat`),
    and `.NAME.XXXXXXXX.tmp` is what start-up clears away as the leftover of an interrupted
    write. Only a data file's extension alone (file_pair's `.dat` / `.csv`), or no name at
    all, is "no file name"; any other name starting with '.' is said to be hidden."""
    base = os.path.basename(name)
    if base in ("", ".") or base.lower() in (".dat", ".csv"):
        return "has no file name before its extension"
    if base.startswith("."):
        return "starts with '.' (a hidden file)"
    return None


def auto_name(data_dir: str, pattern: str) -> str:
    """The data file name used when the operator gave none: `data_dir/strftime(pattern)`."""
    return os.path.join(data_dir, time.strftime(pattern))


def _widest_times():
    """Times whose strftime fields are at their widest, among them every month and weekday
    name (%B, %A, %b, %a, and %c, %x in the locale), AM and PM (%p) and standard and summer
    time (%Z); the numbers two digits or more (%-d, %-H, %-j without padding)."""
    for month in range(1, 13):
        for wday in range(7):
            for hour in (10, 22):
                for isdst in (0, 1):
                    yield (2000, month, 28, hour, 59, 59, wday, 363, isdst)


def widest_name(data_dir: str, pattern: str) -> str:
    """`auto_name` at the time that gives the longest file name: the name a pattern is
    probed with, since names such as %B's ("May", "September") vary in width."""
    names = (os.path.join(data_dir, time.strftime(pattern, t)) for t in _widest_times())
    return max(names, key=lambda n: len(os.fsencode(os.path.basename(n))))


# The strftime codes of C89, POSIX and glibc; anything else after a % (``%Q``, a lone ``%`` at
# the end) is refused rather than kept as literal text, since it is almost surely a typo.
STRFTIME_CODES = "aAbBcCdDeFgGhHIjklmMnpPrRsStTuUVwWxXyYzZ%"
_CODE = re.compile(r"%[_\-0^#]?[0-9]*[EO]?(.?)", re.S)


def _control(text: str) -> str | None:
    """The first control character in ``text`` (a newline, a tab, ...), if any."""
    return next((c for c in text if unicodedata.category(c) == "Cc"), None)


def _pattern_text_problem(pattern: str) -> str | None:
    """Why ``[station] file_pattern`` is no file name pattern as text (None: it is): an
    unknown % code, or a control character in it or in what it expands to (``%n``, ``%t``),
    which would go into a file name and split the headless event lines. NUL is the
    caller's."""
    ch = _control(pattern.replace("\x00", ""))
    if ch is not None:
        return f"contains the control character {ch!r}"
    for m in _CODE.finditer(pattern):
        if m.group(1) == "" or m.group(1) not in STRFTIME_CODES:
            return (f"has {m.group(0)!r}, which is no strftime code (write %% for a literal %)")
    if "\x00" not in pattern:
        ch = _control(time.strftime(pattern))
        if ch is not None:
            return f"expands to a name with the control character {ch!r} (%n is a newline, %t a tab)"
    return None


def pattern_problem(data_dir: str, pattern: str) -> str | None:
    """Why `[station] file_pattern` cannot name data files in `data_dir` (None: it can).

    Checked at start-up, so a run is not lost at dump time for a folder that does not exist
    or a name that would be a hidden file."""
    if "\x00" in pattern:
        return "contains a NUL byte"
    problem = _pattern_text_problem(pattern)
    if problem:
        return problem
    try:
        name = auto_name(data_dir, pattern)
    except ValueError as e:
        return f"is not a strftime pattern ({e})"
    problem = stem_problem(name)
    if problem:
        return f"expands to {name!r}, which {problem}"
    folder = os.path.dirname(name) or "."
    if not os.path.isdir(folder):
        what = "is not a folder" if os.path.exists(folder) else "does not exist"
        return f"expands to {name!r}, whose folder {folder!r} {what}"
    problem = folder_problem(folder)
    if problem:
        return f"expands to {name!r}, whose folder {folder!r} {problem}"
    # in today's folder (checked above) under the widest name any day may give
    widest = os.path.join(os.path.dirname(name), os.path.basename(widest_name(data_dir, pattern)))
    problem = name_problem(widest)
    if problem:
        at = f" (at its widest {os.path.basename(widest)!r})" if widest != name else ""
        return f"expands to {name!r}{at}, which {problem}"
    return None


def file_pair(name: str) -> tuple[str, str]:
    """The 1990 file and CSV names for operator name `name` (".dat" added if no extension)."""
    stem, ext = os.path.splitext(name)
    if ext.lower() == ".csv":
        return stem + ".dat", name
    return (name if ext else name + ".dat"), stem + ".csv"


def partial_name(name: str, tag: str = "partial") -> str:
    """The 1990 file name for part of a run meant for `name`: `stem_partial.ext` (`tag`
    "leftover": a run this station did not take, `stem_leftover.ext`)."""
    stem, ext = os.path.splitext(file_pair(name)[0])
    return f"{stem}_{tag}{ext}"


def free_pair(name: str) -> tuple[str, str]:
    """`file_pair(name)`, or the first `stem_N` variant (N up to MOST_NUMBERED) for which
    neither file is `taken`; with all of those taken, a `stem_XXX` of random lower-case
    letters and digits as long as `stem_MOST_NUMBERED` (so a run is not lost to naming).
    No longer name: it was not probed by name_problem and might be too long to create.
    FileExistsError naming the name only if every name tried is taken."""
    dat, csv_name = file_pair(name)
    stem, ext = os.path.splitext(dat)
    n = 0
    while taken(dat) or taken(csv_name):
        n += 1
        if n <= MOST_NUMBERED:
            suffix = str(n)
        elif n <= 2 * MOST_NUMBERED:
            suffix = "".join(random.choices(string.ascii_lowercase + string.digits,
                                            k=len(str(MOST_NUMBERED))))
        else:
            raise FileExistsError(errno.EEXIST, f"{file_pair(name)[0]}, {stem}_1{ext} to "
                                  f"{stem}_{MOST_NUMBERED}{ext} and {MOST_NUMBERED} random "
                                  "names like them are all taken", file_pair(name)[0])
        dat, csv_name = file_pair(f"{stem}_{suffix}{ext}")
    return dat, csv_name


class CsvNotWritten(OSError):
    """The 1990 file `dat` was written complete, but the CSV `csv_name` could not be."""

    def __init__(self, dat: str, csv_name: str, cause: OSError) -> None:
        super().__init__(cause.errno, cause.strerror or str(cause))
        self.dat, self.csv_name, self.cause = dat, csv_name, cause


def write_run(
    name: str,
    euler: Sequence[int],
    rows: Sequence[Row],
    period_s: float,
    attitude: AttitudeFn,
    setpoints: Setpoints = (),
    raw_gyros: bool = False,
) -> tuple[str, str]:
    """Write the 1990 file and the CSV for one run; returns the two paths actually used.

    `euler` is the run's desired angles at its start (the 1990 file's header, as WPVSECS.C
    printed eulerdes at the up edge); `setpoints` the changes during it, for the CSV's rows.

    If `name` (or its CSV sibling) exists, the next free `stem_N` name is used instead.
    CsvNotWritten if the 1990 file was written but the CSV failed (kept: it is complete).
    """
    for _ in range(100):  # another writer may take a name between the check and the link
        dat, csv_name = free_pair(name)
        try:
            write_new(dat, format_1990(euler, rows))
        except FileExistsError:
            continue
        try:
            write_new(csv_name, format_csv(euler, rows, period_s, attitude, setpoints, raw_gyros))
        except FileExistsError:
            os.unlink(dat)
            continue
        except OSError as e:
            raise CsvNotWritten(dat, csv_name, e) from e
        return dat, csv_name
    raise FileExistsError(f"no free file name found near {name!r}")

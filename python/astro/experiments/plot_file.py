"""`astro-plot FILE [--out IMAGE]`: plot a data file the station wrote, like the thesis did.

Reads either format of SPEC §4 / WPVSECS.C: the 1990 text (desired roll and pitch, the
sample count, then seven raw counts per line) or the station's CSV (header row, columns
``gauge1_counts`` … ``gyro_yaw_counts``).  Roll and pitch are recomputed from the raw gauge
counts with the reference estimator (astro.reference, Eq. (5)–(6)) in both cases, so a
CSV and its 1990 twin plot identically; depth is the mean gauge count (FDepthCtl's
``cdepth``) over ``--counts-per-foot``.  Sample times: a CSV's own ``time_s`` column (the
station writes sample × period); a 1990 file has none, so index × 0.40 s (§4.0); an explicit
``--period`` overrides both.  The desired roll and pitch are each sample's: a CSV row's
own (a set point sent mid-run steps the line and the ±5° band), a 1990 file's one header
pair over the whole run.  A 1990 file may hold several runs back to back (WPVSECS.C
appended until the name was changed): each is plotted to its own PNG, or ``--run N`` picks
one (a CSV holds one run: ``--run 1`` is ignored with a warning, ``--run N`` > 1 refused).
The PNG is named after the file with its format: ``run.dat`` → ``run_dat.png``,
``run.csv`` → ``run_csv.png``, so a run's two files never claim the same PNG; ``--out``
names the image instead, its suffix choosing PNG, JPEG, PDF or SVG.
"""

from __future__ import annotations

import argparse
import codecs
import csv
import io
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from astro.scalars import shortened
from astro.station import datafile
from astro.station.units import gauge_attitude

DEFAULT_PERIOD_S = 0.40  # §4.0: the measured cycle time of the 1990 flight software
DEFAULT_COUNTS_PER_FT = 14.0  # §5.3: gain 40 saturates FDepthCtl at ~2 ft ⇒ ≈14 counts/ft
DEFAULT_ZERO_COUNTS = 2048.0  # mean gauge count at the surface (station calibration)
GAUGE_COLS = datafile.CSV_COLUMNS[4:8]  # gauge1_counts … gauge4_counts
GYRO_COLS = datafile.CSV_COLUMNS[8:11]  # gyro_roll_counts, gyro_pitch_counts, gyro_yaw_counts
TIME_COL = datafile.CSV_COLUMNS[1]  # time_s: sample × the vehicle's period (format_csv)
DESIRED_COLS = datafile.CSV_COLUMNS[2:4]  # desired_roll_deg, desired_pitch_deg


class DataFileError(ValueError):
    """The file is not a station data file; the message says what is wrong."""


@dataclass(frozen=True)
class StationData:
    desired: tuple[int, int]  # deg [roll, pitch] sent when data taking started
    raw: np.ndarray  # (N, 7) int: gauges 1-4, gyros roll/pitch/yaw (counts 0..4095)
    fmt: str  # "1990" or "csv"
    t: np.ndarray | None = None  # s, the file's own sample times (a CSV's time_s), if any
    # (N, 2) int deg: each sample's desired [roll, pitch] (a CSV's per-row columns), if any
    desired_rows: np.ndarray | None = None


def desired_per_sample(data: StationData) -> np.ndarray:
    """(N, 2) desired [roll, pitch] (deg) in force at each sample: a CSV's own per-row angles
    (the station writes each RXEULER sent during the run from its sample on), else the run's
    one set point (the 1990 header's, or (0, 0) for a CSV without the columns)."""
    if data.desired_rows is not None:
        return data.desired_rows
    return np.tile(np.asarray(data.desired, dtype=np.int64), (len(data.raw), 1))


def title(data: StationData, name: str, t: np.ndarray, run: str = "") -> str:
    """The figure's title: file, ``run`` (e.g. "run 2 of 3, "), the desired angles (each
    change of set point with the time it began), sample count and format."""
    per = desired_per_sample(data)
    changes = [k for k in range(1, len(per)) if (per[k] != per[k - 1]).any()]
    first = tuple(per[0]) if len(per) else data.desired
    parts = [f"desired {first[0]}°, {first[1]}°"]
    for k in changes[:3]:
        parts.append(f"{per[k][0]}°, {per[k][1]}° from {t[k]:.1f} s")
    if len(changes) > 3:
        parts.append(f"… ({len(changes)} changes)")
    return f"{name}  ({run}{' → '.join(parts)}; {len(data.raw)} samples, {data.fmt})"


def parse_1990(text: str) -> list[StationData]:
    """Every run of a 1990 file (WPVSECS.C appended runs until the name was changed)."""
    try:
        runs = datafile.parse_1990_runs(text)
    except ValueError as exc:
        raise DataFileError(str(exc)) from None
    # the reader has refused any count outside 0..4095, naming its run, sample and line
    return [StationData(r.euler, _raw(r.rows), "1990") for r in runs]


def _raw(rows: list) -> np.ndarray:
    """The (N, 7) count array of a run whose counts are checked to be 12-bit."""
    return np.asarray(rows, dtype=np.int64).reshape(len(rows), 7)


def _desired_angle(where: str, col: str, text: str | None) -> int:
    """A desired angle of a CSV row: whole degrees on the wire's −255..255 (the 1990 header's
    range), written as the station writes it ("45") or as a spreadsheet may ("45.0")."""
    try:
        v = float(text)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v == int(v) and -255 <= v <= 255):
        raise DataFileError(f"{where}: {col} = {text!r} is not a whole number of degrees "
                            "in -255..255")
    return int(v)


def parse_csv(text: str) -> StationData:
    """The one run of a station CSV; DataFileError naming the row (and its line in the
    file) that is unusable."""
    reader = csv.DictReader(io.StringIO(text))
    header = reader.fieldnames or []
    missing = [c for c in GAUGE_COLS + GYRO_COLS if c not in header]
    if missing:
        raise DataFileError(f"CSV lacks column(s) {', '.join(missing)}")
    has_time = TIME_COL in header
    has_desired = all(c in header for c in DESIRED_COLS)
    rows, times, desired = [], [], []
    for k, row in enumerate(reader):
        where = f"CSV line {reader.line_num} (row {k + 1})"  # line: in the file, header 1
        # DictReader fills a short row with None and puts a long row's extras under None
        n = len(header) - sum(v is None for v in row.values()) + len(row.get(None, ()))
        if n != len(header):
            raise DataFileError(f"{where} has too {'few' if n < len(header) else 'many'} "
                                f"fields: {n}, the header has {len(header)}")
        try:
            counts = [int(row[c]) for c in GAUGE_COLS + GYRO_COLS]
        except (TypeError, ValueError):
            raise DataFileError(f"{where} has a non-integer count") from None
        for c, v in zip(GAUGE_COLS + GYRO_COLS, counts):
            if not 0 <= v <= 4095:  # as the 1990 reader: the A/D's 12 bits (any int64 too)
                raise DataFileError(f"raw counts outside 0..4095 ({where}: {c} = {shortened(row[c])})")
        rows.append(counts)
        if has_desired:  # each row's set point, as the station wrote it (docs/station.md)
            desired.append([_desired_angle(where, c, row[c]) for c in DESIRED_COLS])
        if has_time:
            try:
                times.append(float(row[TIME_COL]))
            except (TypeError, ValueError):
                raise DataFileError(f"{where} has a non-numeric {TIME_COL}") from None
            if not math.isfinite(times[-1]) or (k and times[-1] < times[-2]):
                raise DataFileError(f"{where}: {TIME_COL} = {row[TIME_COL]!r} is not "
                                    "a finite time at or after the previous row's")
    per = np.asarray(desired, dtype=np.int64).reshape(len(desired), 2) if has_desired else None
    start = tuple(int(v) for v in per[0]) if per is not None and len(per) else (0, 0)
    return StationData(start, _raw(rows), "csv", np.asarray(times, dtype=float) if has_time else None,
                       per)


def no_samples(path, k: int, count: int) -> str:
    """The one-line complaint that run ``k`` of ``count`` in ``path`` holds no samples."""
    return f"{path}" + (f" run {k}" if count > 1 else "") + " holds no samples"


def read_runs(path: str | Path, allow_empty: bool = False) -> list[StationData]:
    """Every run in a station data file of either format (a CSV holds one); DataFileError
    if it is neither or a run is unusable, or a run holds no samples (unless
    ``allow_empty``: then such a run is returned, its ``raw`` empty, for the caller to
    judge: astro-plot needs only the runs it draws)."""
    try:
        content = Path(path).read_bytes()
    except OSError as exc:  # e.g. EIO: the message names the file, not just the errno
        raise DataFileError(f"cannot read {path}: {exc.strerror or exc}") from None
    if content.startswith(codecs.BOM_UTF8):  # Excel's "CSV UTF-8" starts with one
        content = content[len(codecs.BOM_UTF8):]
    try:
        text = content.decode("ascii")
    except UnicodeDecodeError:
        raise DataFileError(f"{path} is not a text data file") from None
    is_csv = Path(path).suffix.lower() == ".csv"
    if not text.strip():
        raise DataFileError(f"{path} is empty" + (" (a CSV needs its header row and samples)"
                                                  if is_csv else ""))
    try:
        runs = [parse_csv(text)] if is_csv or text.lstrip().startswith("sample") \
            or "," in text[:200] else parse_1990(text)
    except DataFileError as exc:
        raise DataFileError(f"{path}: {exc}") from None
    for k, data in enumerate(runs, 1):  # (both parsers have range-checked the counts)
        if not len(data.raw) and not allow_empty:
            raise DataFileError(no_samples(path, k, len(runs)))
    return runs


def read(path: str | Path) -> StationData:
    """The one run of a station data file; DataFileError if it holds several (read_runs)."""
    runs = read_runs(path)
    if len(runs) != 1:
        raise DataFileError(f"{path} holds {len(runs)} runs (astro-plot --run N picks one)")
    return runs[0]


def engineering(raw: np.ndarray, counts_per_ft: float, zero_counts: float = DEFAULT_ZERO_COUNTS):
    """Raw rows → roll, pitch (deg, reference estimator) and depth (ft: mean gauge count
    less the surface count, over counts per foot), as the station computes them."""
    eng = np.array([gauge_attitude(tuple(int(v) for v in r[:4]), counts_per_ft, zero_counts)
                    for r in raw]).reshape(len(raw), 3)
    roll, pitch, depth_ft = eng[:, 0], eng[:, 1], eng[:, 2]
    return roll, pitch, depth_ft


def sample_times(data: StationData, period_s: float | None = None) -> np.ndarray:
    """Sample times (s): ``period_s`` × index when given, else the file's own times (a CSV's
    ``time_s``), else index × the thesis's 0.40 s."""
    if period_s is None and data.t is not None:
        return data.t
    return np.arange(len(data.raw)) * (DEFAULT_PERIOD_S if period_s is None else period_s)


def default_png(src: Path) -> Path:
    """FILE's PNG beside it, named with its format so ``x.dat`` and ``x.csv`` do not clash:
    ``x_dat.png``, ``x_csv.png`` (``x.png`` for a file with no suffix)."""
    suffix = src.suffix.lstrip(".")
    return src.with_name(f"{src.stem}_{suffix}.png" if suffix else f"{src.name}.png")


def plot(data: StationData, title: str, period_s: float | None, counts_per_ft: float,
         zero_counts: float = DEFAULT_ZERO_COUNTS):
    from .figures import attitude_figure

    roll, pitch, depth = engineering(data.raw, counts_per_ft, zero_counts)
    t = sample_times(data, period_s)
    per = desired_per_sample(data)  # a set point sent mid-run: the line and band step
    # The hold depth was captured before data taking and is not in the file: the run's
    # median depth stands in for it, and the legend says so.
    return attitude_figure(t, roll, pitch, (per[:, 0], per[:, 1]), title, depth_ft=depth,
                           hold_ft=float(np.median(depth)), depth_label="run median")


def _number(name, positive=False):
    """argparse type: a finite float (> 0 with ``positive``), or one line naming ``name``."""
    def conv(s):
        try:
            v = float(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {s!r}") from None
        if not math.isfinite(v) or (positive and v <= 0):
            need = "> 0" if positive else "a finite number"
            raise argparse.ArgumentTypeError(f"{name} must be {need}, got {s!r}")
        return v
    return conv


def _run_number(s):
    """argparse type of --run: a whole number ≥ 1 ("2" or "2.0"), or one line naming it."""
    try:
        v = float(s)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise argparse.ArgumentTypeError(f"--run must be a whole number ≥ 1, got {s!r}")
    return int(v)


def main(argv=None) -> int:
    from astro.atomic import WriteFailed, remove_stale_temps, write_failure_named
    from astro.cli_support import LosableOutput, tolerant_output

    say = LosableOutput()

    from .cli import _Parser
    from .figures import figure_format, save_figure

    tolerant_output()  # a file name the terminal's encoding cannot show
    ap = _Parser(prog="astro-plot", description=__doc__.splitlines()[0])
    ap.add_argument("file", help="station data file (1990 format or CSV)")
    ap.add_argument("--out", help="image to write; its suffix picks the format: .png, .jpg, "
                                  ".pdf or .svg (default: FILE's name with its format, "
                                  "run.dat -> run_dat.png, run.csv -> run_csv.png)")
    ap.add_argument("--period", type=_number("--period", positive=True), default=None,
                    help="seconds per sample, overriding the file's times (default: a CSV's "
                         "time_s column; 0.40 s, the thesis cycle, for a 1990 file)")
    ap.add_argument("--counts-per-foot", type=_number("--counts-per-foot", positive=True),
                    default=DEFAULT_COUNTS_PER_FT,
                    help=f"gauge counts per foot of depth (default {DEFAULT_COUNTS_PER_FT:g})")
    ap.add_argument("--zero-counts", type=_number("--zero-counts"), default=DEFAULT_ZERO_COUNTS,
                    help="mean gauge count at the surface (default 2048)")
    ap.add_argument("--run", type=_run_number, default=None,
                    help="plot only run N (1 = first) of a 1990 file holding several; "
                         "default: each run that holds samples, FILE_dat_runN.png (a CSV holds "
                         "one run: --run 1 is ignored with a warning, N > 1 is an error)")
    ap.add_argument("--force", action="store_true", help="replace an existing image")
    args = ap.parse_args(argv)
    src = Path(args.file)
    try:
        if src.is_dir():
            raise DataFileError(f"{src}: is a directory, not a data file")
        if not src.exists():
            raise DataFileError(f"{src}: no such file")
        if not src.is_file():
            raise DataFileError(f"{src}: not a regular file")
        # after the checks: "." or "/" has no name to put a PNG beside
        base = Path(args.out) if args.out else default_png(src)
        if base.is_dir():
            raise DataFileError(f"--out {base}: is a directory (name the image file to write, "
                                f"e.g. {base / default_png(src).name})")
        if not base.parent.is_dir():
            raise DataFileError(f"{base.parent}: no such directory")
        try:
            figure_format(base)  # refuse before reading: .png, .jpg/.jpeg, .pdf or .svg
        except ValueError as exc:
            raise DataFileError(f"--out {exc}") from None
        runs = read_runs(src, allow_empty=True)  # only the runs drawn must hold samples
        picked = list(enumerate(runs, 1))
        if args.run is not None:
            n = args.run
            if runs[0].fmt == "csv":  # a CSV file holds exactly one run
                if n != 1:
                    raise DataFileError(f"--run {n}: {src} is a CSV file, which holds "
                                        "one run (--run picks a run of a 1990 file)")
                sys.stderr.write(f"astro-plot: warning: --run 1 ignored: {src} is a CSV file, "
                                 "which holds one run\n")
            elif n > len(runs):
                raise DataFileError(f"--run {n}: {src} holds {len(runs)} run(s)")
            picked = [(n, runs[n - 1])]
        empty = [k for k, d in picked if not len(d.raw)]
        if len(empty) == len(picked):  # nothing to draw: the (first) empty run is named
            raise DataFileError(no_samples(src, empty[0], len(runs)))
        for k in empty:  # a day's file with an aborted run: the others are still drawn
            sys.stderr.write(f"astro-plot: warning: {no_samples(src, k, len(runs))}: "
                             "not drawn\n")
        picked = [(k, d) for k, d in picked if len(d.raw)]
        several = len(runs) > 1
        outs = [(k, d, base.with_name(f"{base.stem}_run{k}{base.suffix}") if several and args.run is None
                 else base) for k, d in picked]
        for _, _, out in outs:  # refuse before drawing anything: nothing half-done
            if out.is_dir():
                raise DataFileError(f"{out}: is a directory, not an image file")
            if datafile.taken(str(out)) and not args.force:  # a dangling symlink too
                raise DataFileError(f"{out} exists (use --force to replace it)")

        for k, data, out in outs:
            run = f"run {k} of {len(runs)}, " if several else ""
            fig = plot(data, title(data, src.name, sample_times(data, args.period), run),
                       args.period, args.counts_per_foot, args.zero_counts)
            remove_stale_temps(out)  # what a killed astro-plot left (not a live writer's)
            with write_failure_named(out):
                save_figure(fig, out, force=args.force)
            say(f"{out}\n")
    except WriteFailed as exc:  # a full disk, a folder refusing files: no usage error
        sys.stderr.write(f"astro-plot: error: {exc}\n")
        return 1
    except (DataFileError, OSError) as exc:
        sys.stderr.write(f"astro-plot: error: {exc}\n")
        return 2
    lost = say.status("astro-plot")  # every figure is saved even if stdout went away
    return 0 if lost is None else lost


if __name__ == "__main__":
    sys.exit(main())

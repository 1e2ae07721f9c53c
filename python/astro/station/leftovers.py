"""Start-up tidying of what an interrupted data-file write left in the data folder.

datafile.write_new (astro.atomic) writes `.NAME.XXXXXXXX.tmp` (tempfile.mkstemp: eight
random characters), fsyncs it, links it onto NAME and removes it. A station killed between
those steps leaves the temporary file behind for ever. At start-up each such leftover of a
data file (`.dat`, `.csv`, or the file pattern's extension) older than MIN_AGE_S (so a
writer still at work, e.g. a second station, is never touched) is

- restored under NAME if it is a complete data file and NAME is free (no overwrite: the same
  link-or-exclusive-create as write_new), or NAME is an empty file older than MIN_AGE_S:
  where there are no hard links, the exclusive create's reservation of a write killed before
  it could replace it (an empty file holds no run);
- removed if it is NAME itself (killed after the link, before the clean-up) or incomplete;
- left alone, and said so, if it is complete but NAME now holds another file: removing it
  would lose a run; so is a whole CSV whose rows cannot be checked against its 1990 twin
  (there is none, or it holds fewer samples than the CSV rows: no cut-short write).

Complete means: a 1990 file that parses with its announced count and ends with its last
line; a CSV with our header, whole rows, and as many rows as its 1990 twin (same stem).
Incomplete: anything else, but a whole CSV is incomplete only with fewer rows than its twin.
Every action is one line for the operator. Nothing else in the folder is touched.
"""

from __future__ import annotations

import csv
import io
import os
import stat
import time

from astro.atomic import STALE_TEMP_AGE_S as MIN_AGE_S
from astro.atomic import fsync_dir, link_new, stale_temps

from .datafile import CSV_COLUMNS, parse_1990

DATA_EXTENSIONS = (".dat", ".csv")


def find(folder: str, extensions=DATA_EXTENSIONS, now: float | None = None) -> list[tuple[str, str]]:
    """(leftover path, the name it was meant for) of each data-file leftover in `folder`
    old enough to be dead; 1990 files first, since a CSV is judged by its restored twin."""
    found = [(temp, os.path.join(folder, name)) for temp, name in stale_temps(
        folder, lambda n: os.path.splitext(n)[1].lower() in extensions, MIN_AGE_S, now)]
    return sorted(found, key=lambda f: (_is_csv(f[1]), f[1]))


def _is_csv(name: str) -> bool:
    return name.lower().endswith(".csv")


def _read(path: str) -> str | None:
    try:
        with open(path, encoding="ascii", newline="") as fh:
            return fh.read()
    except (OSError, UnicodeDecodeError):
        return None


def _count_1990(text: str | None) -> int | None:
    """Samples of a complete one-run 1990 file, else None. The last line must be ended:
    a number cut short still parses."""
    if not text or not text.endswith("\n"):
        return None
    try:
        return len(parse_1990(text).rows)
    except ValueError:
        return None


def _twin_count(csv_name: str) -> int | None:
    """Samples in the complete 1990 file of the same stem as `csv_name`; None if there is
    none, or if several differ and none is the `.dat`.

    The twin may have any extension but .csv, in any case: key `a` takes `RUN.DAT` or
    `run.txt` as the 1990 file's name and writes the CSV beside it as `RUN.csv`, `run.csv`."""
    folder, base = os.path.split(csv_name)
    stem = os.path.splitext(base)[0]
    try:
        names = os.listdir(folder or ".")
    except OSError:
        return None
    counts = {}
    for other in names:
        o_stem, o_ext = os.path.splitext(other)
        if o_stem == stem and o_ext and o_ext.lower() != ".csv":
            n = _count_1990(_read(os.path.join(folder, other)))
            if n is not None:
                counts[o_ext.lower()] = n
    if ".dat" in counts:
        return counts[".dat"]
    return counts.popitem()[1] if len(set(counts.values())) == 1 else None


def _csv_rows(text: str | None) -> int | None:
    """Data rows of a whole CSV (our header, whole rows, last line ended), else None."""
    if not text or not text.endswith("\n"):
        return None
    rows = list(csv.reader(io.StringIO(text)))
    if rows[0] != list(CSV_COLUMNS) or any(len(r) != len(CSV_COLUMNS) for r in rows[1:]):
        return None
    return len(rows) - 1


def _judge(tmp: str, name: str) -> tuple[bool | None, str]:
    """(is_complete's answer, and when None why it cannot be told: the line's reason)."""
    text = _read(tmp)
    if _is_csv(name):
        rows = _csv_rows(text)
        if rows is None:
            return False, ""  # cut short or not ours: incomplete whatever its twin says
        want = _twin_count(name)
        if want is None:
            return None, ("without that run's 1990 file beside it its rows cannot be "
                          "counted")
        if rows > want:
            # whole rows past the twin's count: no write cut short, but not that 1990 file's
            # CSV either (another run's, say): removing it might lose a run
            return None, (f"its {rows} rows are more than the {want} samples of the 1990 "
                          "file beside it, so that file cannot vouch for it")
        return rows == want, ""
    return _count_1990(text) is not None, ""


def is_complete(tmp: str, name: str) -> bool | None:
    """Whether leftover `tmp` holds the whole of the file `name` was to be; None when that
    cannot be told: a well-formed CSV without a 1990 twin to count its rows against, or
    with more rows than its twin holds samples (not cut short, so not incomplete)."""
    return _judge(tmp, name)[0]


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _remove(tmp: str, why: str) -> str:
    os.unlink(tmp)
    return f"removed {tmp}: {why}"


def _empty_reservation(name: str, now: float | None) -> bool:
    """Whether `name` is an empty regular file older than MIN_AGE_S: what atomic.link_new's
    exclusive create leaves when the write is killed before its replace. (An empty file holds
    no run, and one that old is no reservation of a writer still at work.)"""
    try:
        st = os.lstat(name)
    except OSError:
        return False
    now = time.time() if now is None else now
    return stat.S_ISREG(st.st_mode) and st.st_size == 0 and now - st.st_mtime >= MIN_AGE_S


def tidy_one(tmp: str, name: str, now: float | None = None) -> str:
    """Restore, remove or leave one leftover; returns the line saying which."""
    if _same_file(tmp, name):  # killed after the link: `name` is this very file, complete
        return _remove(tmp, f"the leftover of a finished write of {name}")
    complete, why = _judge(tmp, name)
    if complete is None:
        return f"left {tmp} alone: it may be a complete {name}, but {why} (rename it to keep it)"
    if not complete:
        return _remove(tmp, "an incomplete leftover of an interrupted write")
    if _empty_reservation(name, now):
        # killed between link_new's exclusive create and its replace (no hard links here):
        # the empty file is that write's own reservation, and `tmp` the file meant for it
        os.replace(tmp, name)
        fsync_dir(os.path.dirname(os.path.abspath(name)))
        return (f"restored {name} from {tmp}, the complete leftover of an interrupted write "
                f"(replacing the empty file it had reserved {name} with)")
    if not os.path.lexists(name):
        try:
            link_new(tmp, name)
        except FileExistsError:  # taken since we looked: fall through to leaving it
            pass
        else:
            if os.path.exists(tmp):
                os.unlink(tmp)
            fsync_dir(os.path.dirname(os.path.abspath(name)))
            return f"restored {name} from {tmp}, the complete leftover of an interrupted write"
    return (f"left {tmp} alone: it holds a complete file for {name}, but {name} is another "
            "file (rename the leftover to keep it)")


def tidy(folder: str, extensions=DATA_EXTENSIONS, now: float | None = None) -> list[str]:
    """Deal with every dead data-file leftover in `folder`; one line per leftover."""
    lines = []
    for tmp, name in find(folder, extensions, now):
        try:
            lines.append(tidy_one(tmp, name, now))
        except OSError as e:
            lines.append(f"could not tidy {tmp}: {e.strerror or e}")
    return lines

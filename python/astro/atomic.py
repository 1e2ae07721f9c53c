"""Atomic file writes: a file appears under its name only complete, even if the process is
killed the moment after.

The dance, shared by the station's data files (astro.station.datafile.write_new) and the
experiments' figures and reports (astro.experiments.figures): write a temporary file in the
same folder (`.NAME.XXXXXXXX.tmp`, tempfile.mkstemp), fsync it, then put it in place, either

- never replacing anything (`replace=False`): a hard link onto the name, which fails if the
  name exists; where there are no hard links, the name is reserved with an exclusive create
  (an empty file) and our own reservation is then replaced (`link_new`); or
- replacing what is there (`replace=True`, the experiments' --force): os.replace.

The temporary file is removed whatever happens, unless the process dies first: such a
leftover is what astro.station.leftovers looks for in the data folder; the experiments'
writers (report.md, the figures, astro-plot's image) instead remove, before writing a
file, a leftover temporary of that file older than STALE_TEMP_AGE_S (remove_stale_temps:
a younger one may be a concurrent writer's, still at work). write_failure_named makes a
failed write name the file meant, not its hidden temporary.
"""

from __future__ import annotations

import os
import re
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import IO


def taken(path: str) -> bool:
    """Whether a new file cannot be created at `path`: anything there, a dangling symbolic
    link included (os.path.exists says False for one, but the link onto it would fail)."""
    return os.path.lexists(path)


def _umask() -> int:
    old = os.umask(0o022)
    os.umask(old)
    return old


NEW_FILE_MODE = 0o666 & ~_umask()  # what open() would give a new file (mkstemp makes 0600)


def fsync_dir(folder: str) -> None:
    """Make a new name in `folder` durable (a no-op where folders cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # e.g. Windows: directories cannot be opened
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def link_new(tmp: str, path: str) -> None:
    """Give the complete file `tmp` the name `path` without ever replacing a file there
    (FileExistsError if `path` exists). `tmp` may still exist afterwards (a hard link)."""
    try:
        os.link(tmp, path)  # atomic and never replaces an existing file
    except FileExistsError:
        raise
    except OSError:
        # No hard links here: reserve the name exclusively, then replace our own reservation.
        # Killed between the two, the name holds an empty file (open()'s mode, not os.open's
        # 0o777) beside the complete `tmp`: astro.station.leftovers puts `tmp` in its place.
        os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, NEW_FILE_MODE))
        os.replace(tmp, path)


def temp_name_prefix(path: str) -> str:
    """The start of the temporary file names used for `path` (`.NAME.`)."""
    return "." + os.path.basename(path) + "."


# A temporary file of ours: `.NAME.XXXXXXXX.tmp`, mkstemp's eight random characters.
TEMP_NAME = re.compile(r"^\.(?P<name>.+)\.[a-z0-9_]{8}\.tmp$")
STALE_TEMP_AGE_S = 60.0  # a temporary older than this is a dead writer's, not a live one's


def stale_temps(folder: str, wanted: Callable[[str], bool], min_age_s: float = STALE_TEMP_AGE_S,
                now: float | None = None) -> list[tuple[str, str]]:
    """(temporary's path, the name it was written for) of each temporary file of ours in
    `folder` (`.NAME.XXXXXXXX.tmp`, a regular file, no link or folder) whose NAME `wanted`
    accepts and that is older than `min_age_s`: a writer killed before its rename left it
    (a younger one may be a live writer's). A folder that cannot be listed has none."""
    now = time.time() if now is None else now
    try:
        entries = list(os.scandir(folder))
    except OSError:  # no folder (yet), or one that cannot be listed: nothing to tidy
        return []
    found = []
    for entry in entries:
        m = TEMP_NAME.match(entry.name)
        if not m or not wanted(m["name"]):
            continue
        try:
            if not entry.is_file(follow_symlinks=False):
                continue
            if now - entry.stat(follow_symlinks=False).st_mtime < min_age_s:
                continue
        except OSError:
            continue
        found.append((entry.path, m["name"]))
    return found


def remove_stale_temps(path: str | os.PathLike, min_age_s: float = STALE_TEMP_AGE_S,
                       now: float | None = None) -> list[str]:
    """Remove the temporary files of `path` (`.NAME.XXXXXXXX.tmp` in its folder) that a
    writer killed before its rename left, i.e. those older than `min_age_s`; return their
    paths. Only regular files of that exact name pattern are touched (no link, no folder,
    no other file's temporary); one that cannot be removed is left, silently."""
    path = os.fspath(path)
    name = os.path.basename(path)
    removed = []
    for temp, _ in stale_temps(os.path.dirname(os.path.abspath(path)), lambda n: n == name,
                               min_age_s, now):
        try:
            os.unlink(temp)
        except OSError:
            continue
        removed.append(temp)
    return sorted(removed)


class WriteFailed(OSError):
    """Writing `filename` failed (a full disk, a folder that refuses files, an I/O error):
    str() is one line, `cannot write FILE: REASON`, naming the file meant, not a temporary."""

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"


@contextmanager
def write_failure_named(path: str | os.PathLike) -> Iterator[None]:
    """Within it, an OSError writing `path` becomes WriteFailed naming `path` with the
    reason (its strerror); FileExistsError and IsADirectoryError, a writer's own refusals of
    what is in the way, pass through as they are."""
    try:
        yield
    except (FileExistsError, IsADirectoryError, WriteFailed):
        raise
    except OSError as exc:
        raise WriteFailed(exc.errno, exc.strerror or str(exc), os.fspath(path)) from None


def write_atomic(
    path: str | os.PathLike,
    fill: Callable[[IO], None],
    *,
    binary: bool = False,
    encoding: str | None = None,
    newline: str | None = None,
    replace: bool = False,
    mode: int | None = None,
    sync_folder: bool = True,
) -> None:
    """Write `path` atomically: `fill(fh)` writes the content to an open temporary file.

    `replace` False: FileExistsError if `path` exists (nothing replaced); True: replaces it.
    `mode`: the new file's permission bits (None keeps mkstemp's 0600). `sync_folder`: fsync
    the folder after the rename, so the new name itself survives a power cut.
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=temp_name_prefix(path), suffix=".tmp")
    try:
        if mode is not None and hasattr(os, "fchmod"):
            os.fchmod(fd, mode)
        how = "wb" if binary else "w"
        with os.fdopen(fd, how, encoding=None if binary else encoding,
                       newline=None if binary else newline) as fh:
            fill(fh)
            fh.flush()
            os.fsync(fh.fileno())
        if replace:
            os.replace(tmp, path)
        else:
            link_new(tmp, path)
        if sync_folder:
            fsync_dir(folder)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)

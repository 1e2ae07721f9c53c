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
leftover is what astro.station.leftovers looks for.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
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

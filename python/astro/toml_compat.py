"""The standard library's TOML reader (``tomllib``, Python 3.11+), or its backport ``tomli``
(the same API, installed by pip on Python 3.10): import ``tomllib`` from here; and
:func:`read_toml`, a user's TOML file read with one-line errors."""

from __future__ import annotations

from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

__all__ = ["tomllib", "read_toml"]


def read_toml(path: str | Path, what: str) -> tuple[bytes, dict]:
    """The bytes and the parsed table of the TOML file at ``path``, a ``what`` ("parameter
    file", "scenario file") of the user's. ValueError, one line starting with the path: no
    such file, cannot read it, not UTF-8 text (a byte-order mark, as Notepad writes, is
    dropped), not valid TOML (with its line and column)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{path}: no such {what}") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot read it: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start} is {data[exc.start]:#04x}), "
                         f"so not a TOML {what}") from None
    try:
        return data, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None

"""The standard library's TOML reader (``tomllib``, Python 3.11+), or its backport ``tomli``
(the same API, installed by pip on Python 3.10): import ``tomllib`` from here."""

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

__all__ = ["tomllib"]

"""ASTRO flight-control core (Rust), re-exported from the native extension."""

from ._native import *  # noqa: F401,F403
from ._native import __version__  # noqa: F401

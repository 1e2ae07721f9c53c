"""Pure-Python reference of the 1990 ASTRO flight-software math (thesis profile).

The oracle the Rust core (``astro_core``) is proven against; same API shape:
``Controller``, ``step(ctl, gauges, gyros, thc, rhc)`` and its ``Output``.
Arithmetic contract: docs/controller.md.
"""

from .controller import Controller, Output, step

__all__ = ["Controller", "Output", "step"]

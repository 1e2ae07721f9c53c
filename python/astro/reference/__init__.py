"""Pure-Python reference of the 1990 ASTRO flight-software math (thesis profile).

The oracle the Rust core (``astro_core``) is proven against; same API shape:
``Controller``, ``step(ctl, gauges, gyros, thc, rhc)`` and its ``Output``, and the batch
calls ``step_batch``, ``step_bank`` and ``ControllerBank`` (lists where the core gives
numpy arrays).
Arithmetic contract: docs/controller.md.
"""

from .batch import ControllerBank, step_bank, step_batch
from .controller import Controller, Output, step

__all__ = ["Controller", "ControllerBank", "Output", "step", "step_bank", "step_batch"]

"""ASTRO flight software (the vehicle side; thesis Appendix A, WPVASTRO.C and ASTROMSG.C).

``Vehicle(config, link, backend)`` runs the control loop on a PIVECS link; ``astro-vehicle``
(:mod:`astro.vehicle.cli`) is its command line. See docs/vehicle.md.
"""

from .backends import Backend, BoardBackend, NullBackend, PortIOBoard, SensorFrame, SimBackend
from .eventlog import EventLog
from .flight import Vehicle, describe_panel, make_controller
from .loop import FixedRateLoop, LoopStats, ScaledClock, StatsReport

__all__ = ["Backend", "BoardBackend", "NullBackend", "PortIOBoard", "SensorFrame", "SimBackend",
           "EventLog", "Vehicle", "describe_panel", "make_controller", "FixedRateLoop",
           "LoopStats", "ScaledClock", "StatsReport"]

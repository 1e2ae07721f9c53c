"""PIVECS: the ASTRO station ⇄ vehicle message protocol (SPEC §4), shared by both sides.

Public API (see docs/pivecs.md):

* tables: ``VEHICLE_TABLE`` (PVASTRO.MSG), ``STATION_TABLE`` (PVSECS.MSG), ``Side``,
  ``MessageSpec``, ``MessageTable``, ``table_for``
* codec: ``header``, ``split_header``, payload types ``Translation``, ``Rotation``, ``Gains3``,
  ``IntegralGains``, ``DepthGains``, ``Euler``, ``Gauges``, ``Gyros``, flags ``SwitchPanel``,
  ``Status``
* parser: ``Parser``, ``Message``, ``ParserStats``
* dispatcher: ``Endpoint``, ``LinkStats``
* links: ``open_serial``, ``SerialLink``, ``PtyBridge`` (``pty_pair``), ``MemoryLink``,
  ``memory_link_pair``, ``ManualClock``, ``bits_per_byte``, ``LinkError``
"""

from .codec import (
    LEAKS,
    RawBytes,
    DepthGains,
    Euler,
    Gains3,
    Gauges,
    Gyros,
    IntegralGains,
    Rotation,
    Status,
    SwitchPanel,
    Translation,
    header,
    split_header,
)
from .dispatcher import WLEN, Endpoint, LinkStats, Watch
from .links import (
    LinkError,
    ManualClock,
    MemoryLink,
    PtyBridge,
    SerialLink,
    bits_per_byte,
    memory_link_pair,
    open_serial,
    pty_pair,
)
from .parser import Message, Parser, ParserStats
from .tables import STATION_TABLE, TABLES, VEHICLE_TABLE, MessageSpec, MessageTable, Side, table_for

__all__ = [
    "LEAKS", "DepthGains", "Euler", "Gains3", "Gauges", "Gyros", "IntegralGains", "Rotation",
    "Status", "SwitchPanel", "Translation", "header", "split_header",
    "RawBytes", "WLEN", "Endpoint", "LinkStats", "Watch", "LinkError", "ManualClock", "MemoryLink",
    "PtyBridge", "SerialLink", "bits_per_byte", "memory_link_pair", "open_serial", "pty_pair",
    "Message", "Parser", "ParserStats",
    "STATION_TABLE", "TABLES", "VEHICLE_TABLE", "MessageSpec", "MessageTable", "Side", "table_for",
]

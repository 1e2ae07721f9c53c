"""Message handlers of the vehicle (ASTROMSG.C), with the 1990 meanings (SPEC §4).

Every entry of PVASTRO.MSG gets a handler here. They act on a :class:`~astro.vehicle.flight.
Vehicle` (its controller, switch state, data taker, backend) and answer through its PIVECS
``Endpoint``. What the 1990 code did, and what we changed:

* RXSPANEL: the switch byte (see ``Vehicle.apply_panel``: edges of power, TKDATA, depth,
  integral); asks for the panel again at once (``pvRequest(TXSPANEL)``), as RX_SPanel did.
* RXTHC / RXRHC: hand-controller bytes (0x80 centre); while main power is on and the hand
  controllers are not disabled (0x02), ask again at once, as RX_THC / RX_RHC did.
* RXCAMERA: iris = low nibble (RX_Camera), sent to the backend (FireCamera).
* RXEULER: desired roll/pitch, sign-magnitude degrees; clears the integral sums (RX_Euler).
* RXPGAIN / RXRGAIN / RXIGAIN / RXDPGAIN: gains (RX_PGain …), ints 0–255.
* TXSTATS → RXSTATS: leak bits | dumping bit (TX_Stats: ``(PORT3B & LKMASK) | DumpFlg``).
* TXPGAUGE / TXGYROS → RXPGAUGE / RXGYROS: the adjusted gauges and gyros of the last cycle, or
  while dumping the next stored sample (TX_PGauge / TX_Gyros with ``DumpFlg``).
* TXCOUNT → RXCOUNT: samples of the last run (TX_Count).
* COMTEST → COMAOK; COMAOK: noted; SHUTDN: panel all off, hand controllers centred, main power
  off, thrusters zero (ShutDown); STOP: the 1990 vehicle mapped it to BadMsg, so do we (logged).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from astro.pivecs import Status, SwitchPanel

if TYPE_CHECKING:  # pragma: no cover
    from astro.pivecs.parser import Message

    from .flight import Vehicle

__all__ = ["install", "HANDLED"]

HANDLED = ("COMTEST", "COMAOK", "SHUTDN", "STOP", "TXSTATS", "TXPGAUGE", "TXGYROS", "TXCOUNT",
           "RXTHC", "RXRHC", "RXSPANEL", "RXCAMERA", "RXEULER", "RXPGAIN", "RXRGAIN", "RXIGAIN",
           "RXDPGAIN")


def _hc_polling(v: "Vehicle") -> bool:
    # WPVASTRO.C main loop: hand controllers are asked for only when not dumping, not
    # disabled, and main power is on; tested on the panel as received (the 1990 SPanel).
    p = v.panel
    return (not v.data.dumping and not p & SwitchPanel.HC_DISABLED
            and bool(p & SwitchPanel.MAIN_POWER))


def install(v: "Vehicle") -> None:
    """Register every handler and the WLEN watches on ``v.endpoint``."""
    ep = v.endpoint

    def rx_spanel(msg: "Message") -> None:
        v.apply_panel(int(msg.value), v.now())
        if v.config.vehicle.chain_requests:
            ep.request("TXSPANEL")

    def rx_thc(msg: "Message") -> None:
        v.thc = tuple(msg.value)
        if _hc_polling(v) and v.config.vehicle.chain_requests:
            ep.request("TXTHC")

    def rx_rhc(msg: "Message") -> None:
        v.rhc = tuple(msg.value)
        if _hc_polling(v) and v.config.vehicle.chain_requests:
            ep.request("TXRHC")

    def rx_camera(msg: "Message") -> None:
        v.set_iris(int(msg.value))

    def rx_euler(msg: "Message") -> None:
        roll, pitch = msg.value
        v.set_euler(int(roll), int(pitch))

    def rx_pgain(msg: "Message") -> None:
        v.set_gains(p=tuple(msg.value))

    def rx_rgain(msg: "Message") -> None:
        v.set_gains(d=tuple(msg.value))

    def rx_igain(msg: "Message") -> None:
        v.set_gains(i=tuple(msg.value))

    def rx_dpgain(msg: "Message") -> None:
        v.set_gains(depth=tuple(msg.value))

    def tx_stats():
        return Status(v.status_byte())

    def tx_pgauge():
        return v.gauges_for_station()

    def tx_gyros():
        return v.gyros_for_station()

    def tx_count():
        return v.data.count & 0xFFFF

    def comtest(msg: "Message") -> None:
        ep.send("COMAOK")

    def comaok(msg: "Message") -> None:
        v.log("LINK", "COMAOK from the station")

    def shutdn(msg: "Message") -> None:
        v.shutdown(v.now())

    def stop(msg: "Message") -> None:
        v.log("LINK", "STOP received: ignored (the 1990 vehicle handled it as BadMsg)")

    def guard(name, fn):
        # One bad message must not lose the rest of the batch or stop the loop.
        def run(*a):
            try:
                return fn(*a)
            except Exception as e:
                v.handler_errors += 1
                v.log("ERROR", f"{name} handler: {type(e).__name__}: {e}")
                return None
        return run

    for name, fn in (("RXSPANEL", rx_spanel), ("RXTHC", rx_thc), ("RXRHC", rx_rhc),
                     ("RXCAMERA", rx_camera), ("RXEULER", rx_euler), ("RXPGAIN", rx_pgain),
                     ("RXRGAIN", rx_rgain), ("RXIGAIN", rx_igain), ("RXDPGAIN", rx_dpgain),
                     ("COMTEST", comtest), ("COMAOK", comaok), ("SHUTDN", shutdn),
                     ("STOP", stop)):
        ep.on(name, guard(name, fn))
    for name, fn in (("TXSTATS", tx_stats), ("TXPGAUGE", tx_pgauge), ("TXGYROS", tx_gyros),
                     ("TXCOUNT", tx_count)):
        ep.on_request(name, guard(name, fn))

    # WLEN policy (WPVASTRO.C main loop): the panel always, the hand controllers while polled.
    # A lost request is re-sent after half the link timeout, before the watchdog trips.
    vc = v.config.vehicle
    opts = {"wlen": vc.wlen, "timeout": vc.link_timeout / 2}
    ep.watch("TXSPANEL", **opts)
    ep.watch("TXTHC", enabled=lambda: _hc_polling(v), **opts)
    ep.watch("TXRHC", enabled=lambda: _hc_polling(v), **opts)

"""Switch-panel and desired-angle semantics: RX_SPanel, RX_Euler (ASTROMSG.C).

Bit names from PVASTRO.H. In zero-reset mode 0x08/0x04/0x02 are PGADJ1/PGADJ4/PGADJ23.
"""

from .csem import PI

PWR_SWITCH = 0x80
PROP_CTL = 0x40
DER_FDBK = 0x20
GYRO_RESET = 0x10
DEPTH_CTL = 0x08
PGADJ1 = 0x08
INTGRL_CTL = 0x04
PGADJ4 = 0x04
PGADJ23 = 0x02
NOHCCMD = 0x02
TKDATA = 0x01

CENTRE = (0x80, 0x80, 0x80)


def panel_changes(old: int, new: int):
    """RX_SPanel: which side effects a new switch byte triggers.

    Returns (clear_integral, capture_depth). The integral sums are cleared on any change of
    0x04 and the hold depth captured on any change of 0x08, whatever mode the other bits
    select (as the listing; docs/controller.md D8).
    """
    changes = old ^ new
    return bool(changes & INTGRL_CTL), bool(changes & DEPTH_CTL)


def euler_to_rad(roll: int, pitch: int):
    """RX_Euler: integer degrees to the listing's radians (built with PI = 3.14159)."""
    return roll * PI / 180.0, pitch * PI / 180.0


def hand_controllers(panel: int, thc, rhc):
    """Hand controllers off (0x02) ⇒ both treated as centred (SPEC §3)."""
    if panel & NOHCCMD:
        return CENTRE, CENTRE
    return tuple(thc), tuple(rhc)

"""The thesis-profile controller: one WPVASTRO.C main-loop cycle per step().

Composes gauges (RdAtoD), angle_axis + pid (FPropCtl, FDerFdBk, FIntgrlCtl), depth
(FDepthCtl), mixer (JetSelect, FireMotors, EngageMotors) and panel (RX_SPanel, RX_Euler).
The arithmetic contract, step order and the decisions on ambiguous listing passages are in
docs/controller.md; section numbers below refer to it.
"""

import copy
from dataclasses import dataclass

from . import panel as sw
from .angle_axis import angle_axis
from .csem import PI
from .depth import depth_cmd, mean_depth
from .gauges import gauge_zeros, gyro_zeros, rd_atod
from .mixer import fire_motors, jet_select, signed_motors
from .pid import deriv_cmd, integral_step, prop_cmd
from .state import controller_state, output_fields
from .validate import ranged, vector

ZERO_PORTS = (0, 0, 0, 0, 0)


@dataclass(frozen=True)
class Output:
    """One cycle's result (docs/controller.md §7).

    motors: 8 ints −15..15 (LSX USX LPX UPX LY UY SZ PZ, negative = reversed).
    signs: direction byte; flips: signs ^ previous signs; reversal: flips != 0.
    port_words: 5 final EngageMotors words; zero_step_ports: the reversal zero step or None.
    roll, pitch: current angles, degrees (gammac, betac ·180/3.14159).
    theta_e: angle-axis error, degrees; k: axis (3 floats); zeros when P did not run.
    prop, deriv, depth (3 ints), integ (2 ints): the terms mixed this cycle.
    esum: integral sums after the cycle, degree-seconds.
    pgauge: adjusted gauges (counts); gyros: adjusted, flipped gyros (counts).
    """

    motors: tuple
    signs: int
    flips: int
    reversal: bool
    port_words: tuple
    zero_step_ports: object
    roll: float
    pitch: float
    theta_e: float
    k: tuple
    prop: tuple
    deriv: tuple
    integ: tuple
    depth: tuple
    esum: tuple
    pgauge: tuple
    gyros: tuple

    def to_dict(self) -> dict:
        """All fields as a dict (field name → value), as astro_core.Output.to_dict."""
        return {f: getattr(self, f) for f in self.__dataclass_fields__}

    @staticmethod
    def _from_fields(fields) -> "Output":
        """An Output from the dict ``to_dict`` gives, every field checked (ValueError names
        it, e.g. ``fields["motors"][0]``); what unpickling calls, as in astro_core."""
        return Output(**output_fields(fields))

    def __reduce__(self):
        # by its fields, as the core pickles: a pickle made by one holds plain values only
        return (Output._from_fields, (self.to_dict(),))

    # read-only, so a copy is the object itself (docs/controller.md §7), as in the core
    def __copy__(self) -> "Output":
        return self

    def __deepcopy__(self, memo) -> "Output":
        return self


class Controller:
    """Thesis-profile controller state (AstroInit with the Table 5.2.1 gains, defect 10)."""

    def __init__(self):
        self._panel = 0
        self._gains = {"p": (8, 8, 8), "d": (8, 8, 10), "i": (6, 7), "depth": (40, 40, 40)}
        self._gammad = 0.0
        self._betad = 0.0
        self._esum = (0.0, 0.0)
        self._ddepth = 0
        self._pgadj = (0, 0, 0)
        self._gyroadj = (0, 0, 0)
        self._pgauge = None  # no RdAtoD yet
        self._capture_pending = False
        self._old_signs = 0

    def copy(self) -> "Controller":
        """An independent copy of this controller's whole state."""
        return copy.deepcopy(self)

    # --- saving (docs/controller.md §7 "Saving a controller"; the core's state dict) ---
    def __getstate__(self) -> dict:
        """The whole state in plain values, keyed as astro_core's: desired angles in radians
        (built with PI = 3.14159), esum in degree-seconds, ddepth, pgadj, gyroadj and
        last_pgauge in counts (last_pgauge None before the first RdAtoD)."""
        return {
            "profile": self.profile,
            "gains": dict(self._gains),
            "panel": self._panel,
            "desired": (self._gammad, self._betad),
            "esum": self._esum,
            "ddepth": self._ddepth,
            "pgadj": self._pgadj,
            "gyroadj": self._gyroadj,
            "last_pgauge": self._pgauge,
            "capture_pending": self._capture_pending,
            "old_signs": self._old_signs,
        }

    def __setstate__(self, state) -> None:
        """Restore a ``__getstate__`` dict (the core's too). Every entry is checked before
        anything changes; ValueError names a bad one (``state.pgadj[2]``)."""
        self._restore(controller_state(state, "state"))

    def _restore(self, s: dict) -> None:
        """Take a state checked by ``state.controller_state``."""
        # the closed-form angle-axis error reads gammad/betad directly (no R_desired to rebuild)
        self._gains = s["gains"]
        self._panel = s["panel"]
        self._gammad, self._betad = s["desired"]
        self._esum = s["esum"]
        self._ddepth = s["ddepth"]
        self._pgadj = s["pgadj"]
        self._gyroadj = s["gyroadj"]
        self._pgauge = s["last_pgauge"]
        self._capture_pending = s["capture_pending"]
        self._old_signs = s["old_signs"]

    # --- read-only state -------------------------------------------------------------
    @property
    def profile(self) -> str:
        """The profile's name: this reference is the thesis profile only."""
        return "thesis"

    def __repr__(self) -> str:
        return f'Controller(profile="{self.profile}", panel=0x{self.panel:02X})'

    @property
    def panel(self) -> int:
        """The switch byte (SPEC §3)."""
        return self._panel

    @property
    def esum(self) -> tuple:
        """Integral sums (roll, pitch), degree-seconds."""
        return self._esum

    @property
    def hold_depth(self) -> float:
        """Depth held by depth control (ddepth), mean gauge counts; integer-valued."""
        return float(self._ddepth)

    @property
    def pgadj(self) -> tuple:
        """Gauge adjusts (counts): levels 1 to 2, 4 to 3, 2 to 3."""
        return self._pgadj

    @property
    def gyroadj(self) -> tuple:
        """Gyro zero offsets (counts) for roll, pitch, yaw."""
        return self._gyroadj

    @property
    def gains(self) -> dict:
        """Gains as {"p": 3, "d": 3, "i": 2, "depth": 3} tuples of ints 0..255."""
        return dict(self._gains)

    # --- commands (RX_* handlers) ----------------------------------------------------
    def set_gains(self, p=None, d=None, i=None, depth=None) -> None:
        """RX_PGain / RX_RGain / RX_IGain / RX_DpGain; None keeps a term's gains."""
        new = dict(self._gains)
        for name, value, n in (("p", p, 3), ("d", d, 3), ("i", i, 2), ("depth", depth, 3)):
            if value is not None:
                new[name] = vector(name, value, n, 0, 255)
        self._gains = new

    def set_panel(self, panel) -> None:
        """RX_SPanel: new switch byte 0..255; clears esum / captures the hold depth."""
        new = ranged("panel", panel, 0, 255)
        clear, capture = sw.panel_changes(self._panel, new)
        self._panel = new
        if clear:
            self._esum = (0.0, 0.0)
        if capture:
            if self._pgauge is None:
                self._capture_pending = True  # D5: no gauge reading yet
            else:
                self._ddepth = mean_depth(self._pgauge)

    def set_euler(self, roll, pitch) -> None:
        """RX_Euler: desired roll and pitch, integer degrees −255..255; clears esum."""
        r = ranged("roll", roll, -255, 255)
        q = ranged("pitch", pitch, -255, 255)
        self._gammad, self._betad = sw.euler_to_rad(r, q)
        self._esum = (0.0, 0.0)

    # --- one cycle -------------------------------------------------------------------
    def step(self, gauges, gyros, thc=sw.CENTRE, rhc=sw.CENTRE) -> Output:
        """One main-loop cycle on a raw sample (docs/controller.md §3).

        gauges: 4 counts 0..4095; gyros: 3 counts 0..4095 (roll, pitch, yaw);
        thc, rhc: 3 hand-controller bytes 0..255 each (0x80 centre).
        """
        gauges = vector("gauges", gauges, 4, 0, 4095)
        gyros = vector("gyros", gyros, 3, 0, 4095)
        thc = vector("thc", sw.CENTRE if thc is None else thc, 3, 0, 255)  # None: centred
        rhc = vector("rhc", sw.CENTRE if rhc is None else rhc, 3, 0, 255)
        panel = self._panel
        gains = self._gains
        thc, rhc = sw.hand_controllers(panel, thc, rhc)

        rd = rd_atod(gauges, gyros, self._pgadj, self._gyroadj)
        if self._capture_pending:
            self._ddepth = mean_depth(rd.pgauge)
            self._capture_pending = False

        theta_e, k = 0.0, (0.0, 0.0, 0.0)
        prop = deriv = depth = (0, 0, 0)
        integ = (0, 0)
        fired = None
        if not panel & sw.GYRO_RESET:
            if panel & sw.PWR_SWITCH:  # D1, D2
                if panel & sw.PROP_CTL:
                    _, theta_e, k = angle_axis(
                        self._gammad, self._betad, rd.gammac, rd.betac, rd.singc, rd.cosgc
                    )
                    prop = prop_cmd(k, theta_e, gains["p"])
                if panel & sw.DER_FDBK:
                    deriv = deriv_cmd(rd.gyros, gains["d"])
                if panel & sw.DEPTH_CTL:
                    depth = depth_cmd(
                        rd.pgauge, self._ddepth, rd.betac, rd.singc, rd.cosgc, gains["depth"]
                    )
                if panel & sw.INTGRL_CTL:
                    self._esum, integ = integral_step(
                        self._esum, self._gammad, self._betad, rd.gammac, rd.betac, gains["i"]
                    )
                mags, signs = jet_select(thc, rhc, prop, deriv, integ, depth)
                fired = fire_motors(mags, signs, self._old_signs)
                self._old_signs = signs
        else:
            # Reset branch: zero thrusters (defect 8), then re-zero on the same sample (D3).
            fired = fire_motors((0,) * 8, 0, self._old_signs)
            self._old_signs = 0
            rd = rd_atod(gauges, gyros, self._pgadj, (0, 0, 0))
            self._gyroadj = gyro_zeros(rd.gyros)
            self._pgadj = gauge_zeros(panel, gauges, self._pgadj)
        self._pgauge = rd.pgauge

        if fired is None:
            motors, signs, flips, ports, zero_step = (0,) * 8, 0, 0, ZERO_PORTS, None
        else:
            motors = signed_motors(fired.mags, fired.signs)
            signs, flips, ports, zero_step = fired.signs, fired.flips, fired.ports, fired.zero_step
        return Output(
            motors=motors,
            signs=signs,
            flips=flips,
            reversal=flips != 0,
            port_words=ports,
            zero_step_ports=zero_step,
            roll=rd.gammac * 180.0 / PI,
            pitch=rd.betac * 180.0 / PI,
            theta_e=theta_e,
            k=k,
            prop=prop,
            deriv=deriv,
            integ=integ,
            depth=depth,
            esum=self._esum,
            pgauge=rd.pgauge,
            gyros=rd.gyros,
        )


def step(ctl: Controller, gauges, gyros, thc=sw.CENTRE, rhc=sw.CENTRE) -> Output:
    """Module-level form of Controller.step (same arguments and units)."""
    if not isinstance(ctl, Controller):
        raise ValueError(f"ctl must be an astro.reference.Controller, got {type(ctl).__name__}")
    return ctl.step(gauges, gyros, thc=thc, rhc=rhc)

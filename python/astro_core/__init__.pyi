"""Type stubs for astro_core (the Rust core, native module astro_core._native).

Hand-written. Sections are owned by their areas: keep edits inside your own section.
"""

from collections.abc import Sequence
from typing import Any, SupportsFloat, SupportsIndex, TypedDict, final

import numpy as np
import numpy.typing as npt

__version__: str

# What the runtime takes (shared by both sections). An integer is an int, a numpy integer
# (anything with __index__) or a float with a whole value (2048.0, what np.linspace or
# np.zeros give; 2048.5, NaN and bools are refused at runtime, which no type can say);
# a number is anything float() reads (numpy floats and integers included). A vector of
# either is a sequence (list, tuple, bytes, ...) or a 1-D numpy array of numbers.
_Int = int | float | SupportsIndex | np.floating[Any]
_Float = SupportsFloat
_NumberArray = npt.NDArray[np.integer[Any] | np.floating[Any]]
_IntVector = Sequence[_Int] | _NumberArray
_FloatVector = Sequence[_Float] | _NumberArray

# ==========================================================================================
# BEGIN controller section (owner: controller core; docs/controller.md is the contract)
# ==========================================================================================

_IntArray = npt.ArrayLike  # an (N, k) array of integers, or of floats with whole values; NaN, 2048.5, objects refused

@final
class Output:
    """One controller cycle's result (read-only; equality by value; docs/controller.md §7)."""

    @property
    def motors(self) -> tuple[int, int, int, int, int, int, int, int]:
        """Thruster commands −15..15 (steps), order LSX USX LPX UPX LY UY SZ PZ; negative = reversed."""
    @property
    def signs(self) -> int:
        """JetSelect direction byte: bit i set ⇔ motor i reversed."""
    @property
    def flips(self) -> int:
        """MotorFlips = signs ^ previous signs (0 when FireMotors did not run)."""
    @property
    def reversal(self) -> bool:
        """True when a reversal-through-zero step was output first (flips != 0)."""
    @property
    def port_words(self) -> tuple[int, int, int, int, int]:
        """Final EngageMotors bytes: PORT1A UY|LY, PORT1B UPX|LPX, PORT1C USX|LSX, PORT2A PZ|SZ, PORT2C direction bits."""
    @property
    def zero_step_ports(self) -> tuple[int, int, int, int, int] | None:
        """The five port bytes of the reversal zero step, or None when there was none."""
    @property
    def roll(self) -> float:
        """Current roll γc, degrees (·180/3.14159), every cycle."""
    @property
    def pitch(self) -> float:
        """Current pitch βc, degrees (·180/3.14159), every cycle."""
    @property
    def theta_e(self) -> float:
        """Angle-axis error θe, degrees; 0.0 when P did not run."""
    @property
    def k(self) -> tuple[float, float, float]:
        """Rotation axis k (dimensionless; not unit length inside the 1° window); zeros when P did not run."""
    @property
    def prop(self) -> tuple[int, int, int]:
        """Proportional terms roll, pitch, yaw, thruster steps −15..15."""
    @property
    def deriv(self) -> tuple[int, int, int]:
        """Derivative terms roll, pitch, yaw, thruster steps −15..15."""
    @property
    def integ(self) -> tuple[int, int]:
        """Integral terms roll, pitch, thruster steps −15..15."""
    @property
    def depth(self) -> tuple[int, int, int]:
        """Depth terms x, y, z, thruster steps −15..15."""
    @property
    def esum(self) -> tuple[float, float]:
        """Integral sums roll, pitch after the cycle, degree-seconds (±200)."""
    @property
    def pgauge(self) -> tuple[int, int, int, int]:
        """Adjusted pressure gauges, counts."""
    @property
    def gyros(self) -> tuple[int, int, int]:
        """Adjusted, flipped gyros roll, pitch, yaw, counts 0..4095 (2048 = zero rate)."""
    def to_dict(self) -> dict[str, object]:
        """All fields by name."""
    def __eq__(self, other: object, /) -> bool: ...
    def __hash__(self) -> int: ...
    def __copy__(self) -> Output:
        """The object itself (outputs are read-only)."""
    def __deepcopy__(self, memo: object) -> Output: ...
    def __reduce__(self) -> tuple[object, tuple[dict[str, object]]]:
        """Pickling (by its fields, see ``_from_fields``)."""
    @staticmethod
    def _from_fields(fields: dict[str, object]) -> Output:
        """An Output from the dict ``to_dict`` gives (every field checked; ValueError names it)."""

@final
class Controller:
    """Thesis-profile controller (SPEC §3) with the Table 5.2.1 gains P 8/8/8 D 8/8/10 I 6/7 depth 40/40/40.

    While a call holds its state (a ``step_batch`` in another thread), other calls on it raise ValueError.
    """

    def __new__(cls) -> Controller: ...
    def set_gains(
        self,
        p: _IntVector | None = None,
        d: _IntVector | None = None,
        i: _IntVector | None = None,
        depth: _IntVector | None = None,
    ) -> None:
        """Replace the gains of the terms given (p, d, depth: 3 ints; i: 2 ints; each 0..255, dimensionless).

        None keeps a term's gains. All are validated before any is applied (ValueError naming e.g. ``p[0]``).
        """
    def set_panel(self, panel: _Int) -> None:
        """RX_SPanel: the switch byte 0..255 (0x80 power, 0x40 P, 0x20 D, 0x10 zero reset, 0x08 depth,
        0x04 integral, 0x02 hand controllers off, 0x01 take data). Toggling 0x04 clears the integral
        sums; toggling 0x08 captures the mean adjusted gauge count as the hold depth."""
    def set_euler(self, roll: _Int, pitch: _Int) -> None:
        """RX_Euler: desired roll and pitch, integer degrees −255..255; clears the integral sums."""
    def step(
        self,
        gauges: _IntVector,
        gyros: _IntVector,
        thc: _IntVector | None = None,
        rhc: _IntVector | None = None,
    ) -> Output:
        """One control cycle. gauges: 4 raw counts 0..4095; gyros: 3 raw counts 0..4095 (roll, pitch, yaw);
        thc, rhc: 3 hand-controller bytes 0..255 (0x80 centre; None = centred)."""
    def copy(self) -> Controller:
        """An independent copy of the whole state."""
    def __copy__(self) -> Controller: ...
    def __deepcopy__(self, memo: object) -> Controller: ...
    def __getstate__(self) -> dict[str, object]:
        """The whole state as plain values (profile, gains, panel, desired angles in radians,
        esum in degree-seconds, ddepth, pgadj/gyroadj and last_pgauge in counts,
        capture_pending, old_signs); what pickling saves."""
    def __setstate__(self, state: dict[str, object]) -> None:
        """Restore a ``__getstate__`` dict (every entry checked first; ValueError names it)."""
    @property
    def panel(self) -> int:
        """The switch byte."""
    @property
    def esum(self) -> tuple[float, float]:
        """Integral sums roll, pitch, degree-seconds."""
    @property
    def hold_depth(self) -> float:
        """Depth held by depth control (ddepth), mean gauge counts (integer-valued)."""
    @property
    def pgadj(self) -> tuple[int, int, int]:
        """Gauge adjusts, counts: PGADJ1 (1 to 2), PGADJ4 (4 to 3), PGADJ23 (2 to 3)."""
    @property
    def gyroadj(self) -> tuple[int, int, int]:
        """Gyro zero offsets roll, pitch, yaw, counts."""
    @property
    def gains(self) -> dict[str, tuple[int, ...]]:
        """A fresh dict {"p": (3), "d": (3), "i": (2), "depth": (3)} of ints 0..255."""
    @property
    def profile(self) -> str:
        """Profile name ("thesis")."""

def step(
    ctl: Controller,
    gauges: _IntVector,
    gyros: _IntVector,
    thc: _IntVector | None = None,
    rhc: _IntVector | None = None,
) -> Output:
    """Module-level form of ``Controller.step`` (counts 0..4095, bytes 0..255)."""

def step_batch(
    ctl: Controller,
    gauges: _IntArray,
    gyros: _IntArray,
    thc: _IntArray | None = None,
    rhc: _IntArray | None = None,
    fields: Sequence[str] | npt.NDArray[np.str_] | None = None,
) -> dict[str, np.ndarray]:
    """Step one controller through N cycles (GIL released).

    gauges (N, 4) and gyros (N, 3): raw counts 0..4095; thc, rhc (N, 3): bytes 0..255 or None
    (centred). Returns arrays named as the Output fields, one row per cycle: motors (N, 8) int8,
    signs/flips (N,) uint8, reversal (N,) bool, port_words/zero_step_ports (N, 5) uint8 (zero rows
    where reversal is False), roll/pitch/theta_e (N,) float64 degrees, k (N, 3) float64,
    prop/deriv/depth (N, 3) and integ (N, 2) int8 steps, esum (N, 2) float64 degree-seconds,
    pgauge (N, 4) and gyros (N, 3) int32 counts. ``fields`` (Output field names) keeps only those
    arrays (less memory, faster). Identical to N calls of ``step``. MemoryError (the controller
    unchanged) when the output arrays cannot be allocated.
    """

@final
class ControllerBank:
    """M independent controllers stepped one cycle each by ``step_bank``."""

    def __new__(cls, n: _Int | None = None, controllers: ControllerBank | Sequence[Controller] | None = None) -> ControllerBank:
        """``n`` (0..1 000 000) new thesis-profile controllers, or copies of ``controllers`` (a bank or
        a sequence of Controllers, not a set; one of the two)."""
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[object, tuple[int], list[dict[str, object]]]:
        """Pickling: every controller's ``Controller.__getstate__``."""
    def __setstate__(self, states: list[dict[str, object]]) -> None:
        """Replace every controller by these states."""
    def set_gains(
        self,
        p: _IntVector | None = None,
        d: _IntVector | None = None,
        i: _IntVector | None = None,
        depth: _IntVector | None = None,
        index: _Int | None = None,
    ) -> None:
        """As ``Controller.set_gains``, for every controller or only ``index``."""
    def set_panel(self, panel: _Int, index: _Int | None = None) -> None:
        """As ``Controller.set_panel``, for every controller or only ``index``."""
    def set_euler(self, roll: _Int, pitch: _Int, index: _Int | None = None) -> None:
        """As ``Controller.set_euler`` (integer degrees), for every controller or only ``index``."""
    def controller(self, index: _Int) -> Controller:
        """A copy of controller ``index`` (0..len − 1)."""
    def step(
        self,
        gauges: _IntArray,
        gyros: _IntArray,
        thc: _IntArray | None = None,
        rhc: _IntArray | None = None,
        fields: Sequence[str] | npt.NDArray[np.str_] | None = None,
    ) -> dict[str, np.ndarray]:
        """Same as ``step_bank(self, ...)``."""

def step_bank(
    ctls: ControllerBank | Sequence[Controller],
    gauges: _IntArray,
    gyros: _IntArray,
    thc: _IntArray | None = None,
    rhc: _IntArray | None = None,
    fields: Sequence[str] | npt.NDArray[np.str_] | None = None,
) -> dict[str, np.ndarray]:
    """Step M independent controllers one cycle each (GIL released): row j of gauges (M, 4),
    gyros (M, 3) raw counts 0..4095 and thc/rhc (M, 3) bytes 0..255 (or None) feeds controller j.
    A sequence of Controllers is updated in place. Returns the same arrays as ``step_batch``."""

# ==========================================================================================
# END controller section
# ==========================================================================================

# ==========================================================================================
# BEGIN plant section (owner: plant simulator) — append Plant stubs below this line
# ==========================================================================================

# --- plant --- (docs/plant.md is the contract; units in every docstring)

@final
class PlantReading:
    """Raw sensor counts sampled at the end of a step, as RdAtoD reads the A/D."""

    @property
    def gauges(self) -> tuple[int, int, int, int]:
        """Gauges 1–4, 12-bit counts (0..4095), growing with depth."""
    @property
    def gyros(self) -> tuple[int, int, int]:
        """Roll, pitch, yaw gyros, 12-bit counts; 2048 ≈ 0 °/s, ≈22.9 counts per °/s;
        raw roll and yaw counts fall with positive body rate (RdAtoD flips them)."""

@final
class PlantTruth:
    """The simulated vehicle's true state."""

    @property
    def t(self) -> float:
        """Plant clock, s."""
    @property
    def roll(self) -> float:
        """ZYX roll γ, degrees (positive lowers the starboard side)."""
    @property
    def pitch(self) -> float:
        """ZYX pitch β, degrees (positive lowers the nose)."""
    @property
    def yaw(self) -> float:
        """ZYX yaw α, degrees (not measured by any sensor)."""
    @property
    def depth(self) -> float:
        """Depth of the gauge centre (body origin), ft, positive down."""
    @property
    def position(self) -> tuple[float, float, float]:
        """Body origin in the pool frame, m (z up, surface at 0)."""
    @property
    def velocity(self) -> tuple[float, float, float]:
        """Body-frame velocity (u, v, w), m/s."""
    @property
    def omega(self) -> tuple[float, float, float]:
        """Body rates (p, q, r), deg/s."""
    @property
    def pool_velocity(self) -> tuple[float, float, float]:
        """Pool-frame velocity, m/s."""

@final
class Plant:
    """The simulated ASTRO (6-DOF body, thrusters, pool, divers, sensors).

    Bad input raises ValueError naming the argument. If the state stops being finite (an
    input far beyond what the model integrates: a huge velocity or force), ``step`` /
    ``advance`` / ``sample`` raise ValueError naming what diverged and the time span, and
    keep doing so until ``set_pose`` places the vehicle again: no NaN reaches a reading."""

    def __new__(cls, seed: SupportsIndex | None = None, params: dict[str, float] | None = None) -> Plant:
        """A plant at rest, level, at the trim depth (``trim_depth_ft``, ft) in the middle
        of the pool (x = y = 0 m), plant clock t = 0 s.

        ``seed``: int in 0..2**64-1 fixing both random streams (sensor noise; random pushes
        and gusts); ``None`` is the same as 0, not a random seed. ``params``: overrides by
        name, each in the unit of ``plant_param_table()`` (e.g. ``pool_depth_ft`` in ft,
        ``thrust_fwd_n`` in N); an unknown name, a value outside its plausible range, or a
        trim depth the pool does not hold raises ValueError naming it (a trim depth out of
        the pool names ``params["trim_depth_ft"]``, or ``params["pool_depth_ft"]`` when only
        the pool was changed, with the limit of each rounded inward)."""
    def step(self, motors: _IntVector, dt: _Float) -> PlantReading:
        """Fly ``dt`` s (0 < dt ≤ 3600; RK4 at physics_dt_s, 1 kHz default) with 8 thruster
        levels −15..15 (LSX USX LPX UPX LY UY SZ PZ), then sample the sensors. ValueError
        if the state diverges (see the class docstring)."""
    def advance(self, motors: _IntVector, dt: _Float) -> None:
        """Fly ``dt`` s without sampling (ValueError on divergence, as ``step``)."""
    def sample(self) -> PlantReading:
        """Sample the sensors now (ValueError while the state is diverged)."""
    def truth(self) -> PlantTruth:
        """The true state now (what no sensor sees): ``.t`` s; ``.roll .pitch .yaw`` ZYX
        degrees (SPEC §2); ``.depth`` ft of the gauge centre, positive down;
        ``.position`` m (pool frame, z up, surface 0); ``.velocity`` m/s (body);
        ``.pool_velocity`` m/s (pool); ``.omega`` deg/s (body rates)."""
    @property
    def time(self) -> float:
        """Plant clock, s."""
    @property
    def holding(self) -> bool:
        """True while divers hold the vehicle."""
    def set_pose(self, roll: _Float = 0.0, pitch: _Float = 0.0, yaw: _Float = 0.0,
                 depth: _Float | None = None, x: _Float = 0.0, y: _Float = 0.0) -> None:
        """Place at rest: roll/pitch/yaw degrees, depth ft (None = trim depth), x/y m (pool
        frame); clears a divergence. The position must be inside the pool: |x|, |y| at most
        the walls (pool_length_m / 2, pool_width_m / 2) and depth at most the bottom
        (pool_depth_ft), each less the hull's least half-width (16 in: nearer, the hull is
        in the wall at any attitude), else ValueError naming the coordinate and its range.
        And at the given attitude no hull corner may be more than 1 mm into the bottom or
        a wall (tilted, the hull reaches further: at 45° pitch depth is at most 10.073 ft in
        the 12 ft pool), else ValueError naming the coordinate, the attitude and the limit
        there. Printed limits are rounded inward, so each is accepted. Above the surface
        (depth < 0) is allowed: the vehicle is then in air."""
    def set_velocity(self, velocity: _FloatVector | None = None,
                     omega: _FloatVector | None = None) -> None:
        """Set body velocity (m/s) and body rates (deg/s). The water inside turns with the hull
        (no sloshing relative to the frame), so the state set is exactly this rigid motion:
        ``set_velocity([0, 0, 0], [0, 0, 0])`` brings vehicle and water to rest. Speed at most
        30 m/s and each rate within ±1080 deg/s, else ValueError."""
    def push(self, t_start: _Float, duration: _Float, force: _FloatVector | None = None,
             torque: _FloatVector | None = None, frame: str = "body") -> None:
        """Diver push: force N ('body' or 'pool' frame) and torque N m (body) from t_start s."""
    def random_push(self, t_start: _Float, duration: _Float, force: _Float = 0.0,
                    torque: _Float = 0.0) -> None:
        """Push of force N and torque N m (sizes, >= 0) in seeded random directions."""
    def hold(self, t_start: _Float, duration: _Float, roll: _Float = 0.0, pitch: _Float = 0.0,
             yaw: _Float | None = None, position: _FloatVector | None = None) -> None:
        """Divers hold the vehicle at (roll, pitch[, yaw]) degrees and at ``position`` (m,
        pool frame, z up; None = where it is when the hold starts), as for zeroing (§4.0).
        The position must be in the box set_pose uses (|x|, |y| and −z each at most the
        walls and the bottom less 16 in), else ValueError printing the position and the
        coordinate's range in m, rounded inward."""
    def jet(self, position: _FloatVector, direction: _FloatVector, strength: _Float,
            radius: _Float = 2.0, t_start: _Float = 0.0, t_end: _Float = ...,
            gust: _Float = 0.0) -> None:
        """Side water jet at ``position`` (pool m) flowing along ``direction``: ``strength`` N
        at the nozzle, fading as exp(−d²/radius²) downstream; behind the nozzle (upstream)
        it fades smoothly to zero within radius / 4, so it never pulls toward the nozzle;
        ``gust`` = relative unsteadiness."""
    def leak(self, t: _Float, box: str) -> None:
        """Box 'control' | 'camera' | 'battery' starts leaking at t s."""
    def leak_bits(self) -> int:
        """RXSTATS leak bits now: 0x04 control, 0x02 camera, 0x08 battery."""
    def kinetic_energy(self) -> float:
        """Kinetic energy of body, carried/sloshing water and added mass, J."""
    def params(self) -> dict[str, float]:
        """The parameter set in use, name → value, each in the unit ``plant_param_table()``
        lists for it: mostly SI (kg, m, s, N, rad); a name's suffix gives the others
        (``_in`` inches, ``_ft`` feet, ``_l`` litres, ``_dps`` deg/s); most ``gauge_*`` /
        ``gyro_*`` values are raw counts."""

# Typing only: no such class exists at runtime (do not import it). plant_param_table()
# returns plain dicts with exactly these keys.
class _PlantParamInfo(TypedDict):
    name: str
    unit: str  # e.g. "kg", "N s/m", "ft", "counts"
    default: float
    min: float
    max: float
    source: str  # thesis § / scaled / fit …
    doc: str

def plant_param_table() -> list[_PlantParamInfo]:
    """Every plant parameter, one plain dict each: name, unit, default, min, max (the
    plausible range an override must respect), source, doc."""

def run_closed_loop(scenario: dict[str, Any], seed: SupportsIndex | None = None) -> dict[str, np.ndarray]:
    """Fly a scenario closed-loop (plant + Rust thesis controller), GIL released. ``seed``:
    int in 0..2**64-1 fixing every random stream; ``None`` is the same as 0, not random.

    Bad values raise ValueError naming their path (``scenario.pushes[0].frame``); a plant
    state that diverges raises ValueError naming what and the scenario time.

    Scenario keys (all optional): duration s (60; at least control_period, as the run is
    floor(duration / control_period) whole cycles, else ValueError), control_period s (0.40),
    actuation_delay s (0.75·period), tsample s (profile's 0.395), params dict, panel
    (byte or [[t, byte], …]; default 0xEC), euler ([roll, pitch] or [[t, roll, pitch], …]),
    gains (dict p/d/i/depth or [[t, dict], …]; partial dicts keep the rest), thc / rhc
    ([x, y, z] bytes or [[t, x, y, z], …]); only these flat forms (a row [t, [roll, pitch]]
    is refused: "scenario.euler[0] must be [t, roll, pitch], got …"), a bad entry named by
    its own index (scenario.euler[1][1]); pushes [{t, duration, force, torque, frame} |
    {t, duration, random: True, force: N, torque: N m}], holds [{t, duration, roll, pitch,
    yaw?, position?}], jets [{position, direction, strength N (required, as in Plant.jet),
    radius (2 m), t_start (0), t_end (inf), gust (0)}], leaks [{t, box}], initial {roll,
    pitch, yaw deg, depth ft (omitted or None: params' trim_depth_ft), x, y m; a pose
    Plant.set_pose accepts (None refused but for depth), and with zero_first level too, the
    printed ranges being what both poses allow; a default depth out of the pool names
    scenario.params["trim_depth_ft"] or ["pool_depth_ft"]}, zero_first (True: the §4.0
    zeroing with divers' holds before t = 0).

    Returns arrays with one row per control cycle: t, roll, pitch, yaw (deg), depth (ft),
    position (N, 3) m, omega (N, 3) deg/s, gauges (N, 4), gyros (N, 3), motors (N, 8),
    est_roll, est_pitch, theta_e (deg), prop/deriv/depth_cmd (N, 3), integ (N, 2),
    esum (N, 2) deg·s, panel, leaks, hold_depth (counts), pgauge (N, 4) zero-adjusted gauges."""


# ==========================================================================================
# END plant section
# ==========================================================================================

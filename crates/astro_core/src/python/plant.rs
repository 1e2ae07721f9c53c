//! Python bindings of the plant simulator (docs/plant.md; stubs in the "# --- plant ---"
//! section of python/astro_core/__init__.pyi): `Plant`, `PlantReading`, `PlantTruth`,
//! `plant_param_table()`, `run_closed_loop()`.
//!
//! Every argument is checked before anything changes; bad input raises `ValueError` naming
//! it, and nothing panics across the boundary.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyException, PyMemoryError, PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyTuple};

use crate::controller::Gains;
use crate::plant::divers::{Hold, Push};
use crate::plant::pool::Jet;
use crate::plant::runner::{self, Scenario, Trajectory};
use crate::plant::rigid_body::{quat_zyx, rot_of};
use crate::plant::{check_motors, LeakBox, Num, Params, Plant, PlantError, Reading, Truth, PARAM_TABLE};
use nalgebra::Vector3;

use super::args::{is_masked, seq_of, shortened, unordered, Values};

fn err(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

fn perr(e: PlantError) -> PyErr {
    err(e.to_string())
}

/// [`perr`] for a `Plant` method: a divergence says how to go on.
fn plant_err(e: PlantError) -> PyErr {
    match e {
        PlantError::Diverged(_) | PlantError::StillDiverged(_) => {
            err(format!("{e}; the plant stays diverged until set_pose() places it again"))
        }
        e => perr(e),
    }
}

/// What a failed conversion of the caller's value raised: TypeError or ValueError (not that
/// kind of value), OverflowError (too large for it). Anything else — KeyboardInterrupt,
/// MemoryError, an exception of the caller's own `__float__`, `__index__` or `__iter__` —
/// is not about the value and must reach the caller unchanged.
enum Failure {
    Kind,
    Overflow,
}

fn failure(py: Python<'_>, e: &PyErr) -> Option<Failure> {
    if e.is_instance_of::<PyOverflowError>(py) {
        Some(Failure::Overflow)
    } else if e.is_instance_of::<PyTypeError>(py) || e.is_instance_of::<PyValueError>(py) {
        Some(Failure::Kind)
    } else {
        None
    }
}

/// The ValueError for a failed conversion of `obj` (with the original as its `__cause__`),
/// or the failure itself when it is not about the value (see [`Failure`]). `msg` gets the
/// kind of failure and `obj`'s repr.
fn bad_value(obj: &Bound<'_, PyAny>, e: PyErr, msg: impl FnOnce(Failure, &str) -> String) -> PyErr {
    let py = obj.py();
    let Some(f) = failure(py, &e) else { return e };
    let r = match repr(obj) {
        Ok(r) => r,
        Err(e) => return e,
    };
    let out = err(msg(f, &r));
    out.set_cause(py, Some(e));
    out
}

/// A ValueError whose message takes `obj`'s repr (or whatever `repr()` raised that must
/// propagate).
fn bad(obj: &Bound<'_, PyAny>, msg: impl FnOnce(&str) -> String) -> PyErr {
    match repr(obj) {
        Ok(r) => err(msg(&r)),
        Err(e) => e,
    }
}

/// `repr(obj)` for an error message, cut to 80 characters. A broken `__repr__` (an ordinary
/// Exception) gives a placeholder; KeyboardInterrupt, SystemExit, MemoryError and the like
/// propagate.
fn repr(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    match obj.repr() {
        Ok(r) => Ok(shortened(r.to_string())),
        Err(e) if e.is_instance_of::<PyException>(obj.py()) && !e.is_instance_of::<PyMemoryError>(obj.py()) => {
            Ok("<unrepresentable>".into())
        }
        Err(e) => Err(e),
    }
}

/// A float from a number, any value (see [`num`]).
fn float(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() {
        // an int to Python, but True as a force or an angle is a slip (the controller refuses it too)
        return Err(bad(obj, |r| format!("{name} must be a number, got {r}")));
    }
    if is_masked(obj) {
        // numpy.ma.masked would convert to NaN with a warning: refused by name, as in a vector
        return Err(err(format!("{name} = masked is not a number")));
    }
    obj.extract().map_err(|e| {
        bad_value(obj, e, |f, r| match f {
            Failure::Overflow => format!("{name} = {r} is too large (not a finite number)"),
            Failure::Kind => format!("{name} must be a number, got {r}"),
        })
    })
}

/// A finite number.
fn num(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let v = float(obj, name)?;
    if !v.is_finite() {
        return Err(err(format!("{name} = {v} must be finite", v = Num(v))));
    }
    Ok(v)
}

/// A Python argument as given, or `Omitted` when the caller left it out: a default that an
/// explicit `None` does not get (`set_pose(roll=None)` is an error, not roll 0).
enum Arg<'py> {
    Omitted,
    Given(Bound<'py, PyAny>),
}

impl<'a, 'py> FromPyObject<'a, 'py> for Arg<'py> {
    type Error = PyErr;
    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        Ok(Arg::Given(obj.to_owned()))
    }
}

/// A number argument with a default.
fn num_or(a: &Arg<'_>, name: &str, default: f64) -> PyResult<f64> {
    match a {
        Arg::Omitted => Ok(default),
        Arg::Given(o) => num(o, name),
    }
}

/// A number that may be None (absent) or omitted.
fn opt_num(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    obj.filter(|o| !o.is_none()).map(|o| num(o, name)).transpose()
}

/// An integer in lo..=hi, read as the controller reads one (controller.md §8): an int, a
/// numpy integer or a whole-valued float (`45.0` from `np.linspace`), never a bool or 45.5.
///
/// A numpy float scalar (or another float subclass) is read as the float it holds, so that a
/// message prints the number (`= 45.5 is not an integer`), not its repr (`np.float64(45.5)`).
fn int(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<i64> {
    let name = || name.to_string();
    if (obj.is_instance_of::<PyFloat>() && !obj.is_exact_instance_of::<PyFloat>()) || is_numpy_floating(obj) {
        if let Ok(f) = obj.extract::<f64>() {
            return super::controller::int_in(PyFloat::new(obj.py(), f).as_any(), &name, lo, hi);
        }
    }
    super::controller::int_in(obj, &name, lo, hi)
}

/// An instance of `numpy.floating` (float16 … longdouble; numpy's type looked up once).
fn is_numpy_floating(obj: &Bound<'_, PyAny>) -> bool {
    static FLOATING: pyo3::sync::PyOnceLock<Py<pyo3::types::PyType>> = pyo3::sync::PyOnceLock::new();
    match FLOATING.import(obj.py(), "numpy", "floating") {
        Ok(t) => obj.is_instance(t).unwrap_or(false),
        Err(_) => false, // no numpy: nothing is a numpy float
    }
}

fn items<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    items_or(obj, &|r| format!("{name} must be a sequence, got {r}"))
}

/// [`items`] with the message for a value that is no sequence (`msg` gets its repr).
fn items_or<'py>(obj: &Bound<'py, PyAny>, msg: &dyn Fn(&str) -> String) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let not_seq = |e: PyErr| bad_value(obj, e, |_, r| msg(r));
    if unordered(obj) {
        return Err(bad(obj, |r| msg(r)));
    }
    let it = obj.try_iter().map_err(not_seq)?;
    it.collect::<PyResult<_>>().map_err(not_seq)
}

/// N finite numbers, read by the controller's sequence reader ([`seq_of`]: sets, dicts,
/// strings and bytes refused).
fn nums<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    seq_of(obj, name, Values::Numbers, |x, n| num(x, &n()))
}

/// N integers in lo..=hi, read as [`nums`] reads numbers (bytes taken, as by the controller).
fn ints<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<[i64; N]> {
    seq_of(obj, name, Values::Integers, |x, n| int(x, &n(), lo, hi))
}

/// A str argument (its conversion failure named, see [`bad_value`]).
fn string(obj: &Bound<'_, PyAny>, msg: impl FnOnce(&str) -> String) -> PyResult<String> {
    obj.extract::<String>().map_err(|e| bad_value(obj, e, |_, r| msg(r)))
}

fn boolean(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    obj.extract::<bool>().map_err(|e| bad_value(obj, e, |_, r| format!("{name} must be a bool, got {r}")))
}

/// A parameter-override dict; `name` is how the caller calls it (`params`, `scenario.params`).
fn params_from(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Params> {
    let mut p = Params::default();
    if let Some(o) = obj {
        if o.is_none() {
            return Ok(p);
        }
        let d = o.cast::<PyDict>().map_err(|_| bad(o, |r| format!("{name} must be a dict, got {r}")))?;
        // Over a snapshot of the items: a value's __float__ may change the dict, which would
        // make a live dict iterator panic.
        for item in d.items().iter() {
            let (k, v) = item.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()?;
            let key = string(&k, |r| format!("{name} key {r} is not a string"))?;
            let val = num(&v, &format!("{name}[{key:?}]"))?;
            p.set(&key, val).map_err(|e| err(format!("{name}[{key:?}]: {e}")))?;
        }
    }
    Ok(p)
}

/// Is `obj` a dict with `key` (a parameter the caller set)?
fn has_key(obj: Option<&Bound<'_, PyAny>>, key: &str) -> bool {
    obj.and_then(|o| o.cast::<PyDict>().ok()).is_some_and(|d| d.contains(key).unwrap_or(false))
}

/// A plant starts at its trim depth when no depth is given (`Plant()`, a scenario without
/// `initial.depth`), at attitude `att` (roll, pitch, yaw °): is that depth one
/// [`Plant::check_pose`] allows there? The error names the parameter the caller set, as
/// `{name}["trim_depth_ft"]` or, when only the pool was changed, `{name}["pool_depth_ft"]`,
/// and says how far either may go (limits rounded inward: each printed value is allowed).
fn check_trim_start(p: &Plant, name: &str, trim_given: bool, att: [f64; 3]) -> PyResult<()> {
    let (trim, pool) = (p.params().trim_depth_ft, p.params().pool_depth_ft);
    let [roll, pitch, yaw] = att;
    if !att.iter().all(|v| v.is_finite()) {
        return Ok(()); // the runner names the angle
    }
    let r = rot_of(&quat_zyx(roll.to_radians(), pitch.to_radians(), yaw.to_radians()));
    let max = p.max_depth_ft(&r);
    if trim <= max {
        return Ok(());
    }
    // The limit is the pool's depth less a fixed reach: the pool needs as much more as the
    // trim depth is over it.
    let (up, down) = ((max * 1000.0).floor() / 1000.0, ((pool + trim - max) * 1000.0).ceil() / 1000.0);
    let at = if att == [0.0; 3] { String::new() } else { format!(" at roll {roll}°, pitch {pitch}°, yaw {yaw}°", roll = Num(roll), pitch = Num(pitch), yaw = Num(yaw)) };
    let what = "the hull's lowest corner just above the bottom";
    let (trim, pool) = (Num(trim), Num(pool));
    Err(err(if trim_given || has_default(p, "pool_depth_ft") {
        format!(
            "{name}[\"trim_depth_ft\"] = {trim} ft is outside a pool_depth_ft = {pool} ft pool: the plant \
             starts at the trim depth{at}, which must be at most {up:.3} ft there ({what}); lower \
             trim_depth_ft, or deepen pool_depth_ft to at least {down:.3} ft"
        )
    } else {
        format!(
            "{name}[\"pool_depth_ft\"] = {pool} ft is too shallow: the plant starts at the trim depth{at}, \
             trim_depth_ft = {trim} ft (its default), so pool_depth_ft must be at least {down:.3} ft \
             ({what}); or set trim_depth_ft to at most {up:.3} ft as well"
        )
    }))
}

/// Is parameter `key` of `p` at its default?
fn has_default(p: &Plant, key: &str) -> bool {
    p.params().get(key) == Params::default().get(key)
}

fn leak_box(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<LeakBox> {
    let s = string(obj, |r| format!("{name} = {r} is not 'control', 'camera' or 'battery'"))?;
    LeakBox::parse(&s).ok_or_else(|| err(format!("{name} = {s:?} is not 'control', 'camera' or 'battery'")))
}

/// 'body' (false) or 'pool' (true); omitted = 'body'.
fn frame_of(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<bool> {
    let Some(o) = obj else { return Ok(false) };
    let s = string(o, |r| format!("{name} = {r} is not 'body' or 'pool'"))?;
    match s.as_str() {
        "body" => Ok(false),
        "pool" => Ok(true),
        _ => Err(err(format!("{name} = {s:?} is not 'body' or 'pool'"))),
    }
}

/// Raw sensor counts at the end of a step.
#[pyclass(frozen, module = "astro_core", name = "PlantReading")]
pub struct PyReading {
    r: Reading,
}

#[pymethods]
impl PyReading {
    /// Gauges 1–4, raw 12-bit counts (grow with depth).
    #[getter]
    fn gauges(&self) -> (u16, u16, u16, u16) {
        let g = self.r.gauges;
        (g[0], g[1], g[2], g[3])
    }
    /// Roll, pitch, yaw gyros, raw 12-bit counts (2048 ≈ 0; roll and yaw fall with positive rate).
    #[getter]
    fn gyros(&self) -> (u16, u16, u16) {
        let g = self.r.gyros;
        (g[0], g[1], g[2])
    }
    fn __repr__(&self) -> String {
        format!("PlantReading(gauges={:?}, gyros={:?})", self.r.gauges, self.r.gyros)
    }
}

/// The true state (degrees, feet, metres, seconds).
#[pyclass(frozen, module = "astro_core", name = "PlantTruth")]
pub struct PyTruth {
    t: Truth,
}

#[pymethods]
impl PyTruth {
    /// Plant clock, s.
    #[getter]
    fn t(&self) -> f64 { self.t.t }
    /// ZYX roll, degrees (positive lowers starboard).
    #[getter]
    fn roll(&self) -> f64 { self.t.roll }
    /// ZYX pitch, degrees (positive lowers the nose).
    #[getter]
    fn pitch(&self) -> f64 { self.t.pitch }
    /// ZYX yaw, degrees.
    #[getter]
    fn yaw(&self) -> f64 { self.t.yaw }
    /// Depth of the gauge centre, ft, positive down.
    #[getter]
    fn depth(&self) -> f64 { self.t.depth }
    /// Pool-frame position, m (z up, surface 0).
    #[getter]
    fn position(&self) -> (f64, f64, f64) { let p = self.t.position_m; (p[0], p[1], p[2]) }
    /// Body-frame velocity (u, v, w), m/s.
    #[getter]
    fn velocity(&self) -> (f64, f64, f64) { let p = self.t.velocity_mps; (p[0], p[1], p[2]) }
    /// Body rates (p, q, r), deg/s.
    #[getter]
    fn omega(&self) -> (f64, f64, f64) { let p = self.t.omega_dps; (p[0], p[1], p[2]) }
    /// Pool-frame velocity, m/s.
    #[getter]
    fn pool_velocity(&self) -> (f64, f64, f64) { let p = self.t.pool_velocity_mps; (p[0], p[1], p[2]) }
    fn __repr__(&self) -> String {
        format!(
            "PlantTruth(t={:.3}, roll={:.3}, pitch={:.3}, yaw={:.3}, depth={:.3})",
            self.t.t, self.t.roll, self.t.pitch, self.t.yaw, self.t.depth
        )
    }
}

/// The simulated ASTRO: `Plant(seed=None, params=None)`. `seed` (an int in 0..2**64-1; None
/// = 0, not a random seed) fixes both random streams, so a run is a function of its seed
/// and its calls; `params` overrides named parameters (`plant_param_table()`: units and
/// ranges). It starts at rest, level, at the trim depth (`trim_depth_ft`, ft) in the middle
/// of the pool.
#[pyclass(module = "astro_core", name = "Plant")]
pub struct PyPlant {
    p: Plant,
}

/// A seed: a non-negative int below 2**64 (None = 0).
fn seed_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(0) };
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyBool>() {
        return Err(bad(obj, |r| format!("seed = {r} is not an integer")));
    }
    obj.extract::<u64>().map_err(|e| bad_value(obj, e, |_, r| format!("seed = {r} must be an integer in 0..2**64-1")))
}

fn motors_of(obj: &Bound<'_, PyAny>) -> PyResult<[i8; 8]> {
    let m = ints::<8>(obj, "motors", -15, 15)?;
    check_motors(&m).map_err(perr)
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (seed=None, params=None))]
    fn new(seed: Option<&Bound<'_, PyAny>>, params: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let seed = seed_of(seed)?;
        let p = Plant::try_new(params_from(params, "params")?, seed).map_err(|e| err(format!("params: {e}")))?;
        // It starts at the trim depth: that must be inside the pool (as for set_pose).
        check_trim_start(&p, "params", has_key(params, "trim_depth_ft"), [0.0; 3])?;
        Ok(PyPlant { p })
    }

    /// Fly `dt` s (0 < dt <= 3600) with `motors` (8 ints −15..15, LSX USX LPX UPX LY UY SZ
    /// PZ), then sample. ValueError if the state diverges (not finite), naming what and when.
    fn step(&mut self, motors: &Bound<'_, PyAny>, dt: &Bound<'_, PyAny>) -> PyResult<PyReading> {
        let m = motors_of(motors)?;
        let dt = num(dt, "dt")?;
        Ok(PyReading { r: self.p.step(&m, dt).map_err(plant_err)? })
    }

    /// Fly `dt` s without sampling (ValueError on divergence, as `step`).
    fn advance(&mut self, motors: &Bound<'_, PyAny>, dt: &Bound<'_, PyAny>) -> PyResult<()> {
        let m = motors_of(motors)?;
        let dt = num(dt, "dt")?;
        self.p.advance(&m, dt).map_err(plant_err)
    }

    /// Sample the sensors now (ValueError while the state is diverged).
    fn sample(&mut self) -> PyResult<PyReading> {
        self.p.check_state().map_err(plant_err)?;
        Ok(PyReading { r: self.p.sample() })
    }

    /// The true state now (what no sensor sees): `.roll .pitch .yaw` in degrees (ZYX, SPEC §2),
    /// `.depth` in ft (positive down), `.position` (pool frame, m), `.velocity` (body, m/s),
    /// `.pool_velocity` (m/s), `.omega` (body rates, °/s), `.t` (s).
    fn truth(&self) -> PyTruth {
        PyTruth { t: self.p.truth() }
    }

    /// Plant clock, s.
    #[getter]
    fn time(&self) -> f64 {
        self.p.time()
    }

    /// Place at rest: roll, pitch, yaw degrees; depth ft (None = trim depth); x, y m (pool
    /// frame). The position must be inside the pool: |x|, |y| and depth at most the walls and
    /// the bottom less the hull's least half-width (16 in); above the surface is allowed. At
    /// the given attitude no hull corner may be more than 1 mm into the bottom or a wall
    /// (`Plant::check_pose`).
    #[pyo3(
        signature = (roll=Arg::Omitted, pitch=Arg::Omitted, yaw=Arg::Omitted, depth=None, x=Arg::Omitted, y=Arg::Omitted),
        text_signature = "($self, roll=0.0, pitch=0.0, yaw=0.0, depth=None, x=0.0, y=0.0)"
    )]
    fn set_pose(&mut self, roll: Arg<'_>, pitch: Arg<'_>, yaw: Arg<'_>, depth: Option<&Bound<'_, PyAny>>, x: Arg<'_>, y: Arg<'_>) -> PyResult<()> {
        let roll = num_or(&roll, "roll", 0.0)?;
        let pitch = num_or(&pitch, "pitch", 0.0)?;
        let yaw = num_or(&yaw, "yaw", 0.0)?;
        let d = opt_num(depth, "depth")?.unwrap_or(self.p.params().trim_depth_ft);
        let x = num_or(&x, "x", 0.0)?;
        let y = num_or(&y, "y", 0.0)?;
        self.p.check_pose("", roll, pitch, yaw, d, x, y).map_err(perr)?;
        self.p.set_pose(roll, pitch, yaw, d, x, y);
        Ok(())
    }

    /// Set body velocity (m/s) and rates (deg/s); the water inside turns with the hull.
    #[pyo3(signature = (velocity=None, omega=None))]
    fn set_velocity(&mut self, velocity: Option<&Bound<'_, PyAny>>, omega: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let v = velocity.map(|o| nums::<3>(o, "velocity")).transpose()?.unwrap_or([0.0; 3]);
        let w = omega.map(|o| nums::<3>(o, "omega")).transpose()?.unwrap_or([0.0; 3]);
        self.p.check_velocity("", v, w).map_err(perr)?;
        self.p.set_velocity(v, w);
        Ok(())
    }

    /// A diver push from `t_start` s for `duration` s: force N (body or pool frame), torque N m (body).
    #[pyo3(
        signature = (t_start, duration, force=None, torque=None, frame=Arg::Omitted),
        text_signature = "($self, t_start, duration, force=None, torque=None, frame=\"body\")"
    )]
    fn push(&mut self, t_start: &Bound<'_, PyAny>, duration: &Bound<'_, PyAny>, force: Option<&Bound<'_, PyAny>>, torque: Option<&Bound<'_, PyAny>>, frame: Arg<'_>) -> PyResult<()> {
        let (t0, dur) = (num(t_start, "t_start")?, window(duration, "duration")?);
        let frame = match &frame {
            Arg::Omitted => None,
            Arg::Given(f) => Some(f),
        };
        let pu = push_of("", t0, dur, force, torque, frame)?;
        self.p.add_push(pu);
        Ok(())
    }

    /// A push in a random direction from `t_start` s for `duration` s: |force| N, |torque| N m.
    #[pyo3(
        signature = (t_start, duration, force=Arg::Omitted, torque=Arg::Omitted),
        text_signature = "($self, t_start, duration, force=0.0, torque=0.0)"
    )]
    fn random_push(&mut self, t_start: &Bound<'_, PyAny>, duration: &Bound<'_, PyAny>, force: Arg<'_>, torque: Arg<'_>) -> PyResult<()> {
        let (t0, dur) = (num(t_start, "t_start")?, window(duration, "duration")?);
        let (f, m) = (num_or(&force, "force", 0.0)?, num_or(&torque, "torque", 0.0)?);
        magnitudes("", f, m)?;
        self.p.add_random_push(t0, dur, f, m);
        Ok(())
    }

    /// Divers hold the vehicle from `t_start` s for `duration` s at (roll, pitch[, yaw])
    /// degrees, at `position` (pool frame, m) or where it is when the hold starts.
    #[pyo3(
        signature = (t_start, duration, roll=Arg::Omitted, pitch=Arg::Omitted, yaw=None, position=None),
        text_signature = "($self, t_start, duration, roll=0.0, pitch=0.0, yaw=None, position=None)"
    )]
    fn hold(&mut self, t_start: &Bound<'_, PyAny>, duration: &Bound<'_, PyAny>, roll: Arg<'_>, pitch: Arg<'_>, yaw: Option<&Bound<'_, PyAny>>, position: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let (t0, dur) = (num(t_start, "t_start")?, window(duration, "duration")?);
        let (r, p) = (num_or(&roll, "roll", 0.0)?, num_or(&pitch, "pitch", 0.0)?);
        let h = hold_of("", t0, dur, r, p, opt_num(yaw, "yaw")?, position)?;
        if let Some(pos) = &h.pos {
            self.p.check_hold_position("", pos).map_err(perr)?;
        }
        self.p.add_hold(h);
        Ok(())
    }

    /// A side water jet at `position` (pool m) flowing along `direction`: `strength` N at the
    /// nozzle, e-folding `radius` m downstream, fading to zero within `radius`/4 behind the
    /// nozzle; from `t_start` to `t_end` s, `gust` relative unsteadiness.
    #[pyo3(
        signature = (position, direction, strength, radius=Arg::Omitted, t_start=Arg::Omitted, t_end=Arg::Omitted, gust=Arg::Omitted),
        text_signature = "($self, position, direction, strength, radius=2.0, t_start=0.0, t_end=inf, gust=0.0)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn jet(&mut self, position: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, strength: &Bound<'_, PyAny>, radius: Arg<'_>, t_start: Arg<'_>, t_end: Arg<'_>, gust: Arg<'_>) -> PyResult<()> {
        let t1 = match &t_end {
            Arg::Omitted => f64::INFINITY,
            Arg::Given(o) => end_time(o, "t_end")?,
        };
        let j = jet_of(
            "",
            position,
            direction,
            num(strength, "strength")?,
            num_or(&radius, "radius", 2.0)?,
            num_or(&t_start, "t_start", 0.0)?,
            t1,
            num_or(&gust, "gust", 0.0)?,
        )?;
        self.p.check_jet_position("", &j.pos).map_err(perr)?;
        self.p.add_jet(j);
        Ok(())
    }

    /// Box ('control', 'camera', 'battery') starts leaking at `t` s.
    fn leak(&mut self, t: &Bound<'_, PyAny>, r#box: &Bound<'_, PyAny>) -> PyResult<()> {
        let t = num(t, "t")?;
        let b = leak_box(r#box, "box")?;
        self.p.add_leak(t, b);
        Ok(())
    }

    /// RXSTATS leak bits now (0x04 control, 0x02 camera, 0x08 battery).
    fn leak_bits(&self) -> u8 {
        self.p.leak_bits()
    }

    /// True while divers hold the vehicle.
    #[getter]
    fn holding(&self) -> bool {
        self.p.holding()
    }

    /// Kinetic energy, J (body, carried and sloshing water, added mass).
    fn kinetic_energy(&self) -> f64 {
        self.p.kinetic_energy()
    }

    /// The parameter set in use, name → value, each in the unit `plant_param_table()` lists
    /// for it: mostly SI (kg, m, s, N, rad); a name's suffix gives the others (`_in` inches,
    /// `_ft` feet, `_l` litres, `_dps` deg/s); most `gauge_*` / `gyro_*` values are counts.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.p.params().entries() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
}

/// A duration, s: finite and >= 0.
fn window(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let d = num(obj, name)?;
    if d < 0.0 {
        return Err(err(format!("{name} = {d} s must be >= 0", d = Num(d))));
    }
    Ok(d)
}

/// An end time, s: a number, +inf allowed (never ends).
fn end_time(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let v = float(obj, name)?;
    if !(v.is_finite() || v == f64::INFINITY) {
        return Err(err(format!("{name} = {v} s must be finite or +inf", v = Num(v))));
    }
    Ok(v)
}

/// `p` prefixes the names in messages: "" for the Plant methods, "scenario.pushes[i]." in a
/// scenario.
fn push_of(p: &str, t0: f64, dur: f64, force: Option<&Bound<'_, PyAny>>, torque: Option<&Bound<'_, PyAny>>, frame: Option<&Bound<'_, PyAny>>) -> PyResult<Push> {
    let f = force.map(|o| nums::<3>(o, &format!("{p}force"))).transpose()?.unwrap_or([0.0; 3]);
    let m = torque.map(|o| nums::<3>(o, &format!("{p}torque"))).transpose()?.unwrap_or([0.0; 3]);
    let pool_frame = frame_of(frame, &format!("{p}frame"))?;
    Ok(Push { t_start: t0, duration: dur, force: Vector3::from(f), torque: Vector3::from(m), pool_frame })
}

fn hold_of(p: &str, t0: f64, dur: f64, roll: f64, pitch: f64, yaw: Option<f64>, position: Option<&Bound<'_, PyAny>>) -> PyResult<Hold> {
    let mut h = Hold::at_degrees(t0, dur, roll, pitch, yaw);
    if let Some(o) = position.filter(|o| !o.is_none()) {
        h.pos = Some(Vector3::from(nums::<3>(o, &format!("{p}position"))?));
    }
    Ok(h)
}

/// A random push's force and torque are magnitudes (its directions are drawn).
fn magnitudes(p: &str, force: f64, torque: f64) -> PyResult<()> {
    for (name, v, unit) in [("force", force, "N"), ("torque", torque, "N m")] {
        if v < 0.0 {
            return Err(err(format!("{p}{name} = {v} {unit} must be >= 0: a random push's size (its direction is random)", v = Num(v))));
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn jet_of(p: &str, position: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, strength: f64, radius: f64, t0: f64, t1: f64, gust: f64) -> PyResult<Jet> {
    let pos = Vector3::from(nums::<3>(position, &format!("{p}position"))?);
    let dir = Vector3::from(nums::<3>(direction, &format!("{p}direction"))?);
    let Some(unit) = crate::plant::pool::unit_direction(&dir) else {
        return Err(err(format!(
            "{p}direction = ({}, {}, {}) must be finite and not zero",
            Num(dir.x),
            Num(dir.y),
            Num(dir.z)
        )));
    };
    if radius <= 0.0 {
        return Err(err(format!("{p}radius = {radius} m must be > 0", radius = Num(radius))));
    }
    if gust < 0.0 {
        return Err(err(format!("{p}gust = {gust} must be >= 0", gust = Num(gust))));
    }
    if strength < 0.0 {
        return Err(err(format!("{p}strength = {strength} N must be >= 0 (the flow runs along direction)", strength = Num(strength))));
    }
    if t1 < t0 {
        return Err(err(format!("{p}t_end = {t1} s is before {p}t_start = {t0} s", t1 = Num(t1), t0 = Num(t0))));
    }
    Ok(Jet { pos, dir: unit, strength_n: strength, radius_m: radius, gust, t_start: t0, t_end: t1 })
}

/// Table of every plant parameter: list of dicts with name, unit, default, min, max, source, doc.
#[pyfunction]
fn plant_param_table<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
    let l = PyList::empty(py);
    for p in PARAM_TABLE {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("unit", p.unit)?;
        d.set_item("default", p.default)?;
        d.set_item("min", p.min)?;
        d.set_item("max", p.max)?;
        d.set_item("source", p.source)?;
        d.set_item("doc", p.doc)?;
        l.append(d)?;
    }
    Ok(l)
}

// ------------------------------------------------------------------ scenario parsing

fn get<'py>(d: &Bound<'py, PyDict>, k: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(d.get_item(k)?.filter(|v| !v.is_none()))
}

fn dict<'py>(o: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyDict>> {
    o.cast::<PyDict>().cloned().map_err(|_| bad(o, |r| format!("{name} must be a dict, got {r}")))
}

fn check_keys(d: &Bound<'_, PyDict>, name: &str, allowed: &[&str]) -> PyResult<()> {
    for k in d.keys() {
        let s = string(&k, |r| format!("{name} key {r} is not a string"))?;
        if !allowed.contains(&s.as_str()) {
            return Err(err(format!("unknown {name} key {s:?} (allowed: {})", allowed.join(", "))));
        }
    }
    Ok(())
}

/// `d[k]` as a finite number, or `default`; named `{prefix}{k}`, with a '.' between unless
/// `prefix` already ends in one.
fn fget(d: &Bound<'_, PyDict>, k: &str, prefix: &str, default: f64) -> PyResult<f64> {
    let dot = if prefix.ends_with('.') { "" } else { "." };
    match get(d, k)? {
        Some(v) => num(&v, &format!("{prefix}{dot}{k}")),
        None => Ok(default),
    }
}

/// `d[k]` as a duration (s, finite, >= 0), or `default`.
fn dget(d: &Bound<'_, PyDict>, k: &str, prefix: &str, default: f64) -> PyResult<f64> {
    let dot = if prefix.ends_with('.') { "" } else { "." };
    match get(d, k)? {
        Some(v) => window(&v, &format!("{prefix}{dot}{k}")),
        None => Ok(default),
    }
}

/// A schedule's rows (`items`, the schedule's entries): each `shape` (`[t, byte]`,
/// `[t, roll, pitch]`, …: t then `width` values), its t not before the row above. Gives
/// each row's t and entries; a message names the row (`{name}[i]`) or its entry
/// (`{name}[i][0] (t)`).
fn rows<'py>(items: Vec<Bound<'py, PyAny>>, name: &str, shape: &str, width: usize) -> PyResult<Vec<(f64, Vec<Bound<'py, PyAny>>)>> {
    let mut out = Vec::with_capacity(items.len());
    let mut last = f64::NEG_INFINITY;
    for (i, r) in items.iter().enumerate() {
        let rn = format!("{name}[{i}]");
        let wrong = |x: &str| format!("{rn} must be {shape}, got {x}");
        let row = items_or(r, &wrong)?;
        if row.len() != width + 1 {
            return Err(bad(r, wrong));
        }
        let t = num(&row[0], &format!("{rn}[0] (t)"))?;
        if t < last {
            return Err(err(format!("{rn}: times must not decrease")));
        }
        last = t;
        out.push((t, row));
    }
    Ok(out)
}

/// A schedule of one value per row: the value alone (at t = 0; anything but a list or a
/// tuple) or `[[t, value], …]` (`shape`, e.g. `[t, byte]`), the value named `{name}[i][1]`.
fn schedule<T>(o: &Bound<'_, PyAny>, name: &str, shape: &str, single: &dyn Fn(&Bound<'_, PyAny>, &str) -> PyResult<T>) -> PyResult<Vec<(f64, T)>> {
    if !(o.is_instance_of::<PyList>() || o.is_instance_of::<PyTuple>()) {
        return Ok(vec![(0.0, single(o, name)?)]);
    }
    let r = rows(items(o, name)?, name, shape, 1)?;
    r.into_iter().enumerate().map(|(i, (t, row))| Ok((t, single(&row[1], &format!("{name}[{i}][1]"))?))).collect()
}

/// A schedule of N integers in lo..=hi (`values` names them: "roll, pitch", "x, y, z"):
/// `[v…]` alone (at t = 0) or `[[t, v…], …]`, each entry named by its own index
/// (`{name}[i][k]`). Only these flat forms: a row `[t, [v…]]` is refused, as any other shape.
fn int_schedule<const N: usize>(o: &Bound<'_, PyAny>, name: &str, values: &str, lo: i64, hi: i64) -> PyResult<Vec<(f64, [i64; N])>> {
    let py = o.py();
    let forms = |r: &str| format!("{name} must be [{values}] or [[t, {values}], …], got {r}");
    let all = items_or(o, &forms)?;
    // One value when its first entry is a number (an int, a numpy integer, a float: the
    // integer check names a fraction); rows when it is anything else. What the caller's own
    // __index__ raises propagates.
    let is_single = match all.first() {
        None => true,
        Some(f) if f.is_instance_of::<PyFloat>() || is_numpy_floating(f) => true,
        Some(f) => match f.extract::<i64>() {
            Ok(_) => true,
            Err(e) => match failure(py, &e) {
                Some(Failure::Overflow) => true,
                Some(Failure::Kind) => false,
                None => return Err(e),
            },
        },
    };
    let mut out = Vec::new();
    if is_single {
        if all.len() != N {
            return Err(bad(o, forms));
        }
        let mut v = [0i64; N];
        for (k, x) in all.iter().enumerate() {
            v[k] = int(x, &format!("{name}[{k}]"), lo, hi)?;
        }
        out.push((0.0, v));
        return Ok(out);
    }
    for (i, (t, row)) in rows(all, name, &format!("[t, {values}]"), N)?.into_iter().enumerate() {
        let mut v = [0i64; N];
        for k in 0..N {
            v[k] = int(&row[k + 1], &format!("{name}[{i}][{}]", k + 1), lo, hi)?;
        }
        out.push((t, v));
    }
    Ok(out)
}

fn gains_of(o: &Bound<'_, PyAny>, name: &str, base: Gains) -> PyResult<Gains> {
    let d = dict(o, name)?;
    check_keys(&d, name, &["p", "d", "i", "depth"])?;
    let mut g = base;
    if let Some(v) = get(&d, "p")? {
        g.p = ints::<3>(&v, &format!("{name}.p"), 0, 255)?.map(|x| x as u8);
    }
    if let Some(v) = get(&d, "d")? {
        g.d = ints::<3>(&v, &format!("{name}.d"), 0, 255)?.map(|x| x as u8);
    }
    if let Some(v) = get(&d, "i")? {
        g.i = ints::<2>(&v, &format!("{name}.i"), 0, 255)?.map(|x| x as u8);
    }
    if let Some(v) = get(&d, "depth")? {
        g.depth = ints::<3>(&v, &format!("{name}.depth"), 0, 255)?.map(|x| x as u8);
    }
    Ok(g)
}

const SCENARIO_KEYS: &[&str] = &[
    "duration", "control_period", "actuation_delay", "tsample", "params", "panel", "euler",
    "gains", "thc", "rhc", "pushes", "holds", "jets", "leaks", "initial", "zero_first",
];

fn scenario_of(o: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    let d = dict(o, "scenario")?;
    check_keys(&d, "scenario", SCENARIO_KEYS)?;
    let mut s = Scenario { params: params_from(get(&d, "params")?.as_ref(), "scenario.params")?, ..Scenario::default() };
    s.initial[3] = s.params.trim_depth_ft;
    let mut depth_given = false;
    s.duration_s = fget(&d, "duration", "scenario", s.duration_s)?;
    s.control_period_s = fget(&d, "control_period", "scenario", s.control_period_s)?;
    if let Some(v) = get(&d, "actuation_delay")? {
        s.actuation_delay_s = Some(num(&v, "scenario.actuation_delay")?);
    }
    if let Some(v) = get(&d, "tsample")? {
        s.tsample_s = Some(num(&v, "scenario.tsample")?);
    }
    if let Some(v) = get(&d, "zero_first")? {
        s.zero_first = boolean(&v, "scenario.zero_first")?;
    }
    if let Some(v) = get(&d, "panel")? {
        s.panel = schedule(&v, "scenario.panel", "[t, byte]", &|x, n| Ok(int(x, n, 0, 255)? as u8))?;
    }
    if let Some(v) = get(&d, "euler")? {
        let rows = int_schedule::<2>(&v, "scenario.euler", "roll, pitch", -255, 255)?;
        s.euler = rows.into_iter().map(|(t, [r, p])| (t, r as i32, p as i32)).collect();
    }
    if let Some(v) = get(&d, "gains")? {
        // Each gains dict is parsed in time order on top of the one before, under the name
        // of where it sits (scenario.gains, or scenario.gains[i][1]).
        let rows = schedule(&v, "scenario.gains", "[t, dict]", &|x, n| Ok((x.clone().unbind(), n.to_string())))?;
        let mut g = s.profile.default_gains;
        for (t, (x, n)) in rows {
            g = gains_of(x.bind(o.py()), &n, g)?;
            s.gains.push((t, g));
        }
    }
    for (key, slot) in [("thc", 0), ("rhc", 1)] {
        if let Some(v) = get(&d, key)? {
            let rows = int_schedule::<3>(&v, &format!("scenario.{key}"), "x, y, z", 0, 255)?;
            let rows = rows.into_iter().map(|(t, v)| (t, v.map(|b| b as u8))).collect();
            if slot == 0 { s.thc = rows } else { s.rhc = rows }
        }
    }
    if let Some(v) = get(&d, "initial")? {
        let i = dict(&v, "scenario.initial")?;
        check_keys(&i, "scenario.initial", &["roll", "pitch", "yaw", "depth", "x", "y"])?;
        // As set_pose takes them: depth None is the trim depth, any other None is refused.
        for (k, key) in ["roll", "pitch", "yaw", "depth", "x", "y"].iter().enumerate() {
            match i.get_item(key)? {
                Some(v) if !(v.is_none() && *key == "depth") => s.initial[k] = num(&v, &format!("scenario.initial.{key}"))?,
                _ => {}
            }
        }
        depth_given = get(&i, "depth")?.is_some();
        // Inside the pool: checked by the runner (runner::run), which names scenario.initial.*.
    }
    if !depth_given {
        // The start depth is the params' trim depth: a pool too shallow for it is the params'
        // fault, named as Plant(params=…) names it, not an `initial` the caller never wrote.
        let params = get(&d, "params")?;
        let plant = Plant::try_new(s.params.clone(), 0).map_err(|e| err(format!("scenario.params: {e}")))?;
        check_trim_start(&plant, "scenario.params", has_key(params.as_ref(), "trim_depth_ft"), [s.initial[0], s.initial[1], s.initial[2]])?;
    }
    if let Some(v) = get(&d, "pushes")? {
        for (i, x) in items(&v, "scenario.pushes")?.iter().enumerate() {
            let n = format!("scenario.pushes[{i}]");
            let p = dict(x, &n)?;
            check_keys(&p, &n, &["t", "duration", "force", "torque", "frame", "random"])?;
            let n = format!("{n}.");
            let t = fget(&p, "t", &n, 0.0)?;
            let dur = dget(&p, "duration", &n, 1.0)?;
            let random = match get(&p, "random")? {
                Some(r) => boolean(&r, &format!("{n}random"))?,
                None => false,
            };
            if random {
                let (f, m) = (fget(&p, "force", &n, 0.0)?, fget(&p, "torque", &n, 0.0)?);
                magnitudes(&n, f, m)?;
                s.random_pushes.push((t, dur, f, m));
            } else {
                let frame = get(&p, "frame")?;
                s.pushes.push(push_of(&n, t, dur, get(&p, "force")?.as_ref(), get(&p, "torque")?.as_ref(), frame.as_ref())?);
            }
        }
    }
    if let Some(v) = get(&d, "holds")? {
        for (i, x) in items(&v, "scenario.holds")?.iter().enumerate() {
            let n = format!("scenario.holds[{i}]");
            let h = dict(x, &n)?;
            check_keys(&h, &n, &["t", "duration", "roll", "pitch", "yaw", "position"])?;
            let n = format!("{n}.");
            let yaw = get(&h, "yaw")?.map(|y| num(&y, &format!("{n}yaw"))).transpose()?;
            s.holds.push(hold_of(
                &n,
                fget(&h, "t", &n, 0.0)?,
                dget(&h, "duration", &n, 1.0)?,
                fget(&h, "roll", &n, 0.0)?,
                fget(&h, "pitch", &n, 0.0)?,
                yaw,
                get(&h, "position")?.as_ref(),
            )?);
        }
    }
    if let Some(v) = get(&d, "jets")? {
        for (i, x) in items(&v, "scenario.jets")?.iter().enumerate() {
            let n = format!("scenario.jets[{i}]");
            let j = dict(x, &n)?;
            check_keys(&j, &n, &["position", "direction", "strength", "radius", "t_start", "t_end", "gust"])?;
            let n = format!("{n}.");
            let pos = get(&j, "position")?.ok_or_else(|| err(format!("{n}position is required")))?;
            let dir = get(&j, "direction")?.ok_or_else(|| err(format!("{n}direction is required")))?;
            s.jets.push(jet_of(
                &n,
                &pos,
                &dir,
                num(&get(&j, "strength")?.ok_or_else(|| err(format!("{n}strength is required")))?, &format!("{n}strength"))?,
                fget(&j, "radius", &n, 2.0)?,
                fget(&j, "t_start", &n, 0.0)?,
                match get(&j, "t_end")? { Some(t) => end_time(&t, &format!("{n}t_end"))?, None => f64::INFINITY },
                fget(&j, "gust", &n, 0.0)?,
            )?);
        }
    }
    if let Some(v) = get(&d, "leaks")? {
        for (i, x) in items(&v, "scenario.leaks")?.iter().enumerate() {
            let n = format!("scenario.leaks[{i}]");
            let l = dict(x, &n)?;
            check_keys(&l, &n, &["t", "box"])?;
            let b = get(&l, "box")?.ok_or_else(|| err(format!("{n}.box is required")))?;
            s.leaks.push((fget(&l, "t", &format!("{n}."), 0.0)?, leak_box(&b, &format!("{n}.box"))?));
        }
    }
    Ok(s)
}

fn arr1<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}

fn arr2<'py, T: numpy::Element + Copy, const W: usize>(py: Python<'py>, v: &[[T; W]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<T> = v.iter().flat_map(|r| r.iter().copied()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([v.len(), W])?.into_any())
}

fn traj_dict<'py>(py: Python<'py>, tr: Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", arr1(py, tr.t))?;
    d.set_item("roll", arr1(py, tr.roll))?;
    d.set_item("pitch", arr1(py, tr.pitch))?;
    d.set_item("yaw", arr1(py, tr.yaw))?;
    d.set_item("depth", arr1(py, tr.depth))?;
    d.set_item("position", arr2(py, &tr.position)?)?;
    d.set_item("omega", arr2(py, &tr.omega)?)?;
    let g: Vec<[i64; 4]> = tr.gauges.iter().map(|r| r.map(i64::from)).collect();
    d.set_item("gauges", arr2(py, &g)?)?;
    let g: Vec<[i64; 3]> = tr.gyros.iter().map(|r| r.map(i64::from)).collect();
    d.set_item("gyros", arr2(py, &g)?)?;
    let m: Vec<[i64; 8]> = tr.motors.iter().map(|r| r.map(i64::from)).collect();
    d.set_item("motors", arr2(py, &m)?)?;
    d.set_item("est_roll", arr1(py, tr.est_roll))?;
    d.set_item("est_pitch", arr1(py, tr.est_pitch))?;
    d.set_item("theta_e", arr1(py, tr.theta_e))?;
    let w = |v: &[[i32; 3]]| v.iter().map(|r| r.map(i64::from)).collect::<Vec<_>>();
    d.set_item("prop", arr2(py, &w(&tr.prop))?)?;
    d.set_item("deriv", arr2(py, &w(&tr.deriv))?)?;
    d.set_item("depth_cmd", arr2(py, &w(&tr.depth_cmd))?)?;
    let integ: Vec<[i64; 2]> = tr.integ.iter().map(|r| r.map(i64::from)).collect();
    d.set_item("integ", arr2(py, &integ)?)?;
    d.set_item("esum", arr2(py, &tr.esum)?)?;
    d.set_item("panel", arr1(py, tr.panel.into_iter().map(i64::from).collect::<Vec<_>>()))?;
    d.set_item("leaks", arr1(py, tr.leaks.into_iter().map(i64::from).collect::<Vec<_>>()))?;
    d.set_item("hold_depth", arr1(py, tr.hold_depth))?;
    let pg: Vec<[i64; 4]> = tr.pgauge.iter().map(|r| r.map(i64::from)).collect();
    d.set_item("pgauge", arr2(py, &pg)?)?;
    Ok(d)
}

/// Fly a scenario dict closed-loop (plant + Rust thesis controller), GIL released; `seed`
/// (int in 0..2**64-1; None = 0, not random) fixes every random stream.
///
/// Scenario keys, all optional (unknown keys, bad values → ValueError naming the path, e.g.
/// `scenario.pushes[0].frame`): duration s (60; at least control_period: the run is
/// floor(duration / control_period) whole cycles), control_period s (0.40), actuation_delay s
/// (0.75 × period), tsample s (the profile's 0.395), params {name: value} in the units of
/// plant_param_table(), panel (byte, or [[t s, byte], …]; 0xEC), euler ([roll, pitch] deg
/// or [[t s, roll, pitch], …]), gains ({p, d, i, depth} lists of ints, or [[t s, dict], …];
/// partial dicts keep the rest), thc / rhc ([x, y, z] bytes or [[t s, x, y, z], …]; only
/// these flat rows, a bad entry named by its own index, scenario.euler[1][1]),
/// pushes [{t s, duration s, force N (3), torque N m (3), frame 'body' | 'pool'} or
/// {t, duration, random: True, force N, torque N m}], holds [{t s, duration s, roll deg,
/// pitch deg, yaw deg?, position m (3)?}], jets [{position m (3), direction (3), strength N
/// (these three required), radius m, t_start s, t_end s, gust}], leaks [{t s, box}],
/// initial {roll, pitch, yaw deg, depth ft (trim_depth_ft), x, y m} (at rest, a pose
/// set_pose accepts, None as it takes it), zero_first (True: the §4.0 zeroing first).
///
/// Returns numpy arrays, one row per control cycle: t s, roll pitch yaw deg (truth), depth
/// ft, position (N, 3) m (pool), omega (N, 3) deg/s (body), gauges (N, 4) and gyros (N, 3)
/// raw counts, motors (N, 8) steps −15..15, est_roll est_pitch theta_e deg, prop deriv
/// depth_cmd (N, 3) and integ (N, 2) thruster steps, esum (N, 2) deg·s, panel, leaks (bits),
/// hold_depth (mean gauge counts), pgauge (N, 4) zero-adjusted counts. A plant state that
/// diverges (not finite) raises ValueError naming what and the scenario time. docs/plant.md.
#[pyfunction]
#[pyo3(signature = (scenario, seed=None))]
fn run_closed_loop<'py>(py: Python<'py>, scenario: &Bound<'py, PyAny>, seed: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_of(seed)?;
    let s = scenario_of(scenario)?;
    let tr = py.detach(|| runner::run(&s, seed)).map_err(perr)?;
    traj_dict(py, tr)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlant>()?;
    m.add_class::<PyReading>()?;
    m.add_class::<PyTruth>()?;
    m.add_function(wrap_pyfunction!(plant_param_table, m)?)?;
    m.add_function(wrap_pyfunction!(run_closed_loop, m)?)?;
    Ok(())
}

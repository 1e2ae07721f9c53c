//! Python bindings of the controller core: `Controller`, `Output`, `step`, `step_batch`,
//! `ControllerBank`, `step_bank` (API contract: docs/controller.md; stubs:
//! python/astro_core/__init__.pyi).
//!
//! Every argument is validated before any state changes; bad input raises `ValueError` naming
//! the argument (docs/controller.md §8) and nothing panics across the boundary. Batch calls
//! release the GIL while stepping.

use std::sync::{Mutex, MutexGuard, TryLockError};

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyOverflowError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyTuple};

use super::args::{err, no_unknown_keys, or_msg, repr, seq_of, unordered, wrong_kind, Values};
use crate::plant::Num;

use crate::controller::{Controller, ControllerState, CycleOutput, Gains, Profile, RawInput, Zeros};

// ---------------------------------------------------------------------------------------
// Validation helpers
// ---------------------------------------------------------------------------------------

/// The state behind a Python object, or ValueError if a call (a batch step in another thread,
/// say) holds it.
fn lock<'a, T>(m: &'a Mutex<T>, name: &str) -> PyResult<MutexGuard<'a, T>> {
    match m.try_lock() {
        Ok(g) => Ok(g),
        // poisoned only by a panic, which the bindings never let happen; the state is whole
        Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
        Err(TryLockError::WouldBlock) => Err(err(format!("{name} is in use by another call (a batch step in another thread?)"))),
    }
}

/// An integer in lo..=hi: a Python int, anything with `__index__` (numpy integers), or a
/// float with a whole value (2048.0, what numpy's rounding gives); never NaN, 2048.5 or a bool.
pub(super) fn int_in(obj: &Bound<'_, PyAny>, name: &dyn Fn() -> String, lo: i64, hi: i64) -> PyResult<i64> {
    // a bool is an int to Python, but True as a count or a gain is a slip, not a value
    if obj.is_instance_of::<PyBool>() {
        return Err(err(format!("{} = {} is not an integer", name(), repr(obj))));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return whole_in(obj, f.value(), name, lo, hi);
    }
    if !obj.is_instance_of::<PyInt>() && is_numpy_bool(obj) {
        // before the conversion: numpy < 2.3 still gives np.True_ an __index__, which warns
        // (DeprecationWarning, an exception under -W error) before it converts; as True, a slip
        return Err(err(format!("{} = {} is not an integer", name(), repr(obj))));
    }
    let v = match obj.extract::<i64>() {
        Ok(v) => v,
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
            return Err(err(format!("{} = {} is outside {lo}..{hi}", name(), repr(obj))));
        }
        Err(e) if wrong_kind(obj.py(), &e) && is_real(obj) => {
            // numpy's float32, float16, longdouble: real numbers that are not Python floats
            return match obj.extract::<f64>() {
                Ok(f) => whole_in(obj, f, name, lo, hi),
                Err(e) => Err(or_msg(obj.py(), e, || format!("{} = {} is not an integer", name(), repr(obj)))),
            };
        }
        Err(e) => return Err(or_msg(obj.py(), e, || format!("{} = {} is not an integer", name(), repr(obj)))),
    };
    if v < lo || v > hi {
        return Err(err(format!("{} = {v} is outside {lo}..{hi}", name())));
    }
    Ok(v)
}

/// numpy's bool scalar (`numpy.bool_`): asked only of non-int objects that converted, by
/// comparing type objects (numpy's bool type is looked up once).
fn is_numpy_bool(obj: &Bound<'_, PyAny>) -> bool {
    static NUMPY_BOOL: pyo3::sync::PyOnceLock<Py<pyo3::types::PyType>> = pyo3::sync::PyOnceLock::new();
    match NUMPY_BOOL.import(obj.py(), "numpy", "bool_") {
        Ok(t) => obj.get_type().is(t),
        Err(_) => false, // no numpy: nothing can be a numpy bool
    }
}

/// `obj` (whose float value is `f`) as an integer if `f` is whole, finite and in lo..=hi.
fn whole_in(obj: &Bound<'_, PyAny>, f: f64, name: &dyn Fn() -> String, lo: i64, hi: i64) -> PyResult<i64> {
    if f != f.trunc() || !f.is_finite() {
        return Err(err(format!("{} = {} is not an integer", name(), repr(obj))));
    }
    if f < lo as f64 || f > hi as f64 {
        return Err(err(format!("{} = {} is outside {lo}..{hi}", name(), float_repr(obj.py(), f))));
    }
    Ok(f as i64)
}

/// Python's repr of a float (`5000.0`, `nan`, `1e+300`), as the reference prints one.
fn float_repr(py: Python<'_>, f: f64) -> String {
    repr(&PyFloat::new(py, f).into_any())
}

/// An instance of `numbers.Real` (numpy registers its float types there).
fn is_real(obj: &Bound<'_, PyAny>) -> bool {
    let real = obj.py().import("numbers").and_then(|m| m.getattr("Real"));
    real.and_then(|r| obj.is_instance(&r)).unwrap_or(false)
}

/// A sequence of exactly N integers in lo..=hi (tuples and lists on a fast path).
fn int_seq<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<[i64; N]> {
    seq_of(obj, name, Values::Integers, |item, item_name| int_in(item, item_name, lo, hi))
}

/// A sequence of exactly N numbers (floats or ints; bools refused).
fn float_seq<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    seq_of(obj, name, Values::Numbers, float_in)
}

fn u8s<const N: usize>(v: [i64; N]) -> [u8; N] {
    v.map(|x| x as u8)
}

fn u16s<const N: usize>(v: [i64; N]) -> [u16; N] {
    v.map(|x| x as u16)
}

/// One validated raw input from Python sequences (None for a hand controller = centred).
fn raw_input(
    gauges: &Bound<'_, PyAny>,
    gyros: &Bound<'_, PyAny>,
    thc: Option<&Bound<'_, PyAny>>,
    rhc: Option<&Bound<'_, PyAny>>,
) -> PyResult<RawInput> {
    let g = int_seq::<4>(gauges, "gauges", 0, 4095)?;
    let r = int_seq::<3>(gyros, "gyros", 0, 4095)?;
    let t = match thc {
        Some(o) if !o.is_none() => u8s(int_seq::<3>(o, "thc", 0, 255)?),
        _ => [0x80; 3],
    };
    let h = match rhc {
        Some(o) if !o.is_none() => u8s(int_seq::<3>(o, "rhc", 0, 255)?),
        _ => [0x80; 3],
    };
    Ok(RawInput { gauges: u16s(g), gyros: u16s(r), thc: t, rhc: h })
}

// ---------------------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------------------

/// One controller cycle's result (read-only; docs/controller.md §7).
#[pyclass(name = "Output", module = "astro_core", frozen)]
#[derive(Clone)]
pub struct PyOutput {
    inner: CycleOutput,
}

fn tuple<'py, T: IntoPyObject<'py> + Copy>(py: Python<'py>, v: &[T]) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, v.iter().copied())
}

#[pymethods]
impl PyOutput {
    /// 8 thruster commands −15..15 (LSX USX LPX UPX LY UY SZ PZ; negative = reversed).
    #[getter]
    fn motors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.motors)
    }
    /// JetSelect direction byte (bit i set ⇔ motor i reversed).
    #[getter]
    fn signs(&self) -> u8 {
        self.inner.signs
    }
    /// `signs ^ OldSigns` when FireMotors ran, else 0.
    #[getter]
    fn flips(&self) -> u8 {
        self.inner.flips
    }
    /// True when a reversal-through-zero step was output first.
    #[getter]
    fn reversal(&self) -> bool {
        self.inner.reversal
    }
    /// Final EngageMotors words PORT1A, PORT1B, PORT1C, PORT2A, PORT2C.
    #[getter]
    fn port_words<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.port_words)
    }
    /// The reversal zero step's 5 port words, or None.
    #[getter]
    fn zero_step_ports<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyTuple>>> {
        self.inner.zero_step_ports.map(|z| tuple(py, &z)).transpose()
    }
    /// Current roll, degrees (γc·180/3.14159).
    #[getter]
    fn roll(&self) -> f64 {
        self.inner.roll
    }
    /// Current pitch, degrees (βc·180/3.14159).
    #[getter]
    fn pitch(&self) -> f64 {
        self.inner.pitch
    }
    /// Angle-axis error θe, degrees (0.0 when P did not run).
    #[getter]
    fn theta_e(&self) -> f64 {
        self.inner.theta_e
    }
    /// Axis k, 3 floats, dimensionless (not unit length inside the 1° window; zeros when P
    /// did not run).
    #[getter]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.k)
    }
    /// Proportional terms roll, pitch, yaw (thruster steps).
    #[getter]
    fn prop<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.prop)
    }
    /// Derivative terms roll, pitch, yaw (thruster steps).
    #[getter]
    fn deriv<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.deriv)
    }
    /// Integral terms roll, pitch (thruster steps).
    #[getter]
    fn integ<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.integ)
    }
    /// Depth terms x, y, z (thruster steps).
    #[getter]
    fn depth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.depth)
    }
    /// Integral sums roll, pitch after the cycle, degree-seconds.
    #[getter]
    fn esum<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.esum)
    }
    /// Adjusted gauges, counts.
    #[getter]
    fn pgauge<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.pgauge)
    }
    /// Adjusted, flipped gyros, counts (2048 = zero rate).
    #[getter]
    fn gyros<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        tuple(py, &self.inner.gyros)
    }

    /// All fields as a dict (field name → value).
    fn to_dict<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(slf.py());
        for name in FIELDS {
            d.set_item(name, slf.getattr(name)?)?;
        }
        Ok(d)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyOutput>() {
            Ok(o) => o.get().inner == self.inner,
            Err(_) => false,
        }
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        // equal outputs have equal fields, floats by their bits (−0.0 == 0.0 is the one case
        // where equal values differ in bits, so zeros are hashed as +0.0)
        let o = &self.inner;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (o.motors, o.signs, o.flips, o.reversal, o.port_words, o.zero_step_ports).hash(&mut h);
        (o.prop, o.deriv, o.integ, o.depth, o.pgauge, o.gyros).hash(&mut h);
        for v in [o.roll, o.pitch, o.theta_e, o.k[0], o.k[1], o.k[2], o.esum[0], o.esum[1]] {
            (v + 0.0).to_bits().hash(&mut h);
        }
        h.finish()
    }

    /// Pickling: rebuilt from its fields by `Output._from_fields`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let rebuild = slf.get_type().getattr("_from_fields")?;
        Ok((rebuild, (PyOutput::to_dict(slf)?,)))
    }

    /// An Output from the dict `to_dict` gives (for unpickling; every field checked).
    #[staticmethod]
    fn _from_fields(fields: &Bound<'_, PyAny>) -> PyResult<Self> {
        output_from_dict(fields)
    }

    /// Outputs are read-only, so a copy is the object itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, memo: &Bound<'_, PyAny>) -> Py<Self> {
        let _ = memo;
        slf
    }

    /// Every field, as Python would show a dataclass of them.
    fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
        let mut parts = Vec::with_capacity(FIELDS.len());
        for name in FIELDS {
            parts.push(format!("{name}={}", slf.getattr(name)?.repr()?));
        }
        Ok(format!("Output({})", parts.join(", ")))
    }
}

/// What RdAtoD can make of a 12-bit count a (0..4095) with zero adjusts p, each a difference
/// of two counts (−4095..4095, the PGADJ captures): pgauge[0] = a0 + p0 + p2, pgauge[1] =
/// a1 + p2, pgauge[2] = a2, pgauge[3] = a3 − p1 (docs/controller.md §7).
const PGAUGE: [(i64, i64); 4] = [(-8190, 12285), (-4095, 8190), (0, 4095), (-4095, 8190)];

/// The hold depth: FDepthCtl's mean of four adjusted gauges, an integer (C's division
/// truncates toward zero): (−16380)/4..32760/4.
const DDEPTH: (i64, i64) = (-4095, 8190);

/// A captured gauge zero (`pgadj`): a difference of two 12-bit counts.
const PGADJ: [(i64, i64); 3] = [(-4095, 4095); 3];

/// A captured gyro zero (`gyroadj`): `gyros − 0x800` on a 12-bit reading, negated for roll and
/// yaw (WPVASTRO.C reset branch).
const GYROADJ: [(i64, i64); 3] = [(-2047, 2048), (-2048, 2047), (-2047, 2048)];

/// A sequence of exactly N integers, item i within `ranges[i]` (messages as [`int_seq`]'s).
fn int_seq_each<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, ranges: &[(i64, i64); N]) -> PyResult<[i64; N]> {
    let next = std::cell::Cell::new(0usize);
    seq_of(obj, name, Values::Integers, |item, item_name| {
        // seq_of converts items 0..N in order, once each, after checking the length
        let i = next.replace(next.get() + 1).min(N - 1);
        int_in(item, item_name, ranges[i].0, ranges[i].1)
    })
}

fn output_from_dict(fields: &Bound<'_, PyAny>) -> PyResult<PyOutput> {
    let d = fields.cast::<PyDict>().map_err(|_| err(format!("fields must be a dict, got {}", type_name(fields))))?;
    no_unknown_keys(d, "fields", &FIELDS)?;
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> { d.get_item(key)?.ok_or_else(|| err(format!("fields has no {key:?} entry"))) };
    let key = |k: &str| format!("fields[{k:?}]");
    let ints = |k: &str, lo: i64, hi: i64| -> PyResult<i64> { int_in(&get(k)?, &|| key(k), lo, hi) };
    let float = |k: &str| -> PyResult<f64> { float_in(&get(k)?, &|| key(k)) };
    fn i32s<const N: usize>(v: [i64; N]) -> [i32; N] {
        v.map(|x| x as i32)
    }
    // Ranges a cycle can produce (SPEC §3): terms within the ±15 clamp, gyros 12 bits, adjusted
    // gauges each in its PGAUGE range, sums within ±200, and γc within ±180°, βc within ±90° (q2 ≥ 0), θe
    // within 0..180° as the listing converts them, with its π = 3.14159: a half turn fl(π)
    // reads 180.00015203962414°, so the bounds are fl(π) and fl(π/2) converted the same way.
    let term = Profile::thesis().term_limit as i64;
    let deg = |rad: f64| rad * 180.0 / Profile::thesis().pi;
    let (half_turn, quarter_turn) = (deg(std::f64::consts::PI), deg(std::f64::consts::FRAC_PI_2));
    let within = |name: String, v: f64, lo: f64, hi: f64| -> PyResult<f64> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(err(format!("{name} = {} is outside {}..{}", Num(v), Num(lo), Num(hi))))
        }
    };
    let angle = |k: &str, lo: f64, hi: f64| -> PyResult<f64> { within(key(k), float(k)?, lo, hi) };
    let esum = || -> PyResult<[f64; 2]> {
        let v = float_seq::<2>(&get("esum")?, &key("esum"))?;
        let lim = Profile::thesis().esum_limit;
        for (i, x) in v.iter().enumerate() {
            within(format!("{}[{i}]", key("esum")), *x, -lim, lim)?;
        }
        Ok(v)
    };
    let axis = || -> PyResult<[f64; 3]> {
        let k = float_seq::<3>(&get("k")?, &key("k"))?;
        match k.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(err(format!("{}[{i}] = {} is not finite", key("k"), k[i]))),
            None => Ok(k),
        }
    };
    let flag = |k: &str| -> PyResult<bool> {
        Ok(get(k)?.cast::<PyBool>().map_err(|_| err(format!("{} must be True or False", key(k))))?.is_true())
    };
    // field by field in FIELDS' order (the reference's too), so both name the same first bad one
    let inner = CycleOutput {
        motors: int_seq::<8>(&get("motors")?, &key("motors"), -15, 15)?.map(|v| v as i8),
        signs: ints("signs", 0, 255)? as u8,
        flips: ints("flips", 0, 255)? as u8,
        reversal: flag("reversal")?,
        port_words: u8s(int_seq::<5>(&get("port_words")?, &key("port_words"), 0, 255)?),
        zero_step_ports: match get("zero_step_ports")? {
            zs if zs.is_none() => None,
            zs => Some(u8s(int_seq::<5>(&zs, &key("zero_step_ports"), 0, 255)?)),
        },
        roll: angle("roll", -half_turn, half_turn)?,
        pitch: angle("pitch", -quarter_turn, quarter_turn)?,
        theta_e: angle("theta_e", 0.0, half_turn)?,
        k: axis()?,
        prop: i32s(int_seq::<3>(&get("prop")?, &key("prop"), -term, term)?),
        deriv: i32s(int_seq::<3>(&get("deriv")?, &key("deriv"), -term, term)?),
        integ: i32s(int_seq::<2>(&get("integ")?, &key("integ"), -term, term)?),
        depth: i32s(int_seq::<3>(&get("depth")?, &key("depth"), -term, term)?),
        esum: esum()?,
        pgauge: i32s(int_seq_each(&get("pgauge")?, &key("pgauge"), &PGAUGE)?),
        gyros: i32s(int_seq::<3>(&get("gyros")?, &key("gyros"), 0, 4095)?),
    };
    consistent(&inner)?;
    Ok(PyOutput { inner })
}

/// The checks across fields that hold for every cycle (JetSelect, FireMotors and EngageMotors
/// as `Controller::step` runs them, power off and reset included), in the order of the field
/// each names, as the reference's `state._consistent`: signs are motors' direction bits
/// (`saturate`: a bit is set exactly where the sum, and so the motor, is negative; power off
/// and reset give zeros and 0); `reversal` is `flips != 0`; the port words are EngageMotors'
/// packing of the magnitudes and signs; a zero step is there exactly on a reversal, the
/// flipped motors at 0 with the new direction bits. (`flips` itself is `signs ^ OldSigns`,
/// any byte: OldSigns survives power off, so nothing here bounds it.)
fn consistent(o: &CycleOutput) -> PyResult<()> {
    let key = |k: &str| format!("fields[{k:?}]");
    let shown = |b: bool| if b { "True" } else { "False" };
    let words = |w: &[u8; 5]| format!("({}, {}, {}, {}, {})", w[0], w[1], w[2], w[3], w[4]);
    let signs = o.motors.iter().enumerate().fold(0u8, |a, (i, &m)| a | (u8::from(m < 0) << i));
    if o.signs != signs {
        return Err(err(format!(
            "{} = {} disagrees with {} (a bit is set exactly where a motor is negative: {signs})",
            key("signs"),
            o.signs,
            key("motors")
        )));
    }
    if o.reversal != (o.flips != 0) {
        return Err(err(format!("{} = {} disagrees with {} = {} (a reversal is flips != 0)", key("reversal"), shown(o.reversal), key("flips"), o.flips)));
    }
    let mags = o.motors.map(|m| m.unsigned_abs());
    let ports = crate::controller::mixer::port_words(&mags, o.signs);
    if o.port_words != ports {
        return Err(err(format!(
            "{} = {} disagrees with {} (EngageMotors packs them as {})",
            key("port_words"),
            words(&o.port_words),
            key("motors"),
            words(&ports)
        )));
    }
    let mut flipped_off = mags;
    for (i, m) in flipped_off.iter_mut().enumerate() {
        if o.flips & (1 << i) != 0 {
            *m = 0;
        }
    }
    let zero = crate::controller::mixer::port_words(&flipped_off, o.signs);
    match (o.reversal, o.zero_step_ports) {
        (true, None) => Err(err(format!("{} = None disagrees with {} = True (a reversal sends its zero step first)", key("zero_step_ports"), key("reversal")))),
        (false, Some(z)) => Err(err(format!("{} = {} disagrees with {} = False (only a reversal has a zero step)", key("zero_step_ports"), words(&z), key("reversal")))),
        (true, Some(z)) if z != zero => Err(err(format!(
            "{} = {} disagrees with {} and {} (the flipped motors at 0: {})",
            key("zero_step_ports"),
            words(&z),
            key("motors"),
            key("flips"),
            words(&zero)
        ))),
        _ => Ok(()),
    }
}

const FIELDS: [&str; 17] = [
    "motors",
    "signs",
    "flips",
    "reversal",
    "port_words",
    "zero_step_ports",
    "roll",
    "pitch",
    "theta_e",
    "k",
    "prop",
    "deriv",
    "integ",
    "depth",
    "esum",
    "pgauge",
    "gyros",
];

// ---------------------------------------------------------------------------------------
// Controller
// ---------------------------------------------------------------------------------------

/// Thesis-profile controller (Table 5.2.1 gains), one vehicle's flight-software state.
///
/// The state sits behind a lock, so a call that finds it held (a `step_batch` of this
/// controller in another thread) gets a ValueError rather than pyo3's bare RuntimeError.
#[pyclass(name = "Controller", module = "astro_core", frozen)]
pub struct PyController {
    inner: Mutex<Controller>,
}

impl PyController {
    fn wrap(c: Controller) -> Self {
        PyController { inner: Mutex::new(c) }
    }

    fn state(&self) -> PyResult<MutexGuard<'_, Controller>> {
        lock(&self.inner, "the Controller")
    }
}

fn gains_arg(
    current: Gains,
    p: Option<&Bound<'_, PyAny>>,
    d: Option<&Bound<'_, PyAny>>,
    i: Option<&Bound<'_, PyAny>>,
    depth: Option<&Bound<'_, PyAny>>,
) -> PyResult<Gains> {
    let mut g = current;
    // all validated before the caller applies any
    if let Some(o) = p.filter(|o| !o.is_none()) {
        g.p = u8s(int_seq::<3>(o, "p", 0, 255)?);
    }
    if let Some(o) = d.filter(|o| !o.is_none()) {
        g.d = u8s(int_seq::<3>(o, "d", 0, 255)?);
    }
    if let Some(o) = i.filter(|o| !o.is_none()) {
        g.i = u8s(int_seq::<2>(o, "i", 0, 255)?);
    }
    if let Some(o) = depth.filter(|o| !o.is_none()) {
        g.depth = u8s(int_seq::<3>(o, "depth", 0, 255)?);
    }
    Ok(g)
}

fn panel_arg(panel: &Bound<'_, PyAny>) -> PyResult<u8> {
    Ok(int_in(panel, &|| "panel".into(), 0, 255)? as u8)
}

fn euler_args(roll: &Bound<'_, PyAny>, pitch: &Bound<'_, PyAny>) -> PyResult<(i32, i32)> {
    let r = int_in(roll, &|| "roll".into(), -255, 255)? as i32;
    let p = int_in(pitch, &|| "pitch".into(), -255, 255)? as i32;
    Ok((r, p))
}

fn gains_dict<'py>(py: Python<'py>, g: &Gains) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("p", tuple(py, &g.p)?)?;
    d.set_item("d", tuple(py, &g.d)?)?;
    d.set_item("i", tuple(py, &g.i)?)?;
    d.set_item("depth", tuple(py, &g.depth)?)?;
    Ok(d)
}

fn state_dict<'py>(py: Python<'py>, s: &ControllerState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    // the dict names the profile, so it must be the named one exactly
    if s.profile != Profile::thesis() {
        return Err(err(format!("the {:?} profile has changed constants; only the thesis profile is saved by name", s.profile.name)));
    }
    d.set_item("profile", s.profile.name)?;
    d.set_item("gains", gains_dict(py, &s.gains)?)?;
    d.set_item("panel", s.panel)?;
    d.set_item("desired", (s.desired.0, s.desired.1))?;
    d.set_item("esum", tuple(py, &s.esum)?)?;
    d.set_item("ddepth", s.ddepth)?;
    d.set_item("pgadj", tuple(py, &s.zeros.pgadj)?)?;
    d.set_item("gyroadj", tuple(py, &s.zeros.gyroadj)?)?;
    d.set_item("last_pgauge", s.last_pgauge.map(|g| tuple(py, &g)).transpose()?)?;
    d.set_item("capture_pending", s.capture_pending)?;
    d.set_item("old_signs", s.old_signs)?;
    Ok(d)
}

/// The entries of a `Controller.__getstate__` dict (`state_dict`), in its order.
const STATE_KEYS: [&str; 11] =
    ["profile", "gains", "panel", "desired", "esum", "ddepth", "pgadj", "gyroadj", "last_pgauge", "capture_pending", "old_signs"];

/// A number (float or int, not a bool), as a float.
fn float_in(obj: &Bound<'_, PyAny>, name: &dyn Fn() -> String) -> PyResult<f64> {
    if obj.is_instance_of::<PyBool>() {
        return Err(err(format!("{} = {} is not a number", name(), repr(obj))));
    }
    obj.extract::<f64>().map_err(|e| or_msg(obj.py(), e, || format!("{} = {} is not a number", name(), repr(obj))))
}

/// A controller from a dict made by `Controller.__getstate__`; `name` prefixes messages.
fn controller_from_dict(state: &Bound<'_, PyAny>, name: &str) -> PyResult<Controller> {
    let d = state.cast::<PyDict>().map_err(|_| err(format!("{name} must be a dict, got {}", type_name(state))))?;
    no_unknown_keys(d, name, &STATE_KEYS)?;
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?.ok_or_else(|| err(format!("{name} has no {key:?} entry")))
    };
    let profile: String = get("profile")?
        .extract()
        .map_err(|_| err(format!("{name}[\"profile\"] must be a profile name")))?;
    let profile = match profile.as_str() {
        "thesis" => Profile::thesis(),
        other => return Err(err(format!("{name}.profile = {other:?} is not known (known: thesis)"))),
    };
    let gd = get("gains")?;
    let g = gd.cast::<PyDict>().map_err(|_| err(format!("{name}[\"gains\"] must be a dict")))?;
    no_unknown_keys(g, &format!("{name}[\"gains\"]"), &["p", "d", "i", "depth"])?;
    let gain = |k: &str| -> PyResult<Bound<'_, PyAny>> { g.get_item(k)?.ok_or_else(|| err(format!("{name}[\"gains\"] has no {k:?} entry"))) };
    let gains = Gains {
        p: u8s(int_seq::<3>(&gain("p")?, &format!("{name}.gains.p"), 0, 255)?),
        d: u8s(int_seq::<3>(&gain("d")?, &format!("{name}.gains.d"), 0, 255)?),
        i: u8s(int_seq::<2>(&gain("i")?, &format!("{name}.gains.i"), 0, 255)?),
        depth: u8s(int_seq::<3>(&gain("depth")?, &format!("{name}.gains.depth"), 0, 255)?),
    };
    let desired = float_seq::<2>(&get("desired")?, &format!("{name}.desired"))?;
    let last = get("last_pgauge")?;
    let s = ControllerState {
        profile,
        gains,
        panel: int_in(&get("panel")?, &|| format!("{name}.panel"), 0, 255)? as u8,
        desired: (desired[0], desired[1]),
        esum: float_seq::<2>(&get("esum")?, &format!("{name}.esum"))?,
        ddepth: int_in(&get("ddepth")?, &|| format!("{name}.ddepth"), DDEPTH.0, DDEPTH.1)?,
        zeros: Zeros {
            pgadj: int_seq_each(&get("pgadj")?, &format!("{name}.pgadj"), &PGADJ)?.map(|v| v as i32),
            gyroadj: int_seq_each(&get("gyroadj")?, &format!("{name}.gyroadj"), &GYROADJ)?.map(|v| v as i32),
        },
        last_pgauge: if last.is_none() {
            None
        } else {
            Some(int_seq_each(&last, &format!("{name}.last_pgauge"), &PGAUGE)?.map(|v| v as i32))
        },
        capture_pending: get("capture_pending")?
            .cast::<PyBool>()
            .map_err(|_| err(format!("{name}.capture_pending must be True or False")))?
            .is_true(),
        old_signs: int_in(&get("old_signs")?, &|| format!("{name}.old_signs"), 0, 255)? as u8,
    };
    Controller::from_state(s).map_err(|m| err(format!("{name}: {m}")))
}

#[pymethods]
impl PyController {
    /// A controller at start-up: thesis profile, panel 0, desired (0°, 0°).
    #[new]
    fn new() -> Self {
        PyController::wrap(Controller::new(Profile::thesis()))
    }

    /// Replace the gains of the terms given (ints 0..255; None keeps a term's gains).
    #[pyo3(signature = (p=None, d=None, i=None, depth=None))]
    fn set_gains(
        &self,
        p: Option<&Bound<'_, PyAny>>,
        d: Option<&Bound<'_, PyAny>>,
        i: Option<&Bound<'_, PyAny>>,
        depth: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let current = self.state()?.gains();
        // validated without the lock: a user's __index__ may run Python code
        let g = gains_arg(current, p, d, i, depth)?;
        self.state()?.set_gains(g);
        Ok(())
    }

    /// RX_SPanel: the switch byte 0..255 (SPEC §3).
    fn set_panel(&self, panel: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = panel_arg(panel)?;
        self.state()?.set_panel(v);
        Ok(())
    }

    /// RX_Euler: desired roll and pitch, integer degrees −255..255; clears the integral sums.
    fn set_euler(&self, roll: &Bound<'_, PyAny>, pitch: &Bound<'_, PyAny>) -> PyResult<()> {
        let (r, p) = euler_args(roll, pitch)?;
        self.state()?.set_euler(r, p);
        Ok(())
    }

    /// One cycle on a raw sample (gauges: 4 counts, gyros: 3 counts, thc/rhc: 3 bytes).
    #[pyo3(signature = (gauges, gyros, thc=None, rhc=None))]
    fn step(
        &self,
        gauges: &Bound<'_, PyAny>,
        gyros: &Bound<'_, PyAny>,
        thc: Option<&Bound<'_, PyAny>>,
        rhc: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyOutput> {
        let raw = raw_input(gauges, gyros, thc, rhc)?;
        Ok(PyOutput { inner: self.state()?.step(&raw) })
    }

    /// An independent copy of this controller's whole state.
    fn copy(&self) -> PyResult<Self> {
        Ok(PyController::wrap(self.state()?.clone()))
    }

    fn __copy__(&self) -> PyResult<Self> {
        self.copy()
    }

    fn __deepcopy__(&self, memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        let _ = memo; // the state holds no Python objects
        self.copy()
    }

    /// The whole state as a dict of plain values (what pickling saves).
    fn __getstate__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.state()?.state();
        state_dict(py, &s)
    }

    /// Pickling, every protocol (0 and 1 too): a fresh Controller given `__getstate__()`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (), Bound<'py, PyDict>)> {
        let state = state_dict(slf.py(), &slf.get().state()?.state())?;
        Ok((slf.get_type().into_any(), (), state))
    }

    /// Restore a state saved by `__getstate__` (every entry checked first).
    fn __setstate__(&self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        let c = controller_from_dict(state, "state")?;
        *self.state()? = c;
        Ok(())
    }

    /// The switch byte.
    #[getter]
    fn panel(&self) -> PyResult<u8> {
        Ok(self.state()?.panel())
    }
    /// Integral sums roll, pitch, degree-seconds.
    #[getter]
    fn esum<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let e = self.state()?.esum();
        tuple(py, &e)
    }
    /// Hold depth (ddepth), mean gauge counts, integer-valued.
    #[getter]
    fn hold_depth(&self) -> PyResult<f64> {
        Ok(self.state()?.hold_depth() as f64)
    }
    /// Gauge adjusts, counts: (1 to 2, 4 to 3, 2 to 3).
    #[getter]
    fn pgadj<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let z = self.state()?.zeros();
        tuple(py, &z.pgadj)
    }
    /// Gyro zero offsets roll, pitch, yaw, counts.
    #[getter]
    fn gyroadj<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let z = self.state()?.zeros();
        tuple(py, &z.gyroadj)
    }
    /// Gains as a fresh dict {"p": 3, "d": 3, "i": 2, "depth": 3} of int tuples.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.state()?.gains();
        gains_dict(py, &g)
    }
    /// Profile name ("thesis").
    #[getter]
    fn profile(&self) -> PyResult<&'static str> {
        Ok(self.state()?.profile().name)
    }

    fn __repr__(&self) -> String {
        match self.state() {
            Ok(c) => format!("Controller(profile={:?}, panel=0x{:02X})", c.profile().name, c.panel()),
            Err(_) => "Controller(<in use>)".into(),
        }
    }
}

/// Module-level form of `Controller.step` (same arguments and units).
#[pyfunction]
#[pyo3(signature = (ctl, gauges, gyros, thc=None, rhc=None))]
fn step(
    ctl: &Bound<'_, PyAny>,
    gauges: &Bound<'_, PyAny>,
    gyros: &Bound<'_, PyAny>,
    thc: Option<&Bound<'_, PyAny>>,
    rhc: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyOutput> {
    let c = ctl
        .cast::<PyController>()
        .map_err(|_| err(format!("ctl must be an astro_core.Controller, got {}", type_name(ctl))))?;
    let raw = raw_input(gauges, gyros, thc, rhc)?;
    let mut c = lock(&c.get().inner, "ctl")?;
    Ok(PyOutput { inner: c.step(&raw) })
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

// ---------------------------------------------------------------------------------------
// Batch inputs and outputs
// ---------------------------------------------------------------------------------------

/// A float array of counts is taken as integers only if every value is whole, finite and in
/// lo..=hi (as `int_in` takes a float); else ValueError naming the first bad element.
fn whole_counts(np: &Bound<'_, PyModule>, arr: &Bound<'_, PyAny>, name: &str, cols: usize, lo: i64, hi: i64) -> PyResult<()> {
    let flat = arr.call_method0("ravel")?;
    let finite = np.call_method1("isfinite", (&flat,))?;
    let trunc = np.call_method1("trunc", (&flat,))?;
    let whole = np.call_method1("logical_and", (&finite, np.call_method1("equal", (&flat, &trunc))?))?;
    let inside = np.call_method1("logical_and", (np.call_method1("greater_equal", (&flat, lo))?, np.call_method1("less_equal", (&flat, hi))?))?;
    let ok = np.call_method1("logical_and", (&whole, &inside))?;
    if ok.call_method0("all")?.extract::<bool>()? {
        return Ok(());
    }
    let idx: usize = np.call_method1("argmin", (&ok,))?.extract()?;
    let v: f64 = flat.get_item(idx)?.extract()?;
    let what = if whole.get_item(idx)?.extract::<bool>()? { format!("is outside {lo}..{hi}") } else { "is not an integer".into() };
    Err(err(format!("{name}[{}, {}] = {} {what}", idx / cols, idx % cols, float_repr(np.py(), v))))
}

/// A numpy masked array with a masked element is refused, naming the first one (as the
/// reference, which reads `masked` as the value, names it): numpy's conversion would drop
/// the mask and step on the hidden value.
fn masked(np: &Bound<'_, PyModule>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let ma = np.getattr("ma")?;
    if !ma.call_method1("isMaskedArray", (obj,))?.is_truthy()? {
        return Ok(());
    }
    let mask = ma.call_method1("getmaskarray", (obj,))?;
    if !mask.call_method0("any")?.is_truthy()? {
        return Ok(());
    }
    let first: Vec<usize> = np.call_method1("argwhere", (&mask,))?.get_item(0)?.call_method0("tolist")?.extract()?;
    let at = match first.as_slice() {
        [j, i] => format!("[{j}, {i}]"),
        idx => format!("[{}]", idx.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", ")),
    };
    Err(err(format!("{name}{at} = masked is not an integer")))
}

/// An (N, cols) array of integers in lo..=hi, as contiguous i64: integer dtypes, or floats
/// with whole values (`whole_counts`); bools, NaN, 2048.5 and objects refused.
fn int_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
    cols: usize,
    lo: i64,
    hi: i64,
) -> PyResult<PyReadonlyArray2<'py, i64>> {
    let np = py.import("numpy")?;
    let shape_of = || format!("an integer array of shape (N, {cols})");
    if obj.is_none() {
        return Err(err(format!("{name} is required: {}, got None", shape_of())));
    }
    masked(&np, obj, name)?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| or_msg(py, e, || format!("{name} must be an integer array of shape (N, {cols}), got {}", repr(obj))))?;
    let size: usize = arr.getattr("size")?.extract()?;
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    let arr = if size == 0 && ndim == 1 {
        // an empty list arrives as float64 of shape (0,): zero rows is a valid batch
        np.call_method1("zeros", ((0usize, cols), np.getattr("int64")?))?
    } else {
        arr
    };
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    // bool ("b") is refused as `step` refuses True for a count; floats must hold whole values
    if !matches!(kind.as_str(), "i" | "u" | "f" | "O") {
        let dt = repr(&arr.getattr("dtype")?);
        return Err(err(format!("{name} must be an integer array of shape (N, {cols}), got dtype {dt}")));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != cols {
        let got = match shape.as_slice() {
            [n] => format!("({n},)"),
            dims => format!("({})", dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
        };
        return Err(err(format!("{name} must have shape (N, {cols}), got shape {got}")));
    }
    if kind == "O" {
        // Python objects (an int beyond 64 bits, a None in a row): each read as `step` reads
        // one, so the message names the element and says what it is
        let items = arr.call_method0("ravel")?.call_method0("tolist")?;
        let mut vals = Vec::with_capacity(shape[0] * cols);
        for (idx, item) in items.try_iter()?.enumerate() {
            vals.push(int_in(&item?, &|| format!("{name}[{}, {}]", idx / cols, idx % cols), lo, hi)?);
        }
        return Ok(PyArray1::from_vec(py, vals).reshape([shape[0], cols])?.readonly());
    }
    if kind == "f" {
        whole_counts(&np, &arr, name, cols, lo, hi)?;
    }
    let int64 = np.getattr("int64")?;
    let conv = np.call_method1("ascontiguousarray", (&arr, int64));
    // numpy's MemoryError (a huge broadcast view made contiguous) is not a value error
    let conv = conv.map_err(|e| if e.is_instance_of::<PyMemoryError>(py) { e } else { err(format!("{name} values do not fit a 64-bit integer")) })?;
    // uint64 values above i64::MAX wrap in the conversion; they are caught as out of range
    // by comparing with the original maximum below.
    if kind == "u" && shape[0] > 0 {
        let mx: u64 = arr.call_method0("max")?.extract()?;
        if mx > hi as u64 {
            return Err(err(format!("{name} has a value {mx} outside {lo}..{hi}")));
        }
    }
    let ro: PyReadonlyArray2<'py, i64> = conv
        .extract()
        .map_err(|_| err(format!("{name} could not be read as an (N, {cols}) integer array")))?;
    let s = ro.as_slice().map_err(|_| err(format!("{name} is not contiguous")))?;
    // Every range here is 0..2^k−1: a value is outside it iff it has a bit above bit k−1 (a
    // negative one has the sign bit), so one OR over the array (vectorised) clears it; the
    // loop below then only runs to name the first bad element.
    if lo == 0 && hi & (hi + 1) == 0 && s.iter().fold(0u64, |a, &v| a | v as u64) <= hi as u64 {
        return Ok(ro);
    }
    for (idx, &v) in s.iter().enumerate() {
        if v < lo || v > hi {
            return Err(err(format!("{name}[{}, {}] = {v} is outside {lo}..{hi}", idx / cols, idx % cols)));
        }
    }
    Ok(ro)
}

/// Column buffers for N cycles; only the fields in `want` (bit i = FIELDS[i]) are kept.
/// Each buffer is allocated at its final length and row j written in place (no per-row
/// capacity checks or length updates); `into_dict` hands the buffers to numpy without a copy.
struct Batch {
    n: usize,
    want: u32,
    /// Rows written so far.
    j: usize,
    motors: Vec<i8>,
    signs: Vec<u8>,
    flips: Vec<u8>,
    reversal: Vec<bool>,
    port_words: Vec<u8>,
    zero_step_ports: Vec<u8>,
    roll: Vec<f64>,
    pitch: Vec<f64>,
    theta_e: Vec<f64>,
    k: Vec<f64>,
    prop: Vec<i8>,
    deriv: Vec<i8>,
    integ: Vec<i8>,
    depth: Vec<i8>,
    esum: Vec<f64>,
    pgauge: Vec<i32>,
    gyros: Vec<i32>,
}

const ALL_FIELDS: u32 = (1 << FIELDS.len()) - 1;

/// The `fields` argument of the batch calls: None = all, else a sequence of Output field names.
fn fields_arg(fields: Option<&Bound<'_, PyAny>>) -> PyResult<u32> {
    let Some(f) = fields.filter(|o| !o.is_none()) else {
        return Ok(ALL_FIELDS);
    };
    if f.is_instance_of::<pyo3::types::PyString>() {
        return Err(err(format!("fields must be a sequence of field names, got {}", repr(f))));
    }
    let iter = f.try_iter().map_err(|_| err(format!("fields must be a sequence of field names, got {}", repr(f))))?;
    let mut want = 0u32;
    for item in iter {
        let item = item?;
        let name: String = item
            .extract()
            .map_err(|_| err(format!("fields entries must be strings, got {}", repr(&item))))?;
        match FIELDS.iter().position(|&n| n == name) {
            Some(i) => want |= 1 << i,
            None => return Err(err(format!("fields: unknown field {} (known: {})", repr(&item), FIELDS.join(", ")))),
        }
    }
    Ok(want)
}

/// Row j of a C-column buffer.
#[inline]
fn row_of<T: Copy, const C: usize>(v: &mut [T], j: usize, x: &[T; C]) {
    v[C * j..C * j + C].copy_from_slice(x);
}

/// Terms are clamped to ±15 (profile term_limit), so int8 holds them.
#[inline]
fn i8s<const C: usize>(x: &[i32; C]) -> [i8; C] {
    x.map(|v| v as i8)
}

/// Element types of the output columns: all-zero bytes are a valid value of each (0, false,
/// 0.0), so a column can come from the allocator already zeroed.
trait Zeroable: Copy {}
impl Zeroable for i8 {}
impl Zeroable for u8 {}
impl Zeroable for bool {}
impl Zeroable for i32 {}
impl Zeroable for f64 {}

/// A zeroed column of `len` values, or None if the memory is not there. `vec![0; len]`
/// aborts the process on allocation failure, which would take the interpreter down on a
/// valid (only too large) batch; this lets the caller raise MemoryError instead. The zeroed
/// allocation (calloc) also leaves fresh pages untouched until a row is written.
fn zeroed<T: Zeroable>(len: usize) -> Option<Vec<T>> {
    let layout = std::alloc::Layout::array::<T>(len).ok()?;
    if layout.size() == 0 {
        return Some(Vec::new());
    }
    // SAFETY: the layout has a non-zero size; the pointer, if not null, is a zeroed
    // allocation of `len` values of T from the global allocator with exactly the layout Vec
    // uses for capacity `len`, and all-zero bytes are a valid T (Zeroable).
    unsafe {
        let ptr = std::alloc::alloc_zeroed(layout) as *mut T;
        (!ptr.is_null()).then(|| Vec::from_raw_parts(ptr, len, len))
    }
}

impl Batch {
    /// Buffers for `n` rows of the fields in `want`, or MemoryError naming the batch.
    fn with_capacity(n: usize, want: u32) -> PyResult<Self> {
        fn buf<T: Zeroable>(want: u32, i: usize, per: usize, n: usize, short: &mut Option<&str>) -> Vec<T> {
            if want & (1 << i) == 0 || short.is_some() {
                return Vec::new();
            }
            per.checked_mul(n).and_then(zeroed).unwrap_or_else(|| {
                *short = Some(FIELDS[i]);
                Vec::new()
            })
        }
        let mut short = None;
        let sh = &mut short;
        let b = Batch {
            n,
            want,
            j: 0,
            motors: buf(want, 0, 8, n, sh),
            signs: buf(want, 1, 1, n, sh),
            flips: buf(want, 2, 1, n, sh),
            reversal: buf(want, 3, 1, n, sh),
            port_words: buf(want, 4, 5, n, sh),
            zero_step_ports: buf(want, 5, 5, n, sh),
            roll: buf(want, 6, 1, n, sh),
            pitch: buf(want, 7, 1, n, sh),
            theta_e: buf(want, 8, 1, n, sh),
            k: buf(want, 9, 3, n, sh),
            prop: buf(want, 10, 3, n, sh),
            deriv: buf(want, 11, 3, n, sh),
            integ: buf(want, 12, 2, n, sh),
            depth: buf(want, 13, 3, n, sh),
            esum: buf(want, 14, 2, n, sh),
            pgauge: buf(want, 15, 4, n, sh),
            gyros: buf(want, 16, 3, n, sh),
        };
        match short {
            None => Ok(b),
            Some(field) => Err(PyMemoryError::new_err(format!(
                "a batch of {n} rows does not fit in memory (the {field} output); pass fewer rows, or fields=[...] to keep fewer outputs"
            ))),
        }
    }

    #[inline]
    fn push(&mut self, o: &CycleOutput) {
        let (w, j) = (self.want, self.j);
        self.j += 1;
        let on = |i: u32| w & (1 << i) != 0;
        if on(0) {
            row_of(&mut self.motors, j, &o.motors);
        }
        if on(1) {
            self.signs[j] = o.signs;
        }
        if on(2) {
            self.flips[j] = o.flips;
        }
        if on(3) {
            self.reversal[j] = o.reversal;
        }
        if on(4) {
            row_of(&mut self.port_words, j, &o.port_words);
        }
        if on(5) {
            row_of(&mut self.zero_step_ports, j, &o.zero_step_ports.unwrap_or([0; 5]));
        }
        if on(6) {
            self.roll[j] = o.roll;
        }
        if on(7) {
            self.pitch[j] = o.pitch;
        }
        if on(8) {
            self.theta_e[j] = o.theta_e;
        }
        if on(9) {
            row_of(&mut self.k, j, &o.k);
        }
        if on(10) {
            row_of(&mut self.prop, j, &i8s(&o.prop));
        }
        if on(11) {
            row_of(&mut self.deriv, j, &i8s(&o.deriv));
        }
        if on(12) {
            row_of(&mut self.integ, j, &i8s(&o.integ));
        }
        if on(13) {
            row_of(&mut self.depth, j, &i8s(&o.depth));
        }
        if on(14) {
            row_of(&mut self.esum, j, &o.esum);
        }
        if on(15) {
            row_of(&mut self.pgauge, j, &o.pgauge);
        }
        if on(16) {
            row_of(&mut self.gyros, j, &o.gyros);
        }
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        fn put<'py, T: numpy::Element>(
            py: Python<'py>,
            d: &Bound<'py, PyDict>,
            name: &str,
            v: Vec<T>,
            n: usize,
            cols: usize,
        ) -> PyResult<()> {
            let a = PyArray1::from_vec(py, v);
            if cols == 0 {
                d.set_item(name, a)
            } else {
                d.set_item(name, a.reshape([n, cols])?)
            }
        }
        let n = self.n;
        let w = self.want;
        let on = |i: u32| w & (1 << i) != 0;
        let d = PyDict::new(py);
        if on(0) {
            put(py, &d, "motors", self.motors, n, 8)?;
        }
        if on(1) {
            put(py, &d, "signs", self.signs, n, 0)?;
        }
        if on(2) {
            put(py, &d, "flips", self.flips, n, 0)?;
        }
        if on(3) {
            put(py, &d, "reversal", self.reversal, n, 0)?;
        }
        if on(4) {
            put(py, &d, "port_words", self.port_words, n, 5)?;
        }
        if on(5) {
            put(py, &d, "zero_step_ports", self.zero_step_ports, n, 5)?;
        }
        if on(6) {
            put(py, &d, "roll", self.roll, n, 0)?;
        }
        if on(7) {
            put(py, &d, "pitch", self.pitch, n, 0)?;
        }
        if on(8) {
            put(py, &d, "theta_e", self.theta_e, n, 0)?;
        }
        if on(9) {
            put(py, &d, "k", self.k, n, 3)?;
        }
        if on(10) {
            put(py, &d, "prop", self.prop, n, 3)?;
        }
        if on(11) {
            put(py, &d, "deriv", self.deriv, n, 3)?;
        }
        if on(12) {
            put(py, &d, "integ", self.integ, n, 2)?;
        }
        if on(13) {
            put(py, &d, "depth", self.depth, n, 3)?;
        }
        if on(14) {
            put(py, &d, "esum", self.esum, n, 2)?;
        }
        if on(15) {
            put(py, &d, "pgauge", self.pgauge, n, 4)?;
        }
        if on(16) {
            put(py, &d, "gyros", self.gyros, n, 3)?;
        }
        Ok(d)
    }
}

/// Validated batch inputs as flat slices (hand controllers None → centred).
struct BatchIn<'py> {
    n: usize,
    gauges: PyReadonlyArray2<'py, i64>,
    gyros: PyReadonlyArray2<'py, i64>,
    thc: Option<PyReadonlyArray2<'py, i64>>,
    rhc: Option<PyReadonlyArray2<'py, i64>>,
}

impl<'py> BatchIn<'py> {
    fn new(
        py: Python<'py>,
        gauges: &Bound<'py, PyAny>,
        gyros: &Bound<'py, PyAny>,
        thc: Option<&Bound<'py, PyAny>>,
        rhc: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let g = int_array(py, gauges, "gauges", 4, 0, 4095)?;
        let n = g.shape()[0];
        let r = int_array(py, gyros, "gyros", 3, 0, 4095)?;
        let opt = |o: Option<&Bound<'py, PyAny>>, name: &str| -> PyResult<Option<PyReadonlyArray2<'py, i64>>> {
            match o {
                Some(o) if !o.is_none() => Ok(Some(int_array(py, o, name, 3, 0, 255)?)),
                _ => Ok(None),
            }
        };
        let t = opt(thc, "thc")?;
        let h = opt(rhc, "rhc")?;
        for (name, rows) in [
            ("gyros", Some(r.shape()[0])),
            ("thc", t.as_ref().map(|a| a.shape()[0])),
            ("rhc", h.as_ref().map(|a| a.shape()[0])),
        ] {
            if let Some(m) = rows {
                if m != n {
                    return Err(err(format!("{name} has {m} rows but gauges has {n}")));
                }
            }
        }
        Ok(BatchIn { n, gauges: g, gyros: r, thc: t, rhc: h })
    }

    fn slices(&self) -> Slices<'_> {
        // contiguity was ensured by int_array
        Slices {
            gauges: self.gauges.as_slice().unwrap_or(&[]),
            gyros: self.gyros.as_slice().unwrap_or(&[]),
            thc: self.thc.as_ref().and_then(|a| a.as_slice().ok()),
            rhc: self.rhc.as_ref().and_then(|a| a.as_slice().ok()),
        }
    }
}

/// Rows converted at a time by the batch calls (a multiple of the core's block of 32).
const CHUNK: usize = 256;

#[derive(Clone, Copy)]
struct Slices<'a> {
    gauges: &'a [i64],
    gyros: &'a [i64],
    thc: Option<&'a [i64]>,
    rhc: Option<&'a [i64]>,
}

impl Slices<'_> {
    #[inline]
    fn row(&self, j: usize) -> RawInput {
        let g = &self.gauges[4 * j..4 * j + 4];
        let r = &self.gyros[3 * j..3 * j + 3];
        let hc = |s: Option<&[i64]>| match s {
            Some(s) => [s[3 * j] as u8, s[3 * j + 1] as u8, s[3 * j + 2] as u8],
            None => [0x80; 3],
        };
        RawInput {
            gauges: [g[0] as u16, g[1] as u16, g[2] as u16, g[3] as u16],
            gyros: [r[0] as u16, r[1] as u16, r[2] as u16],
            thc: hc(self.thc),
            rhc: hc(self.rhc),
        }
    }
}

/// Step one controller through N cycles. gauges (N, 4) and gyros (N, 3) raw counts 0..4095,
/// thc/rhc (N, 3) bytes 0..255 or None (centred). Returns a dict of numpy arrays named as the
/// Output fields, one row per cycle (zero_step_ports rows are zeros where reversal is False).
/// `fields` (a sequence of names) keeps only those arrays.
#[pyfunction]
#[pyo3(signature = (ctl, gauges, gyros, thc=None, rhc=None, fields=None))]
fn step_batch<'py>(
    py: Python<'py>,
    ctl: &Bound<'py, PyAny>,
    gauges: &Bound<'py, PyAny>,
    gyros: &Bound<'py, PyAny>,
    thc: Option<&Bound<'py, PyAny>>,
    rhc: Option<&Bound<'py, PyAny>>,
    fields: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = ctl
        .cast::<PyController>()
        .map_err(|_| err(format!("ctl must be an astro_core.Controller, got {}", type_name(ctl))))?;
    let input = BatchIn::new(py, gauges, gyros, thc, rhc)?;
    let want = fields_arg(fields)?;
    let mut guard = lock(&c.get().inner, "ctl")?;
    let mut work = guard.clone();
    let s = input.slices();
    let n = input.n;
    let mut b = Batch::with_capacity(n, want)?;
    let batch = py.detach(|| {
        // Rows are converted a chunk at a time into a buffer that stays in L1: a Vec of all N
        // (20 bytes each) would cost fresh pages, i.e. kernel page clearing, every call.
        let mut rows = [RawInput::default(); CHUNK];
        for start in (0..n).step_by(CHUNK) {
            let m = CHUNK.min(n - start);
            for (j, row) in rows[..m].iter_mut().enumerate() {
                *row = s.row(start + j);
            }
            work.step_many(&rows[..m], |o| b.push(o));
        }
        (b, work)
    });
    *guard = batch.1;
    batch.0.into_dict(py)
}

// ---------------------------------------------------------------------------------------
// Bank of independent controllers
// ---------------------------------------------------------------------------------------

/// M independent controllers stepped together, one cycle each, by `step_bank`.
#[pyclass(name = "ControllerBank", module = "astro_core", frozen)]
pub struct PyBank {
    ctls: Mutex<Vec<Controller>>,
}

impl PyBank {
    fn state(&self) -> PyResult<MutexGuard<'_, Vec<Controller>>> {
        lock(&self.ctls, "the ControllerBank")
    }

    /// Controller `index` of a bank of `m`.
    fn one(index: &Bound<'_, PyAny>, m: usize) -> PyResult<usize> {
        if m == 0 {
            return Err(err("index: the bank is empty".into()));
        }
        Ok(int_in(index, &|| "index".into(), 0, m as i64 - 1)? as usize)
    }

    /// The controllers again after arguments were read without the lock (user code in an
    /// `__index__` may have replaced the bank meanwhile): ValueError if its size changed.
    fn relock(&self, m: usize) -> PyResult<MutexGuard<'_, Vec<Controller>>> {
        let ctls = self.state()?;
        if ctls.len() != m {
            return Err(err("the ControllerBank changed while its arguments were read".into()));
        }
        Ok(ctls)
    }

    /// Every controller (index None) or only `index`.
    fn targets(index: Option<&Bound<'_, PyAny>>, m: usize) -> PyResult<std::ops::Range<usize>> {
        match index {
            Some(o) if !o.is_none() => {
                let i = PyBank::one(o, m)?;
                Ok(i..i + 1)
            }
            _ => Ok(0..m),
        }
    }
}

#[pymethods]
impl PyBank {
    /// `n` controllers at start-up (thesis profile), or copies of the given Controllers.
    #[new]
    #[pyo3(signature = (n=None, controllers=None))]
    fn new(n: Option<&Bound<'_, PyAny>>, controllers: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let n = n.filter(|o| !o.is_none());
        if let Some(cs) = controllers.filter(|o| !o.is_none()) {
            if n.is_some() {
                return Err(err("give n or controllers, not both".into()));
            }
            return Ok(PyBank { ctls: Mutex::new(controllers_of(cs, "controllers")?) });
        }
        let n = match n {
            Some(o) => int_in(o, &|| "n".into(), 0, 1_000_000)? as usize,
            None => return Err(err("n (number of controllers) or controllers is required".into())),
        };
        Ok(PyBank { ctls: Mutex::new(vec![Controller::new(Profile::thesis()); n]) })
    }

    fn __len__(&self) -> PyResult<usize> {
        Ok(self.state()?.len())
    }

    /// Pickling: an empty bank, then every controller's state (as `Controller.__getstate__`).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (usize,), Bound<'py, PyList>)> {
        let py = slf.py();
        let states = PyList::empty(py);
        for c in slf.get().state()?.iter() {
            states.append(state_dict(py, &c.state())?)?;
        }
        Ok((slf.get_type().into_any(), (0,), states))
    }

    /// Replace every controller by the states given (a list as `__reduce__` makes).
    fn __setstate__(&self, states: &Bound<'_, PyAny>) -> PyResult<()> {
        let list = states.cast::<PyList>().map_err(|_| err(format!("states must be a list, got {}", type_name(states))))?;
        let mut ctls = Vec::with_capacity(list.len());
        for (i, s) in list.iter().enumerate() {
            ctls.push(controller_from_dict(&s, &format!("states[{i}]"))?);
        }
        *self.state()? = ctls;
        Ok(())
    }

    /// Gains (ints 0..255; p, d, depth 3 each, i 2; None keeps a term's) for every
    /// controller, or only `index`.
    #[pyo3(signature = (p=None, d=None, i=None, depth=None, index=None))]
    fn set_gains(
        &self,
        p: Option<&Bound<'_, PyAny>>,
        d: Option<&Bound<'_, PyAny>>,
        i: Option<&Bound<'_, PyAny>>,
        depth: Option<&Bound<'_, PyAny>>,
        index: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        // every argument checked (outside the lock) before any controller changes
        // in argument order, and even for an empty bank, as set_panel's and set_euler's are;
        // the size first, so a gain's __index__ that changes the bank is caught by relock
        let m = self.state()?.len();
        gains_arg(Gains::thesis(), p, d, i, depth)?;
        let r = PyBank::targets(index, m)?;
        let current: Vec<Gains> = {
            let ctls = self.relock(m)?;
            r.clone().map(|j| ctls[j].gains()).collect()
        };
        let new = current.into_iter().map(|g| gains_arg(g, p, d, i, depth)).collect::<PyResult<Vec<_>>>()?;
        let mut ctls = self.relock(m)?;
        for (j, g) in r.zip(new) {
            ctls[j].set_gains(g);
        }
        Ok(())
    }

    /// Switch byte 0..255 (SPEC §3) for every controller, or only `index`.
    #[pyo3(signature = (panel, index=None))]
    fn set_panel(&self, panel: &Bound<'_, PyAny>, index: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let v = panel_arg(panel)?;
        let m = self.state()?.len();
        let r = PyBank::targets(index, m)?;
        let mut ctls = self.relock(m)?;
        for j in r {
            ctls[j].set_panel(v);
        }
        Ok(())
    }

    /// Desired roll and pitch, integer degrees −255..255, for every controller, or only
    /// `index`; clears their integral sums.
    #[pyo3(signature = (roll, pitch, index=None))]
    fn set_euler(&self, roll: &Bound<'_, PyAny>, pitch: &Bound<'_, PyAny>, index: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let (rr, p) = euler_args(roll, pitch)?;
        let m = self.state()?.len();
        let r = PyBank::targets(index, m)?;
        let mut ctls = self.relock(m)?;
        for j in r {
            ctls[j].set_euler(rr, p);
        }
        Ok(())
    }

    /// A copy of controller `index` (0..len−1) as a standalone Controller.
    fn controller(&self, index: &Bound<'_, PyAny>) -> PyResult<PyController> {
        let m = self.state()?.len();
        let i = PyBank::one(index, m)?;
        Ok(PyController::wrap(self.relock(m)?[i].clone()))
    }

    /// Step every controller one cycle: row j of each array feeds controller j.
    #[pyo3(signature = (gauges, gyros, thc=None, rhc=None, fields=None))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        gauges: &Bound<'py, PyAny>,
        gyros: &Bound<'py, PyAny>,
        thc: Option<&Bound<'py, PyAny>>,
        rhc: Option<&Bound<'py, PyAny>>,
        fields: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        // inputs first: converting them may run Python code, which must not find the bank locked
        let input = BatchIn::new(py, gauges, gyros, thc, rhc)?;
        let want = fields_arg(fields)?;
        let mut ctls = self.state()?;
        if input.n != ctls.len() {
            return Err(err(format!("gauges has {} rows but the bank has {} controllers", input.n, ctls.len())));
        }
        let s = input.slices();
        let ctls = &mut *ctls;
        let b = Batch::with_capacity(ctls.len(), want)?;
        let b = py.detach(|| bank_cycle(ctls, s, b));
        b.into_dict(py)
    }

    fn __repr__(&self) -> String {
        match self.state() {
            Ok(c) => format!("ControllerBank({} controllers)", c.len()),
            Err(_) => "ControllerBank(<in use>)".into(),
        }
    }
}

/// One cycle of each controller into `b` (allocated for `ctls.len()` rows).
fn bank_cycle(ctls: &mut [Controller], s: Slices<'_>, mut b: Batch) -> Batch {
    let n = ctls.len();
    let mut rows = [RawInput::default(); CHUNK];
    for start in (0..n).step_by(CHUNK) {
        let m = CHUNK.min(n - start);
        for (j, row) in rows[..m].iter_mut().enumerate() {
            *row = s.row(start + j);
        }
        crate::controller::step_each(&mut ctls[start..start + m], &rows[..m], |_, o| b.push(o));
    }
    b
}

/// Copies of the states of a ControllerBank or a sequence of Controllers (argument `name`).
fn controllers_of(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Controller>> {
    if let Ok(bank) = obj.cast::<PyBank>() {
        return Ok(bank.get().state()?.clone());
    }
    let mut out = Vec::new();
    for (i, c) in controller_items(obj, name)?.iter().enumerate() {
        out.push(lock(&c.get().inner, &format!("{name}[{i}]"))?.clone());
    }
    Ok(out)
}

/// The Controllers of a sequence (argument `name`), each checked to be one.
fn controller_items<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyController>>> {
    let py = obj.py();
    let msg = || format!("{name} must be a ControllerBank or a sequence of Controllers, got {}", type_name(obj));
    // a set's order is arbitrary, so row j would meet an arbitrary controller
    if unordered(obj) {
        return Err(err(msg()));
    }
    let iter = obj.try_iter().map_err(|e| or_msg(py, e, msg))?;
    let mut out = Vec::new();
    for (i, item) in iter.enumerate() {
        let item = item.map_err(|e| or_msg(py, e, msg))?;
        let c = item
            .cast_into::<PyController>()
            .map_err(|e| err(format!("{name}[{i}] must be an astro_core.Controller, got {}", type_name(&e.into_inner()))))?;
        out.push(c);
    }
    Ok(out)
}

/// Step many independent controllers one cycle each. `ctls` is a ControllerBank or a
/// sequence of Controllers (each updated in place); row j of gauges (M, 4), gyros (M, 3),
/// thc/rhc (M, 3) or None feeds controller j. Returns the same dict as `step_batch`.
#[pyfunction]
#[pyo3(signature = (ctls, gauges, gyros, thc=None, rhc=None, fields=None))]
fn step_bank<'py>(
    py: Python<'py>,
    ctls: &Bound<'py, PyAny>,
    gauges: &Bound<'py, PyAny>,
    gyros: &Bound<'py, PyAny>,
    thc: Option<&Bound<'py, PyAny>>,
    rhc: Option<&Bound<'py, PyAny>>,
    fields: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Ok(bank) = ctls.cast::<PyBank>() {
        return bank.get().step(py, gauges, gyros, thc, rhc, fields);
    }
    // A sequence of Controller objects: check everything, lock each (a duplicate finds its
    // own lock held), step copies, write back.
    let items = controller_items(ctls, "ctls")?;
    let input = BatchIn::new(py, gauges, gyros, thc, rhc)?;
    let want = fields_arg(fields)?;
    if input.n != items.len() {
        return Err(err(format!("gauges has {} rows but ctls has {} controllers", input.n, items.len())));
    }
    let mut guards = Vec::with_capacity(items.len());
    for (i, c) in items.iter().enumerate() {
        let g = c.get().inner.try_lock().map_err(|_| err(format!("ctls[{i}] appears more than once (or is in use)")))?;
        guards.push(g);
    }
    let mut work: Vec<Controller> = guards.iter().map(|g| (**g).clone()).collect();
    let s = input.slices();
    let b = Batch::with_capacity(work.len(), want)?;
    let b = py.detach(|| bank_cycle(&mut work, s, b));
    for (g, c) in guards.iter_mut().zip(work) {
        **g = c;
    }
    b.into_dict(py)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyController>()?;
    m.add_class::<PyOutput>()?;
    m.add_class::<PyBank>()?;
    m.add_function(wrap_pyfunction!(step, m)?)?;
    m.add_function(wrap_pyfunction!(step_batch, m)?)?;
    m.add_function(wrap_pyfunction!(step_bank, m)?)?;
    Ok(())
}

//! Python bindings of the plant simulator (docs/plant.md; stubs in the "# --- plant ---"
//! section of python/astro_core/__init__.pyi): `Plant`, `PlantReading`, `PlantTruth`,
//! `plant_param_table()`, `run_closed_loop()`.
//!
//! Every argument is checked before anything changes; bad input raises `ValueError` naming
//! it, and nothing panics across the boundary.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyTuple};

use crate::controller::Gains;
use crate::plant::divers::{Hold, Push};
use crate::plant::pool::Jet;
use crate::plant::runner::{self, Scenario, Trajectory};
use crate::plant::{check_motors, LeakBox, Params, Plant, PlantError, Reading, Truth, PARAM_TABLE};
use nalgebra::Vector3;

fn err(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

fn perr(e: PlantError) -> PyErr {
    err(e.to_string())
}

fn num(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let v: f64 = obj.extract().map_err(|_| err(format!("{name} must be a number, got {}", repr(obj))))?;
    if !v.is_finite() {
        return Err(err(format!("{name} = {v} must be finite")));
    }
    Ok(v)
}

fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr().map(|r| r.to_string()).unwrap_or_else(|_| "<unrepresentable>".into())
}

fn int(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<i64> {
    if obj.is_instance_of::<PyFloat>() {
        return Err(err(format!("{name} = {} is not an integer", repr(obj))));
    }
    let v: i64 = obj.extract().map_err(|_| err(format!("{name} = {} is not an integer in {lo}..{hi}", repr(obj))))?;
    if v < lo || v > hi {
        return Err(err(format!("{name} = {v} is outside {lo}..{hi}")));
    }
    Ok(v)
}

fn items<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let not_seq = || err(format!("{name} must be a sequence, got {}", repr(obj)));
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.is_instance_of::<PyDict>() {
        return Err(not_seq());
    }
    let it = obj.try_iter().map_err(|_| not_seq())?;
    it.collect::<PyResult<_>>().map_err(|_| not_seq())
}

fn nums<const N: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    let v = items(obj, name)?;
    if v.len() != N {
        return Err(err(format!("{name} must have {N} values, got {}", v.len())));
    }
    let mut out = [0.0; N];
    for (i, x) in v.iter().enumerate() {
        out[i] = num(x, &format!("{name}[{i}]"))?;
    }
    Ok(out)
}

fn ints<const N: usize>(obj: &Bound<'_, PyAny>, name: &str, lo: i64, hi: i64) -> PyResult<[i64; N]> {
    let v = items(obj, name)?;
    if v.len() != N {
        return Err(err(format!("{name} must have {N} values, got {}", v.len())));
    }
    let mut out = [0i64; N];
    for (i, x) in v.iter().enumerate() {
        out[i] = int(x, &format!("{name}[{i}]"), lo, hi)?;
    }
    Ok(out)
}

fn params_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Params> {
    let mut p = Params::default();
    if let Some(o) = obj {
        if o.is_none() {
            return Ok(p);
        }
        let d = o.cast::<PyDict>().map_err(|_| err(format!("params must be a dict, got {}", repr(o))))?;
        for (k, v) in d.iter() {
            let name: String = k.extract().map_err(|_| err(format!("params key {} is not a string", repr(&k))))?;
            let val = num(&v, &format!("params[{name:?}]"))?;
            p.set(&name, val).map_err(|e| err(e.to_string()))?;
        }
    }
    Ok(p)
}

fn leak_box(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<LeakBox> {
    let s: String = obj.extract().map_err(|_| err(format!("{name} must be 'control', 'camera' or 'battery'")))?;
    LeakBox::parse(&s).ok_or_else(|| err(format!("{name} = {s:?} is not 'control', 'camera' or 'battery'")))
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

/// The simulated ASTRO: `Plant(seed=0, params=None)`.
#[pyclass(module = "astro_core", name = "Plant")]
pub struct PyPlant {
    p: Plant,
}

/// A seed: a non-negative int below 2**64 (None = 0).
fn seed_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else { return Ok(0) };
    if obj.is_instance_of::<PyFloat>() {
        return Err(err(format!("seed = {} is not an integer", repr(obj))));
    }
    obj.extract::<u64>().map_err(|_| err(format!("seed = {} must be an integer in 0..2**64", repr(obj))))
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
        Ok(PyPlant { p: Plant::new(params_from(params)?, seed_of(seed)?) })
    }

    /// Fly `dt` s with `motors` (8 ints −15..15, LSX USX LPX UPX LY UY SZ PZ), then sample.
    fn step(&mut self, motors: &Bound<'_, PyAny>, dt: &Bound<'_, PyAny>) -> PyResult<PyReading> {
        let m = motors_of(motors)?;
        let dt = num(dt, "dt")?;
        Ok(PyReading { r: self.p.step(&m, dt).map_err(perr)? })
    }

    /// Fly `dt` s without sampling.
    fn advance(&mut self, motors: &Bound<'_, PyAny>, dt: &Bound<'_, PyAny>) -> PyResult<()> {
        let m = motors_of(motors)?;
        let dt = num(dt, "dt")?;
        self.p.advance(&m, dt).map_err(perr)
    }

    /// Sample the sensors now.
    fn sample(&mut self) -> PyReading {
        PyReading { r: self.p.sample() }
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

    /// Place at rest: degrees, depth ft (None = trim depth), x/y m.
    #[pyo3(signature = (roll=0.0, pitch=0.0, yaw=0.0, depth=None, x=0.0, y=0.0))]
    fn set_pose(&mut self, roll: f64, pitch: f64, yaw: f64, depth: Option<f64>, x: f64, y: f64) -> PyResult<()> {
        let d = depth.unwrap_or(self.p.params().trim_depth_ft);
        for (n, v) in [("roll", roll), ("pitch", pitch), ("yaw", yaw), ("depth", d), ("x", x), ("y", y)] {
            if !v.is_finite() {
                return Err(err(format!("{n} = {v} must be finite")));
            }
        }
        self.p.set_pose(roll, pitch, yaw, d, x, y);
        Ok(())
    }

    /// Set body velocity (m/s) and rates (deg/s).
    #[pyo3(signature = (velocity=None, omega=None))]
    fn set_velocity(&mut self, velocity: Option<&Bound<'_, PyAny>>, omega: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let v = velocity.map(|o| nums::<3>(o, "velocity")).transpose()?.unwrap_or([0.0; 3]);
        let w = omega.map(|o| nums::<3>(o, "omega")).transpose()?.unwrap_or([0.0; 3]);
        self.p.set_velocity(v, w);
        Ok(())
    }

    /// A diver push from `t_start` for `duration` s: force N (body or pool frame), torque N m (body).
    #[pyo3(signature = (t_start, duration, force=None, torque=None, frame="body"))]
    fn push(&mut self, t_start: f64, duration: f64, force: Option<&Bound<'_, PyAny>>, torque: Option<&Bound<'_, PyAny>>, frame: &str) -> PyResult<()> {
        let pu = push_of(t_start, duration, force, torque, frame)?;
        self.p.add_push(pu);
        Ok(())
    }

    /// A push in a random direction: |force| N, |torque| N m.
    #[pyo3(signature = (t_start, duration, force=0.0, torque=0.0))]
    fn random_push(&mut self, t_start: f64, duration: f64, force: f64, torque: f64) -> PyResult<()> {
        check_window(t_start, duration)?;
        if !(force.is_finite() && torque.is_finite()) {
            return Err(err("force and torque must be finite"));
        }
        self.p.add_random_push(t_start, duration, force, torque);
        Ok(())
    }

    /// Divers hold the vehicle at (roll, pitch[, yaw]) degrees; position (m) or where it is.
    #[pyo3(signature = (t_start, duration, roll=0.0, pitch=0.0, yaw=None, position=None))]
    fn hold(&mut self, t_start: f64, duration: f64, roll: f64, pitch: f64, yaw: Option<f64>, position: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let h = hold_of(t_start, duration, roll, pitch, yaw, position)?;
        self.p.add_hold(h);
        Ok(())
    }

    /// A side water jet at `position` (pool m) flowing along `direction`.
    #[pyo3(signature = (position, direction, strength, radius=2.0, t_start=0.0, t_end=f64::INFINITY, gust=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn jet(&mut self, position: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, strength: f64, radius: f64, t_start: f64, t_end: f64, gust: f64) -> PyResult<()> {
        let j = jet_of(position, direction, strength, radius, t_start, t_end, gust)?;
        self.p.add_jet(j);
        Ok(())
    }

    /// Box ('control', 'camera', 'battery') starts leaking at t s.
    fn leak(&mut self, t: f64, r#box: &Bound<'_, PyAny>) -> PyResult<()> {
        if !t.is_finite() {
            return Err(err("t must be finite"));
        }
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

    /// The parameter set in use, name → value.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.p.params().entries() {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
}

fn check_window(t0: f64, dur: f64) -> PyResult<()> {
    if !t0.is_finite() {
        return Err(err(format!("t_start = {t0} must be finite")));
    }
    if !(dur.is_finite() && dur >= 0.0) {
        return Err(err(format!("duration = {dur} must be finite and >= 0")));
    }
    Ok(())
}

fn push_of(t0: f64, dur: f64, force: Option<&Bound<'_, PyAny>>, torque: Option<&Bound<'_, PyAny>>, frame: &str) -> PyResult<Push> {
    check_window(t0, dur)?;
    let f = force.map(|o| nums::<3>(o, "force")).transpose()?.unwrap_or([0.0; 3]);
    let m = torque.map(|o| nums::<3>(o, "torque")).transpose()?.unwrap_or([0.0; 3]);
    let pool_frame = match frame {
        "body" => false,
        "pool" => true,
        _ => return Err(err(format!("frame = {frame:?} is not 'body' or 'pool'"))),
    };
    Ok(Push { t_start: t0, duration: dur, force: Vector3::from(f), torque: Vector3::from(m), pool_frame })
}

fn hold_of(t0: f64, dur: f64, roll: f64, pitch: f64, yaw: Option<f64>, position: Option<&Bound<'_, PyAny>>) -> PyResult<Hold> {
    check_window(t0, dur)?;
    if !(roll.is_finite() && pitch.is_finite() && yaw.is_none_or(f64::is_finite)) {
        return Err(err("hold angles must be finite"));
    }
    let mut h = Hold::at_degrees(t0, dur, roll, pitch, yaw);
    if let Some(p) = position {
        if !p.is_none() {
            h.pos = Some(Vector3::from(nums::<3>(p, "position")?));
        }
    }
    Ok(h)
}

fn jet_of(position: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>, strength: f64, radius: f64, t0: f64, t1: f64, gust: f64) -> PyResult<Jet> {
    let pos = Vector3::from(nums::<3>(position, "position")?);
    let dir = Vector3::from(nums::<3>(direction, "direction")?);
    if dir.norm() < 1e-9 {
        return Err(err("direction must not be zero"));
    }
    let ok = strength.is_finite() && radius.is_finite() && radius > 0.0 && gust.is_finite() && gust >= 0.0;
    if !ok {
        return Err(err(format!("jet strength {strength}, radius {radius} (> 0), gust {gust} (>= 0) must be finite")));
    }
    if t0.is_nan() || t1.is_nan() {
        return Err(err("jet times must not be NaN"));
    }
    Ok(Jet { pos, dir: dir.normalize(), strength_n: strength, radius_m: radius, gust, t_start: t0, t_end: t1 })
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
    o.cast::<PyDict>().cloned().map_err(|_| err(format!("{name} must be a dict, got {}", repr(o))))
}

fn check_keys(d: &Bound<'_, PyDict>, name: &str, allowed: &[&str]) -> PyResult<()> {
    for k in d.keys() {
        let s: String = k.extract().map_err(|_| err(format!("{name} key {} is not a string", repr(&k))))?;
        if !allowed.contains(&s.as_str()) {
            return Err(err(format!("unknown {name} key {s:?} (allowed: {})", allowed.join(", "))));
        }
    }
    Ok(())
}

fn fget(d: &Bound<'_, PyDict>, k: &str, name: &str, default: f64) -> PyResult<f64> {
    match get(d, k)? {
        Some(v) => num(&v, &format!("{name}.{k}")),
        None => Ok(default),
    }
}

/// A schedule: either one value (at t = 0) or a list of [t, value…] rows. `is_row` tells a
/// single value from a list of rows.
fn schedule<T>(o: &Bound<'_, PyAny>, name: &str, single: &dyn Fn(&Bound<'_, PyAny>, &str) -> PyResult<T>, row_is_list: bool) -> PyResult<Vec<(f64, T)>> {
    let as_rows = |o: &Bound<'_, PyAny>| -> PyResult<Vec<(f64, T)>> {
        let mut out = Vec::new();
        let mut last = f64::NEG_INFINITY;
        for (i, r) in items(o, name)?.iter().enumerate() {
            let rn = format!("{name}[{i}]");
            let row = items(r, &rn)?;
            if row.len() < 2 {
                return Err(err(format!("{rn} must be [t, value]")));
            }
            let t = num(&row[0], &format!("{rn}[0] (t)"))?;
            if t < last {
                return Err(err(format!("{rn}: times must not decrease")));
            }
            last = t;
            let v = if row.len() == 2 {
                single(&row[1], &format!("{rn}[1]"))?
            } else {
                let rest = PyList::new(o.py(), &row[1..])?;
                single(rest.as_any(), &format!("{rn}[1:]"))?
            };
            out.push((t, v));
        }
        Ok(out)
    };
    // A single value when the first element is not itself a [t, value] row.
    let is_single = if row_is_list {
        match items(o, name) {
            Ok(v) => v.first().is_none_or(|f| f.is_instance_of::<PyFloat>() || f.extract::<i64>().is_ok()),
            Err(_) => true,
        }
    } else {
        !(o.is_instance_of::<PyList>() || o.is_instance_of::<PyTuple>())
    };
    if is_single {
        Ok(vec![(0.0, single(o, name)?)])
    } else {
        as_rows(o)
    }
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
    let mut s = Scenario { params: params_from(get(&d, "params")?.as_ref())?, ..Scenario::default() };
    s.initial[3] = s.params.trim_depth_ft;
    s.duration_s = fget(&d, "duration", "scenario", s.duration_s)?;
    s.control_period_s = fget(&d, "control_period", "scenario", s.control_period_s)?;
    if let Some(v) = get(&d, "actuation_delay")? {
        s.actuation_delay_s = Some(num(&v, "scenario.actuation_delay")?);
    }
    if let Some(v) = get(&d, "tsample")? {
        s.tsample_s = Some(num(&v, "scenario.tsample")?);
    }
    if let Some(v) = get(&d, "zero_first")? {
        s.zero_first = v.extract::<bool>().map_err(|_| err("scenario.zero_first must be a bool"))?;
    }
    if let Some(v) = get(&d, "panel")? {
        s.panel = schedule(&v, "scenario.panel", &|x, n| Ok(int(x, n, 0, 255)? as u8), false)?;
    }
    if let Some(v) = get(&d, "euler")? {
        let rows = schedule(&v, "scenario.euler", &|x, n| ints::<2>(x, n, -255, 255), true)?;
        s.euler = rows.into_iter().map(|(t, [r, p])| (t, r as i32, p as i32)).collect();
    }
    if let Some(v) = get(&d, "gains")? {
        let rows = schedule(&v, "scenario.gains", &|x, _n| Ok(x.clone().unbind()), false)?;
        let mut g = s.profile.default_gains;
        for (i, (t, x)) in rows.into_iter().enumerate() {
            g = gains_of(x.bind(o.py()), &format!("scenario.gains[{i}]"), g)?;
            s.gains.push((t, g));
        }
    }
    for (key, slot) in [("thc", 0), ("rhc", 1)] {
        if let Some(v) = get(&d, key)? {
            let rows = schedule(&v, &format!("scenario.{key}"), &|x, n| Ok(ints::<3>(x, n, 0, 255)?.map(|b| b as u8)), true)?;
            if slot == 0 { s.thc = rows } else { s.rhc = rows }
        }
    }
    if let Some(v) = get(&d, "initial")? {
        let i = dict(&v, "scenario.initial")?;
        check_keys(&i, "scenario.initial", &["roll", "pitch", "yaw", "depth", "x", "y"])?;
        for (k, key) in ["roll", "pitch", "yaw", "depth", "x", "y"].iter().enumerate() {
            s.initial[k] = fget(&i, key, "scenario.initial", s.initial[k])?;
        }
    }
    if let Some(v) = get(&d, "pushes")? {
        for (i, x) in items(&v, "scenario.pushes")?.iter().enumerate() {
            let n = format!("scenario.pushes[{i}]");
            let p = dict(x, &n)?;
            check_keys(&p, &n, &["t", "duration", "force", "torque", "frame", "random"])?;
            let t = fget(&p, "t", &n, 0.0)?;
            let dur = fget(&p, "duration", &n, 1.0)?;
            let random = match get(&p, "random")? {
                Some(r) => r.extract::<bool>().map_err(|_| err(format!("{n}.random must be a bool")))?,
                None => false,
            };
            if random {
                check_window(t, dur)?;
                s.random_pushes.push((t, dur, fget(&p, "force", &n, 0.0)?, fget(&p, "torque", &n, 0.0)?));
            } else {
                let frame: String = match get(&p, "frame")? {
                    Some(f) => f.extract().map_err(|_| err(format!("{n}.frame must be 'body' or 'pool'")))?,
                    None => "body".into(),
                };
                s.pushes.push(push_of(t, dur, get(&p, "force")?.as_ref(), get(&p, "torque")?.as_ref(), &frame)?);
            }
        }
    }
    if let Some(v) = get(&d, "holds")? {
        for (i, x) in items(&v, "scenario.holds")?.iter().enumerate() {
            let n = format!("scenario.holds[{i}]");
            let h = dict(x, &n)?;
            check_keys(&h, &n, &["t", "duration", "roll", "pitch", "yaw", "position"])?;
            let yaw = get(&h, "yaw")?.map(|y| num(&y, &format!("{n}.yaw"))).transpose()?;
            s.holds.push(hold_of(
                fget(&h, "t", &n, 0.0)?,
                fget(&h, "duration", &n, 1.0)?,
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
            let pos = get(&j, "position")?.ok_or_else(|| err(format!("{n}.position is required")))?;
            let dir = get(&j, "direction")?.ok_or_else(|| err(format!("{n}.direction is required")))?;
            s.jets.push(jet_of(
                &pos,
                &dir,
                fget(&j, "strength", &n, 10.0)?,
                fget(&j, "radius", &n, 2.0)?,
                fget(&j, "t_start", &n, 0.0)?,
                match get(&j, "t_end")? { Some(t) => num(&t, &format!("{n}.t_end"))?, None => f64::INFINITY },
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
            s.leaks.push((fget(&l, "t", &n, 0.0)?, leak_box(&b, &format!("{n}.box"))?));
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

/// Fly a scenario dict closed-loop (plant + Rust controller core); returns a dict of numpy
/// arrays, one row per control cycle. Keys and units: docs/plant.md.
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

//! The simulated ASTRO (SPEC §5, issue 4): what the flight software flies when no vehicle
//! is attached.
//!
//! [`Plant::step`] takes the eight thruster levels (SPEC §2 order, −15…15) and a duration,
//! integrates the 6-DOF body with fixed-step RK4 at `physics_dt_s` (1 kHz by default)
//! sub-stepped inside the call, and returns the raw 12-bit gauge and gyro counts sampled at
//! the end. [`Plant::truth`] gives the true state. Divers, jets and leaks are scheduled on
//! the plant's own clock. Two seeded random streams (sensors, environment) make a run a
//! function of its seed and its calls only.

pub mod divers;
pub mod fast;
pub mod params;
pub mod pool;
pub mod rigid_body;
pub mod runner;
pub mod sensors;
pub mod thrusters;

use divers::{Divers, Hold, Push};
use nalgebra::{Vector3, Vector6};
pub use params::{ParamError, ParamInfo, Params, PARAM_TABLE};
use params::{FT, G};
use pool::{Jet, Pool};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal, UnitSphere};
use rand_pcg::Pcg64Mcg;
use rigid_body::{add_wrench, euler_zyx, quat_zyx, rot_of, BodyModel, BodyState};
pub use sensors::LeakBox;
use sensors::{gauge_positions, Gauges, Gyros};
use thrusters::Thrusters;

/// A caller's number as every message prints one: Rust's `{}` (`0.4`, `-3`, `1000000000`)
/// for 0, NaN, ±inf and 1e-4 <= |v| < 1e16, else `{:e}` (`1e300`, `-2.5e-7`), so a message
/// stays one short line however far out the value is.
///
/// ```
/// use astro_core::plant::Num;
/// assert_eq!(format!("{} {} {} {}", Num(0.4), Num(-3.0), Num(1e300), Num(2.5e-7)), "0.4 -3 1e300 2.5e-7");
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (v, a) = (self.0, self.0.abs());
        if !v.is_finite() || v == 0.0 || (1e-4..1e16).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// How close the clock must come to a scheduled time to have reached it, s: 1 ns, 10⁻⁵ of
/// the shortest physics step, so it absorbs only the rounding of sums of decimal times (a
/// runner's t_k plus its zeroing's length, a push's start plus its duration).
pub const TIME_TOL_S: f64 = 1e-9;

/// Has a clock reading `now` reached the scheduled time `t` (within [`TIME_TOL_S`])? The one
/// comparison behind every schedule: leaks, pushes, holds, jets (each physics step at its
/// start time) and the runner's schedules (at each t_k). An event due at `t` takes effect at
/// the first step (or cycle) at or after `t`; one that ends at `t` is over there.
///
/// ```
/// use astro_core::plant::reached;
/// assert!(reached(2.0, 2.0) && reached(1.9999999999998905, 2.0) && !reached(1.999, 2.0));
/// assert!(!reached(1e300, f64::INFINITY));
/// ```
#[inline(always)]
pub fn reached(now: f64, t: f64) -> bool {
    now >= t - TIME_TOL_S
}

/// Raw sensor counts, as RdAtoD reads them from the A/D (before any zero adjustment).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reading {
    pub gauges: [u16; 4],
    pub gyros: [u16; 3],
}

/// The true state, in the public API's units (degrees, feet, SI otherwise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// Plant clock, s.
    pub t: f64,
    /// ZYX Euler angles, degrees (SPEC §2).
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
    /// Depth of the body origin (centre of the gauges), ft, positive down.
    pub depth: f64,
    /// Body origin in the pool frame, m (z up, surface at 0).
    pub position_m: [f64; 3],
    /// Body-frame velocity [u v w], m/s.
    pub velocity_mps: [f64; 3],
    /// Body-frame rates [p q r], deg/s.
    pub omega_dps: [f64; 3],
    /// Pool-frame velocity, m/s.
    pub pool_velocity_mps: [f64; 3],
}

#[derive(Debug, Clone, PartialEq)]
pub enum PlantError {
    Motor { index: usize, value: i64 },
    Dt(f64),
    Arg(String),
    /// The state stopped being finite during a flight (boxed: the error stays as small as
    /// it was, so the `Result`s of the per-cycle calls do too).
    Diverged(Box<Divergence>),
    /// A flight or sample asked of a plant whose state is not finite (it diverged in an
    /// earlier flight and has not been placed again); `from` = `to` = the plant time.
    StillDiverged(Box<Divergence>),
}

/// What stopped being finite, and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Plant time at the start and the end of the flight, s.
    pub from: f64,
    pub to: f64,
    /// The parts of the state not finite (position, attitude, velocity, rates, slosh), or,
    /// with `beyond`, past their physical bounds (velocity, rates, position).
    pub what: Vec<&'static str>,
    /// Finite but past [`MAX_SPEED_MPS`], [`MAX_RATE_DPS`] or [`OUTSIDE_POOL_M`].
    pub beyond: bool,
}

/// The fastest the plant flies, m/s: ≈ 60 × the vehicle's own top speed (≈ 0.5 m/s on its
/// thrusters), and what a fall from 100 m above the water reaches at the 0.43 g the model
/// gives a vehicle in air. A faster state is a divergence ([`Plant::check_velocity`] refuses
/// it as an input).
pub const MAX_SPEED_MPS: f64 = 30.0;
/// The fastest rate on any body axis, deg/s: 3 turns a second, 12 × the gyros' ±90 °/s range
/// (the thrusters turn the vehicle at a few °/s, divers at tens).
pub const MAX_RATE_DPS: f64 = 1080.0;
/// How far beyond a wall or the bottom the body origin may get, m, before the state is a
/// divergence (the contact model keeps it within centimetres of them).
pub const OUTSIDE_POOL_M: f64 = 10.0;

impl PlantError {
    /// The same error with its times moved by `dt` s (the runner reports scenario time).
    pub fn shifted(self, dt: f64) -> Self {
        let shift = |mut d: Box<Divergence>| {
            d.from += dt;
            d.to += dt;
            d
        };
        match self {
            PlantError::Diverged(d) => PlantError::Diverged(shift(d)),
            PlantError::StillDiverged(d) => PlantError::StillDiverged(shift(d)),
            e => e,
        }
    }
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlantError::Motor { index, value } => write!(
                f,
                "motors[{index}] ({}) = {value} is outside -15..15",
                thrusters::NAMES[*index]
            ),
            PlantError::Dt(dt) => write!(f, "dt = {dt} s must be finite, > 0 and <= 3600", dt = Num(*dt)),
            PlantError::Arg(s) => write!(f, "{s}"),
            PlantError::Diverged(d) if d.beyond => write!(
                f,
                "the plant state diverged: {} beyond what the model flies (speed {MAX_SPEED_MPS} m/s, \
                 rates {MAX_RATE_DPS} deg/s, {OUTSIDE_POOL_M} m outside the pool) after flying from \
                 t = {:.3} s to t = {:.3} s (an input far beyond what the model integrates: a \
                 velocity, a force or a pose inside a wall)",
                d.what.join(", "),
                d.from,
                d.to
            ),
            PlantError::Diverged(d) => write!(
                f,
                "the plant state diverged: {} not finite after flying from t = {:.3} s to \
                 t = {:.3} s (an input far beyond what the model integrates: a velocity, a \
                 force or a pose inside a wall)",
                d.what.join(", "),
                d.from,
                d.to
            ),
            PlantError::StillDiverged(d) => write!(
                f,
                "the plant state is not finite ({}) at t = {:.3} s: it diverged in an earlier \
                 flight",
                d.what.join(", "),
                d.to
            ),
        }
    }
}

impl std::error::Error for PlantError {}

/// Does this CPU have AVX2 and FMA (for [`Plant`]'s fused sub-step loop)?
fn has_fma() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Check a motor vector from an outside caller.
pub fn check_motors(m: &[i64]) -> Result<[i8; 8], PlantError> {
    if m.len() != 8 {
        return Err(PlantError::Arg(format!("motors must have 8 values, got {}", m.len())));
    }
    let mut out = [0i8; 8];
    for (i, &v) in m.iter().enumerate() {
        if !(-15..=15).contains(&v) {
            return Err(PlantError::Motor { index: i, value: v });
        }
        out[i] = v as i8;
    }
    Ok(out)
}

/// A stretch of sub-steps with the motors held: n steps of h s, `dt` s in all as asked (the
/// clock adds `dt`, not n × h).
#[derive(Debug, Clone, Copy)]
struct Segment {
    motors: [i8; 8],
    n: usize,
    h: f64,
    dt: f64,
}

#[derive(Debug, Clone)]
pub struct Plant {
    params: Params,
    body: BodyModel,
    fast: fast::FastBody,
    state: BodyState,
    thrusters: Thrusters,
    pool: Pool,
    divers: Divers,
    gauges: Gauges,
    gyros: Gyros,
    gauge_pos: [Vector3<f64>; 4],
    leaks: Vec<(f64, LeakBox)>,
    gusts: Vec<f64>,
    rng_sensor: Pcg64Mcg,
    rng_env: Pcg64Mcg,
    /// The clock, s: `t` + `t_lo` is the exact sum of the durations flown ([`Plant::tick`]);
    /// during a flight `t` is the current sub-step's start.
    t: f64,
    t_lo: f64,
    last_sample: f64,
    h: f64,
    /// Tests: always take the general (nalgebra) path, to check the fast one against it.
    pub(crate) general_only: bool,
    /// Run the sub-steps compiled for AVX2 + FMA (set when the CPU has both; tests clear it
    /// to check the portable loop gives the same bits).
    pub(crate) fma: bool,
    // No field records a divergence: the state is the record (a flight that diverges leaves
    // `state.pos.z` NaN), so the layout of the hot fields stays as it was — moving `fast` by
    // 40 bytes cost ≈ 15 % in some runs of the fused loop (its lanes' alignment).
}

/// Where a pose may be placed: the deepest depth (ft) and the x, y ranges (m).
struct PoseLimits {
    depth_ft: f64,
    x: [f64; 2],
    y: [f64; 2],
}

/// A pose checked at a position ([`Plant::check_start`]): its attitude (roll, pitch, yaw °),
/// how a message says a range is this pose's (after the range), and what it appends to a
/// message about this pose's hull.
#[derive(Clone, Copy)]
struct Placement<'a> {
    att: [f64; 3],
    label: &'a str,
    note: &'a str,
}

/// A limit printed rounded inward to the millimetre (or 0.001 ft): a maximum down, a minimum
/// up, so every value a message allows is allowed.
fn floor_mm(v: f64) -> f64 {
    (v * 1000.0).floor() / 1000.0
}

fn ceil_mm(v: f64) -> f64 {
    (v * 1000.0).ceil() / 1000.0
}

/// Every coordinate of a position finite, or an error naming it (`{prefix}depth` …).
fn finite_position(prefix: &str, depth_ft: f64, x_m: f64, y_m: f64) -> Result<(), PlantError> {
    for (name, v, unit) in [("depth", depth_ft, "ft"), ("x", x_m, "m"), ("y", y_m, "m")] {
        if !v.is_finite() {
            return Err(PlantError::Arg(format!("{prefix}{name} = {v} {unit} must be finite", v = Num(v))));
        }
    }
    Ok(())
}

/// How far a placed pose's hull corners may be in the bottom or a wall, m
/// ([`Plant::check_pose`]): room for rounding at a flat resting on the bottom, and 1 mm
/// stores 0.1 J per corner in the fitted penalty spring (2·10⁵ N/m) — the 0.182 m that
/// threw the vehicle stored 3.3 kJ in its lowest corner alone.
pub const PLACE_OVERLAP_M: f64 = 0.001;

/// Where [`Plant::set_pose`] may put the body origin (see [`Plant::check_position`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLimits {
    /// |x| and |y| at most these, m.
    pub x_m: f64,
    pub y_m: f64,
    /// Depth at most this, ft (no limit above the surface: the model flies the vehicle in air).
    pub depth_ft: f64,
    /// The hull's least half-width, m: the margin kept from walls and bottom.
    pub margin_m: f64,
}

impl Plant {
    /// [`Plant::new`] for a parameter set from outside: `Err` naming the parameters when
    /// they do not make a body together ([`Params::check`]).
    pub fn try_new(params: Params, seed: u64) -> Result<Self, ParamError> {
        params.check()?;
        Ok(Plant::new(params, seed))
    }

    /// A plant at rest, level, at the trim depth in the middle of the pool. Unchecked (callers
    /// with a set from outside use [`Plant::try_new`]); a set that makes the mass matrix
    /// singular does not panic, its first flight reports a divergence.
    pub fn new(params: Params, seed: u64) -> Self {
        let mut rng_sensor = Pcg64Mcg::seed_from_u64(seed.wrapping_mul(2).wrapping_add(0x5eed));
        let rng_env = Pcg64Mcg::seed_from_u64(seed.wrapping_mul(2).wrapping_add(0x5eee));
        let body = BodyModel::new(&params);
        let gyros = Gyros::new(&params, &mut rng_sensor);
        let start = Vector3::new(0.0, 0.0, -params.trim_depth_ft * FT);
        Plant {
            fast: fast::FastBody::new(&body),
            body,
            state: BodyState::at_rest(start, quat_zyx(0.0, 0.0, 0.0)),
            thrusters: Thrusters::new(&params),
            pool: Pool::new(&params),
            divers: Divers::new(&params),
            gauges: Gauges::new(&params),
            gyros,
            gauge_pos: gauge_positions(&params),
            leaks: Vec::new(),
            gusts: Vec::new(),
            rng_sensor,
            rng_env,
            t: 0.0,
            t_lo: 0.0,
            last_sample: 0.0,
            h: params.physics_dt_s,
            general_only: false,
            fma: has_fma(),
            params,
        }
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The plant clock, s: the sum of the durations flown, rounded once (no rounding builds
    /// up over sub-steps: `advance(0.4)` ten times reads 4.0, `advance(3600)` 3600.0).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Move the clock on by `dt` s, keeping `t` + `t_lo` the exact sum (Knuth's two-sum; the
    /// sum of a run's durations needs far fewer than the pair's 106 bits).
    fn tick(&mut self, dt: f64) {
        let s = self.t + dt;
        let b = s - self.t;
        let e = (self.t - (s - b)) + (dt - b) + self.t_lo;
        self.t = s + e;
        self.t_lo = e - (self.t - s);
    }

    /// Place the vehicle at rest: angles in degrees (ZYX), depth in ft, x/y in m. Unchecked:
    /// callers that take a pose from outside check it with [`Plant::check_pose`] first
    /// (the Python binding and the runner do). Clears a divergence (the whole body state is
    /// replaced). At rest includes the props: a prop still spinning from the last command
    /// would push the placed vehicle off at once (the next command spins them up again).
    pub fn set_pose(&mut self, roll: f64, pitch: f64, yaw: f64, depth_ft: f64, x_m: f64, y_m: f64) {
        let q = quat_zyx(roll.to_radians(), pitch.to_radians(), yaw.to_radians());
        self.state = BodyState::at_rest(Vector3::new(x_m, y_m, -depth_ft * FT), q);
        self.thrusters.stop();
    }

    /// The box the body origin may be placed in. Bottom and walls push on the hull's sixteen
    /// corners (pool.rs); closer to one than the hull's least half-width (half the 32 in
    /// section across flats) the hull is inside it whatever the attitude, and the penalty
    /// contact either flings the vehicle out or, far enough in, the state overflows. Within
    /// the box it depends on the attitude: [`Plant::check_pose`] checks a placed pose's
    /// corners as well (holds keep to the box: the divers' springs hold the hull there). The
    /// surface is no wall: above it the model has the vehicle in air (no buoyancy, no
    /// thrust, gauges at their offsets), so depth has no lower limit.
    pub fn position_limits(&self) -> PositionLimits {
        let w = self.pool.least_half_width();
        PositionLimits {
            x_m: self.pool.half_len - w,
            y_m: self.pool.half_wid - w,
            depth_ft: (self.pool.depth_m - w) / FT,
            margin_m: w,
        }
    }

    /// Is (depth ft, x m, y m) a position [`Plant::set_pose`] may use? The error names the
    /// coordinate as `{prefix}depth`, `{prefix}x` or `{prefix}y` and gives its allowed range.
    pub fn check_position(&self, prefix: &str, depth_ft: f64, x_m: f64, y_m: f64) -> Result<(), PlantError> {
        self.check_placements(prefix, &[], depth_ft, x_m, y_m)
    }

    /// Is a pose (roll, pitch, yaw °, depth ft, x m, y m) one [`Plant::set_pose`] may place
    /// the vehicle at, from outside (the Python `set_pose`)? [`Plant::check_position`]'s box,
    /// then the attitude: no hull corner more than [`PLACE_OVERLAP_M`] into the bottom or a
    /// wall. The box alone let a tilted hull start deep in the bottom (depth 10.666 ft at 45°
    /// pitch: 0.182 m), and the contact's penalty spring, fitted for touching down, then
    /// released that compression at once and threw the vehicle ~10 ft up. Either error prints
    /// the ranges at this attitude (within the box), rounded inward, so every value a message
    /// allows is allowed, and says what sets them. Runs only when a pose is placed.
    #[allow(clippy::too_many_arguments)]
    pub fn check_pose(&self, prefix: &str, roll: f64, pitch: f64, yaw: f64, depth_ft: f64, x_m: f64, y_m: f64) -> Result<(), PlantError> {
        self.check_start(prefix, [roll, pitch, yaw], false, depth_ft, x_m, y_m)
    }

    /// [`Plant::check_pose`] for a run's start at attitude `att` (roll, pitch, yaw °): with
    /// `zero_first` the §4.0 zeroing holds the vehicle level at the same place and yaw
    /// first, and that pose is checked as well. The ranges a message prints are the
    /// intersection over both poses (rounded inward), so every value printed is one the
    /// whole run accepts, and the message says which pose sets the limit.
    pub fn check_start(&self, prefix: &str, att: [f64; 3], zero_first: bool, depth_ft: f64, x_m: f64, y_m: f64) -> Result<(), PlantError> {
        for (k, v) in ["roll", "pitch", "yaw"].into_iter().zip(att) {
            if !v.is_finite() {
                return Err(PlantError::Arg(format!("{prefix}{k} = {v} must be finite", v = Num(v))));
            }
        }
        let start = Placement { att, label: " at this attitude", note: "" };
        let level = Placement {
            att: [0.0, 0.0, att[2]],
            label: ", as the §4.0 zeroing (zero_first) holds the vehicle level there first",
            note: "; the §4.0 zeroing (zero_first) holds the vehicle level there first",
        };
        if zero_first && att != level.att {
            self.check_placements(prefix, &[start, level], depth_ft, x_m, y_m)
        } else {
            self.check_placements(prefix, &[start], depth_ft, x_m, y_m)
        }
    }

    /// The check behind [`Plant::check_position`] (no poses: the box) and
    /// [`Plant::check_start`]: the position in the box, then each pose's hull corners at most
    /// [`PLACE_OVERLAP_M`] into the bottom or a wall. Every range printed is the intersection
    /// over the box and `poses`, rounded inward; the message explains the limit that binds
    /// (the box's margin, or how far the hull reaches at that pose's attitude).
    fn check_placements(&self, prefix: &str, poses: &[Placement<'_>], depth_ft: f64, x_m: f64, y_m: f64) -> Result<(), PlantError> {
        let lim = self.position_limits();
        let pool = &self.pool;
        let bad = |m: String| Err(PlantError::Arg(m));
        finite_position(prefix, depth_ft, x_m, y_m)?;
        let reach: Vec<[f64; 5]> = poses
            .iter()
            .map(|p| {
                let [roll, pitch, yaw] = p.att;
                self.pool.reach(&rot_of(&quat_zyx(roll.to_radians(), pitch.to_radians(), yaw.to_radians())))
            })
            .collect();
        // The intersection of the poses' ranges (each within the box), and the pose that
        // sets each limit, in `Pool::reach`'s order (bottom, x −, x +, y −, y +; None: the box).
        let a = PLACE_OVERLAP_M;
        let mut l = [lim.depth_ft, -lim.x_m, lim.x_m, -lim.y_m, lim.y_m];
        let mut by: [Option<usize>; 5] = [None; 5];
        for (j, r) in reach.iter().enumerate() {
            let at = self.pose_limits(r);
            let v = [at.depth_ft, at.x[0], at.x[1], at.y[0], at.y[1]];
            for i in 0..5 {
                // the minimum sides (x −, y −) rise, the others fall
                if (i % 2 == 1 && v[i] > l[i]) || (i % 2 == 0 && v[i] < l[i]) {
                    l[i] = v[i];
                    by[i] = Some(j);
                }
            }
        }
        let (max_depth_ft, xr, yr) = (l[0], [l[1], l[2]], [l[3], l[4]]);
        let att_of = |j: usize| {
            let [roll, pitch, yaw] = poses[j].att;
            format!("roll {roll}°, pitch {pitch}°, yaw {yaw}°", roll = Num(roll), pitch = Num(pitch), yaw = Num(yaw))
        };
        let margin = format!("the hull's least half-width, {:.3} m, from", lim.margin_m);
        for (name, v, max, half, [lo, hi], surf) in
            [("x", x_m, lim.x_m, pool.half_len, xr, 1), ("y", y_m, lim.y_m, pool.half_wid, yr, 3)]
        {
            if v.abs() > max {
                // the side the value is on: the wall at −half (surface `surf`) or +half
                let (i, wall) = if v < 0.0 { (surf, -half) } else { (surf + 1, half) };
                let (at, why) = match by[i] {
                    None => (String::new(), format!("{margin} the walls at {name} = ±{half} m; closer, the hull is in the wall at any attitude", half = Num(half))),
                    Some(j) => (
                        poses[j].label.to_string(),
                        format!(
                            "at {} the hull reaches {:.3} m from the body origin toward the wall at {name} = {wall} m, \
                             and a placed pose may be {a} m into it",
                            att_of(j),
                            reach[j][i],
                            wall = Num(wall)
                        ),
                    ),
                };
                return bad(format!(
                    "{prefix}{name} = {v} m is outside the pool: {name} must be in {:.3}..{:.3} m{at} ({why})",
                    ceil_mm(lo),
                    floor_mm(hi),
                    v = Num(v)
                ));
            }
        }
        let air = "above the surface, depth < 0, the vehicle is in air";
        let bottom_ft = pool.depth_m / FT;
        if depth_ft > lim.depth_ft {
            let (at, why) = match by[0] {
                None => (String::new(), format!("{margin} the bottom at {bottom_ft} ft; deeper, the hull is through the bottom at any attitude; {air}", bottom_ft = Num(bottom_ft))),
                Some(j) => (
                    poses[j].label.to_string(),
                    format!(
                        "at {} the hull's lowest corner is {:.3} m below the body origin, and a placed pose may be \
                         {a} m into the bottom at {bottom_ft} ft; {air}",
                        att_of(j),
                        reach[j][0],
                        bottom_ft = Num(bottom_ft)
                    ),
                ),
            };
            return bad(format!(
                "{prefix}depth = {depth_ft} ft is outside the pool: depth must be at most {:.3} ft{at} ({why})",
                floor_mm(max_depth_ft),
                depth_ft = Num(depth_ft)
            ));
        }
        // Inside the box: the pose whose hull is furthest into a surface, if past the
        // allowance. The clearance is the same for every pose (one position), so the pose
        // furthest in at a surface is the one that sets that surface's printed limit.
        let z = -depth_ft * FT;
        // Clearance of the origin from each surface, in `Pool::reach`'s order.
        let clear = [z + pool.depth_m, x_m + pool.half_len, pool.half_len - x_m, y_m + pool.half_wid, pool.half_wid - y_m];
        let mut worst: Option<(usize, usize, f64)> = None;
        for (j, r) in reach.iter().enumerate() {
            for i in 0..5 {
                let pen = r[i] - clear[i];
                if pen > a && worst.is_none_or(|w| pen > w.2) {
                    worst = Some((j, i, pen));
                }
            }
        }
        let Some((j, i, pen)) = worst else { return Ok(()) };
        let (att, note) = (att_of(j), poses[j].note);
        let pen = ceil_mm(pen); // rounded up: just past the allowance reads 0.002 m, not 0.001
        let why = "placed further in, the contact's penalty spring starts compressed and throws the vehicle";
        Err(PlantError::Arg(if i == 0 {
            format!(
                "{prefix}depth = {depth_ft} ft at {att} puts the hull {pen:.3} m into the bottom: at this \
                 attitude depth must be at most {:.3} ft (its lowest corner is {:.3} m below the body \
                 origin; {why}){note}",
                floor_mm(max_depth_ft),
                reach[j][0],
                depth_ft = Num(depth_ft)
            )
        } else {
            let (name, v, half, [lo, hi]) = if i < 3 { ("x", x_m, pool.half_len, xr) } else { ("y", y_m, pool.half_wid, yr) };
            let wall = if i % 2 == 1 { -half } else { half };
            format!(
                "{prefix}{name} = {v} m at {att} puts the hull {pen:.3} m into the wall at {name} = {wall} m: \
                 at this attitude {name} must be in {:.3}..{:.3} m ({why}){note}",
                ceil_mm(lo),
                floor_mm(hi),
                v = Num(v),
                wall = Num(wall)
            )
        }))
    }

    /// The ranges a pose whose hull reaches `reach` ([`Pool::reach`]) may be placed in: the
    /// box, narrowed where the hull reaches further than across its flats (plus the
    /// [`PLACE_OVERLAP_M`] allowance, never past the box).
    fn pose_limits(&self, reach: &[f64; 5]) -> PoseLimits {
        let (lim, pool) = (self.position_limits(), &self.pool);
        let a = PLACE_OVERLAP_M;
        PoseLimits {
            depth_ft: lim.depth_ft.min((pool.depth_m - reach[0] + a) / FT),
            x: [(-lim.x_m).max(-pool.half_len + reach[1] - a), lim.x_m.min(pool.half_len - reach[2] + a)],
            y: [(-lim.y_m).max(-pool.half_wid + reach[3] - a), lim.y_m.min(pool.half_wid - reach[4] + a)],
        }
    }

    /// The deepest the body origin may be placed at attitude `r` (body to pool), ft: the
    /// box's limit, or less where the hull reaches further down than across its flats.
    pub fn max_depth_ft(&self, r: &nalgebra::Matrix3<f64>) -> f64 {
        self.pose_limits(&self.pool.reach(r)).depth_ft
    }

    /// Is `pos` (pool frame, m, z up) a place divers may hold the vehicle at? The same box as
    /// [`Plant::check_position`] (z = −depth), in the position's own terms: the error prints
    /// `{prefix}position` as given and the range of the coordinate that is out, in m (z up),
    /// rounded inward.
    pub fn check_hold_position(&self, prefix: &str, pos: &Vector3<f64>) -> Result<(), PlantError> {
        let (lim, pool) = (self.position_limits(), &self.pool);
        let p = format!("{prefix}position = ({}, {}, {}) m", Num(pos.x), Num(pos.y), Num(pos.z));
        if !pos.iter().all(|v| v.is_finite()) {
            return Err(PlantError::Arg(format!("{p} must be finite")));
        }
        let margin = format!("the hull's least half-width, {:.3} m,", lim.margin_m);
        for (name, v, max, half) in [("x", pos.x, lim.x_m, pool.half_len), ("y", pos.y, lim.y_m, pool.half_wid)] {
            if v.abs() > max {
                return Err(PlantError::Arg(format!(
                    "{p} is outside the pool: {name} must be in {:.3}..{:.3} m ({margin} from the walls at \
                     {name} = ±{half} m; closer, the hull is in the wall at any attitude)",
                    ceil_mm(-max),
                    floor_mm(max),
                    half = Num(half)
                )));
            }
        }
        let z_min = -lim.depth_ft * FT;
        if pos.z < z_min {
            return Err(PlantError::Arg(format!(
                "{p} is outside the pool: z must be at least {:.3} m (z up, 0 at the surface; {margin} \
                 above the bottom at z = {:.4} m; deeper, the hull is through the bottom at any attitude)",
                ceil_mm(z_min),
                -pool.depth_m
            )));
        }
        Ok(())
    }

    /// Is `pos` (pool frame, m, z up) a jet nozzle's place: in the water, walls included?
    pub fn check_jet_position(&self, prefix: &str, pos: &Vector3<f64>) -> Result<(), PlantError> {
        let pool = &self.pool;
        let inside = pos.iter().all(|v| v.is_finite())
            && pos.x.abs() <= pool.half_len
            && pos.y.abs() <= pool.half_wid
            && (-pool.depth_m..=0.0).contains(&pos.z);
        if inside {
            return Ok(());
        }
        Err(PlantError::Arg(format!(
            "{prefix}position = ({}, {}, {}) m is not in the pool's water: x in ±{} m, y in ±{} m, \
             z in {}..0 m (z up, 0 at the surface)",
            Num(pos.x),
            Num(pos.y),
            Num(pos.z),
            Num(floor_mm(pool.half_len)),
            Num(floor_mm(pool.half_wid)),
            Num(ceil_mm(-pool.depth_m))
        )))
    }

    /// `Err(StillDiverged)` while the state is not finite (a flight diverged and the vehicle
    /// has not been placed again): for callers about to sample or fly.
    pub fn check_state(&self) -> Result<(), PlantError> {
        if self.state_finite() {
            Ok(())
        } else {
            Err(self.still_diverged())
        }
    }

    #[cold]
    #[inline(never)]
    fn still_diverged(&self) -> PlantError {
        PlantError::StillDiverged(Box::new(Divergence { from: self.t, to: self.t, what: self.non_finite(), beyond: false }))
    }

    /// Set body velocities: [u v w] m/s, [p q r] deg/s. The water inside turns with the hull
    /// (SPEC §5: it "moves with it"): the sloshing water is given the same rates, so the state
    /// set is the rigid motion asked for, with no sloshing relative to the frame —
    /// `set_velocity([0; 3], [0; 3])` brings the vehicle and its water to rest. Unchecked:
    /// callers with values from outside check them with [`Plant::check_velocity`] first.
    pub fn set_velocity(&mut self, v_mps: [f64; 3], omega_dps: [f64; 3]) {
        for k in 0..3 {
            self.state.nu[k] = v_mps[k];
            self.state.nu[k + 3] = omega_dps[k].to_radians();
            self.state.slosh[k] = omega_dps[k].to_radians();
        }
    }

    /// Are these velocities ones [`Plant::set_velocity`] may set? Finite, speed at most
    /// [`MAX_SPEED_MPS`] and each rate at most [`MAX_RATE_DPS`]: beyond them the state would
    /// be a divergence at the next flight. `{prefix}velocity` / `{prefix}omega` name them.
    pub fn check_velocity(&self, prefix: &str, v_mps: [f64; 3], omega_dps: [f64; 3]) -> Result<(), PlantError> {
        let speed = Vector3::from(v_mps).norm();
        if !v_mps.iter().all(|v| v.is_finite()) || !(speed <= MAX_SPEED_MPS) {
            return Err(PlantError::Arg(format!(
                "{prefix}velocity = ({}, {}, {}) m/s must be finite with a speed of at most {MAX_SPEED_MPS} m/s",
                Num(v_mps[0]),
                Num(v_mps[1]),
                Num(v_mps[2])
            )));
        }
        if let Some(k) = (0..3).find(|&k| !(omega_dps[k].abs() <= MAX_RATE_DPS)) {
            return Err(PlantError::Arg(format!(
                "{prefix}omega[{k}] = {} deg/s must be finite and within ±{MAX_RATE_DPS} deg/s",
                Num(omega_dps[k])
            )));
        }
        Ok(())
    }

    pub fn add_push(&mut self, p: Push) {
        self.divers.pushes.push(p);
    }

    /// A push in a random direction (environment stream): |force| N and |torque| N m.
    pub fn add_random_push(&mut self, t_start: f64, duration: f64, force_n: f64, torque_nm: f64) {
        let f: [f64; 3] = UnitSphere.sample(&mut self.rng_env);
        let m: [f64; 3] = UnitSphere.sample(&mut self.rng_env);
        self.add_push(Push {
            t_start,
            duration,
            force: Vector3::from(f) * force_n,
            torque: Vector3::from(m) * torque_nm,
            pool_frame: false,
        });
    }

    pub fn add_hold(&mut self, h: Hold) {
        self.divers.holds.push(h);
    }

    pub fn add_jet(&mut self, j: Jet) {
        self.pool.jets.push(j);
        self.gusts.push(1.0);
    }

    /// A box starts leaking at `t`: its sensor bit sets and water adds weight there.
    pub fn add_leak(&mut self, t: f64, which: LeakBox) {
        self.leaks.push((t, which));
    }

    /// RXSTATS leak bits (SPEC §4) at the plant's current time.
    pub fn leak_bits(&self) -> u8 {
        self.leaks.iter().filter(|(t, _)| reached(self.t, *t)).fold(0, |b, (_, w)| b | w.bit())
    }

    /// True while divers are holding the vehicle.
    pub fn holding(&self) -> bool {
        self.divers.holding(self.t)
    }

    /// Kinetic energy of body, carried and sloshing water, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.body.kinetic_energy(&self.state, self.params.slosh_inertia)
    }

    pub fn truth(&self) -> Truth {
        let r = self.state.rot();
        let (roll, pitch, yaw) = euler_zyx(&r);
        let pv = r * self.state.v();
        let w = self.state.w();
        Truth {
            t: self.t,
            roll: roll.to_degrees(),
            pitch: pitch.to_degrees(),
            yaw: yaw.to_degrees(),
            depth: -self.state.pos.z / FT,
            position_m: self.state.pos.into(),
            velocity_mps: self.state.v().into(),
            omega_dps: [w.x.to_degrees(), w.y.to_degrees(), w.z.to_degrees()],
            pool_velocity_mps: pv.into(),
        }
    }

    /// Run `dt` seconds with `motors` held, then sample the sensors.
    pub fn step(&mut self, motors: &[i8; 8], dt: f64) -> Result<Reading, PlantError> {
        self.advance(motors, dt)?;
        Ok(self.sample())
    }

    /// Run `dt` seconds with `motors` held (levels already −15…15), without sampling.
    ///
    /// If the state stops being finite (an input beyond what the model integrates), returns
    /// [`PlantError::Diverged`] naming what and when; every later flight returns
    /// [`PlantError::StillDiverged`] until [`Plant::set_pose`]. Callers sampling on their own
    /// ask [`Plant::check_state`] first: then no NaN reaches the sensors or the caller.
    pub fn advance(&mut self, motors: &[i8; 8], dt: f64) -> Result<(), PlantError> {
        let s = self.segment(motors, dt)?;
        let t0 = self.t;
        self.run_segments(&[s]);
        self.check_finite(t0)
    }

    /// `advance(first)` then `advance(then)` in one pass (the runner's actuation delay and
    /// the rest of its period): the same f64s as the two calls, less overhead. Both are
    /// checked before either runs.
    pub fn advance_pair(&mut self, first: (&[i8; 8], f64), then: (&[i8; 8], f64)) -> Result<(), PlantError> {
        let segs = [self.segment(first.0, first.1)?, self.segment(then.0, then.1)?];
        let t0 = self.t;
        self.run_segments(&segs);
        self.check_finite(t0)
    }

    /// After a stretch that began at `t0`: one branch-free pass over the sixteen state
    /// variables (the sub-step loop itself is untouched; NaN and ∞ persist through the RK4
    /// sums, so the end state shows them).
    /// Then the physical bounds: a finite state far beyond anything the vehicle does (speed
    /// over [`MAX_SPEED_MPS`], a rate over [`MAX_RATE_DPS`], the body origin more than
    /// [`OUTSIDE_POOL_M`] beyond a wall or the bottom) is a divergence too — a few
    /// comparisons per flight, none per physics step.
    #[inline(always)]
    fn check_finite(&mut self, t0: f64) -> Result<(), PlantError> {
        if !self.state_finite() {
            return Err(self.diverged_since(t0));
        }
        let s = &self.state;
        let (v, w, p) = (s.v(), s.w(), &s.pos);
        let pool = &self.pool;
        let beyond = (v.norm_squared() > MAX_SPEED_MPS * MAX_SPEED_MPS)
            | (w.amax() > MAX_RATE_DPS.to_radians())
            | (p.x.abs() > pool.half_len + OUTSIDE_POOL_M)
            | (p.y.abs() > pool.half_wid + OUTSIDE_POOL_M)
            | (-p.z > pool.depth_m + OUTSIDE_POOL_M);
        if beyond {
            return Err(self.beyond_since(t0));
        }
        Ok(())
    }

    /// The bounds [`Plant::check_finite`] found crossed after a stretch from `t0`; marks the
    /// state as [`Plant::diverged_since`] does.
    #[cold]
    #[inline(never)]
    fn beyond_since(&mut self, t0: f64) -> PlantError {
        let s = &self.state;
        let pool = &self.pool;
        let p = &s.pos;
        let mut what = Vec::new();
        if s.v().norm() > MAX_SPEED_MPS {
            what.push("velocity");
        }
        if s.w().amax() > MAX_RATE_DPS.to_radians() {
            what.push("rates");
        }
        if p.x.abs() > pool.half_len + OUTSIDE_POOL_M || p.y.abs() > pool.half_wid + OUTSIDE_POOL_M || -p.z > pool.depth_m + OUTSIDE_POOL_M {
            what.push("position");
        }
        self.state.pos.z = f64::NAN;
        PlantError::Diverged(Box::new(Divergence { from: t0, to: self.t, what, beyond: true }))
    }

    #[inline(always)]
    fn state_finite(&self) -> bool {
        let s = &self.state;
        let f = |v: &[f64]| v.iter().fold(true, |a, x| a & x.is_finite());
        f(s.pos.as_slice()) & f(s.quat.coords.as_slice()) & f(s.nu.as_slice()) & f(s.slosh.as_slice())
    }

    /// The divergence found after a stretch from `t0`; marks the state (pos.z = NaN, if it
    /// is not already) so that the next flight's one-number test in [`Plant::segment`] sees it.
    #[cold]
    #[inline(never)]
    fn diverged_since(&mut self, t0: f64) -> PlantError {
        let what = self.non_finite();
        self.state.pos.z = f64::NAN;
        PlantError::Diverged(Box::new(Divergence { from: t0, to: self.t, what, beyond: false }))
    }

    /// The parts of the state that are not finite.
    #[cold]
    fn non_finite(&self) -> Vec<&'static str> {
        let s = &self.state;
        let bad = |v: &[f64]| v.iter().any(|x| !x.is_finite());
        let parts: [(&'static str, bool); 5] = [
            ("position", bad(s.pos.as_slice())),
            ("attitude", bad(s.quat.coords.as_slice())),
            ("velocity", bad(&s.nu.as_slice()[..3])),
            ("rates", bad(&s.nu.as_slice()[3..])),
            ("slosh", bad(s.slosh.as_slice())),
        ];
        parts.iter().filter(|(_, b)| *b).map(|(n, _)| *n).collect()
    }

    /// Check a stretch and split it into sub-steps of at most `physics_dt_s`.
    fn segment(&self, motors: &[i8; 8], dt: f64) -> Result<Segment, PlantError> {
        // Only a flight makes the state non-finite, and then `diverged_since` left pos.z NaN:
        // one number tells a diverged plant.
        if !self.state.pos.z.is_finite() {
            return Err(self.still_diverged());
        }
        if !(dt.is_finite() && dt > 0.0 && dt <= 3600.0) {
            return Err(PlantError::Dt(dt));
        }
        if let Some(i) = motors.iter().position(|m| !(-15..=15).contains(m)) {
            return Err(PlantError::Motor { index: i, value: i64::from(motors[i]) });
        }
        let n = (dt / self.h - 1e-9).ceil().max(1.0) as usize;
        Ok(Segment { motors: *motors, n, h: dt / n as f64, dt })
    }

    fn run_segments(&mut self, segs: &[Segment]) {
        #[cfg(target_arch = "x86_64")]
        if self.fma {
            // SAFETY: `fma` is only set where the CPU has AVX2 and FMA (`Plant::new`).
            unsafe { self.segments_fma(segs) };
            return;
        }
        self.segments_any(segs);
    }

    /// The sub-step loop compiled for AVX2 + FMA: the free-flight step (fast.rs) inlines
    /// into it, so its fused multiply-adds are single instructions. Same f64s as
    /// [`Plant::segments_any`] (every operation is correctly rounded either way).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn segments_fma(&mut self, segs: &[Segment]) {
        self.segments_body::<fast::Avx>(segs);
    }

    /// The sub-step loop for any x86-64 (or other) CPU: `f64::mul_add` is the library's
    /// correctly rounded `fma` there.
    #[inline(never)]
    fn segments_any(&mut self, segs: &[Segment]) {
        self.segments_body::<fast::Soft>(segs);
    }

    #[inline(always)]
    fn segments_body<S: fast::Lanes>(&mut self, segs: &[Segment]) {
        let Some(first) = segs.first() else { return };
        let mut m = self.fast.scaled::<S>(first.h);
        for s in segs {
            if s.h != m.h() {
                m = self.fast.scaled(s.h);
            }
            self.thrusters.command(&s.motors);
            self.thrusters.set_step(s.h);
            let t0 = self.t;
            self.run_substeps(s.n, &m);
            self.t = t0;
            self.tick(s.dt);
        }
    }

    /// Sample the sensors now (their drift catches up with the time since the last sample).
    pub fn sample(&mut self) -> Reading {
        #[cfg(target_arch = "x86_64")]
        if self.fma {
            // SAFETY: `fma` is only set where the CPU has AVX2 and FMA (`Plant::new`).
            return unsafe { self.sample_fma() };
        }
        self.sample_any()
    }

    /// [`Plant::sample`] compiled for AVX2 + FMA (rounding to counts is one instruction
    /// there; the same f64s, as nothing in it is fused).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn sample_fma(&mut self) -> Reading {
        self.sample_any()
    }

    #[inline(always)]
    fn sample_any(&mut self) -> Reading {
        let dt = self.t - self.last_sample;
        if dt > 0.0 {
            self.gauges.drift(&mut self.rng_sensor, dt);
            self.gyros.drift(&mut self.rng_sensor, dt);
            self.last_sample = self.t;
        }
        let r = self.state.rot();
        let up = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
        let depths = self.gauge_pos.map(|g| -(self.state.pos.z + up.dot(&g)));
        Reading {
            gauges: self.gauges.sample(&mut self.rng_sensor, &depths),
            gyros: self.gyros.sample(&mut self.rng_sensor, &self.state.w()),
        }
    }

    /// Pushes, jets and leaks (rare; the thrusters are added by the caller).
    #[inline(never)]
    fn other_loads(&mut self, h: f64) -> Vector6<f64> {
        let s = &self.state;
        let r = s.rot();
        let mut c = Vector6::zeros();
        if !self.divers.pushes.is_empty() {
            c += self.divers.push_wrench(self.t, &r);
        }
        if !self.pool.jets.is_empty() {
            for (g, j) in self.gusts.iter_mut().zip(&self.pool.jets) {
                // Gusting: an Ornstein–Uhlenbeck factor about 1 with a 2 s memory.
                let a = h / 2.0;
                let x: f64 = StandardNormal.sample(&mut self.rng_env);
                *g = 1.0 + (*g - 1.0) * (1.0 - a) + j.gust * (2.0 * a).sqrt() * x;
            }
            c += self.pool.jet_wrench(self.t, &s.pos, &r, &self.gusts);
        }
        for &(t0, which) in &self.leaks {
            if reached(self.t, t0) {
                let kg = (self.params.leak_rate_kg_s * (self.t - t0)).clamp(0.0, 30.0);
                let f = r.transpose() * Vector3::new(0.0, 0.0, -kg * G);
                let m = which.position().cross(&f);
                add_wrench(&mut c, &f, &m);
            }
        }
        c
    }

    /// The sub-step loop: the state stays flat from step to step (it goes back to
    /// `self.state` only around the rare paths and at the end). Step i starts at
    /// `t0 + i·h` (`self.t`, what the schedules see); the caller sets the clock after it.
    #[inline(always)]
    fn run_substeps<S: fast::Lanes>(&mut self, n: usize, m: &fast::Scaled<S>) {
        let h = m.h();
        let t0 = self.t;
        let mut xs = fast::St::<S>::load(&fast::to_flat(&self.state));
        let mut depth = self.fast.cb_depth(&xs.store());
        for i in 0..n {
            self.t = t0 + i as f64 * h;
            let x = xs.store();
            let pos = Vector3::new(x[0], x[1], x[2]);
            let holding = self.divers.holding(self.t);
            if holding {
                self.divers.latch(self.t, &pos);
            }
            let mut c: fast::Wrench<S> = if self.thrusters.deep(x[2]) {
                self.thrusters.wrench_deep_lanes()
            } else {
                fast::Wrench::from6(&self.thrusters.wrench(x[2], &fast::up(&x)).into())
            };
            if !(self.divers.pushes.is_empty() && self.pool.jets.is_empty() && self.leaks.is_empty()) {
                self.state = fast::from_flat(&x);
                c = c.add(&fast::Wrench::from6(&self.other_loads(h).into()));
            }
            // Contact only matters near a surface; within one step the origin moves < 1 cm.
            let touching = self.pool.near_moving(&pos, &Vector3::new(x[8], x[9], x[10]), h);
            let buoy = self.body.buoyancy(depth);
            if !touching && !holding && !self.general_only {
                // Free flight (the usual case): the flat, straight-line RK4 of fast.rs.
                (xs, depth) = self.fast.step_st(&xs, &c, buoy, m);
                self.thrusters.advance();
            } else {
                self.state = fast::from_flat(&x);
                self.substep_general(h, &Vector6::from(c.to6()), touching, holding, buoy);
                let x = fast::to_flat(&self.state);
                xs = fast::St::load(&x);
                depth = self.fast.cb_depth(&x);
            }
        }
        self.state = fast::from_flat(&xs.store());
    }

    /// The nalgebra RK4 step with contact and/or holding wrenches (state dependent, so
    /// evaluated at every stage); rarer than free flight, kept out of the inlined hot loop.
    #[inline(never)]
    fn substep_general(&mut self, h: f64, c: &Vector6<f64>, touching: bool, holding: bool, buoy: f64) {
        let c = *c;
        let t = self.t;
        let (body, pool, divers) = (&self.body, &self.pool, &self.divers);
        let f = |s: &BodyState| {
            let r = s.rot();
            let mut tau = c;
            if touching {
                tau += pool.contact(&s.pos, &r, &s.v(), &s.w());
            }
            if holding {
                tau += divers.hold_wrench(t, s, &r);
            }
            body.deriv(s, &r, &tau, buoy)
        };
        let s0 = self.state;
        let k1 = f(&s0);
        let k2 = f(&s0.add(&k1, 0.5 * h));
        let k3 = f(&s0.add(&k2, 0.5 * h));
        let k4 = f(&s0.add(&k3, h));
        let mut s = s0;
        s.pos += (k1.pos + (k2.pos + k3.pos) * 2.0 + k4.pos) * (h / 6.0);
        s.quat += (k1.quat + (k2.quat + k3.quat) * 2.0 + k4.quat) * (h / 6.0);
        s.nu += (k1.nu + (k2.nu + k3.nu) * 2.0 + k4.nu) * (h / 6.0);
        s.slosh += (k1.slosh + (k2.slosh + k3.slosh) * 2.0 + k4.slosh) * (h / 6.0);
        // Renormalise by one Newton step for 1/√|q|² (|q|² is within ~1e-7 of 1 after a step):
        // exact to ~1e-14, and no square root or division in the inner loop.
        s.quat *= 0.5 * (3.0 - s.quat.norm_squared());
        self.state = s;
        self.thrusters.advance();
    }
}

#[cfg(test)]
mod tests;

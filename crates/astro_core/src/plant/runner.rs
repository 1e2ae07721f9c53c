//! Closed-loop runner: the plant flown by the Rust controller core on a scenario, returning
//! whole trajectories (for the experiments issue's batch runs and fits).
//!
//! One control cycle at t_k: sample the sensors (RdAtoD), apply the scenario's schedule
//! (panel, Euler angles, gains, hand controllers), run the controller, record, then fly:
//! the previous motor commands stay on for `actuation_delay_s` (the 1990 loop spends most of
//! its 0.40 s computing before FireMotors), the new ones for the rest of the period.
//!
//! With `zero_first`, divers first hold the vehicle for the §4.0 zeroing procedure: level
//! with PGADJ1 (gauges 1 to 2), on its side (90° roll) with PGADJ4 (4 to 3), at 45° roll with
//! PGADJ23 (2 to 3), then level again in plain zero-reset to capture the gyro zeros. That
//! takes [`ZERO_PHASE_S`] × 4 of plant time before the scenario's t = 0, and again if the
//! operator's check of the result fails ([`zero_is_good`]).

use super::divers::{Hold, Push};
use super::pool::Jet;
use super::{reached, LeakBox, Num, Params, Plant, PlantError, Reading, Truth};
use crate::controller::{Controller, Gains, Profile, RawInput};

/// Length of each zeroing phase, s.
pub const ZERO_PHASE_S: f64 = 6.0;

/// A random-direction push: (t_start s, duration s, |force| N, |torque| N m).
pub type RandomPush = (f64, f64, f64, f64);

/// Everything a closed-loop run needs; times are scenario seconds from t = 0.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub duration_s: f64,
    /// Control cycle, s (0.40 for the 1990 loop, 0.02 for 50 Hz).
    pub control_period_s: f64,
    /// Time from a sample to its thruster command, s; `None` = 0.75 × period.
    pub actuation_delay_s: Option<f64>,
    /// Replace the profile's integral step (0.395 s in the thesis profile); `None` = keep.
    pub tsample_s: Option<f64>,
    pub params: Params,
    pub profile: Profile,
    /// (t, switch byte), applied at the first cycle at or after t.
    pub panel: Vec<(f64, u8)>,
    /// (t, roll°, pitch°): RX_Euler.
    pub euler: Vec<(f64, i32, i32)>,
    pub gains: Vec<(f64, Gains)>,
    pub thc: Vec<(f64, [u8; 3])>,
    pub rhc: Vec<(f64, [u8; 3])>,
    pub pushes: Vec<Push>,
    pub random_pushes: Vec<RandomPush>,
    pub holds: Vec<Hold>,
    pub jets: Vec<Jet>,
    pub leaks: Vec<(f64, LeakBox)>,
    /// Initial pose at rest: roll°, pitch°, yaw°, depth ft, x m, y m.
    pub initial: [f64; 6],
    pub zero_first: bool,
}

impl Default for Scenario {
    /// 60 s at (0°, 0°), thesis cycle, power + P + D + I + depth on, zeroed first.
    fn default() -> Self {
        let params = Params::default();
        let depth = params.trim_depth_ft;
        Scenario {
            duration_s: 60.0,
            control_period_s: 0.40,
            actuation_delay_s: None,
            tsample_s: None,
            params,
            profile: Profile::thesis(),
            panel: vec![(0.0, 0xEC)],
            euler: Vec::new(),
            gains: Vec::new(),
            thc: Vec::new(),
            rhc: Vec::new(),
            pushes: Vec::new(),
            random_pushes: Vec::new(),
            holds: Vec::new(),
            jets: Vec::new(),
            leaks: Vec::new(),
            initial: [0.0, 0.0, 0.0, depth, 0.0, 0.0],
            zero_first: true,
        }
    }
}

/// Per-cycle records, each `Vec` of length `n` (× width for the multi-column ones).
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    pub n: usize,
    /// Scenario time of each sample, s.
    pub t: Vec<f64>,
    /// True ZYX angles, degrees; depth ft; position m; body rates deg/s.
    pub roll: Vec<f64>,
    pub pitch: Vec<f64>,
    pub yaw: Vec<f64>,
    pub depth: Vec<f64>,
    pub position: Vec<[f64; 3]>,
    pub omega: Vec<[f64; 3]>,
    /// Raw counts as sampled.
    pub gauges: Vec<[u16; 4]>,
    pub gyros: Vec<[u16; 3]>,
    /// Controller output of the cycle.
    pub motors: Vec<[i8; 8]>,
    pub est_roll: Vec<f64>,
    pub est_pitch: Vec<f64>,
    pub theta_e: Vec<f64>,
    pub prop: Vec<[i32; 3]>,
    pub deriv: Vec<[i32; 3]>,
    pub integ: Vec<[i32; 2]>,
    pub depth_cmd: Vec<[i32; 3]>,
    pub esum: Vec<[f64; 2]>,
    pub panel: Vec<u8>,
    pub leaks: Vec<u8>,
    /// Controller hold depth, mean gauge counts.
    pub hold_depth: Vec<i64>,
    /// RdAtoD's zero-adjusted gauges (what WPVASTRO.C stores in `data[][]`), counts.
    pub pgauge: Vec<[i32; 4]>,
}

impl Trajectory {
    /// Empty, with room for `n` cycles (no reallocation while recording).
    fn with_capacity(n: usize) -> Self {
        Trajectory {
            n: 0,
            t: Vec::with_capacity(n),
            roll: Vec::with_capacity(n),
            pitch: Vec::with_capacity(n),
            yaw: Vec::with_capacity(n),
            depth: Vec::with_capacity(n),
            position: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            gauges: Vec::with_capacity(n),
            gyros: Vec::with_capacity(n),
            motors: Vec::with_capacity(n),
            est_roll: Vec::with_capacity(n),
            est_pitch: Vec::with_capacity(n),
            theta_e: Vec::with_capacity(n),
            prop: Vec::with_capacity(n),
            deriv: Vec::with_capacity(n),
            integ: Vec::with_capacity(n),
            depth_cmd: Vec::with_capacity(n),
            esum: Vec::with_capacity(n),
            panel: Vec::with_capacity(n),
            leaks: Vec::with_capacity(n),
            hold_depth: Vec::with_capacity(n),
            pgauge: Vec::with_capacity(n),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn push(&mut self, t: f64, tr: &Truth, rd: &Reading, c: &crate::controller::CycleOutput, panel: u8, leaks: u8, hold: i64) {
        self.n += 1;
        self.t.push(t);
        self.roll.push(tr.roll);
        self.pitch.push(tr.pitch);
        self.yaw.push(tr.yaw);
        self.depth.push(tr.depth);
        self.position.push(tr.position_m);
        self.omega.push(tr.omega_dps);
        self.gauges.push(rd.gauges);
        self.gyros.push(rd.gyros);
        self.motors.push(c.motors);
        self.est_roll.push(c.roll);
        self.est_pitch.push(c.pitch);
        self.theta_e.push(c.theta_e);
        self.prop.push(c.prop);
        self.deriv.push(c.deriv);
        self.integ.push(c.integ);
        self.depth_cmd.push(c.depth);
        self.esum.push(c.esum);
        self.panel.push(panel);
        self.leaks.push(leaks);
        self.hold_depth.push(hold);
        self.pgauge.push(c.pgauge);
    }
}

fn check(s: &Scenario) -> Result<(), PlantError> {
    let bad = |m: String| Err(PlantError::Arg(m));
    if let Err(e) = s.params.check() {
        return bad(format!("scenario.params: {e}"));
    }
    if !(s.duration_s.is_finite() && s.duration_s > 0.0 && s.duration_s <= 1.0e5) {
        return bad(format!("scenario.duration = {} s must be in (0, 1e5]", Num(s.duration_s)));
    }
    if !(s.control_period_s.is_finite() && s.control_period_s >= s.params.physics_dt_s && s.control_period_s <= 10.0) {
        return bad(format!("scenario.control_period = {} s must be in [physics_dt, 10]", Num(s.control_period_s)));
    }
    // The runner flies whole cycles, each recorded at its t_k and then flown for the period
    // after it (docs/plant.md, "Closed-loop runner"): floor(duration / period) of them.
    // Shorter than one period there is none, and empty arrays would pass for a run.
    if cycles(s) == 0 {
        return bad(format!(
            "scenario.duration = {} s is shorter than one scenario.control_period = {} s: the runner \
             flies whole control cycles (each samples at its t_k, then flies the period after it), \
             so duration must be at least control_period",
            Num(s.duration_s), Num(s.control_period_s)
        ));
    }
    if let Some(d) = s.actuation_delay_s {
        if !(d.is_finite() && (0.0..=s.control_period_s).contains(&d)) {
            return bad(format!("scenario.actuation_delay = {d} s must be in [0, control_period]", d = Num(d)));
        }
    }
    if let Some(ts) = s.tsample_s {
        if !(ts.is_finite() && ts > 0.0 && ts <= 10.0) {
            return bad(format!("scenario.tsample = {ts} s must be in (0, 10]", ts = Num(ts)));
        }
    }
    Ok(())
}

/// The whole control cycles in `s.duration_s`.
fn cycles(s: &Scenario) -> usize {
    (s.duration_s / s.control_period_s + 1e-9).floor() as usize
}

/// Value of a step schedule at time t (last entry whose time t has [`reached`]), if any is due.
fn due<T: Copy>(sched: &[(f64, T)], next: &mut usize, t: f64) -> Option<T> {
    let mut out = None;
    while *next < sched.len() && reached(t, sched[*next].0) {
        out = Some(sched[*next].1);
        *next += 1;
    }
    out
}

/// The §4.0 zeroing procedure from plant time 0, 4·ZERO_PHASE_S long, done again (at most
/// [`ZERO_ATTEMPTS`] times in all) while [`zero_is_good`] finds it bad; returns its length.
fn zero(plant: &mut Plant, ctl: &mut Controller, period: f64) -> Result<f64, PlantError> {
    let phases: [(f64, u8); 4] = [(0.0, 0x18), (90.0, 0x14), (45.0, 0x12), (0.0, 0x10)];
    let n = (ZERO_PHASE_S / period).round().max(1.0) as usize;
    let capture = ZERO_CAPTURE_CYCLES.min(n);
    let mut t0 = plant.time();
    for _ in 0..ZERO_ATTEMPTS {
        let mut shown = [(0.0, 0.0); ZERO_CAPTURE_CYCLES];
        for (roll, panel) in phases {
            plant.add_hold(Hold::at_degrees(t0, ZERO_PHASE_S, roll, 0.0, None));
            // Move to the attitude with the power off, then zero over the last cycles.
            ctl.set_panel(0x00);
            for k in 0..n {
                if k == n - capture {
                    ctl.set_panel(panel);
                }
                let rd = plant.sample();
                let o = ctl.step(&RawInput { gauges: rd.gauges, gyros: rd.gyros, thc: [0x80; 3], rhc: [0x80; 3] });
                if k >= n - capture {
                    shown[k - (n - capture)] = (o.roll, o.pitch);
                }
                plant.advance(&[0; 8], period)?;
            }
            t0 = plant.time();
        }
        if zero_is_good(&shown[..capture]) {
            break;
        }
    }
    ctl.set_panel(0x00);
    Ok(t0)
}

/// The zeroing's capture cycles per phase.
pub const ZERO_CAPTURE_CYCLES: usize = 3;
/// How often the operator zeroes at most before flying anyway.
pub const ZERO_ATTEMPTS: usize = 3;
/// A level-held vehicle shown further off level than this (degrees) is zeroed again.
pub const ZERO_CHECK_DEG: f64 = 10.0;

/// The operator's look at the station's display during the last, level phase of a zeroing,
/// whose attitude already uses the gauge adjusts just taken: `shown` holds its (roll, pitch)
/// in degrees. A capture keeps its last sample, so a gauge spike there gives a zero that is
/// tens of degrees out for the whole run; the median ignores a one-sample spike.
///
/// ```
/// use astro_core::plant::runner::zero_is_good;
/// assert!(zero_is_good(&[(1.0, -2.0), (90.0, 0.5), (-0.5, 2.2)]));
/// assert!(!zero_is_good(&[(180.0, 67.4), (-179.0, 66.0), (180.0, 67.0)]));
/// ```
pub fn zero_is_good(shown: &[(f64, f64)]) -> bool {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    median(shown.iter().map(|s| s.0.abs()).collect()) <= ZERO_CHECK_DEG
        && median(shown.iter().map(|s| s.1.abs()).collect()) <= ZERO_CHECK_DEG
}

/// Fly `s` with seed `seed`. A divergence of the plant state is reported in scenario time
/// (the `t` of the trajectory), or as during the zeroing.
pub fn run(s: &Scenario, seed: u64) -> Result<Trajectory, PlantError> {
    check(s)?;
    let mut plant = Plant::new(s.params.clone(), seed);
    let [r0, p0, y0, d0, x0, yy0] = s.initial;
    // With zero_first the zeroing holds it level at the start's position and yaw first (rolled
    // 45° and 90° the octagon's corners are where they were level): longways, a level hull
    // can reach a wall that the start's attitude keeps clear of. Both poses are checked, and
    // a message prints the ranges both allow.
    plant.check_start("scenario.initial.", [r0, p0, y0], s.zero_first, d0, x0, yy0)?;
    for (i, h) in s.holds.iter().enumerate() {
        if let Some(pos) = &h.pos {
            plant.check_hold_position(&format!("scenario.holds[{i}]."), pos)?;
        }
    }
    for (i, j) in s.jets.iter().enumerate() {
        plant.check_jet_position(&format!("scenario.jets[{i}]."), &j.pos)?;
    }
    let mut profile = s.profile.clone();
    if let Some(ts) = s.tsample_s {
        profile.tsample = ts;
    }
    let mut ctl = Controller::new(profile);
    let period = s.control_period_s;
    let offset = if s.zero_first {
        plant.set_pose(0.0, 0.0, y0, d0, x0, yy0);
        let off = zero(&mut plant, &mut ctl, period)
            .map_err(|e| PlantError::Arg(format!("{e} (plant time, in the §4.0 zeroing before the scenario's t = 0)")))?;
        // Divers put it where the scenario starts, at rest.
        plant.set_pose(r0, p0, y0, d0, x0, yy0);
        off
    } else {
        plant.set_pose(r0, p0, y0, d0, x0, yy0);
        0.0
    };
    for p in &s.pushes {
        plant.add_push(Push { t_start: p.t_start + offset, ..*p });
    }
    for &(t, d, f, m) in &s.random_pushes {
        plant.add_random_push(t + offset, d, f, m);
    }
    for h in &s.holds {
        plant.add_hold(Hold { t_start: h.t_start + offset, ..*h });
    }
    for j in &s.jets {
        plant.add_jet(Jet { t_start: j.t_start + offset, t_end: j.t_end + offset, ..*j });
    }
    for &(t, b) in &s.leaks {
        plant.add_leak(t + offset, b);
    }
    let delay = s.actuation_delay_s.unwrap_or(0.75 * period).min(period);
    let n = cycles(s);
    let mut traj = Trajectory::with_capacity(n);
    let (mut ip, mut ie, mut ig, mut it, mut ir) = (0, 0, 0, 0, 0);
    let (mut thc, mut rhc) = ([0x80u8; 3], [0x80u8; 3]);
    let mut motors = [0i8; 8];
    let euler: Vec<(f64, (i32, i32))> = s.euler.iter().map(|&(t, r, p)| (t, (r, p))).collect();
    for k in 0..n {
        let t = k as f64 * period;
        let rd = plant.sample();
        if let Some(g) = due(&s.gains, &mut ig, t) {
            ctl.set_gains(g);
        }
        if let Some((r, p)) = due(&euler, &mut ie, t) {
            ctl.set_euler(r, p);
        }
        if let Some(b) = due(&s.panel, &mut ip, t) {
            ctl.set_panel(b);
        }
        if let Some(v) = due(&s.thc, &mut it, t) {
            thc = v;
        }
        if let Some(v) = due(&s.rhc, &mut ir, t) {
            rhc = v;
        }
        let out = ctl.step(&RawInput { gauges: rd.gauges, gyros: rd.gyros, thc, rhc });
        traj.push(t, &plant.truth(), &rd, &out, ctl.panel(), plant.leak_bits(), ctl.hold_depth());
        if delay > 0.0 && period - delay > 1e-12 {
            plant.advance_pair((&motors, delay), (&out.motors, period - delay)).map_err(|e| e.shifted(-offset))?;
            motors = out.motors;
        } else {
            if delay > 0.0 {
                plant.advance(&motors, delay).map_err(|e| e.shifted(-offset))?;
            }
            motors = out.motors;
            if period - delay > 1e-12 {
                plant.advance(&motors, period - delay).map_err(|e| e.shifted(-offset))?;
            }
        }
    }
    Ok(traj)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step45(seed: u64) -> Trajectory {
        let s = Scenario { duration_s: 40.0, euler: vec![(0.0, 45, 0)], ..Scenario::default() };
        run(&s, seed).unwrap()
    }

    #[test]
    fn given_zeroing_then_level_vehicle_reads_near_level() {
        // Power off, divers holding it level: the estimate must match the truth.
        let s = Scenario {
            duration_s: 20.0,
            panel: vec![(0.0, 0x00)],
            holds: vec![Hold::at_degrees(0.0, 30.0, 0.0, 0.0, None)],
            ..Scenario::default()
        };
        let tr = run(&s, 3).unwrap();
        let err: f64 = tr.est_roll.iter().zip(&tr.roll).map(|(e, r)| e - r).sum::<f64>() / tr.n as f64;
        let perr: f64 = tr.est_pitch.iter().zip(&tr.pitch).map(|(e, r)| e - r).sum::<f64>() / tr.n as f64;
        assert!(err.abs() < 2.0 && perr.abs() < 2.0, "estimate bias roll {err} pitch {perr}");
    }

    #[test]
    fn given_45_roll_step_then_vehicle_rolls_toward_45_and_stays_finite() {
        let tr = step45(1);
        let last: f64 = tr.roll[tr.n - 25..].iter().sum::<f64>() / 25.0;
        assert!((last - 45.0).abs() < 12.0, "late mean roll {last}");
        assert!(tr.roll.iter().all(|r| r.is_finite()));
    }

    #[test]
    fn given_same_seed_then_same_trajectory() {
        let a = step45(5);
        let b = step45(5);
        assert_eq!(a.roll, b.roll);
        assert_eq!(a.motors, b.motors);
    }

    #[test]
    fn given_bad_scenario_then_error_names_field() {
        let s = Scenario { control_period_s: 0.0, ..Scenario::default() };
        assert!(run(&s, 0).unwrap_err().to_string().contains("scenario.control_period"));
    }

    #[test]
    fn given_duration_shorter_than_one_control_period_then_error_names_both() {
        // GIVEN runs with no whole control cycle in them
        for (d, p) in [(0.3, 0.4), (1.0, 5.0)] {
            let s = Scenario { duration_s: d, control_period_s: p, zero_first: false, ..Scenario::default() };
            // WHEN flown THEN a ValueError names duration and control_period (not 0 rows)
            let e = run(&s, 0).unwrap_err().to_string();
            assert!(e.starts_with(&format!("scenario.duration = {d} s is shorter than one scenario.control_period = {p} s")), "{e}");
        }
        // AND exactly one period gives the one cycle at t = 0
        let s = Scenario { duration_s: 0.4, zero_first: false, ..Scenario::default() };
        assert_eq!(run(&s, 0).unwrap().t, vec![0.0]);
    }

    #[test]
    fn given_initial_pose_tilted_into_the_bottom_then_error_names_depth_attitude_and_limit() {
        // GIVEN a start at 45° pitch, deep enough that a hull corner is 0.182 m in the bottom
        let mut s = Scenario { duration_s: 2.0, zero_first: false, ..Scenario::default() };
        s.initial = [0.0, 45.0, 0.0, 10.666, 0.0, 0.0];
        // WHEN run THEN refused, naming the path, the attitude and the limit there
        let e = run(&s, 0).unwrap_err().to_string();
        assert!(e.starts_with("scenario.initial.depth = 10.666 ft at roll 0°, pitch 45°, yaw 0° puts the hull"), "{e}");
    }

    #[test]
    fn given_start_clear_of_the_wall_tilted_but_not_level_then_the_zeroing_pose_is_refused() {
        // GIVEN a nose-down start near the end wall: vertical, the hull's length points down
        let lim = Plant::new(Params::default(), 0).position_limits();
        let mut s = Scenario { duration_s: 2.0, ..Scenario::default() };
        s.initial = [0.0, 90.0, 0.0, 6.0, lim.x_m, 0.0];
        assert!(run(&Scenario { zero_first: false, ..s.clone() }, 0).is_ok());
        // WHEN zeroed first (held level there) THEN refused: level, the hull's end is in the wall
        let e = run(&s, 0).unwrap_err().to_string();
        assert!(e.contains("roll 0°, pitch 0°, yaw 0° puts the hull") && e.contains("zeroing"), "{e}");
    }

    #[test]
    fn given_zero_first_start_outside_the_pool_then_the_printed_range_is_what_both_poses_allow() {
        // GIVEN a start far out at 90° pitch (its own x range is the box's ±11.023 m), zeroed
        // first, held level there (±11.005 m end-on)
        let mut s = Scenario { duration_s: 0.4, ..Scenario::default() };
        s.initial = [0.0, 90.0, 0.0, 6.0, 30.0, 0.0];
        // WHEN run THEN the message prints the level pose's range and says why
        let e = run(&s, 0).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "scenario.initial.x = 30 m is outside the pool: x must be in -11.005..11.005 m, as the §4.0 \
                 zeroing (zero_first) holds the vehicle level there first (at roll 0°, pitch 0°, yaw 0° the hull \
                 reaches 0.425 m"
            ),
            "{e}"
        );
        // AND the printed limit starts the run at the first try
        s.initial[4] = 11.005;
        run(&s, 0).unwrap();
        // AND without the zeroing the start's own range is printed
        s.initial[4] = 30.0;
        let e = run(&Scenario { zero_first: false, ..s.clone() }, 0).unwrap_err().to_string();
        assert!(e.contains("x must be in -11.023..11.023 m (the hull's least half-width"), "{e}");
    }

    #[test]
    fn given_initial_position_outside_the_pool_then_error_names_it() {
        let mut s = Scenario { duration_s: 2.0, ..Scenario::default() };
        s.initial[4] = 100.0;
        let e = run(&s, 0).unwrap_err().to_string();
        assert!(e.starts_with("scenario.initial.x = 100 m is outside the pool"), "{e}");
    }

    #[test]
    fn given_scenario_that_diverges_then_error_gives_scenario_time() {
        let push = Push { t_start: 1.0, duration: 1.0, force: nalgebra::Vector3::new(1e9, 0.0, 0.0), torque: nalgebra::Vector3::zeros(), pool_frame: false };
        let s = Scenario { duration_s: 4.0, pushes: vec![push], ..Scenario::default() };
        let e = run(&s, 0).unwrap_err();
        assert!(matches!(e, PlantError::Diverged(_)), "{e:?}");
        assert!(e.to_string().contains("from t = 0.800 s to t = 1.200 s"), "{e}");
    }
}

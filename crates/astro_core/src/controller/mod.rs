//! The thesis flight software's controller arithmetic (thesis §3, Appendix A), one module per
//! concern in the PX4 AttitudeControl style. The contract, operation by operation, is
//! docs/controller.md; the pure-Python reference (python/astro/reference) is its oracle.
//!
//! ```
//! use astro_core::controller::{Controller, Gains, RawInput, Profile};
//! let mut c = Controller::new(Profile::thesis());
//! c.set_gains(Gains { p: [8, 8, 8], d: [8, 8, 10], i: [6, 7], depth: [40, 40, 40] });
//! c.set_panel(0xEC);
//! c.set_euler(45, 0);
//! let out = c.step(&RawInput { gauges: [2048; 4], gyros: [2048; 3], thc: [0x80; 3], rhc: [0x80; 3] });
//! assert_eq!(out.prop[0], 15); // level vehicle, 45° roll wanted: full positive roll command
//! ```

pub mod angle_axis;
pub mod depth;
pub mod gauges;
mod lanes;
pub mod legs;
pub mod mixer;
pub mod panel;
pub mod pid;
pub mod profile;
pub mod state;

use nalgebra::Rotation3;

pub use gauges::Zeros;
pub use mixer::Terms;
pub use profile::Profile;
pub use state::ControllerState;

/// Controller gains, as the station sends them (RX_PGain, RX_RGain, RX_IGain, RX_DpGain),
/// each 0..255 (dimensionless; divided by the profile's scales).
///
/// ```
/// use astro_core::controller::Gains;
/// assert_eq!(Gains::thesis().i, [6, 7]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gains {
    /// Proportional roll, pitch, yaw.
    pub p: [u8; 3],
    /// Derivative (rate) roll, pitch, yaw.
    pub d: [u8; 3],
    /// Integral roll, pitch.
    pub i: [u8; 2],
    /// Depth x, y, z.
    pub depth: [u8; 3],
}

impl Gains {
    /// The final gains of Table 5.2.1: P 8/8/8, D 8/8/10, I 6/7, depth 40/40/40.
    pub const fn thesis() -> Self {
        Gains { p: [8, 8, 8], d: [8, 8, 10], i: [6, 7], depth: [40, 40, 40] }
    }
}

impl Default for Gains {
    fn default() -> Self {
        Gains::thesis()
    }
}

/// One raw sample and the hand controllers.
///
/// Counts are 12-bit (0..4095; callers validate — the Python layer rejects anything else).
///
/// ```
/// use astro_core::controller::RawInput;
/// let level = RawInput { gauges: [2048; 4], ..RawInput::default() };
/// assert_eq!(level.thc, [0x80; 3]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RawInput {
    /// Pressure gauges 1–4, raw counts (grow with depth).
    pub gauges: [u16; 4],
    /// Rate gyros roll, pitch, yaw, raw counts (2048 ≈ 0 °/s, ≈ 22.9 counts per °/s).
    pub gyros: [u16; 3],
    /// Translational hand controller x, y, z bytes (0x80 centre).
    pub thc: [u8; 3],
    /// Rotational hand controller roll, pitch, yaw bytes (0x80 centre).
    pub rhc: [u8; 3],
}

impl Default for RawInput {
    fn default() -> Self {
        RawInput { gauges: [2048; 4], gyros: [2048; 3], thc: [0x80; 3], rhc: [0x80; 3] }
    }
}

/// Everything one cycle produced (docs/controller.md §7).
///
/// ```
/// use astro_core::controller::{Controller, RawInput};
/// let mut c = Controller::default();
/// c.set_panel(0x80); // power only: the hand controllers drive the thrusters
/// let o = c.step(&RawInput { thc: [0xFF, 0x80, 0x80], ..RawInput::default() });
/// assert_eq!(o.motors, [15, 15, 15, 15, 0, 0, 0, 0]); // full +x
/// assert_eq!(o.port_words, [0x00, 0xFF, 0xFF, 0x00, 0x00]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CycleOutput {
    /// Thruster commands −15..15, LSX USX LPX UPX LY UY SZ PZ; negative = reversed.
    pub motors: [i8; 8],
    /// JetSelect direction byte (bit i ⇔ motor i reversed).
    pub signs: u8,
    /// `signs ^ OldSigns` when FireMotors ran, else 0.
    pub flips: u8,
    /// A reversal-through-zero step was output first (`flips != 0`).
    pub reversal: bool,
    /// Final EngageMotors words: PORT1A, PORT1B, PORT1C, PORT2A, PORT2C (direction bits).
    pub port_words: [u8; 5],
    /// The reversal zero step's port words, if any.
    pub zero_step_ports: Option<[u8; 5]>,
    /// Current roll γc, degrees (profile π), every cycle.
    pub roll: f64,
    /// Current pitch βc, degrees (profile π), every cycle.
    pub pitch: f64,
    /// Angle-axis error θe, degrees (0 when P did not run).
    pub theta_e: f64,
    /// Axis k (zeros when P did not run).
    pub k: [f64; 3],
    /// Proportional terms roll, pitch, yaw, thruster steps.
    pub prop: [i32; 3],
    /// Derivative terms roll, pitch, yaw, thruster steps.
    pub deriv: [i32; 3],
    /// Integral terms roll, pitch, thruster steps.
    pub integ: [i32; 2],
    /// Depth terms x, y, z, thruster steps.
    pub depth: [i32; 3],
    /// Integral sums after the cycle, degree-seconds.
    pub esum: [f64; 2],
    /// Adjusted gauges, counts.
    pub pgauge: [i32; 4],
    /// Adjusted, flipped gyros, counts (2048 = zero rate).
    pub gyros: [i32; 3],
}

/// The sample-only half of a cycle (see [`Controller::step_many`]).
#[derive(Clone, Copy, Debug, Default)]
struct Sensed {
    pgauge: [i32; 4],
    gyros: [i32; 3],
    gammac: f64,
    betac: f64,
    theta_e: f64,
    k: [f64; 3],
    terms: Terms,
}

/// The flight-software controller: state of WPVASTRO.C's globals for one vehicle.
///
/// ```
/// use astro_core::controller::{Controller, Profile, RawInput};
/// let mut c = Controller::new(Profile::thesis());
/// let out = c.step(&RawInput::default());
/// assert_eq!(out.motors, [0; 8]); // power off
/// ```
#[derive(Clone, Debug)]
pub struct Controller {
    profile: Profile,
    gains: Gains,
    panel: u8,
    gammad: f64,
    betad: f64,
    r_desired: Rotation3<f64>,
    esum: [f64; 2],
    ddepth: i64,
    zeros: Zeros,
    last_pgauge: Option<[i32; 4]>,
    capture_pending: bool,
    old_signs: u8,
}

impl Default for Controller {
    fn default() -> Self {
        Controller::new(Profile::thesis())
    }
}

impl Controller {
    /// A controller at start-up (AstroInit): panel 0, desired (0, 0), the profile's gains.
    ///
    /// ```
    /// use astro_core::controller::{Controller, Gains, Profile};
    /// assert_eq!(Controller::new(Profile::thesis()).gains(), Gains::thesis());
    /// ```
    pub fn new(profile: Profile) -> Self {
        let gains = profile.default_gains;
        Controller {
            profile,
            gains,
            panel: 0,
            gammad: 0.0,
            betad: 0.0,
            r_desired: angle_axis::rotation(0.0, 0.0),
            esum: [0.0; 2],
            ddepth: 0,
            zeros: Zeros::default(),
            last_pgauge: None,
            capture_pending: false,
            old_signs: 0,
        }
    }

    /// The profile in use.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Current gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// Replace all gains (RX_PGain/RGain/IGain/DpGain).
    ///
    /// ```
    /// use astro_core::controller::{Controller, Gains};
    /// let mut c = Controller::default();
    /// c.set_gains(Gains { p: [9, 9, 9], ..Gains::thesis() });
    /// assert_eq!(c.gains().p, [9, 9, 9]);
    /// ```
    pub fn set_gains(&mut self, gains: Gains) {
        self.gains = gains;
    }

    /// The switch byte.
    pub fn panel(&self) -> u8 {
        self.panel
    }

    /// RX_SPanel: new switch byte (SPEC §3). Toggling 0x04 clears the integral sums; toggling
    /// 0x08 captures the mean of the last adjusted gauges as the hold depth (deferred to the
    /// next step if no step has run yet).
    ///
    /// ```
    /// use astro_core::controller::{Controller, RawInput};
    /// let mut c = Controller::default();
    /// c.step(&RawInput { gauges: [2000, 2002, 2004, 2007], ..RawInput::default() });
    /// c.set_panel(0x88);
    /// assert_eq!(c.hold_depth(), 2003);
    /// ```
    pub fn set_panel(&mut self, panel: u8) {
        let (clear, capture) = panel::changes(self.panel, panel);
        self.panel = panel;
        if clear {
            self.esum = [0.0; 2];
        }
        if capture {
            match self.last_pgauge {
                Some(pg) => self.ddepth = depth::mean_depth(&pg),
                None => self.capture_pending = true,
            }
        }
    }

    /// RX_Euler: desired roll and pitch, integer degrees (−255..255 on the wire); clears the
    /// integral sums.
    ///
    /// ```
    /// use astro_core::controller::Controller;
    /// let mut c = Controller::default();
    /// c.set_euler(180, -45);
    /// assert_eq!(c.desired(), (3.14159, -45.0 * 3.14159 / 180.0));
    /// ```
    pub fn set_euler(&mut self, roll: i32, pitch: i32) {
        self.gammad = panel::euler_to_rad(roll, self.profile.pi);
        self.betad = panel::euler_to_rad(pitch, self.profile.pi);
        self.r_desired = angle_axis::rotation(self.gammad, self.betad);
        self.esum = [0.0; 2];
    }

    /// Desired roll and pitch, radians (as built with the profile's π).
    pub fn desired(&self) -> (f64, f64) {
        (self.gammad, self.betad)
    }

    /// Integral sums roll, pitch, degree-seconds.
    pub fn esum(&self) -> [f64; 2] {
        self.esum
    }

    /// Hold depth `ddepth`, mean gauge counts (a C `long`).
    pub fn hold_depth(&self) -> i64 {
        self.ddepth
    }

    /// Zero offsets (gauge adjusts and gyro zeros), counts.
    pub fn zeros(&self) -> Zeros {
        self.zeros
    }

    /// One WPVASTRO.C main-loop cycle on a raw sample (docs/controller.md §3).
    ///
    /// ```
    /// use astro_core::controller::{Controller, RawInput};
    /// let mut c = Controller::default();
    /// c.set_panel(0x10 | 0x08); // zero reset, level gauge 1 to 2
    /// let o = c.step(&RawInput { gauges: [2000, 2013, 2048, 2048], ..RawInput::default() });
    /// assert_eq!(o.motors, [0; 8]); // defect 8: no thrust while zeroing
    /// assert_eq!(c.zeros().pgadj, [13, 0, 0]);
    /// ```
    pub fn step(&mut self, raw: &RawInput) -> CycleOutput {
        if self.capture_pending {
            // D5: the first sample after a depth toggle that came before any sample
            self.ddepth = depth::mean_depth(&gauges::adjust_gauges(&raw.gauges, &self.zeros.pgadj));
            self.capture_pending = false;
        }
        if self.panel & panel::ZERO_RESET != 0 {
            return self.reset_cycle(raw);
        }
        let s = self.sense(raw);
        self.act(&s, raw)
    }

    /// Step through `inputs` in order, handing each cycle's output to `sink`; identical to
    /// calling [`Controller::step`] on each, bit for bit. Outside zero-reset mode the
    /// sample-only half of each cycle (RdAtoD, P, D, depth) is computed for a block of samples
    /// first, eight at a time in SIMD lanes (`lanes`), so neighbouring samples overlap.
    ///
    /// ```
    /// use astro_core::controller::{Controller, RawInput};
    /// let inputs = vec![RawInput::default(); 3];
    /// let (mut a, mut b) = (Controller::default(), Controller::default());
    /// a.set_panel(0xEC);
    /// b.set_panel(0xEC);
    /// let mut outs = Vec::new();
    /// a.step_many(&inputs, |o| outs.push(*o));
    /// assert_eq!(outs, inputs.iter().map(|r| b.step(r)).collect::<Vec<_>>());
    /// ```
    pub fn step_many(&mut self, inputs: &[RawInput], mut sink: impl FnMut(&CycleOutput)) {
        const BLOCK: usize = 32;
        let mut i = 0;
        let n = inputs.len();
        let mut buf = [Sensed::default(); BLOCK];
        while i < n {
            if self.capture_pending || self.panel & panel::ZERO_RESET != 0 {
                sink(&self.step(&inputs[i]));
                i += 1;
                continue;
            }
            // sense() reads only state that act() leaves alone outside zero-reset mode
            let m = BLOCK.min(n - i);
            self.sense_block(&inputs[i..i + m], &mut buf[..m]);
            for j in 0..m {
                let o = self.act(&buf[j], &inputs[i + j]);
                sink(&o);
            }
            i += m;
        }
    }

    /// RdAtoD and the terms that depend only on the sample and the settings (P, D, depth).
    #[inline(always)]
    fn sense(&self, raw: &RawInput) -> Sensed {
        let p = &self.profile;
        let panel = self.panel;
        let pgauge = gauges::adjust_gauges(&raw.gauges, &self.zeros.pgadj);
        let gyros = gauges::adjust_gyros(&raw.gyros, &self.zeros.gyroadj);
        let att = gauges::attitude(&pgauge, p);
        let mut s = Sensed { pgauge, gyros, gammac: att.gammac, betac: att.betac, ..Sensed::default() };
        if panel & panel::POWER == 0 {
            return s;
        }
        // sin βc, cos βc from the legs of Eq. (6) (see `legs`), only when P or depth needs them
        let (sinbc, cosbc) = if panel & (panel::PROP | panel::DEPTH) != 0 {
            let b = legs::legs(-(att.q as i64), att.q2 as i64, att.betac);
            (b.sin, b.cos)
        } else {
            (0.0, 1.0)
        };
        if panel & panel::PROP != 0 {
            let rc = angle_axis::rotation_from_sin_cos(att.singc, att.cosgc, sinbc, cosbc);
            let mut aa = angle_axis::angle_axis(&angle_axis::correction(&self.r_desired, &rc), p);
            if aa.near_half_turn {
                // k = skew/(2 sin θe) magnifies the legs' ≤ 4.5e-16 difference from libm's
                // sines by 1/sin θe here: take libm's, as the listing (and the reference) does.
                let ((sg, cg), (sb, cb)) = (att.gammac.sin_cos(), att.betac.sin_cos());
                let rc = angle_axis::rotation_from_sin_cos(sg, cg, sb, cb);
                aa = angle_axis::angle_axis(&angle_axis::correction(&self.r_desired, &rc), p);
            }
            s.theta_e = aa.theta_ed;
            s.k = aa.k;
            s.terms.prop = pid::proportional(aa.theta_ed, &aa.k, &self.gains.p, p);
        }
        if panel & panel::DERIV != 0 {
            s.terms.deriv = pid::derivative(&gyros, &self.gains.d, p);
        }
        if panel & panel::DEPTH != 0 {
            // Eq. (23): the third row of R_current (yaw 0), as the listing writes it; libm's
            // sines and cosines (the reference's) wherever a command sits on a step edge.
            let zpool = [-sinbc, cosbc * att.singc, cosbc * att.cosgc];
            let exact = || {
                let ((sb, cb), (sg, cg)) = (att.betac.sin_cos(), att.gammac.sin_cos());
                [-sb, cb * sg, cb * cg]
            };
            s.terms.depth = depth::depth_commands_checked(depth::mean_depth(&pgauge), self.ddepth, &zpool, exact, &self.gains.depth, p);
        }
        s
    }

    /// The stateful half of a normal-mode cycle: integral, JetSelect, FireMotors, output.
    #[inline(always)]
    fn act(&mut self, s: &Sensed, raw: &RawInput) -> CycleOutput {
        let p = &self.profile;
        let panel = self.panel;
        self.last_pgauge = Some(s.pgauge);
        let mut t = s.terms;
        if panel & panel::POWER == 0 {
            // D2: nothing computed, FireMotors not called, OldSigns kept
            return self.output(s, &t, &[0; 8], 0, None);
        }
        if panel & panel::INTEGRAL != 0 {
            t.integ = pid::integral(&mut self.esum, [self.gammad, self.betad], [s.gammac, s.betac], &self.gains.i, p);
        }
        let (thc, rhc) = panel::hand_controllers(panel, raw.thc, raw.rhc);
        let (mags, signs) = mixer::saturate(&mixer::jet_sums(&thc, &rhc, &t), p.tmax);
        let fired = mixer::fire(&mags, signs, &mut self.old_signs);
        self.output(s, &t, &mags, signs, Some(fired))
    }

    /// WPVASTRO.C reset branch: thrusters to zero (defect 8), then re-zero on the same sample
    /// (docs/controller.md D3).
    fn reset_cycle(&mut self, raw: &RawInput) -> CycleOutput {
        let fired = mixer::fire(&[0; 8], 0, &mut self.old_signs);
        self.zeros.gyroadj = [0; 3];
        let pgauge = gauges::adjust_gauges(&raw.gauges, &self.zeros.pgadj);
        let gyros = gauges::adjust_gyros(&raw.gyros, &self.zeros.gyroadj);
        let att = gauges::attitude(&pgauge, &self.profile);
        self.zeros = panel::zero_reset(self.panel, &raw.gauges, &raw.gyros, self.zeros);
        self.last_pgauge = Some(pgauge);
        let s = Sensed { pgauge, gyros, gammac: att.gammac, betac: att.betac, ..Sensed::default() };
        self.output(&s, &Terms::default(), &[0; 8], 0, Some(fired))
    }

    #[inline(always)]
    fn output(&self, s: &Sensed, t: &Terms, mags: &[u8; 8], signs: u8, fired: Option<mixer::Fired>) -> CycleOutput {
        let p = &self.profile;
        let (flips, port_words, zero_step_ports) = match fired {
            Some(f) => (f.flips, f.ports, f.zero_step),
            None => (0, [0; 5], None),
        };
        CycleOutput {
            motors: mixer::signed_motors(mags, signs),
            signs,
            flips,
            reversal: flips != 0,
            port_words,
            zero_step_ports,
            roll: s.gammac * 180.0 / p.pi,
            pitch: s.betac * 180.0 / p.pi,
            theta_e: s.theta_e,
            k: s.k,
            prop: t.prop,
            deriv: t.deriv,
            integ: t.integ,
            depth: t.depth,
            esum: self.esum,
            pgauge: s.pgauge,
            gyros: s.gyros,
        }
    }
}

/// Step many independent controllers one cycle each: `ctls[j]` gets `inputs[j]` (extra
/// entries of the longer slice are ignored); outputs go to `sink` in order. Identical to
/// `ctls[j].step(&inputs[j])` for each j, with the sample-only halves computed in blocks.
///
/// ```
/// use astro_core::controller::{step_each, Controller, RawInput};
/// let mut bank = vec![Controller::default(); 4];
/// let mut n = 0;
/// step_each(&mut bank, &[RawInput::default(); 4], |_, _| n += 1);
/// assert_eq!(n, 4);
/// ```
pub fn step_each(ctls: &mut [Controller], inputs: &[RawInput], mut sink: impl FnMut(usize, &CycleOutput)) {
    const BLOCK: usize = 32;
    let n = ctls.len().min(inputs.len());
    let mut buf = [Sensed::default(); BLOCK];
    let mut i = 0;
    while i < n {
        let m = BLOCK.min(n - i);
        for j in 0..m {
            let c = &mut ctls[i + j];
            if c.capture_pending || c.panel & panel::ZERO_RESET != 0 {
                continue; // stepped the ordinary way below
            }
            buf[j] = c.sense(&inputs[i + j]);
        }
        for j in 0..m {
            let c = &mut ctls[i + j];
            let o = if c.capture_pending || c.panel & panel::ZERO_RESET != 0 {
                c.step(&inputs[i + j])
            } else {
                c.act(&buf[j], &inputs[i + j])
            };
            sink(i + j, &o);
        }
        i += m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(n: usize, seed: u32) -> Vec<RawInput> {
        let mut x = seed;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        };
        (0..n)
            .map(|_| RawInput {
                gauges: [0; 4].map(|_: u16| (next() % 4096) as u16),
                gyros: [0; 3].map(|_: u16| (next() % 4096) as u16),
                thc: [0; 3].map(|_: u8| next() as u8),
                rhc: [0; 3].map(|_: u8| next() as u8),
            })
            .collect()
    }

    #[test]
    fn step_many_and_step_each_equal_step() {
        // GIVEN controllers in every interesting mode, one with a capture pending
        for panel in [0x00u8, 0x80, 0xEC, 0xEE, 0xC8, 0x1E, 0x9E, 0x24] {
            let ins = inputs(100, 7 + panel as u32);
            let mut a = Controller::default();
            a.set_euler(30, -20);
            a.set_panel(panel);
            let start = a.clone();
            let mut b = a.clone();
            let mut bank = vec![a.clone(); 100];
            // WHEN stepped by step_many, by step, and as a bank of copies
            let mut got = Vec::new();
            a.step_many(&ins, |o| got.push(*o));
            let want: Vec<_> = ins.iter().map(|r| b.step(r)).collect();
            // THEN the outputs and final states are the same
            assert_eq!(got, want, "panel {panel:#x}");
            assert_eq!((a.esum(), a.hold_depth(), a.zeros()), (b.esum(), b.hold_depth(), b.zeros()));
            let mut each = vec![None; 100];
            step_each(&mut bank, &ins, |j, o| each[j] = Some(*o));
            for (j, r) in ins.iter().enumerate() {
                let mut single = start.clone();
                assert_eq!(each[j], Some(single.step(r)), "panel {panel:#x} ctl {j}");
            }
        }
    }

    #[test]
    fn power_off_keeps_old_signs_for_next_reversal() {
        // GIVEN a reversed motor, then power off (D2), then power on with it forward
        let mut c = Controller::default();
        c.set_panel(0x80);
        let back = RawInput { rhc: [0x80, 0x00, 0x80], ..RawInput::default() };
        let fwd = RawInput { rhc: [0x80, 0xFF, 0x80], ..RawInput::default() };
        assert_ne!(c.step(&back).signs, 0);
        c.set_panel(0x00);
        assert_eq!(c.step(&fwd).flips, 0);
        c.set_panel(0x80);
        // THEN the first powered cycle reverses through zero against the pre-power-off signs
        let o = c.step(&fwd);
        assert!(o.reversal && o.zero_step_ports.is_some());
    }

    #[test]
    fn zero_reset_outputs_zero_and_resets_old_signs() {
        // GIVEN reversed motors WHEN zero-reset mode runs THEN all thrust is zero (defect 8),
        // the zero step is all zeros and the signs are cleared for the next cycle
        let mut c = Controller::default();
        c.set_panel(0x80);
        c.step(&RawInput { rhc: [0x00, 0x80, 0x80], ..RawInput::default() });
        c.set_panel(0x10);
        let o = c.step(&RawInput::default());
        assert_eq!((o.motors, o.signs, o.port_words), ([0; 8], 0, [0; 5]));
        assert_eq!(o.zero_step_ports, Some([0; 5]));
        assert_eq!(c.step(&RawInput::default()).flips, 0);
    }
}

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
pub mod mixer;
pub mod panel;
pub mod pid;
pub mod profile;

use nalgebra::Rotation3;

pub use gauges::Zeros;
pub use mixer::Terms;
pub use profile::Profile;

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
    pub fn step(&mut self, raw: &RawInput) -> CycleOutput {
        let p = &self.profile;
        let panel = self.panel;
        let (thc, rhc) = panel::hand_controllers(panel, raw.thc, raw.rhc);

        let mut pgauge = gauges::adjust_gauges(&raw.gauges, &self.zeros.pgadj);
        let mut gyros = gauges::adjust_gyros(&raw.gyros, &self.zeros.gyroadj);
        let mut att = gauges::attitude(&pgauge, p);
        if self.capture_pending {
            self.ddepth = depth::mean_depth(&pgauge);
            self.capture_pending = false;
        }

        let mut theta_e = 0.0;
        let mut k = [0.0; 3];
        let mut t = Terms::default();
        let mut fired = None;
        let mut mags = [0u8; 8];
        let mut signs = 0u8;
        if panel & panel::ZERO_RESET == 0 {
            if panel & panel::POWER != 0 {
                if panel & panel::PROP != 0 {
                    let rc = angle_axis::rotation_from_sin_cos(att.singc, att.cosgc, att.sinbc, att.cosbc);
                    let aa = angle_axis::angle_axis(&angle_axis::correction(&self.r_desired, &rc), p);
                    theta_e = aa.theta_ed;
                    k = aa.k;
                    t.prop = pid::proportional(aa.theta_ed, &aa.k, &self.gains.p, p);
                }
                if panel & panel::DERIV != 0 {
                    t.deriv = pid::derivative(&gyros, &self.gains.d, p);
                }
                if panel & panel::DEPTH != 0 {
                    // Eq. (23): the third row of R_current (yaw 0), as the listing writes it.
                    let zpool = [-att.sinbc, att.cosbc * att.singc, att.cosbc * att.cosgc];
                    t.depth = depth::depth_commands(depth::mean_depth(&pgauge), self.ddepth, &zpool, &self.gains.depth, p);
                }
                if panel & panel::INTEGRAL != 0 {
                    t.integ = pid::integral(&mut self.esum, [self.gammad, self.betad], [att.gammac, att.betac], &self.gains.i, p);
                }
                let (m, s) = mixer::saturate(&mixer::jet_sums(&thc, &rhc, &t), p.tmax);
                mags = m;
                signs = s;
                fired = Some(mixer::fire(&mags, signs, &mut self.old_signs));
            }
        } else {
            // Reset branch: thrusters to zero (defect 8), then re-zero on the same sample (D3).
            fired = Some(mixer::fire(&[0; 8], 0, &mut self.old_signs));
            self.zeros.gyroadj = [0; 3];
            pgauge = gauges::adjust_gauges(&raw.gauges, &self.zeros.pgadj);
            gyros = gauges::adjust_gyros(&raw.gyros, &self.zeros.gyroadj);
            att = gauges::attitude(&pgauge, p);
            self.zeros.gyroadj = gauges::capture_gyro_zeros(&raw.gyros);
            self.zeros.pgadj = panel::gauge_zeros(panel, &raw.gauges, self.zeros.pgadj);
        }
        self.last_pgauge = Some(pgauge);

        let (flips, port_words, zero_step_ports) = match fired {
            Some(f) => (f.flips, f.ports, f.zero_step),
            None => (0, [0; 5], None),
        };
        CycleOutput {
            motors: mixer::signed_motors(&mags, signs),
            signs,
            flips,
            reversal: flips != 0,
            port_words,
            zero_step_ports,
            roll: att.gammac * 180.0 / p.pi,
            pitch: att.betac * 180.0 / p.pi,
            theta_e,
            k,
            prop: t.prop,
            deriv: t.deriv,
            integ: t.integ,
            depth: t.depth,
            esum: self.esum,
            pgauge,
            gyros,
        }
    }
}

//! A controller's whole state as plain values, to save it and restore it later (the Python
//! bindings pickle a `Controller` through this). Everything else a controller holds is
//! derived: R_desired is rebuilt from the desired angles, as `set_euler` builds it.

use super::gauges::Zeros;
use super::{angle_axis, panel, Controller, Gains, Profile};

/// Every value of a [`Controller`] (WPVASTRO.C's globals for one vehicle).
///
/// ```
/// use astro_core::controller::{Controller, RawInput};
/// let mut c = Controller::default();
/// c.set_panel(0xEC);
/// c.step(&RawInput::default());
/// let back = Controller::from_state(c.state()).unwrap();
/// assert_eq!(format!("{back:?}"), format!("{c:?}"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerState {
    /// The profile, whole (a caller may have changed its constants, e.g. `tsample`).
    pub profile: Profile,
    /// Gains, 0..255 each.
    pub gains: Gains,
    /// Switch byte.
    pub panel: u8,
    /// Desired roll γd and pitch βd, radians (as built with the profile's π).
    pub desired: (f64, f64),
    /// Integral sums roll, pitch, degree-seconds.
    pub esum: [f64; 2],
    /// Hold depth, mean gauge counts.
    pub ddepth: i64,
    /// Zero offsets, counts.
    pub zeros: Zeros,
    /// The last cycle's adjusted gauges, counts (None before the first cycle).
    pub last_pgauge: Option<[i32; 4]>,
    /// A depth toggle before any sample: capture on the next one.
    pub capture_pending: bool,
    /// FireMotors' `OldSigns`.
    pub old_signs: u8,
}

impl Controller {
    /// Everything this controller holds (see [`ControllerState`]).
    pub fn state(&self) -> ControllerState {
        ControllerState {
            profile: self.profile.clone(),
            gains: self.gains,
            panel: self.panel,
            desired: (self.gammad, self.betad),
            esum: self.esum,
            ddepth: self.ddepth,
            zeros: self.zeros,
            last_pgauge: self.last_pgauge,
            capture_pending: self.capture_pending,
            old_signs: self.old_signs,
        }
    }

    /// A controller with exactly this state. A value no sequence of calls could have left is
    /// an error naming it: a non-finite angle or sum, a desired angle that is not what
    /// `set_euler` builds from integer degrees −255..255, a sum beyond the integral clamp.
    pub fn from_state(s: ControllerState) -> Result<Controller, String> {
        let (gammad, betad) = s.desired;
        let pi = s.profile.pi;
        for (name, v) in [("desired[0]", gammad), ("desired[1]", betad), ("esum[0]", s.esum[0]), ("esum[1]", s.esum[1])] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} is not finite"));
            }
        }
        for (name, v) in [("desired[0]", gammad), ("desired[1]", betad)] {
            let deg = (v * 180.0 / pi).round();
            if deg.abs() > 255.0 || panel::euler_to_rad(deg as i32, pi) != v {
                return Err(format!("{name} = {v} rad is not an angle set_euler makes (k·PI/180 for an integer k in −255..255)"));
            }
        }
        let lim = s.profile.esum_limit;
        for (i, v) in s.esum.iter().enumerate() {
            if v.abs() > lim {
                return Err(format!("esum[{i}] = {v} is beyond the integral clamp ±{lim}"));
            }
        }
        let mut c = Controller::new(s.profile);
        c.gains = s.gains;
        c.panel = s.panel;
        c.gammad = gammad;
        c.betad = betad;
        c.r_desired = angle_axis::rotation(gammad, betad);
        c.esum = s.esum;
        c.ddepth = s.ddepth;
        c.zeros = s.zeros;
        c.last_pgauge = s.last_pgauge;
        c.capture_pending = s.capture_pending;
        c.old_signs = s.old_signs;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::super::RawInput;
    use super::*;

    #[test]
    fn given_a_used_controller_when_restored_then_it_steps_on_identically() {
        // GIVEN a controller after a zero reset, a depth capture, integral sums and reversals
        let mut c = Controller::default();
        c.set_euler(30, -20);
        c.set_panel(0x1E);
        c.step(&RawInput { gauges: [2000, 2011, 2030, 2042], gyros: [2100, 1990, 2000], ..RawInput::default() });
        c.set_panel(0xEC);
        let raws: Vec<RawInput> = (0..40u16)
            .map(|i| RawInput { gauges: [2000 + 9 * i, 2010, 2040 - 3 * i, 2030], gyros: [2048 + i, 2000, 2100 - i], ..RawInput::default() })
            .collect();
        for r in &raws[..20] {
            c.step(r);
        }
        // WHEN saved and restored
        let mut back = Controller::from_state(c.state()).unwrap();
        // THEN the copy has the same state and the same next 20 outputs, bit for bit
        assert_eq!(format!("{back:?}"), format!("{c:?}"));
        for r in &raws[20..] {
            assert_eq!(format!("{:?}", back.step(r)), format!("{:?}", c.step(r)));
        }
    }

    #[test]
    fn a_changed_profile_is_kept_and_nan_is_refused() {
        let mut p = Profile::thesis();
        p.tsample = 0.02;
        let s = Controller::new(p.clone()).state();
        assert_eq!(Controller::from_state(s.clone()).unwrap().profile(), &p);
        assert!(Controller::from_state(ControllerState { esum: [f64::NAN, 0.0], ..s.clone() }).unwrap_err().contains("esum[0]"));
    }

    #[test]
    fn given_values_no_calls_could_leave_then_from_state_names_them() {
        // GIVEN the state of a controller set to (−255°, 90°) with its sums at the clamp
        let mut c = Controller::default();
        c.set_euler(-255, 90);
        let s = ControllerState { esum: [200.0, -200.0], ..c.state() };
        assert!(Controller::from_state(s.clone()).is_ok());
        // WHEN an angle off the integer-degree grid, past 255°, or a sum past ±200 is loaded
        let off_grid = ControllerState { desired: (s.desired.0 + 1e-12, s.desired.1), ..s.clone() };
        let past = ControllerState { desired: (0.0, 256.0 * 3.14159 / 180.0), ..s.clone() };
        let sum = ControllerState { esum: [0.0, 200.5], ..s };
        // THEN each is refused, named
        assert!(Controller::from_state(off_grid).unwrap_err().starts_with("desired[0] = "));
        assert!(Controller::from_state(past).unwrap_err().starts_with("desired[1] = "));
        assert!(Controller::from_state(sum).unwrap_err().contains("esum[1] = 200.5 is beyond the integral clamp ±200"));
    }
}

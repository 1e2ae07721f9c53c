//! A controller's whole state as plain values, to save it and restore it later (the Python
//! bindings pickle a `Controller` through this). Everything else a controller holds is
//! derived: R_desired is rebuilt from the desired angles, as `set_euler` builds it.

use super::gauges::Zeros;
use super::{angle_axis, Controller, Gains, Profile};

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

    /// A controller with exactly this state; a non-finite angle or sum is an error naming it.
    pub fn from_state(s: ControllerState) -> Result<Controller, String> {
        let (gammad, betad) = s.desired;
        for (name, v) in [("desired[0]", gammad), ("desired[1]", betad), ("esum[0]", s.esum[0]), ("esum[1]", s.esum[1])] {
            if !v.is_finite() {
                return Err(format!("{name} = {v} is not finite"));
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
        assert!(Controller::from_state(ControllerState { esum: [f64::NAN, 0.0], ..s }).unwrap_err().contains("esum[0]"));
    }
}

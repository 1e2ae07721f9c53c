//! The constants a controller profile fixes.
//!
//! The thesis profile reproduces the 1990 flight software (SPEC §3): `pi = 3.14159`,
//! `tsample = 0.395` s, scales 10 / 250 / 60 / 75 (thesis §3.3–3.5), clamps ±15 and the
//! integral-sum clamp ±200, the 1° `sintemp` window of `FPropCtl` and the 80°–100° branch of
//! `RdAtoD`. An improved profile (SPEC §7) is another value of this struct, not a fork of
//! the core.

use super::Gains;

/// Every constant the controller arithmetic depends on.
///
/// ```
/// use astro_core::controller::Profile;
/// let p = Profile::thesis();
/// assert_eq!(p.pi, 3.14159);
/// assert_eq!(p.tsample, 0.395);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Short name ("thesis").
    pub name: &'static str,
    /// The value of π used in every degree/radian conversion (listing: 3.14159).
    pub pi: f64,
    /// Integral time step, seconds (listing `tsample` 0.395 s, fixed, not measured).
    pub tsample: f64,
    /// Proportional scale K_pscale (thesis §3.4: 10).
    pub p_scale: f64,
    /// Derivative scale K_dscale (thesis §3.4: 250), gyro counts per unit.
    pub d_scale: f64,
    /// Integral scale K_iscale (thesis §3.4: 60).
    pub i_scale: f64,
    /// Depth scale K_scale of Eq. (24) (thesis §3.5: 75).
    pub depth_scale: f64,
    /// Limit on each P/D/I/depth term, thruster steps (listing: 15).
    pub term_limit: i32,
    /// Limit on each integral sum, degree-seconds (listing: 200.0).
    pub esum_limit: f64,
    /// Largest thruster magnitude, steps (listing `TMAX` 0x0F).
    pub tmax: i32,
    /// Half-width of the `sintemp = 1.0` window of `FPropCtl`, degrees (listing: 1.0).
    pub window_deg: f64,
    /// Roll band, degrees, inside which `RdAtoD` takes β from Δp12/sinγ (listing: 80–100).
    pub beta_branch_deg: (f64, f64),
    /// Gains at start-up (Table 5.2.1, SPEC §3.1 defect 10).
    pub default_gains: Gains,
}

impl Profile {
    /// The 1990 flight software's arithmetic (SPEC §3), with the §3.1 defect fixes.
    ///
    /// ```
    /// use astro_core::controller::Profile;
    /// assert_eq!(Profile::thesis().default_gains.d, [8, 8, 10]);
    /// ```
    // `pi = 3.14159` is the listing's `#define pi`, deliberately not `std::f64::consts::PI`.
    #[allow(clippy::approx_constant)]
    pub fn thesis() -> Self {
        Profile {
            name: "thesis",
            pi: 3.14159,
            tsample: 0.395,
            p_scale: 10.0,
            d_scale: 250.0,
            i_scale: 60.0,
            depth_scale: 75.0,
            term_limit: 15,
            esum_limit: 200.0,
            tmax: 15,
            window_deg: 1.0,
            beta_branch_deg: (80.0, 100.0),
            default_gains: Gains::thesis(),
        }
    }
}

impl Default for Profile {
    fn default() -> Self {
        Profile::thesis()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::approx_constant)]
    fn thesis_profile_holds_listing_constants() {
        // GIVEN the thesis profile WHEN read THEN it carries the listing's constants
        let p = Profile::thesis();
        assert_eq!(p.pi, 3.14159);
        assert_eq!((p.p_scale, p.d_scale, p.i_scale, p.depth_scale), (10.0, 250.0, 60.0, 75.0));
        assert_eq!((p.term_limit, p.tmax), (15, 15));
        assert_eq!(p.esum_limit, 200.0);
        assert_eq!(p.beta_branch_deg, (80.0, 100.0));
        assert_eq!(p.default_gains, Gains { p: [8, 8, 8], d: [8, 8, 10], i: [6, 7], depth: [40, 40, 40] });
    }
}

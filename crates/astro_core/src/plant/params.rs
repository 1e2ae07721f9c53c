//! Every number the plant uses, in one documented parameter set (SPEC §5, issue 4).
//!
//! Each entry carries its units, a first-pass value, the plausible range an experiment may
//! fit it within, and its source:
//! - **thesis**: a figure printed in the thesis (section named);
//! - **scaled**: a published ROV model (Fossen 2011 §7 box-shaped ROV coefficients, and
//!   open-frame ROV identifications of comparable size) scaled to ASTRO's 32 in × 31 in body;
//! - **fit**: chosen so that the thesis controller lands in the SPEC §5 bands; the
//!   experiments issue refits these;
//! - **assumed**: a figure the thesis does not give, chosen as its doc string says;
//! - **physical constant**: a property of water, not of ASTRO or its pools.
//!
//! Frames (SPEC §2): body x forward, y port, z up, origin at the centre of the gauge array;
//! pool frame z up with the surface at z = 0 (depth = −z). SI units inside the plant except
//! where a name says ft, in, counts or levels.

use std::fmt;

/// Metadata of one parameter: what the Python `params()` dict and the docs show.
#[derive(Debug, Clone, Copy)]
pub struct ParamInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub default: f64,
    pub min: f64,
    pub max: f64,
    pub source: &'static str,
    pub doc: &'static str,
}

/// A failed override: unknown name or a value outside its plausible range.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    Unknown(String),
    OutOfRange { name: String, value: f64, min: f64, max: f64 },
    /// A set whose values are each in range but do not make a body together (the message
    /// names the parameters and the limit; [`Params::check`]).
    Inconsistent(String),
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Unknown(n) => write!(f, "unknown plant parameter {n:?}"),
            ParamError::OutOfRange { name, value, min, max } => {
                let (value, min, max) = (super::Num(*value), super::Num(*min), super::Num(*max));
                write!(f, "plant parameter {name} = {value} is outside {min}..{max}")
            }
            ParamError::Inconsistent(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for ParamError {}

/// The least radius of gyration about the mass centre the rigid body (dry parts plus the
/// carried water) may have on any axis, m ([`Params::check`]). 0.15 m is all of that mass
/// packed uniformly into a ball 0.47 m across (k = √(2/5)·R, R = 0.237 m), little more than
/// half the 32 in (0.81 m) section, while the vehicle carries its shell, frame and thrusters at
/// the outside of the section and its water throughout it (a uniform fill of the 32 in ×
/// 33.5 in hull gives k ≈ 0.34 m; the defaults have 0.27–0.37 m). Less is no ASTRO, and far
/// less is no body at all: the inertias are given about the body origin, and below m·r² (r the
/// mass centre's offset) the mass matrix is indefinite — negative kinetic energy, a torque
/// turning the vehicle the other way — or singular.
pub const MIN_GYRATION_RADIUS_M: f64 = 0.15;

macro_rules! param_set {
    ($( $(#[$m:meta])* $name:ident : $unit:literal = $def:expr, [$lo:expr, $hi:expr], $src:literal, $doc:literal; )*) => {
        /// The plant's parameter set; field docs give units, range and source.
        #[derive(Debug, Clone, PartialEq)]
        pub struct Params { $( $(#[$m])* #[doc = $doc] pub $name: f64, )* }

        impl Default for Params {
            fn default() -> Self { Params { $( $name: $def, )* } }
        }

        /// One row per parameter, in declaration order.
        pub const PARAM_TABLE: &[ParamInfo] = &[ $( ParamInfo {
            name: stringify!($name), unit: $unit, default: $def, min: $lo, max: $hi,
            source: $src, doc: $doc,
        }, )* ];

        impl Params {
            /// The value of a parameter by name.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name { $( stringify!($name) => Some(self.$name), )* _ => None }
            }

            fn slot(&mut self, name: &str) -> Option<&mut f64> {
                match name { $( stringify!($name) => Some(&mut self.$name), )* _ => None }
            }
        }
    };
}

param_set! {
    // --- geometry (thesis §2.1, §3.2) ---
    shell_across_in: "in" = 32.0, [32.0, 32.0], "thesis §2.1", "octagonal shell across flats";
    shell_length_in: "in" = 22.25, [22.25, 22.25], "thesis §2.1", "shell (tube) length along x";
    battery_box_depth_in: "in" = 8.25, [8.25, 8.25], "thesis §2.1", "battery box on the back, same section as the shell";
    front_lid_depth_in: "in" = 3.0, [0.0, 8.0], "fit", "front lid / manipulator mount depth";
    gauge_spacing_in: "in" = 31.5, [30.0, 33.0], "thesis §3.2", "distance L between gauges 1-2, 3-4 and the pair midpoints";

    // --- mass and inertia (scaled) ---
    mass_dry_kg: "kg" = 180.0, [120.0, 260.0], "scaled", "mass of all solid parts (frame, shell, foam, boxes, 12 batteries, thrusters, lead)";
    water_carried_kg: "kg" = 110.0, [40.0, 200.0], "scaled", "water inside the flooded frame that moves rigidly with the vehicle";
    inertia_xx: "kg m^2" = 15.9941, [8.0, 40.0], "fit (python/astro/experiments/fitted_params.toml)", "dry roll inertia about the body origin";
    inertia_yy: "kg m^2" = 38.0745, [8.0, 40.0], "fit (python/astro/experiments/fitted_params.toml)", "dry pitch inertia about the body origin";
    inertia_zz: "kg m^2" = 19.0, [8.0, 40.0], "scaled", "dry yaw inertia about the body origin";
    water_inertia: "kg m^2" = 6.0, [0.0, 20.0], "scaled", "rigidly carried water's inertia (each axis)";
    slosh_inertia: "kg m^2" = 15.0, [0.0, 20.0], "fit (python/astro/experiments/fitted_params.toml)", "inertia of the internal water that lags the frame (sloshes), each axis";
    slosh_time_s: "s" = 1.22927, [0.05, 5.0], "fit (python/astro/experiments/fitted_params.toml)", "time constant coupling the sloshing water to the frame";
    added_mass_x: "kg" = 90.0, [20.0, 300.0], "scaled", "added mass -X_udot";
    added_mass_y: "kg" = 120.0, [20.0, 300.0], "scaled", "added mass -Y_vdot";
    added_mass_z: "kg" = 120.0, [20.0, 300.0], "scaled", "added mass -Z_wdot";
    added_inertia_x: "kg m^2" = 23.0, [0.0, 30.0], "fit (python/astro/experiments/fitted_params.toml)", "added inertia -K_pdot, incl. internal water the frame drags round";
    added_inertia_y: "kg m^2" = 23.5, [0.0, 30.0], "fit", "added inertia -M_qdot, incl. internal water the frame drags round";
    added_inertia_z: "kg m^2" = 23.5, [0.0, 30.0], "fit", "added inertia -N_rdot, incl. internal water the frame drags round";

    // --- centres of gravity and buoyancy (fit: trimmed, never perfectly, thesis §2.1) ---
    cg_x_m: "m" = -0.0505591, [-0.15, 0.05], "fit (python/astro/experiments/fitted_params.toml)", "centre of gravity x (battery box aft pulls it back)";
    cg_y_m: "m" = 0.0005, [-0.01, 0.01], "fit (python/astro/experiments/fitted_params.toml)", "centre of gravity y: residual lateral imbalance";
    cg_z_m: "m" = -0.00205657, [-0.03, 0.0], "fit (python/astro/experiments/fitted_params.toml)", "centre of gravity z (below the centre of buoyancy: weak righting)";
    cb_x_m: "m" = -0.050, [-0.15, 0.05], "fit", "centre of buoyancy x";
    cb_y_m: "m" = 0.0, [-0.01, 0.01], "fit", "centre of buoyancy y";
    cb_z_m: "m" = 0.0, [-0.02, 0.02], "fit", "centre of buoyancy z";
    net_buoyancy_n: "N" = 0.946958, [-80.0, 20.0], "fit (python/astro/experiments/fitted_params.toml)", "buoyancy minus weight at the trim depth (positive floats); negative = weighted down";
    trim_depth_ft: "ft" = 6.0, [0.0, 40.0], "fit", "depth at which net_buoyancy_n holds (where it was trimmed)";
    gas_volume_l: "L" = 4.97225, [0.0, 10.0], "fit (python/astro/experiments/fitted_params.toml)", "compressible gas (sealed boxes, tank regulator, foam) at trim depth; Boyle's law";
    hull_half_height_m: "m" = 0.41, [0.3, 0.5], "thesis §2.1", "half of the 32 in section: band over which the hull breaches the surface";

    // --- hydrodynamic damping (scaled; linear + quadratic, Fossen 2011 §7.4) ---
    damp_lin_x: "N s/m" = 25.0, [0.0, 200.0], "scaled", "linear surge damping";
    damp_lin_y: "N s/m" = 30.0, [0.0, 200.0], "scaled", "linear sway damping";
    damp_lin_z: "N s/m" = 30.0, [0.0, 200.0], "scaled", "linear heave damping";
    damp_lin_roll: "N m s/rad" = 19.2595, [0.0, 60.0], "fit (python/astro/experiments/fitted_params.toml)", "linear roll damping (low, as the quadratic)";
    damp_lin_pitch: "N m s/rad" = 6.34672, [0.0, 60.0], "fit (python/astro/experiments/fitted_params.toml)", "linear pitch damping";
    damp_lin_yaw: "N m s/rad" = 3.8, [0.0, 60.0], "fit", "linear yaw damping";
    damp_quad_x: "N s^2/m^2" = 200.0, [20.0, 1000.0], "scaled", "quadratic surge damping (flooded frame, Cd A ~ 0.4 m^2)";
    damp_quad_y: "N s^2/m^2" = 260.0, [20.0, 1000.0], "scaled", "quadratic sway damping";
    damp_quad_z: "N s^2/m^2" = 260.0, [20.0, 1000.0], "scaled", "quadratic heave damping";
    damp_quad_roll: "N m s^2/rad^2" = 3.0, [2.0, 200.0], "fit (python/astro/experiments/fitted_params.toml)", "quadratic roll damping: low, the octagonal tube turns about its own axis";
    damp_quad_pitch: "N m s^2/rad^2" = 168.089, [2.0, 200.0], "fit (python/astro/experiments/fitted_params.toml)", "quadratic pitch damping";
    damp_quad_yaw: "N m s^2/rad^2" = 179.481, [2.0, 200.0], "fit (python/astro/experiments/fitted_params.toml)", "quadratic yaw damping";

    // --- thrusters (thesis §2.1: Minnkota trolling motors in screened ducts, 15 levels) ---
    thrust_fwd_n: "N" = 13.7528, [5.0, 120.0], "fit (python/astro/experiments/fitted_params.toml)", "one unit's thrust at level +15";
    reverse_ratio: "1" = 0.938776, [0.3, 1.0], "fit (python/astro/experiments/fitted_params.toml)", "reverse / forward thrust at the same level";
    speed_exponent: "1" = 0.6, [0.5, 1.0], "fit", "prop speed ~ (level/15)^e; thrust ~ speed^2";
    spinup_time_s: "s" = 0.3376, [0.02, 1.5], "fit (python/astro/experiments/fitted_params.toml)", "first-order prop speed time constant";
    duct_radius_m: "m" = 0.06, [0.03, 0.12], "scaled", "duct radius: band over which a unit breaching the surface loses thrust";
    x_units_x_m: "m" = 0.0, [-0.3, 0.3], "fit", "x position of the four X units";
    x_units_y_m: "m" = 0.30, [0.2, 0.41], "fit", "lateral offset |y| of the X units";
    x_units_upper_z_m: "m" = 0.30, [0.2, 0.41], "fit", "height of the upper X units (USX, UPX)";
    x_units_lower_z_m: "m" = -0.26, [-0.41, -0.2], "fit", "height of the lower X units (LSX, LPX); asymmetry makes x commands pitch (thesis §5.2)";
    y_units_x_m: "m" = 0.0, [-0.3, 0.3], "fit", "x position of LY, UY; offset from the CG makes y commands yaw (thesis §5.2)";
    y_units_z_m: "m" = 0.33, [0.2, 0.41], "fit", "|z| of LY (below) and UY (above)";
    z_units_x_m: "m" = -0.0511546, [-0.3, 0.3], "fit (python/astro/experiments/fitted_params.toml)", "x position of SZ, PZ";
    z_units_y_m: "m" = 0.33, [0.2, 0.41], "fit", "|y| of SZ (starboard) and PZ (port)";

    // --- pool (thesis §1.0 names the pools, §4.0 the set-up; neither gives a size) ---
    pool_depth_ft: "ft" = 12.0, [4.0, 60.0], "assumed", "water depth; the thesis names the MIT Alumni Pool and the MSFC Neutral Buoyancy Simulator (§1.0) but gives neither depth: 12 ft leaves room under the 6 ft trim depth (trim_depth_ft) for the 33.5 in hull; 40 for NASA's published depth of the simulator";
    pool_length_m: "m" = 22.86, [5.0, 60.0], "fit", "pool length along pool x (25 yd)";
    pool_width_m: "m" = 12.0, [5.0, 60.0], "fit", "pool width along pool y";
    contact_stiffness: "N/m" = 2.0e5, [1.0e4, 1.0e6], "fit", "penalty stiffness of the hull against bottom and walls";
    contact_damping: "N s/m" = 6.0e3, [1.0e2, 5.0e4], "fit", "penalty damping (normal)";
    contact_friction: "1" = 0.5, [0.0, 1.5], "fit", "Coulomb friction coefficient, regularised";
    water_density: "kg/m^3" = 998.0, [990.0, 1030.0], "physical constant", "fresh water at about 21 °C (998 kg/m^3); the range reaches sea water (1030)";

    // --- divers holding the vehicle (thesis §4.0) ---
    hold_stiffness_att: "N m/rad" = 600.0, [10.0, 5000.0], "fit", "how firmly divers hold an attitude";
    hold_damping_att: "N m s/rad" = 250.0, [1.0, 3000.0], "fit", "divers' damping of rotation while holding";
    hold_stiffness_pos: "N/m" = 800.0, [10.0, 5000.0], "fit", "how firmly divers hold a position";
    hold_damping_pos: "N s/m" = 800.0, [1.0, 5000.0], "fit", "divers' damping of translation while holding";

    // --- pressure gauges (thesis §2.2, §5.4; Omega PX242-030G-5V into a 12-bit A/D) ---
    gauge_counts_per_ft: "counts/ft" = 14.0, [9.67, 19.33], "fit", "gauge sensitivity; thesis §5.3: depth gain 40 gives full thrust at ~2 ft (FDepthCtl: at 29 counts, 2.07 ft at 14 counts/ft); the range is 29/3 to 29/1.5 counts/ft rounded inward, full thrust within SPEC's 1.5-3 ft";
    gauge_offset_1: "counts" = 2048.0, [0.0, 3000.0], "fit", "gauge 1 reading at zero depth";
    gauge_offset_2: "counts" = 2051.0, [0.0, 3000.0], "fit", "gauge 2 reading at zero depth";
    gauge_offset_3: "counts" = 2046.0, [0.0, 3000.0], "fit", "gauge 3 reading at zero depth";
    gauge_offset_4: "counts" = 2050.0, [0.0, 3000.0], "fit", "gauge 4 reading at zero depth";
    gauge_noise_common: "counts" = 2.24711, [0.0, 5.0], "fit (python/astro/experiments/fitted_params.toml)", "std of noise shared by all four gauges (common regulator, surface waves); thesis §5.4 ±5";
    gauge_noise_indep: "counts" = 0.308688, [0.0, 3.0], "fit (python/astro/experiments/fitted_params.toml)", "std of each gauge's own noise; sets the angle noise (thesis §5.4 ±2-3°)";
    gauge_spike_prob: "1/sample" = 0.00206882, [0.0, 0.05], "fit (python/astro/experiments/fitted_params.toml)", "probability per gauge per sample of a spike (thesis §5.4, §5.2)";
    gauge_spike_counts: "counts" = 51.4658, [0.0, 200.0], "fit (python/astro/experiments/fitted_params.toml)", "largest spike; spikes are uniform in ±(1/3..1)x this";
    gauge_drift_rate: "counts/sqrt(min)" = 0.44551, [0.0, 5.0], "fit (python/astro/experiments/fitted_params.toml)", "random-walk drift of each gauge (thesis §5.4: small)";
    gauge_drift_tau_s: "s" = 1800.0, [60.0, 36000.0], "fit", "mean reversion of the gauge drift";

    // --- rate gyros (thesis §2.2, §5.4; Humphrey RT02-0608-1, ±5 V for ±90 °/s) ---
    gyro_counts_per_dps: "counts/(deg/s)" = 22.876, [20.0, 25.0], "thesis App. B", "1/0.043714 from the station display formula (SPEC §2)";
    gyro_zero_counts: "counts" = 2048.0, [1900.0, 2200.0], "thesis App. A", "count at zero rate (0x800 in WPVASTRO.C: the reset branch's gyroadj[i] = gyros[i] - 0x800 and AstroInit's gyros[i] = 0x800; 2048 in FDerFdBk)";
    gyro_range_dps: "deg/s" = 90.0, [90.0, 90.0], "thesis §2.2", "saturation of each gyro";
    gyro_noise: "counts" = 7.90071, [0.0, 30.0], "fit (python/astro/experiments/fitted_params.toml)", "white noise std (thesis §5.4: ±0.5-1 °/s)";
    gyro_zero_error: "counts" = 10.0, [0.0, 60.0], "fit", "std of each gyro's initial zero error";
    gyro_drift_rate: "counts/sqrt(min)" = 4.62575, [0.0, 30.0], "fit (python/astro/experiments/fitted_params.toml)", "random-walk drift of the zero (thesis §2.2, §5.4: reset often)";
    gyro_scale_error: "1" = 0.01, [0.0, 0.05], "thesis §2.2", "std of scale factor error (±1 % of full scale)";

    // --- leaks ---
    leak_rate_kg_s: "kg/s" = 0.005, [0.0, 1.0], "fit", "water entering a leaking box (adds weight at that box)";

    // --- integration ---
    physics_dt_s: "s" = 0.001, [0.0001, 0.001], "issue 4", "fixed RK4 step (>= 1 kHz), sub-stepped inside each call";
}

impl Params {
    /// Override one parameter by name, checking name and plausible range.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let info = PARAM_TABLE
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| ParamError::Unknown(name.to_string()))?;
        if !value.is_finite() || value < info.min || value > info.max {
            return Err(ParamError::OutOfRange {
                name: name.to_string(),
                value,
                min: info.min,
                max: info.max,
            });
        }
        *self.slot(name).expect("table and struct share one macro") = value;
        Ok(())
    }

    /// Apply a list of overrides in order; the first failure is returned.
    pub fn with_overrides<'a, I>(mut self, items: I) -> Result<Self, ParamError>
    where
        I: IntoIterator<Item = (&'a str, f64)>,
    {
        for (k, v) in items {
            self.set(k, v)?;
        }
        Ok(self)
    }

    /// Do the values, each in its range, make a body together? The rigid body's inertia
    /// about its mass centre (the inertias are given about the body origin, less m·r² of the
    /// mass centre's offset r) must be at least m·[`MIN_GYRATION_RADIUS_M`]² on every axis,
    /// which keeps M_RB (and M = M_RB + M_A, the added mass and inertia being ≥ 0) positive
    /// definite with margin, and every such set integrates at `physics_dt_s` up to 1 ms. The
    /// error names the parameters behind the axis and the limit. Runs once per plant.
    pub fn check(&self) -> Result<(), ParamError> {
        let m = self.mass_dry_kg + self.water_carried_kg;
        // As BodyModel::new: the carried water sits at the CB.
        let c = |g: f64, b: f64| (g * self.mass_dry_kg + b * self.water_carried_kg) / m;
        let r = [c(self.cg_x_m, self.cb_x_m), c(self.cg_y_m, self.cb_y_m), c(self.cg_z_m, self.cb_z_m)];
        let axes = [
            ("roll", "inertia_xx", self.inertia_xx, [1, 2]),
            ("pitch", "inertia_yy", self.inertia_yy, [0, 2]),
            ("yaw", "inertia_zz", self.inertia_zz, [0, 1]),
        ];
        let xyz = ["x", "y", "z"];
        let min = m * MIN_GYRATION_RADIUS_M * MIN_GYRATION_RADIUS_M;
        for (axis, name, i_dry, [a, b]) in axes {
            let i_o = i_dry + self.water_inertia;
            let r2 = r[a] * r[a] + r[b] * r[b];
            let i_cg = i_o - m * r2;
            if !(i_cg >= min) {
                let (na, nb) = (xyz[a], xyz[b]);
                return Err(ParamError::Inconsistent(format!(
                    "plant parameters {name} = {i_dry} and water_inertia = {} kg m^2 give a {axis} inertia \
                     about the mass centre of {i_cg:.3} kg m^2 ({i_o} kg m^2 about the body origin less \
                     m·r² = {m} kg × ({:.4} m)², the mass centre's {na}{nb} offset from cg_{na}_m, \
                     cb_{na}_m, cg_{nb}_m, cb_{nb}_m, mass_dry_kg and water_carried_kg), below the \
                     plausible minimum {min:.3} kg m^2 (m × ({MIN_GYRATION_RADIUS_M} m)²): raise {name} or \
                     water_inertia, or bring the CG and CB nearer the origin",
                    super::Num(self.water_inertia),
                    r2.sqrt(),
                    i_dry = super::Num(i_dry),
                    i_o = super::Num(i_o),
                    m = super::Num(m),
                )));
            }
        }
        Ok(())
    }

    /// (name, value) pairs in table order.
    pub fn entries(&self) -> Vec<(&'static str, f64)> {
        PARAM_TABLE.iter().map(|p| (p.name, self.get(p.name).unwrap())).collect()
    }
}

/// Feet → metres.
pub const FT: f64 = 0.3048;
/// Inches → metres.
pub const INCH: f64 = 0.0254;
/// Standard gravity, m/s².
pub const G: f64 = 9.80665;
/// Atmospheric pressure at the pool surface, Pa.
pub const P_ATM: f64 = 101_325.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_defaults_then_every_default_lies_in_its_range() {
        for p in PARAM_TABLE {
            assert!(p.min <= p.default && p.default <= p.max, "{}", p.name);
            assert_eq!(Params::default().get(p.name), Some(p.default));
        }
    }

    #[test]
    fn given_unknown_or_out_of_range_when_set_then_error_names_it() {
        let mut p = Params::default();
        let e = p.set("thrust_fwd", 3.0).unwrap_err();
        assert!(e.to_string().contains("thrust_fwd"));
        let e = p.set("thrust_fwd_n", 1e6).unwrap_err();
        assert!(e.to_string().contains("thrust_fwd_n"));
        assert!(p.set("thrust_fwd_n", f64::NAN).is_err());
        p.set("thrust_fwd_n", 40.0).unwrap();
        assert_eq!(p.thrust_fwd_n, 40.0);
    }

    #[test]
    fn names_are_unique() {
        let mut names: Vec<_> = PARAM_TABLE.iter().map(|p| p.name).collect();
        names.sort();
        let n = names.len();
        names.dedup();
        assert_eq!(n, names.len());
    }
}

//! Raw 12-bit counts → adjusted gauges, flipped gyros, and the gauge attitude (`RdAtoD`).
//!
//! All integer arithmetic is the listing's: C `long`, division truncating toward zero
//! (Rust `/` on signed integers does the same). Gauge geometry and signs: SPEC §2.

use super::legs::legs;
use super::Profile;

/// Zero offsets captured in zero-reset mode (`pgadj`, `gyroadj` of the listing).
///
/// ```
/// use astro_core::controller::gauges::Zeros;
/// assert_eq!(Zeros::default().pgadj, [0, 0, 0]);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Zeros {
    /// Gauge levelling offsets, counts: [PGADJ1 (1 to 2), PGADJ4 (4 to 3), PGADJ23 (2 to 3)].
    pub pgadj: [i32; 3],
    /// Gyro zero offsets, counts (roll and yaw stored negated, as the listing does).
    pub gyroadj: [i32; 3],
}

/// Adjusted pressure gauges, counts (`RdAtoD`: `pgauge[i] = adnum[i] + …`).
///
/// ```
/// use astro_core::controller::gauges::adjust_gauges;
/// assert_eq!(adjust_gauges(&[100, 200, 300, 400], &[1, 2, 3]), [104, 203, 300, 398]);
/// ```
#[inline]
pub fn adjust_gauges(adnum: &[u16; 4], pgadj: &[i32; 3]) -> [i32; 4] {
    [
        adnum[0] as i32 + pgadj[0] + pgadj[2],
        adnum[1] as i32 + pgadj[2],
        adnum[2] as i32,
        adnum[3] as i32 - pgadj[1],
    ]
}

/// Adjusted, limited and flipped gyro counts (`RdAtoD`): subtract the zero (floor at 0 when the
/// zero is non-negative), mirror roll and yaw about 0xFFF, keep 12 bits. 2048 = zero rate.
///
/// ```
/// use astro_core::controller::gauges::adjust_gyros;
/// assert_eq!(adjust_gyros(&[2048, 2048, 2048], &[0, 0, 0]), [2047, 2048, 2047]);
/// assert_eq!(adjust_gyros(&[10, 10, 10], &[20, 20, 20]), [4095, 0, 4095]);
/// ```
#[inline]
pub fn adjust_gyros(adnum: &[u16; 3], gyroadj: &[i32; 3]) -> [i32; 3] {
    let mut out = [0i32; 3];
    for i in 0..3 {
        let a = adnum[i] as i32;
        let mut g = if gyroadj[i] >= 0 {
            if a <= gyroadj[i] {
                0
            } else {
                a - gyroadj[i]
            }
        } else {
            a - gyroadj[i]
        };
        if i == 0 || i == 2 {
            g = -g + 0xFFF;
        }
        // Two's-complement mask, as `gyros[i] &= 0xfff` on a C long.
        out[i] = g & 0xFFF;
    }
    out
}

/// New gyro zeros from one zero-reset reading (WPVASTRO.C reset branch): the gyros are read
/// with zero offsets, then `gyroadj = gyros − 0x800`, negated for roll and yaw.
///
/// ```
/// use astro_core::controller::gauges::{adjust_gyros, capture_gyro_zeros};
/// let z = capture_gyro_zeros(&[2100, 2000, 1900]);
/// assert_eq!(adjust_gyros(&[2100, 2000, 1900], &z), [2048, 2048, 2048]);
/// ```
#[inline]
pub fn capture_gyro_zeros(adnum: &[u16; 3]) -> [i32; 3] {
    let g = adjust_gyros(adnum, &[0, 0, 0]);
    [-(g[0] - 0x800), g[1] - 0x800, -(g[2] - 0x800)]
}

/// Current attitude from the adjusted gauges (`RdAtoD`, Eq. (4)–(6)); see [`attitude`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaugeAttitude {
    /// Roll γc, radians (Eq. (5)), −π..π.
    pub gammac: f64,
    /// Pitch βc, radians (Eq. (6)), −π/2..π/2.
    pub betac: f64,
    /// `Δp12 = pg1 − pg2`, counts.
    pub y: i32,
    /// `Δp34 = pg4 − pg3`, counts.
    pub x: i32,
    /// `Δp_q = (pg3+pg4)/2 − (pg1+pg2)/2`, counts (integer divisions).
    pub q: i32,
    /// sin γc (`singc`), computed once and reused by R_current and depth.
    pub singc: f64,
    /// cos γc (`cosgc`).
    pub cosgc: f64,
    /// `q2 = Δp12/sinγ` or `Δp34/cosγ`, counts, truncated toward zero (`long` in RdAtoD).
    pub q2: f64,
}

/// Roll and pitch from the adjusted gauges, Eq. (5)–(6) with the listing's 80°–100° branch
/// (β from Δp12/sinγ there, else from Δp34/cosγ); the branch test converts with the
/// profile's π.
///
/// `q2 = trunc(Δp34/cos γc)` (or `Δp12/sin γc`) is the length r = √(Δp12² + Δp34²) up to
/// rounding: the divisor keeps |cos| (|sin|) ≥ sin 10°, so the quotient is within
/// 3e-15·r < 1e-10 of r, while a non-integer r is at least 1/(2r) > 1.7e-5 from an integer.
/// So off an integer circle (see [`super::legs`]) `q2 = floor(r)` exactly, and sin, cos of
/// γc come from the legs; on one, libm's sin, cos and the listing's division, as written.
///
/// ```
/// use astro_core::controller::{gauges::attitude, Profile};
/// let a = attitude(&[2048, 2048, 2048, 2048], &Profile::thesis());
/// assert_eq!((a.gammac, a.betac), (0.0, 0.0));
/// ```
#[inline]
pub fn attitude(pg: &[i32; 4], profile: &Profile) -> GaugeAttitude {
    let y = pg[0] - pg[1];
    let x = pg[3] - pg[2];
    let gammac = (y as f64).atan2(x as f64);
    let q = (pg[2] + pg[3]) / 2 - (pg[0] + pg[1]) / 2;
    let g = legs(y as i64, x as i64, gammac);
    let (singc, cosgc) = (g.sin, g.cos);
    let q2 = if g.on_integer_circle {
        let deg = gammac * 180.0 / profile.pi;
        let (lo, hi) = profile.beta_branch_deg;
        // RdAtoD declares q2 `long`, so the quotient is truncated toward zero before atan2.
        if (deg > lo && deg < hi) || (deg < -lo && deg > -hi) {
            (y as f64 / singc).trunc()
        } else {
            (x as f64 / cosgc).trunc()
        }
    } else {
        (g.r as i64) as f64
    };
    let betac = ((-q) as f64).atan2(q2); // negate the long first, as C does: +0.0 when q = 0
    GaugeAttitude { gammac, betac, singc, cosgc, y, x, q, q2 }
}

/// The listing's RdAtoD attitude with libm throughout (sin, cos of γc and the branch
/// division on every sample): what [`attitude`] must equal, kept for the tests.
#[cfg(test)]
pub(crate) fn attitude_libm(pg: &[i32; 4], profile: &Profile) -> GaugeAttitude {
    let y = pg[0] - pg[1];
    let x = pg[3] - pg[2];
    let gammac = (y as f64).atan2(x as f64);
    let q = (pg[2] + pg[3]) / 2 - (pg[0] + pg[1]) / 2;
    let deg = gammac * 180.0 / profile.pi;
    let (lo, hi) = profile.beta_branch_deg;
    let (singc, cosgc) = (gammac.sin(), gammac.cos());
    let q2 = if (deg > lo && deg < hi) || (deg < -lo && deg > -hi) {
        (y as f64 / singc).trunc()
    } else {
        (x as f64 / cosgc).trunc()
    };
    let betac = ((-q) as f64).atan2(q2); // negate the long first, as C does: +0.0 when q = 0
    GaugeAttitude { gammac, betac, singc, cosgc, y, x, q, q2 }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(r: f64) -> f64 {
        r.to_degrees()
    }

    #[test]
    fn fast_attitude_equals_listing_libm() {
        // GIVEN gauge differences over the whole range, including axes and integer circles
        let p = Profile::thesis();
        let mut n = 0;
        for y in (-8190i32..=8190).step_by(61) {
            for x in (-8190i32..=8190).step_by(67).chain([0, 3 * y / 4, -4 * y / 3]) {
                for q in [-5000i32, -7, 0, 1, 2900] {
                    let pg = [2000 + y, 2000, 2000 + q - x / 2 - x % 2, 2000 + q + x / 2];
                    // WHEN computed both ways
                    let (a, b) = (attitude(&pg, &p), attitude_libm(&pg, &p));
                    // THEN angles and q2 are identical; sin, cos within 4.5e-16 (see `legs`)
                    assert_eq!((a.gammac, a.betac, a.q2), (b.gammac, b.betac, b.q2), "{pg:?}");
                    assert!((a.singc - b.singc).abs() < 4.5e-16 && (a.cosgc - b.cosgc).abs() < 4.5e-16, "{pg:?}");
                    n += 1;
                }
            }
        }
        assert!(n > 100_000);
    }

    #[test]
    fn level_vehicle_reads_zero() {
        // GIVEN four equal gauges WHEN the attitude is computed THEN roll and pitch are 0
        let a = attitude(&[1500, 1500, 1500, 1500], &Profile::thesis());
        assert_eq!((a.gammac, a.betac), (0.0, 0.0));
        // and pitch is +0.0, as the listing's (double)(-q) gives, not −0.0
        let level = attitude(&[2048, 2048, 1523, 2573], &Profile::thesis());
        assert!(level.betac == 0.0 && level.betac.is_sign_positive());
    }

    #[test]
    fn roll_30_from_gauge_pairs() {
        // GIVEN Δp12 = C·cosβ·sinγ, Δp34 = C·cosβ·cosγ for γ = ±30°, β = 0 (SPEC §2)
        for sign in [1.0, -1.0] {
            let g = sign * 30f64.to_radians();
            let c = 1000.0;
            let y = (c * g.sin()).round() as i32;
            let x = (c * g.cos()).round() as i32;
            // pg1 − pg2 = y, pg4 − pg3 = x, mean(3,4) = mean(1,2)
            let pg = [2000 + y - y / 2, 2000 - y / 2, 2000 - x / 2, 2000 - x / 2 + x];
            // WHEN
            let a = attitude(&pg, &Profile::thesis());
            // THEN roll within the rounding of the counts, pitch ≈ 0
            assert!((deg(a.gammac) - sign * 30.0).abs() < 0.1, "{}", deg(a.gammac));
            assert!(deg(a.betac).abs() < 0.2, "{}", deg(a.betac));
        }
    }

    #[test]
    fn pitch_30_from_mean_difference() {
        // GIVEN level roll and Δp_q = −C·sinβ for β = ±30°
        for sign in [1.0f64, -1.0] {
            let b = sign * 30f64.to_radians();
            let c = 1000.0;
            let x = (c * b.cos()).round() as i32;
            let q = (-c * b.sin()).round() as i32;
            let pg = [2000, 2000, 2000 + q - x / 2, 2000 + q - x / 2 + x];
            // WHEN
            let a = attitude(&pg, &Profile::thesis());
            // THEN β ≈ ±30°, γ = 0
            assert_eq!(a.gammac, 0.0);
            assert!((deg(a.betac) - sign * 30.0).abs() < 0.1, "{}", deg(a.betac));
        }
    }

    #[test]
    fn branch_80_100_uses_dp12_over_sin() {
        // GIVEN γ = 90° exactly (Δp34 = 0) and a pitch WHEN computed
        let pg = [2500, 2000, 2100, 2100];
        let a = attitude(&pg, &Profile::thesis());
        // THEN q2 = Δp12 / sin γ = 500, not Δp34 / cos γ = 0
        assert!((a.q2 - 500.0).abs() < 1e-9);
        assert!((deg(a.gammac) - 90.0).abs() < 1e-12);
        // and outside the band q2 comes from Δp34 / cos γ
        let b = attitude(&[2000, 2000, 2000, 2500], &Profile::thesis());
        assert!((b.q2 - 500.0).abs() < 1e-9);
    }

    #[test]
    fn gauge_offsets_follow_listing() {
        // GIVEN offsets WHEN applied THEN g1 gets PGADJ1+PGADJ23, g2 PGADJ23, g4 −PGADJ4
        assert_eq!(adjust_gauges(&[0, 0, 0, 0], &[5, 7, 11]), [16, 11, 0, -7]);
    }

    #[test]
    fn gyro_flip_and_floor() {
        // GIVEN a positive zero larger than the count WHEN adjusted THEN floored to 0 before the flip
        assert_eq!(adjust_gyros(&[5, 5, 5], &[6, 6, 6]), [0xFFF, 0, 0xFFF]);
        // GIVEN a negative zero pushing past 12 bits WHEN adjusted THEN masked to 12 bits
        assert_eq!(adjust_gyros(&[4095, 4095, 4095], &[-10, -10, -10]), [(0xFFF - 4105) & 0xFFF, 4105 & 0xFFF, (0xFFF - 4105) & 0xFFF]);
    }

    #[test]
    fn gyro_zero_capture_recentres() {
        // GIVEN a reading at rest WHEN zeros are captured THEN the same reading maps to 2048
        for raw in [[0u16, 4095, 1234], [2048, 2048, 2048], [3000, 100, 2047]] {
            let z = capture_gyro_zeros(&raw);
            let g = adjust_gyros(&raw, &z);
            // floor at 0 can only bite when the count is at or below a positive zero
            for i in 0..3 {
                if !(z[i] >= 0 && (raw[i] as i32) <= z[i]) {
                    assert_eq!(g[i], 2048, "axis {i} raw {raw:?}");
                }
            }
        }
    }
}

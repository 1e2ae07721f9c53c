//! Proportional depth control (`FDepthCtl`, thesis §3.5, Eq. (22)–(24)).
//!
//! The depth error is in gauge counts (mean of the four adjusted gauges, C `long` division),
//! weighted by the pool ẑ axis in body coordinates (Eq. (23)), the third row of R_current.

use super::Profile;

/// Current depth, counts: `(pg1 + pg2 + pg3 + pg4) / 4`, truncated toward zero (`cdepth`).
///
/// ```
/// use astro_core::controller::depth::mean_depth;
/// assert_eq!(mean_depth(&[1, 2, 3, 5]), 2);
/// assert_eq!(mean_depth(&[-1, -2, -3, -5]), -2);
/// ```
#[inline]
pub fn mean_depth(pg: &[i32; 4]) -> i64 {
    (pg[0] as i64 + pg[1] as i64 + pg[2] as i64 + pg[3] as i64) / 4
}

/// Depth commands along body x, y, z, thruster steps:
/// `trunc(Kdepth·(cdepth − ddepth)·ẑpool / 75)`, clamped (Eq. (24)).
///
/// `cdepth`, `ddepth` in counts; `zpool` = (−sinβ, cosβ·sinγ, cosβ·cosγ); gains 0..255.
/// Deeper than the hold depth (count grows with depth) pushes up (+z when level).
///
/// ```
/// use astro_core::controller::{depth::depth_commands, Profile};
/// assert_eq!(depth_commands(2075, 2048, &[0.0, 0.0, 1.0], &[40, 40, 40], &Profile::thesis()), [0, 0, 14]);
/// ```
#[inline]
pub fn depth_commands(cdepth: i64, ddepth: i64, zpool: &[f64; 3], gains: &[u8; 3], profile: &Profile) -> [i32; 3] {
    let mut out = [0i32; 3];
    for i in 0..3 {
        // long × long first, then the double product, as in the listing
        let v = (gains[i] as i64 * (cdepth - ddepth)) as f64 * zpool[i] / profile.depth_scale;
        out[i] = super::pid::clamp_term(v as i32, profile.term_limit);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_gain_40_full_thrust_near_28_counts() {
        // GIVEN gain 40 and a level vehicle WHEN the error is 28 counts THEN 40·28/75 = 14.9 → 14
        let p = Profile::thesis();
        assert_eq!(depth_commands(2028, 2000, &[0.0, 0.0, 1.0], &[40, 40, 40], &p), [0, 0, 14]);
        // 29 counts → 15.47 → clamped 15; the sign follows the error
        assert_eq!(depth_commands(2000, 2029, &[0.0, 0.0, 1.0], &[40, 40, 40], &p), [0, 0, -15]);
    }

    #[test]
    fn depth_is_weighted_by_pool_z() {
        // GIVEN pitch 90° (ẑpool = −x̂ body) WHEN deep THEN the push is along −x
        let p = Profile::thesis();
        assert_eq!(depth_commands(2100, 2000, &[-1.0, 0.0, 0.0], &[40, 40, 40], &p), [-15, 0, 0]);
    }
}

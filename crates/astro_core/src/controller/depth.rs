//! Proportional depth control (`FDepthCtl`, thesis §3.5, Eq. (22)–(24)).
//!
//! The depth error is in gauge counts (mean of the four adjusted gauges, C `long` division),
//! weighted by the pool ẑ axis in body coordinates (Eq. (23)), the third row of R_current.

use super::pid::trunc_clamp;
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
        out[i] = trunc_clamp(v, profile.term_limit);
    }
    out
}

/// How close to a thruster step (an integer 1..15 in magnitude) a depth command may be
/// before [`depth_commands_checked`] recomputes it from libm's ẑ. The legs' ẑ is within
/// ~1e-15 (absolute, per component) of libm's, so the commands differ by at most
/// 255·12 300·1e-15/75 ≈ 4e-11 (gain × the largest depth error in counts): 1e-9 leaves a
/// factor of 25 in hand.
pub const STEP_EDGE: f64 = 1e-9;

/// `v` (a command before truncation) is within [`STEP_EDGE`] of a step: the truncated, clamped
/// command differs at the two ends of [v − STEP_EDGE, v + STEP_EDGE]. Truncation and the ±limit
/// clamp are monotone, so when the ends agree every value inside the bracket — the listing's
/// command from libm's ẑ is one — gives the same integer (at 0 and beyond the clamp they
/// always agree). Six branch-free instructions a side, no fraction arithmetic.
#[inline]
pub(crate) fn near_step(v: f64, limit: i32) -> bool {
    trunc_clamp(v - STEP_EDGE, limit) != trunc_clamp(v + STEP_EDGE, limit)
}

/// [`depth_commands`] for a ẑ computed within ~1e-15 of the listing's (the legs of
/// Eq. (5)–(6), see `legs`): identical to `depth_commands(…, &exact(), …)`, because where a
/// command lies within [`STEP_EDGE`] of a step the listing's libm ẑ (`exact`) is used instead.
///
/// ```
/// use astro_core::controller::{depth::depth_commands_checked, Profile};
/// // 75·(1 − 1e-16)/75 truncates to 0 but sits on the step 1: the exact ẑ decides (1).
/// let p = Profile::thesis();
/// let z = [0.0, 0.6, 1.0 - 1e-16];
/// assert_eq!(depth_commands_checked(2075, 2000, &z, || [0.0, 0.6, 1.0], &[40, 1, 1], &p), [0, 0, 1]);
/// ```
#[inline(always)]
pub fn depth_commands_checked(
    cdepth: i64,
    ddepth: i64,
    zpool: &[f64; 3],
    exact: impl FnOnce() -> [f64; 3],
    gains: &[u8; 3],
    profile: &Profile,
) -> [i32; 3] {
    let mut out = [0i32; 3];
    let mut edge = false;
    for i in 0..3 {
        let v = (gains[i] as i64 * (cdepth - ddepth)) as f64 * zpool[i] / profile.depth_scale;
        edge |= near_step(v, profile.term_limit);
        out[i] = trunc_clamp(v, profile.term_limit);
    }
    if edge {
        return depth_commands(cdepth, ddepth, &exact(), gains, profile);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checked_takes_exact_z_only_on_a_step_edge() {
        // GIVEN a ẑ one ulp off the exact one
        let p = Profile::thesis();
        let exact = [0.6, -0.48, 0.64];
        let off = exact.map(|z: f64| f64::from_bits(z.to_bits() - 1));
        for (cd, g) in [(2125i64, 1u8), (2000 + 125 * 3, 1), (2013, 40), (2000, 40), (9000, 255)] {
            // WHEN checked against the exact computation THEN always identical to it
            let want = depth_commands(cd, 2000, &exact, &[g; 3], &p);
            assert_eq!(depth_commands_checked(cd, 2000, &off, || exact, &[g; 3], &p), want, "{cd} {g}");
        }
        // and the exact closure is not evaluated away from the edges
        let r = depth_commands_checked(2013, 2000, &off, || panic!("not on an edge"), &[40; 3], &p);
        assert_eq!(r, depth_commands(2013, 2000, &exact, &[40; 3], &p));
    }

    #[test]
    fn near_step_is_the_truncation_edges() {
        let n = |v: f64| near_step(v, 15);
        assert!(n(1.0) && n(-15.0) && n(3.0 - 1e-12) && n(7.0 + 1e-12) && n(-1.0 + 1e-10));
        assert!(!n(0.0) && !n(16.0) && !n(2.5) && !n(-0.9) && !n(3.0 + 1e-6) && !n(15.0 + 1e-6) && !n(1e-10));
    }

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

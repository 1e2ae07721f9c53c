//! The P, D and I terms of the attitude PID (`FPropCtl`, `FDerFdBk`, `FIntgrlCtl`; thesis
//! §3.3–3.4, Eq. (18)–(21)).
//!
//! C semantics: a `double` assigned to an `int` truncates toward zero (`as i32` does, and
//! saturates where C would be undefined; the ±15 clamp follows either way); the operation order
//! of each listing expression is kept so rounding matches the reference bit for bit.

use super::Profile;

/// Clamp a truncated term to ±limit (`if (c >= 15) c = 15; else if (c <= -15) c = -15;`).
///
/// ```
/// use astro_core::controller::pid::clamp_term;
/// assert_eq!(clamp_term(40, 15), 15);
/// assert_eq!(clamp_term(-3, 15), -3);
/// ```
#[inline]
pub fn clamp_term(v: i32, limit: i32) -> i32 {
    if v >= limit {
        limit
    } else if v <= -limit {
        -limit
    } else {
        v
    }
}

/// `clamp_term(trunc(v), limit)` for a term computed in double (`int c = <double>;` then the
/// ±15 test), clamping in double first: for a finite `v` and an integer `limit ≥ 0` the two
/// orders give the same integer (truncation is monotone and ±limit are integers), and the
/// clamped value converts without Rust's saturating-cast fix-ups, as `maxsd`, `minsd`,
/// `cvttsd2si` and no data-dependent branch. A NaN `v` (none arises: every term is a finite
/// product, see `angle_axis` for sintemp) would give −limit where `clamp_term(v as i32)` gives 0.
///
/// ```
/// use astro_core::controller::pid::{clamp_term, trunc_clamp};
/// for v in [-1e300, -15.0, -14.999, -0.7, 0.0, 3.9, 15.0, 15.2, 1e18] {
///     assert_eq!(trunc_clamp(v, 15), clamp_term(v as i32, 15));
/// }
/// ```
#[inline]
pub fn trunc_clamp(v: f64, limit: i32) -> i32 {
    let l = limit as f64;
    // written as selects on `>` / `<` so they lower to maxsd / minsd; a NaN takes −l here
    let c = if v > -l { v } else { -l };
    let c = if c < l { c } else { l };
    // SAFETY: c is in [−limit, limit] ⊂ i32 and not NaN (the first select maps NaN to −l).
    unsafe { c.to_int_unchecked::<i32>() }
}

/// Proportional commands, thruster steps: `trunc(−(k·θed)·Kp/10)`, clamped (Eq. (18)).
///
/// `theta_ed` in degrees (profile π), `k` dimensionless, `gains` 0..255.
///
/// ```
/// use astro_core::controller::{pid::proportional, Profile};
/// assert_eq!(proportional(45.0, &[1.0, 0.0, -0.1], &[8, 8, 8], &Profile::thesis()), [-15, 0, 3]);
/// ```
#[inline]
pub fn proportional(theta_ed: f64, k: &[f64; 3], gains: &[u8; 3], profile: &Profile) -> [i32; 3] {
    let mut out = [0i32; 3];
    for i in 0..3 {
        let v = -(k[i] * theta_ed) * gains[i] as f64 / profile.p_scale;
        out[i] = trunc_clamp(v, profile.term_limit);
    }
    out
}

/// Derivative (rate) commands, thruster steps: `trunc(−(gyro − 2048)·Kd / 250)`, clamped
/// (Eq. (19)). `gyros` are adjusted, flipped counts (2048 = zero rate).
///
/// ```
/// use astro_core::controller::{pid::derivative, Profile};
/// assert_eq!(derivative(&[2048 + 500, 2048, 0], &[8, 8, 10], &Profile::thesis()), [-16 + 1, 0, 15]);
/// ```
#[inline]
pub fn derivative(gyros: &[i32; 3], gains: &[u8; 3], profile: &Profile) -> [i32; 3] {
    let mut out = [0i32; 3];
    for i in 0..3 {
        // int × int first, as in the listing, then the double division
        let v = (-(gyros[i] - 2048) * gains[i] as i32) as f64 / profile.d_scale;
        out[i] = trunc_clamp(v, profile.term_limit);
    }
    out
}

/// One integral step (Eq. (21)): `esum += (desired − current)·180/π·tsample`, clamped to
/// ±200 degree-seconds, then `trunc(esum·Ki/60)` clamped. Angles in radians.
///
/// ```
/// use astro_core::controller::{pid::integral, Profile};
/// let mut esum = [0.0, 0.0];
/// let cmd = integral(&mut esum, [0.5, 0.0], [0.0, 0.0], &[6, 7], &Profile::thesis());
/// assert!(esum[0] > 11.3 && esum[0] < 11.4);
/// assert_eq!(cmd, [1, 0]);
/// ```
#[inline]
pub fn integral(esum: &mut [f64; 2], desired: [f64; 2], current: [f64; 2], gains: &[u8; 2], profile: &Profile) -> [i32; 2] {
    let mut out = [0i32; 2];
    for i in 0..2 {
        let eangle = (desired[i] - current[i]) * 180.0 / profile.pi;
        esum[i] += eangle * profile.tsample;
        if esum[i] >= profile.esum_limit {
            esum[i] = profile.esum_limit;
        } else if esum[i] <= -profile.esum_limit {
            esum[i] = -profile.esum_limit;
        }
        let v = esum[i] * gains[i] as f64 / profile.i_scale;
        out[i] = trunc_clamp(v, profile.term_limit);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trunc_clamp_is_clamp_of_truncation() {
        // GIVEN doubles around every step edge and far outside the range, limits 0..20
        for limit in [0, 1, 15, 20] {
            for i in -4000..=4000 {
                for v in [i as f64 / 100.0, i as f64 / 100.0 + 1e-12, i as f64 / 100.0 - 1e-12, i as f64 * 1e12] {
                    // WHEN clamped in double THEN the listing's trunc-then-clamp integer
                    assert_eq!(trunc_clamp(v, limit), clamp_term(v as i32, limit), "{v} {limit}");
                }
            }
        }
    }

    #[test]
    fn proportional_truncates_toward_zero() {
        // GIVEN k·θed·Kp/10 = ±1.9 WHEN converted THEN ∓1, not ∓2
        let p = Profile::thesis();
        assert_eq!(proportional(1.9, &[1.0, -1.0, 0.0], &[10, 10, 10], &p), [-1, 1, 0]);
    }

    #[test]
    fn proportional_clamps_at_15() {
        // GIVEN a large error WHEN converted THEN ±15
        let p = Profile::thesis();
        assert_eq!(proportional(170.0, &[1.0, -1.0, 0.5], &[255, 255, 255], &p), [-15, 15, -15]);
    }

    #[test]
    fn derivative_scale_250() {
        // GIVEN 250 counts above zero rate and gain 1 WHEN computed THEN −1; gain 0 → 0
        let p = Profile::thesis();
        assert_eq!(derivative(&[2298, 2298, 1798], &[1, 0, 1], &p), [-1, 0, 1]);
        // just short of one step truncates to 0
        assert_eq!(derivative(&[2297, 2048, 2048], &[1, 1, 1], &p), [0, 0, 0]);
    }

    #[test]
    fn integral_sum_clamps_at_200() {
        // GIVEN a 90° error held for many cycles WHEN integrated THEN esum stops at +200
        let p = Profile::thesis();
        let mut esum = [0.0; 2];
        let mut cmd = [0; 2];
        for _ in 0..20 {
            cmd = integral(&mut esum, [1.5, -1.5], [0.0, 0.0], &[6, 255], &p);
        }
        assert_eq!(esum, [200.0, -200.0]);
        // 200·6/60 = 20 → clamped 15; −200·255/60 → −15
        assert_eq!(cmd, [15, -15]);
    }

    #[test]
    fn integral_uses_fixed_tsample() {
        // GIVEN a 1° error (profile π) for one step WHEN integrated THEN esum = 0.395
        let p = Profile::thesis();
        let mut esum = [0.0; 2];
        integral(&mut esum, [p.pi / 180.0, 0.0], [0.0, 0.0], &[6, 7], &p);
        assert!((esum[0] - 0.395).abs() < 1e-15);
    }
}

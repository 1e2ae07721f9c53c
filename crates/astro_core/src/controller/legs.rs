//! Sine and cosine of an `atan2` angle from its integer legs, without libm where that is safe.
//!
//! RdAtoD takes γc = atan2(Δp12, Δp34) and βc = atan2(−Δpq, q2) of integer gauge counts
//! (thesis Eq. (5)–(6)), and the listing then needs sin and cos of both (`singc`, `cosgc`,
//! R_current, Eq. (23)). For legs (a, b) with r = √(a² + b²), sin = a/r and cos = b/r: a² + b²
//! is an exact integer in a double (|a|, |b| < 2²⁶), so r is correctly rounded and each ratio is
//! within about one ulp of the true value, against ~20 ns per libm `sin_cos`. libm's
//! sin, cos of the rounded atan2 angle (what the reference uses) are within 4.5e-16 of the
//! same numbers (the angle's own rounding, up to half an ulp of π, carried through); every
//! integer result that depends on them is taken from the libm values whenever the fast ones
//! could land on the other side of a truncation step (see `depth::depth_commands_checked`).
//!
//! The exception is a leg pair on an integer circle (a² + b² a perfect square: the axes, and
//! Pythagorean triples such as 3-4-5). There the angles are special: on an axis libm's
//! rounding residue (sin(fl(π)) ≈ 1.2e-16, cos(fl(π/2)) ≈ 6.1e-17) is what the reference
//! computes with and what keeps the listing's half-turn axis k finite, and r is an integer,
//! so `trunc(Δp34/cos γc)` may fall either side of it. Those pairs take libm's values, exactly
//! as the listing does.

/// sin and cos of `atan2(a, b)`, and the length r of the legs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Legs {
    /// sin of the angle (a/r, or libm's on an integer circle).
    pub sin: f64,
    /// cos of the angle (b/r, or libm's on an integer circle).
    pub cos: f64,
    /// √(a² + b²), counts, correctly rounded.
    pub r: f64,
    /// a² + b² is a perfect square: `sin`, `cos` are libm's `sin_cos(angle)`.
    pub on_integer_circle: bool,
}

/// sin and cos of `angle` = `atan2(a, b)` (radians; the caller's libm value) for integer
/// legs a, b (counts, |a|, |b| < 2²⁶).
///
/// ```
/// use astro_core::controller::legs::legs;
/// let l = legs(1, 2, 1f64.atan2(2.0));
/// assert!((l.sin - 1f64.atan2(2.0).sin()).abs() < 4.5e-16 && !l.on_integer_circle);
/// let l = legs(0, -7, 0f64.atan2(-7.0)); // on an axis: libm's residue sin(fl(π)) is kept
/// assert_eq!((l.sin, l.cos, l.r), (std::f64::consts::PI.sin(), -1.0, 7.0));
/// ```
#[inline]
pub fn legs(a: i64, b: i64, angle: f64) -> Legs {
    let m = a * a + b * b;
    let r = (m as f64).sqrt();
    let n = r as i64; // r ≥ 0: truncation is floor
    if n * n == m {
        let (sin, cos) = angle.sin_cos();
        Legs { sin, cos, r, on_integer_circle: true }
    } else {
        Legs { sin: a as f64 / r, cos: b as f64 / r, r, on_integer_circle: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_match_libm_within_4_5e_16_on_a_grid() {
        // GIVEN every leg pair on a coarse grid of the count range (both signs)
        let mut fast = 0;
        for a in (-8190i64..=8190).step_by(97) {
            for b in (-8190i64..=8190).step_by(89) {
                let ang = (a as f64).atan2(b as f64);
                // WHEN sin and cos are taken from the legs
                let l = legs(a, b, ang);
                // THEN they agree with libm's sin/cos of the atan2 angle to 4.5e-16 absolute
                let (s, c) = ang.sin_cos();
                assert!((l.sin - s).abs() < 4.5e-16 && (l.cos - c).abs() < 4.5e-16, "{a} {b}");
                fast += !l.on_integer_circle as i32;
            }
        }
        assert!(fast > 20_000);
    }

    #[test]
    fn integer_circles_use_libm() {
        // GIVEN axes and a Pythagorean triple WHEN taken THEN libm's values, r integer
        for (a, b) in [(0i64, 0i64), (0, 5), (5, 0), (-3, 4), (30, -40), (0, -1)] {
            let ang = (a as f64).atan2(b as f64);
            let l = legs(a, b, ang);
            assert!(l.on_integer_circle, "{a} {b}");
            assert_eq!((l.sin, l.cos), ang.sin_cos());
            assert_eq!(l.r, ((a * a + b * b) as f64).sqrt());
        }
        assert!(!legs(1, 1, 1f64.atan2(1.0)).on_integer_circle);
    }
}

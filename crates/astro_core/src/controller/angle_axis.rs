//! Equivalent angle-axis error (thesis §3.2): R_correction = R_desiredᵀ·R_current (Eq. 8),
//! with angle and axis read off the matrix (Eq. (12)–(13)).
//!
//! The reference (python/astro/reference) evaluates the closed forms of Eq. (14)–(15) instead;
//! agreeing with it from a different derivation is the point of the comparison (SPEC §3.2).
//! The listing's quirks are replicated on the matrix-derived values: the argument of `acos` is
//! clamped to [−1, 1] (defect 9), and inside the 1° window `sintemp = 1.0`, so k is the raw
//! skew part, not a unit vector.

use nalgebra::{Matrix3, Rotation3};

use super::Profile;

/// Body-to-pool rotation for roll γ and pitch β (radians), yaw 0: R = Ry(β)·Rx(γ) (Eq. (3)
/// with SPEC §3.1 defect 6 fixed: R32 = +cosβ·sinγ).
///
/// ```
/// use astro_core::controller::angle_axis::rotation;
/// let r = rotation(0.3, -0.2);
/// assert!((r[(2, 1)] - (-0.2f64).cos() * 0.3f64.sin()).abs() < 1e-15);
/// ```
#[inline]
pub fn rotation(gamma: f64, beta: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(gamma, beta, 0.0)
}

/// The same rotation as [`rotation`] from already computed sines and cosines of γ and β
/// (entry for entry identical to nalgebra's ZYX construction with yaw 0; saves four libm calls
/// per cycle because RdAtoD computes them anyway).
///
/// ```
/// use astro_core::controller::angle_axis::{rotation, rotation_from_sin_cos};
/// let (g, b) = (0.7f64, -0.3f64);
/// let r = rotation_from_sin_cos(g.sin(), g.cos(), b.sin(), b.cos());
/// assert_eq!(r, rotation(g, b));
/// ```
#[inline]
pub fn rotation_from_sin_cos(sg: f64, cg: f64, sb: f64, cb: f64) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(
        cb,
        sb * sg,
        sb * cg,
        0.0,
        cg,
        -sg,
        -sb,
        cb * sg,
        cb * cg,
    ))
}

/// R_correction = R_desiredᵀ · R_current (Eq. 8).
///
/// ```
/// use astro_core::controller::angle_axis::{correction, rotation};
/// let r = correction(&rotation(0.5, 0.1), &rotation(0.5, 0.1));
/// assert!((r.matrix().trace() - 3.0).abs() < 1e-15);
/// ```
#[inline]
pub fn correction(desired: &Rotation3<f64>, current: &Rotation3<f64>) -> Rotation3<f64> {
    desired.inverse() * current
}

/// Angle and axis of the correction, as `FPropCtl` uses them; see [`angle_axis()`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleAxis {
    /// θe, radians (Eq. (12)).
    pub theta_e: f64,
    /// θe in degrees with the profile's π (`thetaed`).
    pub theta_ed: f64,
    /// `sintemp`: 1/(2·sinθe), or 1.0 inside the window.
    pub sintemp: f64,
    /// k (Eq. (13)), dimensionless; not unit length inside the window.
    pub k: [f64; 3],
    /// θe within ~0.06° of a half turn (sin θe < 1e-3), where k = skew/(2 sin θe) turns an
    /// error δ in the matrix into ~δ/sin²θe (see [`sin_of_acos`]).
    pub near_half_turn: bool,
}

/// θe from the trace (Eq. (12)), k from the skew part (Eq. (13)), with the listing's window
/// `|θed| < window_deg ⇒ sintemp = 1.0` and the acos clamp.
///
/// ```
/// use astro_core::controller::{angle_axis::{angle_axis, correction, rotation}, Profile};
/// let p = Profile::thesis();
/// let aa = angle_axis(&correction(&rotation(0.0, 0.0), &rotation(0.5, 0.0)), &p);
/// assert!((aa.theta_e - 0.5).abs() < 1e-12);
/// assert!((aa.k[0] - 1.0).abs() < 1e-12);
/// ```
#[inline]
pub fn angle_axis(r: &Rotation3<f64>, profile: &Profile) -> AngleAxis {
    let m = r.matrix();
    // r22 last: in the degenerate γd − γc = π case r11 + r33 cancels exactly, as the closed
    // form's cos(βd−βc)·(1 + cos(γd−γc)) does.
    let trace = m[(1, 1)] + (m[(0, 0)] + m[(2, 2)]);
    let c = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0);
    let near_half_turn = near_half_turn(c);
    let skew = [m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]];
    let theta_e = theta_of(c, &skew);
    // The listing's `thetae*180.0/PI`, in its order: a multiply by 180/PI instead rounds once
    // more, and at integer set points with round gains (level vehicle, P 5 or 10) that ulp
    // decided the truncated P term against the reference 3 times as often.
    let theta_ed = theta_e * 180.0 / profile.pi;
    let sintemp = sintemp(c, theta_e, theta_ed, profile);
    let k = skew.map(|v| sintemp * v);
    AngleAxis { theta_e, theta_ed, sintemp, k, near_half_turn }
}

/// sin²θe below which [`sin_of_acos`] takes libm's sin and [`AngleAxis::near_half_turn`] is set
/// (sin θe < 1e-3: θe within 0.06° of 0° or 180°).
const HALF_TURN_SIN2: f64 = 1e-6;

/// θe within ≈ 0.06° of a half turn (sin²θe ≤ 1e-6), from c = cos θe.
#[inline]
pub(crate) fn near_half_turn(c: f64) -> bool {
    c < 0.0 && near_end(c)
}

/// θe within ≈ 0.06° of 0° or of a half turn (sin²θe ≤ 1e-6), from c = cos θe.
#[inline]
pub(crate) fn near_end(c: f64) -> bool {
    (1.0 - c) * (1.0 + c) <= HALF_TURN_SIN2
}

/// θe (radians) from c = cos θe and the skew part (r32−r23, r13−r31, r21−r12) = 2 sin θe·k.
///
/// Eq. (12)'s `acos(c)`, except within 0.06° of 0° or 180° (sin θe < 1e-3), where acos's
/// slope 1/sin θe turns the last bit of c into up to ~1e-8° of θe: there two derivations of c
/// (this matrix's trace, the reference's closed form) cannot agree to SPEC §3.2's 1e-9°, so
/// both take θe = atan2(½‖skew‖, c), which is exact to an ulp at every angle. It is the same
/// angle: elsewhere the two formulas differ by less than acos's own rounding.
///
/// ```
/// use astro_core::controller::angle_axis::theta_of;
/// let th = 2e-6f64; // a 2 µrad roll error: c rounds to 1 − 2e-12 ± 1e-16
/// let got = theta_of(th.cos(), &[2.0 * th.sin(), 0.0, 0.0]);
/// assert!((got - th).abs() < 1e-20 && (th.cos().acos() - th).abs() > 1e-12);
/// ```
#[inline]
pub fn theta_of(c: f64, skew: &[f64; 3]) -> f64 {
    if near_end(c) {
        let s = 0.5 * (skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2]).sqrt();
        s.atan2(c)
    } else {
        c.acos()
    }
}

/// The listing's `sintemp`: 1 inside the ±window° of θed, else 1/(2 sin θe).
#[inline]
pub(crate) fn sintemp(c: f64, theta_e: f64, theta_ed: f64, profile: &Profile) -> f64 {
    if theta_ed < profile.window_deg && theta_ed > -profile.window_deg {
        1.0
    } else {
        1.0 / (2.0 * sin_of_acos(c, theta_e))
    }
}

/// sin θe for θe = `theta_of(c, …)` (radians): √((1 − c)(1 + c)), within about an ulp of
/// the exact value and one libm call cheaper. Within 0.06° of either end (sin θe < 1e-3) it
/// is libm's `sin(θe)` instead, as the listing computes it (`1/(2 sin(thetae))`): there θe
/// comes from atan2 and is exact, while the square root of the cancelling (1 − c)(1 + c) is
/// not, and at an exact half turn sin(fl(π)) ≈ 1.2e-16 keeps `1/(2 sin θe)` finite where
/// the square root gives 0.
#[inline]
fn sin_of_acos(c: f64, theta_e: f64) -> f64 {
    let s2 = (1.0 - c) * (1.0 + c);
    if s2 > HALF_TURN_SIN2 {
        s2.sqrt()
    } else {
        theta_e.sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn closed_form(gd: f64, bd: f64, gc: f64, bc: f64) -> (f64, [f64; 3]) {
        // Eq. (14)–(15) with defect 7 fixed, outside the window
        let (cdb, cdg) = ((bd - bc).cos(), (gd - gc).cos());
        let (sdg, sdb) = ((gd - gc).sin(), (bd - bc).sin());
        let th = ((cdb * (1.0 + cdg) + cdg - 1.0) / 2.0).acos();
        let s = 1.0 / (2.0 * th.sin());
        (th, [s * (-sdg * (cdb + 1.0)), s * (-sdb * (gc.cos() + gd.cos())), s * (sdb * (gd.sin() + gc.sin()))])
    }

    #[test]
    fn matrix_agrees_with_closed_form() {
        // GIVEN a spread of desired and current attitudes
        let p = Profile::thesis();
        let mut n = 0;
        for gd in [-170.0f64, -45.0, 0.0, 30.0, 120.0] {
            for bd in [-80.0f64, -10.0, 0.0, 45.0] {
                for gc in [-150.0f64, -20.0, 5.0, 60.0, 179.0] {
                    for bc in [-60.0f64, 0.0, 15.0, 85.0] {
                        let (gd, bd, gc, bc) = (gd.to_radians(), bd.to_radians(), gc.to_radians(), bc.to_radians());
                        // WHEN angle and axis are taken from the matrix
                        let aa = angle_axis(&correction(&rotation(gd, bd), &rotation(gc, bc)), &p);
                        let (th, k) = closed_form(gd, bd, gc, bc);
                        // outside the window, and away from θe = 180° where the axis of a
                        // half turn is not defined by the skew part (0/0)
                        if aa.theta_ed.abs() < 1.0 || th.sin() < 1e-3 {
                            continue;
                        }
                        n += 1;
                        // THEN they match Eq. (14)–(15) to rounding
                        assert!((aa.theta_e - th).abs() < 1e-12, "{gd} {bd} {gc} {bc}");
                        for (i, (got, want)) in aa.k.iter().zip(k).enumerate() {
                            assert!((got - want).abs() < 1e-9, "k[{i}] {got} vs {want} at {gd} {bd} {gc} {bc} th {}", aa.theta_ed);
                        }
                    }
                }
            }
        }
        assert!(n > 300);
    }

    #[test]
    fn sin_cos_construction_matches_nalgebra_euler() {
        // GIVEN angles over the whole range WHEN built both ways THEN bit-identical matrices
        for i in -40..=40 {
            for j in -20..=20 {
                let (g, b) = (i as f64 * 0.0787, j as f64 * 0.0785);
                let r = rotation_from_sin_cos(g.sin(), g.cos(), b.sin(), b.cos());
                assert_eq!(r.matrix(), rotation(g, b).matrix(), "{g} {b}");
            }
        }
    }

    #[test]
    fn sin_of_acos_matches_libm() {
        // GIVEN cosines over [−1, 1] WHEN sin(acos c) is taken from the square root THEN it is
        // libm's within 5e-16 (the rounding of acos) where used, and libm's own near the half turn
        for i in 0..=20_000 {
            let c = -1.0 + i as f64 / 10_000.0;
            let th = c.acos();
            let (got, want) = (sin_of_acos(c, th), th.sin());
            assert!((got - want).abs() <= 5e-16, "{c}: {got} vs {want}");
        }
        assert_eq!(sin_of_acos(-1.0, std::f64::consts::PI), std::f64::consts::PI.sin());
    }

    #[test]
    fn identity_gives_zero_angle_and_window() {
        // GIVEN desired = current WHEN decomposed THEN θe = 0, sintemp = 1, k = 0
        let p = Profile::thesis();
        let aa = angle_axis(&correction(&rotation(0.0, 0.0), &rotation(0.0, 0.0)), &p);
        assert_eq!((aa.theta_e, aa.sintemp, aa.k), (0.0, 1.0, [0.0, 0.0, 0.0]));
    }

    #[test]
    fn window_keeps_raw_skew_part() {
        // GIVEN a 0.5° roll error WHEN decomposed THEN sintemp = 1 and kx = 2·sin(θ) (not unit)
        let p = Profile::thesis();
        let g = 0.5f64.to_radians();
        let aa = angle_axis(&correction(&rotation(0.0, 0.0), &rotation(g, 0.0)), &p);
        assert_eq!(aa.sintemp, 1.0);
        assert!((aa.k[0] - 2.0 * g.sin()).abs() < 1e-15);
        // and just outside the window k is a unit vector
        let g = 1.5f64.to_radians();
        let aa = angle_axis(&correction(&rotation(0.0, 0.0), &rotation(g, 0.0)), &p);
        assert!((aa.k[0] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn half_turn_roll_has_finite_axis() {
        // GIVEN γd − γc = −π exactly (upside down, desired level) WHEN decomposed
        let p = Profile::thesis();
        let aa = angle_axis(&correction(&rotation(0.0, 0.2), &rotation(std::f64::consts::PI, 0.1)), &p);
        // THEN the acos argument is clamped/exact at −1 and k stays finite
        assert_eq!(aa.theta_e, std::f64::consts::PI);
        assert!(aa.k.iter().all(|v| v.is_finite()));
    }
}

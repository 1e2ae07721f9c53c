//! 6-DOF rigid body in the style of Fossen (2011, ch. 6–7):
//! M·ν̇ + C(ν)·ν + D(ν)·ν + g(η) = τ, with M = M_RB + M_A.
//!
//! - ν = [u v w p q r] in the body frame (x forward, y port, z up; SPEC §2), η = pool
//!   position and unit quaternion q (body → pool), so 90° of pitch is no singularity.
//! - M_RB holds the dry mass plus the water carried inside the flooded frame (it moves with
//!   the frame and is weightless in water); M_A is diagonal added mass.
//! - C(ν)·ν uses the Kirchhoff form with h = M·ν: [ω×h₁; ω×h₂ + v×h₁], which covers C_RB and
//!   C_A together and does no work (νᵀCν = 0), so only damping removes energy.
//! - g(η): weight at the dry CG, buoyancy at the CB; buoyancy grows with the gas volume by
//!   Boyle's law (thesis §5.3) and fades as the hull breaches the surface.
//! - Part of the internal water lags the frame ("sloshes"): a rotor per axis tied to the body
//!   by a viscous coupling, which stores a little angular momentum and dissipates energy.

use super::params::{Params, FT, G, INCH, P_ATM};
use nalgebra::{Matrix3, Matrix6, Quaternion, Vector3, Vector6};

/// Continuous state of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Body origin in the pool frame, m (z up, surface at 0).
    pub pos: Vector3<f64>,
    /// Attitude, body → pool (kept normalised by the integrator).
    pub quat: Quaternion<f64>,
    /// [u v w] m/s and [p q r] rad/s, body frame.
    pub nu: Vector6<f64>,
    /// Angular velocity of the sloshing water, rad/s, body axes.
    pub slosh: Vector3<f64>,
}

/// Time derivative of [`BodyState`].
#[derive(Debug, Clone, Copy)]
pub struct BodyDot {
    pub pos: Vector3<f64>,
    pub quat: Quaternion<f64>,
    pub nu: Vector6<f64>,
    pub slosh: Vector3<f64>,
}

impl BodyState {
    /// At rest at `depth_m` with attitude `quat`.
    pub fn at_rest(pos: Vector3<f64>, quat: Quaternion<f64>) -> Self {
        BodyState { pos, quat, nu: Vector6::zeros(), slosh: Vector3::zeros() }
    }

    /// `self + h·d`, the RK4 stage update.
    #[inline]
    pub fn add(&self, d: &BodyDot, h: f64) -> Self {
        BodyState {
            pos: self.pos + d.pos * h,
            quat: self.quat + d.quat * h,
            nu: self.nu + d.nu * h,
            slosh: self.slosh + d.slosh * h,
        }
    }

    #[inline]
    pub fn v(&self) -> Vector3<f64> {
        Vector3::new(self.nu[0], self.nu[1], self.nu[2])
    }

    #[inline]
    pub fn w(&self) -> Vector3<f64> {
        Vector3::new(self.nu[3], self.nu[4], self.nu[5])
    }

    /// Rotation body → pool of the (possibly slightly unnormalised) quaternion.
    #[inline]
    pub fn rot(&self) -> Matrix3<f64> {
        rot_of(&self.quat)
    }
}

/// Rotation matrix of a near-unit quaternion (RK4 stages drift off unit norm by ~1e-7).
#[inline]
pub fn rot_of(q: &Quaternion<f64>) -> Matrix3<f64> {
    // 2/|q|² by one Newton step about 1: RK4 stages leave |q|² within ~1e-7 of 1, where the
    // error (1 − |q|²)² is below 1e-13; a division would cost more than the whole product.
    let n2 = q.norm_squared();
    let s = 2.0 * (2.0 - n2);
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    Matrix3::new(
        1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),
        s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x),
        s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y),
    )
}

/// ZYX Euler angles (roll γ, pitch β, yaw α), radians, of R = Rz(α)Ry(β)Rx(γ) (SPEC §2).
pub fn euler_zyx(r: &Matrix3<f64>) -> (f64, f64, f64) {
    let roll = r[(2, 1)].atan2(r[(2, 2)]);
    let pitch = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
    let yaw = r[(1, 0)].atan2(r[(0, 0)]);
    (roll, pitch, yaw)
}

/// Quaternion of ZYX Euler angles, radians.
pub fn quat_zyx(roll: f64, pitch: f64, yaw: f64) -> Quaternion<f64> {
    let (sr, cr) = (roll * 0.5).sin_cos();
    let (sp, cp) = (pitch * 0.5).sin_cos();
    let (sy, cy) = (yaw * 0.5).sin_cos();
    Quaternion::new(
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    )
}

/// Constants of the body derived once from [`Params`].
#[derive(Debug, Clone)]
pub struct BodyModel {
    pub m: Matrix6<f64>,
    /// Diagonals of M's translational and rotational blocks, and m·r_m for its coupling.
    m_t: Vector3<f64>,
    m_r: Vector3<f64>,
    m_rm: Vector3<f64>,
    pub minv: Matrix6<f64>,
    /// Dry weight, N, acting at `r_g`.
    pub weight: f64,
    pub r_g: Vector3<f64>,
    pub r_b: Vector3<f64>,
    /// Buoyancy of the solid volume at the trim depth, N.
    pub b_trim: f64,
    /// ρ·g·V_gas at trim, N, and the trim pressure, Pa (Boyle: V ∝ 1/P).
    gas_b_trim: f64,
    p_trim: f64,
    rho_g: f64,
    half_height: f64,
    /// 2 · half_height, m (the breach band).
    height: f64,
    d_lin: Vector6<f64>,
    d_quad: Vector6<f64>,
    slosh_k: f64,
    slosh_rate: f64,
    /// Bounding radius of the hull about the origin, m.
    pub radius: f64,
}

impl BodyModel {
    pub fn new(p: &Params) -> Self {
        let r_g = Vector3::new(p.cg_x_m, p.cg_y_m, p.cg_z_m);
        let r_b = Vector3::new(p.cb_x_m, p.cb_y_m, p.cb_z_m);
        let m_rb = p.mass_dry_kg + p.water_carried_kg;
        // The carried water sits about the volume centroid, so the rigid body's mass centre
        // is the mass-weighted mean of the dry CG and the CB.
        let r_m = (r_g * p.mass_dry_kg + r_b * p.water_carried_kg) / m_rb;
        let s = skew(&r_m) * m_rb;
        let i_o = Matrix3::from_diagonal(&Vector3::new(
            p.inertia_xx + p.water_inertia + p.added_inertia_x,
            p.inertia_yy + p.water_inertia + p.added_inertia_y,
            p.inertia_zz + p.water_inertia + p.added_inertia_z,
        ));
        let mt = Matrix3::from_diagonal(&Vector3::new(
            m_rb + p.added_mass_x,
            m_rb + p.added_mass_y,
            m_rb + p.added_mass_z,
        ));
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&mt);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_o);
        // Params::check keeps M positive definite (Plant::try_new); a set it refuses, passed
        // unchecked, must not panic here: a singular M gives NaN rates, and the first flight
        // reports a divergence.
        let minv = m.try_inverse().unwrap_or_else(|| Matrix6::from_element(f64::NAN));
        let weight = p.mass_dry_kg * G;
        let rho_g = p.water_density * G;
        let d_trim = p.trim_depth_ft * FT;
        let p_trim = P_ATM + rho_g * d_trim;
        let len = (p.shell_length_in + p.battery_box_depth_in + p.front_lid_depth_in) * INCH;
        let circ = p.shell_across_in * INCH / (2.0 * (std::f64::consts::PI / 8.0).cos());
        BodyModel {
            m_t: mt.diagonal(),
            m_r: i_o.diagonal(),
            m_rm: r_m * m_rb,
            m,
            minv,
            weight,
            r_g,
            r_b,
            b_trim: weight + p.net_buoyancy_n,
            gas_b_trim: rho_g * p.gas_volume_l * 1e-3,
            p_trim,
            rho_g,
            half_height: p.hull_half_height_m,
            height: 2.0 * p.hull_half_height_m,
            d_lin: Vector6::new(
                p.damp_lin_x, p.damp_lin_y, p.damp_lin_z,
                p.damp_lin_roll, p.damp_lin_pitch, p.damp_lin_yaw,
            ),
            d_quad: Vector6::new(
                p.damp_quad_x, p.damp_quad_y, p.damp_quad_z,
                p.damp_quad_roll, p.damp_quad_pitch, p.damp_quad_yaw,
            ),
            slosh_k: if p.slosh_inertia > 0.0 { p.slosh_inertia / p.slosh_time_s } else { 0.0 },
            slosh_rate: 1.0 / p.slosh_time_s,
            radius: ((len * 0.5).powi(2) + circ * circ).sqrt(),
        }
    }

    /// Buoyancy, N, with the CB at `depth_m` (positive down): Boyle's law on the gas plus
    /// the fraction of the hull under water.
    #[inline(always)]
    pub fn buoyancy(&self, depth_m: f64) -> f64 {
        // b_trim + gas_b_trim·(p_trim/P − 1) as (b_trim − gas_b_trim) + gas_b_trim·p_trim/P:
        // one division after the depth, nothing after it but an add (the physics step waits
        // for this value).
        let d = depth_m.max(0.0);
        let b = (self.b_trim - self.gas_b_trim) + (self.gas_b_trim * self.p_trim) / self.rho_g.mul_add(d, P_ATM);
        let x = depth_m + self.half_height;
        if x >= self.height {
            // Fully under water (the usual case): x / height ≥ 1 clamps to 1, and b · 1 = b.
            return b;
        }
        b * (x / self.height).clamp(0.0, 1.0)
    }

    /// [`BodyModel::buoyancy`] as first written (the reference for its rearrangement).
    #[cfg(test)]
    fn buoyancy_reference(&self, depth_m: f64) -> f64 {
        let d = depth_m.max(0.0);
        let gas = self.gas_b_trim * (self.p_trim / (P_ATM + self.rho_g * d) - 1.0);
        let wet = ((depth_m + self.half_height) / (2.0 * self.half_height)).clamp(0.0, 1.0);
        (self.b_trim + gas) * wet
    }

    /// Kinetic energy of the body and its sloshing water, J (M includes added mass).
    pub fn kinetic_energy(&self, s: &BodyState, slosh_inertia: f64) -> f64 {
        0.5 * s.nu.dot(&(self.m * s.nu)) + 0.5 * slosh_inertia * s.slosh.norm_squared()
    }

    /// Diagonals and coupling of M, damping and slosh constants (for the flat fast path).
    #[allow(clippy::type_complexity)]
    pub fn parts(&self) -> ([f64; 3], [f64; 3], [f64; 3], [f64; 6], [f64; 6], f64, f64) {
        (
            self.m_t.into(),
            self.m_r.into(),
            self.m_rm.into(),
            self.d_lin.into(),
            self.d_quad.into(),
            self.slosh_k,
            self.slosh_rate,
        )
    }

    /// Depth of the CB, m, for a body at pool height `z` with attitude `r`.
    #[inline(always)]
    pub fn cb_depth(&self, z: f64, r: &Matrix3<f64>) -> f64 {
        -(z + r[(2, 0)] * self.r_b.x + r[(2, 1)] * self.r_b.y + r[(2, 2)] * self.r_b.z)
    }

    /// State derivative under an external wrench `tau` (body frame, about the origin) with
    /// buoyancy `buoyancy_n` N. The caller evaluates [`BodyModel::buoyancy`] once per
    /// physics step: within 1 ms the CB moves well under a millimetre (≪ 0.01 N change).
    #[inline]
    pub fn deriv(&self, s: &BodyState, r: &Matrix3<f64>, tau: &Vector6<f64>, buoyancy_n: f64) -> BodyDot {
        let v = s.v();
        let w = s.w();
        // Restoring forces: pool vertical expressed in body axes is the third row of R.
        let up = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
        let f_b = up * buoyancy_n;
        let f_w = up * (-self.weight);
        let f_rest = f_b + f_w;
        let m_rest = self.r_b.cross(&f_b) + self.r_g.cross(&f_w);
        // Kirchhoff Coriolis / centripetal terms, h = M·ν from M's block structure.
        let h1 = self.m_t.component_mul(&v) - self.m_rm.cross(&w);
        let h2 = self.m_r.component_mul(&w) + self.m_rm.cross(&v);
        let c1 = w.cross(&h1);
        let c2 = w.cross(&h2) + v.cross(&h1);
        // Sloshing water drags on the frame through a viscous coupling.
        let slosh_tau = (s.slosh - w) * self.slosh_k;
        let mut f = Vector6::zeros();
        for i in 0..6 {
            let x = s.nu[i];
            let damp = (self.d_lin[i] + self.d_quad[i] * x.abs()) * x;
            let (rest, cor) =
                if i < 3 { (f_rest[i], c1[i]) } else { (m_rest[i - 3] + slosh_tau[i - 3], c2[i - 3]) };
            f[i] = tau[i] + rest - cor - damp;
        }
        let nu_dot = self.minv * f;
        let pos_dot = r * v;
        let qw = Quaternion::new(0.0, w.x, w.y, w.z);
        let quat_dot = s.quat * qw * 0.5;
        BodyDot { pos: pos_dot, quat: quat_dot, nu: nu_dot, slosh: (w - s.slosh) * self.slosh_rate }
    }
}

/// Cross-product matrix: skew(a)·b = a × b.
/// Add a force `f` (N) and a moment `m` (N m) into a body wrench [F; M].
///
/// ```
/// use astro_core::plant::rigid_body::add_wrench;
/// use nalgebra::{Vector3, Vector6};
/// let mut w = Vector6::zeros();
/// add_wrench(&mut w, &Vector3::new(1.0, 0.0, 0.0), &Vector3::new(0.0, 0.0, 2.0));
/// assert_eq!(w, Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 2.0));
/// ```
#[inline(always)]
pub fn add_wrench(out: &mut Vector6<f64>, f: &Vector3<f64>, m: &Vector3<f64>) {
    for k in 0..3 {
        out[k] += f[k];
        out[k + 3] += m[k];
    }
}

pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> BodyModel {
        BodyModel::new(&Params::default())
    }

    #[test]
    fn given_euler_angles_when_round_tripped_then_same() {
        for &(r, p, y) in &[(0.3, -0.4, 1.2), (-2.5, 1.2, -0.3), (0.0, 0.0, 0.0)] {
            let (r2, p2, y2) = euler_zyx(&rot_of(&quat_zyx(r, p, y)));
            assert!((r - r2).abs() < 1e-12 && (p - p2).abs() < 1e-12 && (y - y2).abs() < 1e-12);
        }
    }

    #[test]
    fn given_positive_roll_then_starboard_side_goes_down() {
        // SPEC §2: positive roll lowers the starboard side (−y), positive pitch the nose.
        let r = rot_of(&quat_zyx(0.2, 0.0, 0.0));
        assert!((r * Vector3::new(0.0, -1.0, 0.0)).z < 0.0);
        let r = rot_of(&quat_zyx(0.0, 0.2, 0.0));
        assert!((r * Vector3::new(1.0, 0.0, 0.0)).z < 0.0);
    }

    #[test]
    fn given_any_motion_then_coriolis_does_no_work() {
        let m = model();
        let mut s = BodyState::at_rest(Vector3::new(0.0, 0.0, -2.0), quat_zyx(0.1, 0.2, 0.3));
        s.nu = Vector6::new(0.3, -0.2, 0.1, 0.4, -0.5, 0.2);
        let h = m.m * s.nu;
        let (v, w) = (s.v(), s.w());
        let c1 = w.cross(&Vector3::new(h[0], h[1], h[2]));
        let c2 = w.cross(&Vector3::new(h[3], h[4], h[5])) + v.cross(&Vector3::new(h[0], h[1], h[2]));
        assert!((v.dot(&c1) + w.dot(&c2)).abs() < 1e-9);
    }

    #[test]
    fn given_deeper_then_less_buoyant_and_breaching_then_less() {
        let m = model();
        assert!(m.buoyancy(3.0) < m.buoyancy(1.0));
        assert!(m.buoyancy(-0.2) < m.buoyancy(1.0));
        assert_eq!(m.buoyancy(-1.0), 0.0);
    }

    #[test]
    fn given_any_depth_then_buoyancy_is_the_reference_to_rounding() {
        let m = model();
        let hh = m.half_height;
        let mut depths = vec![-1.0, -hh, -hh * 0.5, 0.0, hh * 0.999_999, hh, hh * 1.000_001, 3.0, 12.0];
        // Around the band edge, where x / height rounds to 1 from below.
        let mut d = hh;
        for _ in 0..200 {
            depths.push(d);
            d = f64::from_bits(d.to_bits() - 1);
        }
        for k in 0..2000 {
            depths.push(-1.0 + k as f64 * 0.001_37);
        }
        for d in depths {
            let (a, r) = (m.buoyancy(d), m.buoyancy_reference(d));
            assert!((a - r).abs() <= 1e-14 * r.abs(), "depth {d}: {a} vs {r}");
        }
    }

    #[test]
    fn given_cg_below_cb_when_rolled_then_moment_rights_it() {
        let m = model();
        let q = quat_zyx(0.5, 0.0, 0.0);
        let s = BodyState::at_rest(Vector3::new(0.0, 0.0, -6.0 * FT), q);
        let b = m.buoyancy(m.cb_depth(s.pos.z, &s.rot()));
        let d = m.deriv(&s, &s.rot(), &Vector6::zeros(), b);
        assert!(d.nu[3] < 0.0, "roll acceleration {}", d.nu[3]);
    }
}

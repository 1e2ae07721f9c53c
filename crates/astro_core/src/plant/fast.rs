//! The free-flight RK4 step on a flat state, for speed (issue 4: ≥ 10 000× real time).
//!
//! Same equations as [`BodyModel::deriv`] (which stays the readable reference; a test holds
//! the two to 1e-12), written on `[f64; 16]` = [pos 3 | quat w x y z | ν 6 | slosh 3] with the
//! constant external wrench of the step, so that the four stages are straight-line scalar
//! code. Used when no contact and no hold is active; otherwise the general path runs.

use super::rigid_body::{BodyModel, BodyState};
use nalgebra::{Quaternion, Vector3, Vector6};

pub type Flat = [f64; 16];

/// Constants of [`BodyModel`] laid out for the flat right-hand side.
#[derive(Debug, Clone)]
pub struct FastBody {
    /// Columns of M⁻¹: `minv_col[j][i]` = M⁻¹(i, j).
    minv_col: [[f64; 6]; 6],
    mt: [f64; 3],
    mr: [f64; 3],
    mrm: [f64; 3],
    r_b: [f64; 3],
    /// W·r_g, N m.
    w_rg: [f64; 3],
    weight: f64,
    dl: [f64; 6],
    dq: [f64; 6],
    slosh_k: f64,
    slosh_rate: f64,
}

/// a·b + c with one rounding (IEEE fusedMultiplyAdd): the same f64 on every machine, from
/// the FMA instruction where the caller is compiled with it, else from the C library's
/// correctly rounded software `fma`.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// 2/|q|² by one Newton step about |q|² = 1 (see rigid_body::rot_of).
#[inline(always)]
fn two_over_n2(qw: f64, qx: f64, qy: f64, qz: f64) -> f64 {
    let n2 = fma(qw, qw, qx * qx) + fma(qy, qy, qz * qz);
    fma(-2.0, n2, 4.0)
}

/// p with s·p + e_z = the pool vertical in body axes (third row of R), s = [`two_over_n2`].
#[inline(always)]
fn up_unscaled(qw: f64, qx: f64, qy: f64, qz: f64) -> [f64; 3] {
    [fma(qx, qz, -(qw * qy)), fma(qy, qz, qw * qx), -fma(qx, qx, qy * qy)]
}

/// Pool vertical in body axes (third row of R).
#[inline(always)]
fn up_of(qw: f64, qx: f64, qy: f64, qz: f64, s: f64) -> [f64; 3] {
    let p = up_unscaled(qw, qx, qy, qz);
    [s * p[0], s * p[1], fma(s, p[2], 1.0)]
}

impl FastBody {
    /// Pool vertical in body axes of the flat state `x` (what its first RK4 stage uses).
    #[inline(always)]
    pub fn up(&self, x: &Flat) -> [f64; 3] {
        up_of(x[3], x[4], x[5], x[6], two_over_n2(x[3], x[4], x[5], x[6]))
    }

    /// Depth of the CB, m, of the flat state `x` with pool vertical `up` (body axes).
    #[inline(always)]
    pub fn cb_depth(&self, x: &Flat, up: &[f64; 3]) -> f64 {
        -(x[2] + fma(up[0], self.r_b[0], fma(up[1], self.r_b[1], up[2] * self.r_b[2])))
    }

    pub fn new(b: &BodyModel) -> Self {
        let (mt, mr, mrm, dl, dq, sk, sr) = b.parts();
        let mut minv_col = [[0.0; 6]; 6];
        for (j, col) in minv_col.iter_mut().enumerate() {
            for (i, v) in col.iter_mut().enumerate() {
                *v = b.minv[(i, j)];
            }
        }
        FastBody {
            minv_col,
            mt,
            mr,
            mrm,
            r_b: b.r_b.into(),
            w_rg: (b.r_g * b.weight).into(),
            weight: b.weight,
            dl,
            dq,
            slosh_k: sk,
            slosh_rate: sr,
        }
    }

    /// d/dt of the flat state under body wrench `c` with buoyancy `b` N.
    ///
    /// The equations of [`BodyModel::deriv`], evaluated with fused multiply-adds and in an
    /// order chosen for short dependency chains (terms that are ready late enter each sum
    /// last): rounding-level differences only.
    #[inline(always)]
    pub fn deriv(&self, x: &Flat, c: &[f64; 6], b: f64) -> Flat {
        let (qw, qx, qy, qz) = (x[3], x[4], x[5], x[6]);
        let v = [x[7], x[8], x[9]];
        let w = [x[10], x[11], x[12]];
        let s = two_over_n2(qw, qx, qy, qz);
        // Pool vertical in body axes: up = s·p + e_z.
        let p = up_unscaled(qw, qx, qy, qz);
        // Pool-frame velocity R·v = v + s·(q_w·(u × v) + u × (u × v)), u = vector part of q.
        let t = [fma(qy, v[2], -(qz * v[1])), fma(qz, v[0], -(qx * v[2])), fma(qx, v[1], -(qy * v[0]))];
        let t2 = [
            fma(qw, t[0], fma(qy, t[2], -(qz * t[1]))),
            fma(qw, t[1], fma(qz, t[0], -(qx * t[2]))),
            fma(qw, t[2], fma(qx, t[1], -(qy * t[0]))),
        ];
        // Restoring: force up·(B − W); moment k × up = s·(k × p) + k × e_z, k = B·r_b − W·r_g.
        let k = [fma(b, self.r_b[0], -self.w_rg[0]), fma(b, self.r_b[1], -self.w_rg[1]), fma(b, self.r_b[2], -self.w_rg[2])];
        let bw = b - self.weight;
        let bws = bw * s;
        let kp = [fma(k[1], p[2], -(k[2] * p[1])), fma(k[2], p[0], -(k[0] * p[2])), fma(k[0], p[1], -(k[1] * p[0]))];
        let kez = [k[1], -k[0], 0.0];
        // Kirchhoff terms with h = M·ν: h₁ = m_t∘v − m r_m × ω, h₂ = m_r∘ω + m r_m × v;
        // the forces take −ω × h₁, the moments −(ω × h₂ + v × h₁).
        let m = &self.mrm;
        let h1 = [
            fma(self.mt[0], v[0], fma(w[1], m[2], -(w[2] * m[1]))),
            fma(self.mt[1], v[1], fma(w[2], m[0], -(w[0] * m[2]))),
            fma(self.mt[2], v[2], fma(w[0], m[1], -(w[1] * m[0]))),
        ];
        let h2 = [
            fma(self.mr[0], w[0], fma(m[1], v[2], -(m[2] * v[1]))),
            fma(self.mr[1], w[1], fma(m[2], v[0], -(m[0] * v[2]))),
            fma(self.mr[2], w[2], fma(m[0], v[1], -(m[1] * v[0]))),
        ];
        let mut f = [0.0; 6];
        for i in 0..3 {
            let (j, l) = ((i + 1) % 3, (i + 2) % 3);
            let xv = v[i];
            let dv = fma(self.dq[i], xv.abs(), self.dl[i]);
            let et = fma(-dv, xv, if i == 2 { c[i] + bw } else { c[i] });
            f[i] = fma(bws, p[i], fma(w[l], h1[j], fma(-w[j], h1[l], et)));
            let xw = w[i];
            let dw = fma(self.dq[3 + i], xw.abs(), self.dl[3 + i]);
            let er = fma(-dw, xw, fma(self.slosh_k, x[13 + i] - xw, c[3 + i] + kez[i]));
            let a = fma(v[l], h1[j], fma(-v[j], h1[l], er));
            let bb = fma(w[l], h2[j], -(w[j] * h2[l]));
            f[3 + i] = fma(s, kp[i], a + bb);
        }
        let mut d = [0.0; 16];
        // ν̇ = M⁻¹·f by columns, as two partial sums (forces, moments).
        let col = &self.minv_col;
        let mut a = [0.0; 6];
        let mut e = [0.0; 6];
        for i in 0..6 {
            a[i] = fma(col[2][i], f[2], fma(col[1][i], f[1], col[0][i] * f[0]));
            e[i] = fma(col[5][i], f[5], fma(col[4][i], f[4], col[3][i] * f[3]));
        }
        for i in 0..6 {
            d[7 + i] = a[i] + e[i];
        }
        for i in 0..3 {
            d[i] = fma(s, t2[i], v[i]);
        }
        let hw = [0.5 * w[0], 0.5 * w[1], 0.5 * w[2]];
        d[3] = -fma(qx, hw[0], fma(qy, hw[1], qz * hw[2]));
        d[4] = fma(qw, hw[0], fma(qy, hw[2], -(qz * hw[1])));
        d[5] = fma(qw, hw[1], fma(qz, hw[0], -(qx * hw[2])));
        d[6] = fma(qw, hw[2], fma(qx, hw[1], -(qy * hw[0])));
        for i in 0..3 {
            d[13 + i] = (w[i] - x[13 + i]) * self.slosh_rate;
        }
        d
    }

    /// One classical RK4 step of length h.
    #[inline(always)]
    pub fn rk4(&self, x: &Flat, c: &[f64; 6], b: f64, h: f64) -> Flat {
        let stage = |k: &Flat, a: f64| -> Flat {
            let mut y = [0.0; 16];
            for i in 0..16 {
                y[i] = fma(a, k[i], x[i]);
            }
            y
        };
        let hh = 0.5 * h;
        let k1 = self.deriv(x, c, b);
        let k2 = self.deriv(&stage(&k1, hh), c, b);
        let k3 = self.deriv(&stage(&k2, hh), c, b);
        let k4 = self.deriv(&stage(&k3, h), c, b);
        let h6 = h / 6.0;
        let mut y = [0.0; 16];
        for i in 0..16 {
            y[i] = fma(h6, fma(2.0, k2[i] + k3[i], k1[i]) + k4[i], x[i]);
        }
        y
    }

    /// [`FastBody::rk4`], then the quaternion renormalised by one Newton step for
    /// 1/√|q|² (|q|² is within ~1e-7 of 1 after a step).
    #[inline(always)]
    pub fn step(&self, x: &Flat, c: &[f64; 6], b: f64, h: f64) -> Flat {
        let mut y = self.rk4(x, c, b, h);
        let n2 = fma(y[3], y[3], y[4] * y[4]) + fma(y[5], y[5], y[6] * y[6]);
        let k = fma(-0.5, n2, 1.5);
        for q in &mut y[3..7] {
            *q *= k;
        }
        y
    }
}

pub fn to_flat(s: &BodyState) -> Flat {
    let mut x = [0.0; 16];
    x[0..3].copy_from_slice(s.pos.as_slice());
    x[3] = s.quat.w;
    x[4] = s.quat.i;
    x[5] = s.quat.j;
    x[6] = s.quat.k;
    x[7..13].copy_from_slice(s.nu.as_slice());
    x[13..16].copy_from_slice(s.slosh.as_slice());
    x
}

pub fn from_flat(x: &Flat) -> BodyState {
    BodyState {
        pos: Vector3::new(x[0], x[1], x[2]),
        quat: Quaternion::new(x[3], x[4], x[5], x[6]),
        nu: Vector6::from_column_slice(&x[7..13]),
        slosh: Vector3::new(x[13], x[14], x[15]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::params::Params;
    use crate::plant::rigid_body::quat_zyx;

    #[test]
    fn given_any_state_then_flat_derivative_matches_the_reference() {
        let m = BodyModel::new(&Params::default());
        let fb = FastBody::new(&m);
        let mut s = BodyState::at_rest(Vector3::new(0.3, -0.2, -2.0), quat_zyx(0.4, -0.7, 1.1));
        s.nu = Vector6::new(0.3, -0.2, 0.1, 0.4, -0.5, 0.2);
        s.slosh = Vector3::new(0.1, 0.2, -0.3);
        let tau = Vector6::new(3.0, -2.0, 5.0, 1.0, -4.0, 2.5);
        let b = 1770.0;
        let d_ref = m.deriv(&s, &s.rot(), &tau, b);
        let d = fb.deriv(&to_flat(&s), &tau.into(), b);
        let r = to_flat(&s.add(&d_ref, 1.0));
        let x0 = to_flat(&s);
        for i in 0..16 {
            assert!((d[i] - (r[i] - x0[i])).abs() < 1e-12, "component {i}: {} vs {}", d[i], r[i] - x0[i]);
        }
    }
}

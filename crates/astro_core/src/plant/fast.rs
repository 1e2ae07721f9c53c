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
    minv: [[f64; 6]; 6],
    mt: [f64; 3],
    mr: [f64; 3],
    mrm: [f64; 3],
    r_b: [f64; 3],
    r_g: [f64; 3],
    weight: f64,
    dl: [f64; 6],
    dq: [f64; 6],
    slosh_k: f64,
    slosh_rate: f64,
}

#[inline(always)]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl FastBody {
    pub fn new(b: &BodyModel) -> Self {
        let (mt, mr, mrm, dl, dq, sk, sr) = b.parts();
        let mut minv = [[0.0; 6]; 6];
        for (i, row) in minv.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = b.minv[(i, j)];
            }
        }
        FastBody {
            minv,
            mt,
            mr,
            mrm,
            r_b: b.r_b.into(),
            r_g: b.r_g.into(),
            weight: b.weight,
            dl,
            dq,
            slosh_k: sk,
            slosh_rate: sr,
        }
    }

    /// d/dt of the flat state under body wrench `c` with buoyancy `b` N.
    #[inline(always)]
    pub fn deriv(&self, x: &Flat, c: &[f64; 6], b: f64) -> Flat {
        let (qw, qx, qy, qz) = (x[3], x[4], x[5], x[6]);
        let n2 = qw * qw + qx * qx + qy * qy + qz * qz;
        let s = 2.0 * (2.0 - n2);
        let r00 = 1.0 - s * (qy * qy + qz * qz);
        let r01 = s * (qx * qy - qw * qz);
        let r02 = s * (qx * qz + qw * qy);
        let r10 = s * (qx * qy + qw * qz);
        let r11 = 1.0 - s * (qx * qx + qz * qz);
        let r12 = s * (qy * qz - qw * qx);
        let up = [s * (qx * qz - qw * qy), s * (qy * qz + qw * qx), 1.0 - s * (qx * qx + qy * qy)];
        let v = [x[7], x[8], x[9]];
        let w = [x[10], x[11], x[12]];
        // Restoring: force up·(B − W); moment (B·r_b − W·r_g) × up.
        let k = [
            b * self.r_b[0] - self.weight * self.r_g[0],
            b * self.r_b[1] - self.weight * self.r_g[1],
            b * self.r_b[2] - self.weight * self.r_g[2],
        ];
        let m_rest = cross(k, up);
        let bw = b - self.weight;
        // Kirchhoff terms with h = M·ν.
        let a = cross(self.mrm, w);
        let bb = cross(self.mrm, v);
        let h1 = [self.mt[0] * v[0] - a[0], self.mt[1] * v[1] - a[1], self.mt[2] * v[2] - a[2]];
        let h2 = [self.mr[0] * w[0] + bb[0], self.mr[1] * w[1] + bb[1], self.mr[2] * w[2] + bb[2]];
        let c1 = cross(w, h1);
        let wh2 = cross(w, h2);
        let vh1 = cross(v, h1);
        let mut f = [0.0; 6];
        for i in 0..3 {
            let xv = x[7 + i];
            f[i] = c[i] + up[i] * bw - c1[i] - (self.dl[i] + self.dq[i] * xv.abs()) * xv;
            let xw = x[10 + i];
            let sl = (x[13 + i] - xw) * self.slosh_k;
            f[3 + i] = c[3 + i] + m_rest[i] + sl - (wh2[i] + vh1[i]) - (self.dl[3 + i] + self.dq[3 + i] * xw.abs()) * xw;
        }
        let mut d = [0.0; 16];
        for i in 0..6 {
            let row = &self.minv[i];
            d[7 + i] = row[0] * f[0] + row[1] * f[1] + row[2] * f[2] + row[3] * f[3] + row[4] * f[4] + row[5] * f[5];
        }
        d[0] = r00 * v[0] + r01 * v[1] + r02 * v[2];
        d[1] = r10 * v[0] + r11 * v[1] + r12 * v[2];
        d[2] = up[0] * v[0] + up[1] * v[1] + up[2] * v[2];
        d[3] = -0.5 * (qx * w[0] + qy * w[1] + qz * w[2]);
        d[4] = 0.5 * (qw * w[0] + qy * w[2] - qz * w[1]);
        d[5] = 0.5 * (qw * w[1] + qz * w[0] - qx * w[2]);
        d[6] = 0.5 * (qw * w[2] + qx * w[1] - qy * w[0]);
        for i in 0..3 {
            d[13 + i] = (w[i] - x[13 + i]) * self.slosh_rate;
        }
        d
    }

    /// One classical RK4 step of length h.
    #[inline]
    pub fn rk4(&self, x: &Flat, c: &[f64; 6], b: f64, h: f64) -> Flat {
        let stage = |k: &Flat, a: f64| -> Flat {
            let mut y = *x;
            for i in 0..16 {
                y[i] += a * k[i];
            }
            y
        };
        let k1 = self.deriv(x, c, b);
        let k2 = self.deriv(&stage(&k1, 0.5 * h), c, b);
        let k3 = self.deriv(&stage(&k2, 0.5 * h), c, b);
        let k4 = self.deriv(&stage(&k3, h), c, b);
        let mut y = *x;
        let h6 = h / 6.0;
        for i in 0..16 {
            y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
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

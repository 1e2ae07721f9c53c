//! The pool: surface at z = 0, a flat bottom (12 ft by default, 40 ft for the tank option),
//! four walls, and water jets at the sides (thesis §5.1).
//!
//! The surface needs no contact: buoyancy fades as the hull breaches (rigid_body.rs) and
//! units above it stop pushing (thrusters.rs), so a light vehicle floats there. Bottom and
//! walls push back on the sixteen corners of the octagonal hull through a stiff,
//! well-damped penalty spring with regularised friction: smooth forces, so the fixed-step
//! RK4 is never reset or upset.

use super::params::{Params, FT, INCH};
use super::reached;
use super::rigid_body::add_wrench;
use nalgebra::{Matrix3, Vector3, Vector6};

/// Behind a jet's nozzle its force fades to zero over this fraction of its `radius_m`
/// ([`Pool::jet_wrench`]): a short fade, as the water behind a nozzle is not blown at all,
/// but not a step.
pub const JET_BACK_FADE: f64 = 0.25;

/// A water jet at the pool side: pushes the vehicle along `dir` when it is near `pos` and
/// downstream of it (behind the nozzle the force fades to zero, see [`Pool::jet_wrench`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jet {
    /// Nozzle position, pool frame, m.
    pub pos: Vector3<f64>,
    /// Unit direction of the flow, pool frame.
    pub dir: Vector3<f64>,
    /// Force on the vehicle at the nozzle, N.
    pub strength_n: f64,
    /// e-folding distance of the force, m.
    pub radius_m: f64,
    /// Relative unsteadiness (std of the gusting factor, 0 = steady).
    pub gust: f64,
    pub t_start: f64,
    pub t_end: f64,
}

#[derive(Debug, Clone)]
pub struct Pool {
    /// Bottom at z = −depth, m.
    pub depth_m: f64,
    pub half_len: f64,
    pub half_wid: f64,
    hull: [Vector3<f64>; 16],
    radius: f64,
    k: f64,
    c: f64,
    mu: f64,
    pub jets: Vec<Jet>,
}

/// The unit vector along `d`, or `None` for a zero or non-finite `d` (a jet's direction).
/// Scaled by its largest component first, so no square overflows or underflows: (1e200, 0, 0)
/// and (1e-200, 0, 0) are both +x (through the squared norm the first was ∞ and normalised to
/// 0 — a silent no-jet — and the second 0, "zero").
///
/// ```
/// use astro_core::plant::pool::unit_direction;
/// use nalgebra::Vector3;
/// assert_eq!(unit_direction(&Vector3::new(1e200, 0.0, 0.0)), Some(Vector3::x()));
/// assert_eq!(unit_direction(&Vector3::new(0.0, -1e-200, 0.0)), Some(-Vector3::y()));
/// assert_eq!(unit_direction(&Vector3::zeros()), None);
/// assert_eq!(unit_direction(&Vector3::new(f64::INFINITY, 0.0, 0.0)), None);
/// assert_eq!(unit_direction(&Vector3::new(f64::NAN, 1.0, 0.0)), None);
/// ```
pub fn unit_direction(d: &Vector3<f64>) -> Option<Vector3<f64>> {
    let big = d.amax();
    if !(d.iter().all(|v| v.is_finite()) && big > 0.0) {
        return None;
    }
    let s = d / big;
    Some(s / s.norm())
}

/// The outward normals of the surfaces the hull can hit, and their offsets: n·x ≥ −d inside.
fn planes(p: &Pool) -> [(Vector3<f64>, f64); 5] {
    [
        (Vector3::z(), p.depth_m),
        (Vector3::x(), p.half_len),
        (-Vector3::x(), p.half_len),
        (Vector3::y(), p.half_wid),
        (-Vector3::y(), p.half_wid),
    ]
}

impl Pool {
    pub fn new(p: &Params) -> Self {
        let len = (p.shell_length_in + p.battery_box_depth_in + p.front_lid_depth_in) * INCH;
        let circ = p.shell_across_in * INCH / (2.0 * (std::f64::consts::PI / 8.0).cos());
        let mut hull = [Vector3::zeros(); 16];
        for k in 0..8 {
            let a = std::f64::consts::PI / 8.0 + k as f64 * std::f64::consts::PI / 4.0;
            let (s, c) = a.sin_cos();
            hull[k] = Vector3::new(0.5 * len, circ * c, circ * s);
            hull[k + 8] = Vector3::new(-0.5 * len, circ * c, circ * s);
        }
        Pool {
            depth_m: p.pool_depth_ft * FT,
            half_len: 0.5 * p.pool_length_m,
            half_wid: 0.5 * p.pool_width_m,
            hull,
            radius: ((0.5 * len).powi(2) + circ * circ).sqrt(),
            k: p.contact_stiffness,
            c: p.contact_damping,
            mu: p.contact_friction,
            jets: Vec::new(),
        }
    }

    /// The hull's least half-width, m: the smallest distance from the body origin to a
    /// plane that touches the hull from outside, over all attitudes — half the section
    /// across flats (the first corner's y, circ·cos(π/8)), or half the length (its x) if that
    /// were shorter. Nearer a wall than this, the hull is inside it whatever the attitude.
    /// (A method, not a field: the pool's layout is read in the hot loop and stays as it was.)
    pub fn least_half_width(&self) -> f64 {
        self.hull[0].x.min(self.hull[0].y)
    }

    /// How far the hull reaches from the body origin toward each surface at attitude `r`
    /// (body to pool), m: the largest −n·(r·corner) over the sixteen contact corners, in
    /// the order of `planes` (bottom, the walls at x = −, +half_len, y = −, +half_wid). A
    /// placed pose keeps the origin at least this far from each surface, or the contact's
    /// penalty spring starts compressed and throws the vehicle (docs/plant.md, Positions).
    /// Only for placing a pose: never called in the integration step.
    pub fn reach(&self, r: &Matrix3<f64>) -> [f64; 5] {
        planes(self).map(|(n, _)| self.hull.iter().map(|c| -n.dot(&(r * c))).fold(f64::MIN, f64::max))
    }

    /// Could the hull touch bottom or a wall within `margin` m of the body origin's motion?
    pub fn near(&self, pos: &Vector3<f64>, margin: f64) -> bool {
        planes(self).iter().any(|(n, d)| n.dot(pos) + d <= self.radius + margin)
    }

    /// [`Pool::near`] with `margin` = 0.05 + |v|·h, without its square root in the usual
    /// case. The planes' normals are ±unit axes, so n·pos + d is ±(one coordinate) + d as
    /// the same f64 (the other products are ±0). |v|₁·1.0001 + 1e-150 bounds the rounded
    /// |v| from above, and every operation in the threshold is monotone, so if no plane is
    /// within the bounded threshold none is within the exact one; otherwise the exact test
    /// decides. The result is the boolean [`Pool::near`] gives.
    #[inline(always)]
    pub fn near_moving(&self, pos: &Vector3<f64>, v: &Vector3<f64>, h: f64) -> bool {
        let within = |thr: f64| {
            (pos.z + self.depth_m <= thr)
                | (pos.x + self.half_len <= thr)
                | (self.half_len - pos.x <= thr)
                | (pos.y + self.half_wid <= thr)
                | (self.half_wid - pos.y <= thr)
        };
        let bound = (v.x.abs() + v.y.abs() + v.z.abs()) * 1.0001 + 1e-150;
        within(self.radius + (0.05 + bound * h)) && within(self.radius + (0.05 + v.norm() * h))
    }

    /// Contact wrench on the body, body frame about the origin, for pose (pos, r) and body
    /// velocities (v, w).
    pub fn contact(&self, pos: &Vector3<f64>, r: &Matrix3<f64>, v: &Vector3<f64>, w: &Vector3<f64>) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for (n, d) in planes(self) {
            // Most of the time the hull is nowhere near a surface: one dot product decides.
            if n.dot(pos) + d > self.radius {
                continue;
            }
            for rb in &self.hull {
                let x = pos + r * rb;
                let pen = -(n.dot(&x) + d);
                if pen <= 0.0 {
                    continue;
                }
                let vel = r * (v + w.cross(rb));
                let vn = n.dot(&vel);
                let fn_ = (self.k * pen - self.c * vn).max(0.0);
                let vt = vel - n * vn;
                // Coulomb friction, regularised below 1 cm/s so sticking is a stiff damper.
                let ft = -vt * (self.mu * fn_ / (vt.norm_squared() + 1e-4).sqrt());
                let f_body = r.transpose() * (n * fn_ + ft);
                let m = rb.cross(&f_body);
                add_wrench(&mut out, &f_body, &m);
            }
        }
        out
    }

    /// Jet wrench at time t, body frame about the origin; `gusts[i]` is jet i's current
    /// gust factor (1 = mean). The force is `strength_n`·exp(−d²/r²) along `dir` downstream
    /// of the nozzle; behind it, that times a smoothstep that is 1 at the nozzle's plane and
    /// 0 from `JET_BACK_FADE`·r behind it (a jet pushes what is in front of it: SPEC §5's
    /// "water jets at the pool sides" blow into the pool, they do not pull).
    pub fn jet_wrench(&self, t: f64, pos: &Vector3<f64>, r: &Matrix3<f64>, gusts: &[f64]) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for (j, g) in self.jets.iter().zip(gusts) {
            if !reached(t, j.t_start) || reached(t, j.t_end) {
                continue;
            }
            let rel = pos - j.pos;
            let mut mag = j.strength_n * (-rel.norm_squared() / (j.radius_m * j.radius_m)).exp() * g.max(0.0);
            // A jet blows downstream only: behind its nozzle (rel·dir < 0) the force fades to
            // nothing over `JET_BACK_FADE` radii, by a C² smoothstep, so the fixed-step RK4
            // meets no jump in the force or its first two derivatives. Downstream it is as it was.
            let along = rel.dot(&j.dir);
            if along < 0.0 {
                let u = (1.0 + along / (JET_BACK_FADE * j.radius_m)).max(0.0);
                mag *= u * u * u * (10.0 + u * (6.0 * u - 15.0));
            }
            if mag < 1e-9 {
                continue;
            }
            let f_body = r.transpose() * (j.dir * mag);
            // The flow hits the face turned toward the nozzle, off the centre: a torque too.
            let d = rel.norm();
            let toward = if d > 1e-9 { r.transpose() * (-rel / d) * 0.3 } else { Vector3::zeros() };
            let m = toward.cross(&f_body);
            add_wrench(&mut out, &f_body, &m);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_hull_through_bottom_then_pushed_up_and_clear_then_nothing() {
        let pool = Pool::new(&Params::default());
        let z0 = Vector3::zeros();
        let deep = Vector3::new(0.0, 0.0, -pool.depth_m + 0.40);
        let w = pool.contact(&deep, &Matrix3::identity(), &z0, &z0);
        assert!(w[2] > 100.0, "{w:?}");
        let mid = Vector3::new(0.0, 0.0, -pool.depth_m * 0.5);
        assert_eq!(pool.contact(&mid, &Matrix3::identity(), &z0, &z0), Vector6::zeros());
    }

    #[test]
    fn given_any_pose_and_speed_then_near_moving_agrees_with_near() {
        let pool = Pool::new(&Params::default());
        let mut x = 0.377_f64;
        let mut next = || {
            x = (x * 7.31 + 0.113).fract();
            x
        };
        for _ in 0..200_000 {
            let pos = Vector3::new(
                (next() - 0.5) * 2.2 * pool.half_len,
                (next() - 0.5) * 2.2 * pool.half_wid,
                -next() * 1.1 * pool.depth_m,
            );
            let s = [0.0, 1e-170, 1e-3, 0.5, 3.0][(next() * 5.0) as usize];
            let v = Vector3::new((next() - 0.5) * s, (next() - 0.5) * s, (next() - 0.5) * s);
            let h = 0.001;
            assert_eq!(pool.near_moving(&pos, &v, h), pool.near(&pos, 0.05 + v.norm() * h), "{pos:?} {v:?}");
        }
        // Right at the threshold, both sides of it.
        let v = Vector3::new(0.3, -0.2, 0.1);
        let thr: f64 = pool.radius + (0.05 + v.norm() * 0.001);
        for k in -3i64..=3 {
            let z = f64::from_bits((thr - pool.depth_m).to_bits().wrapping_add_signed(k));
            let pos = Vector3::new(0.0, 0.0, z);
            assert_eq!(pool.near_moving(&pos, &v, 0.001), pool.near(&pos, 0.05 + v.norm() * 0.001), "k {k}");
        }
    }

    #[test]
    fn given_any_attitude_then_the_hull_reaches_at_least_its_least_half_width_from_the_origin() {
        // The support of the sixteen contact corners in direction d, minimised over d, is
        // `least_half_width` (and reached across the flats): nearer a wall than that, some
        // corner is in it whatever the attitude.
        let pool = Pool::new(&Params::default());
        let support = |d: &Vector3<f64>| pool.hull.iter().map(|c| c.dot(d)).fold(f64::MIN, f64::max);
        let mut least = f64::MAX;
        for i in 0..=180 {
            for j in 0..360 {
                let (th, ph) = ((i as f64).to_radians(), (j as f64).to_radians());
                let d = Vector3::new(th.cos(), th.sin() * ph.cos(), th.sin() * ph.sin());
                least = least.min(support(&d));
            }
        }
        assert!((least - pool.least_half_width()).abs() < 1e-12, "{least} vs {}", pool.least_half_width());
        assert!((pool.least_half_width() - 16.0 * INCH).abs() < 1e-12);
    }

    #[test]
    fn given_sliding_on_bottom_then_friction_opposes() {
        let pool = Pool::new(&Params::default());
        let deep = Vector3::new(0.0, 0.0, -pool.depth_m + 0.40);
        let w = pool.contact(&deep, &Matrix3::identity(), &Vector3::new(0.2, 0.0, 0.0), &Vector3::zeros());
        assert!(w[0] < 0.0);
    }

    #[test]
    fn given_jet_then_force_along_it_and_fading_with_distance() {
        let mut pool = Pool::new(&Params::default());
        pool.jets.push(Jet {
            pos: Vector3::new(0.0, pool.half_wid, -1.0),
            dir: -Vector3::y(),
            strength_n: 20.0,
            radius_m: 2.0,
            gust: 0.0,
            t_start: 0.0,
            t_end: 10.0,
        });
        let near = pool.jet_wrench(1.0, &Vector3::new(0.0, pool.half_wid - 1.0, -1.0), &Matrix3::identity(), &[1.0]);
        let far = pool.jet_wrench(1.0, &Vector3::new(0.0, 0.0, -1.0), &Matrix3::identity(), &[1.0]);
        assert!(near[1] < -5.0 && far[1] > near[1]);
        let off = pool.jet_wrench(11.0, &Vector3::new(0.0, pool.half_wid - 1.0, -1.0), &Matrix3::identity(), &[1.0]);
        assert_eq!(off, Vector6::zeros());
    }

    #[test]
    fn given_vehicle_behind_a_jets_nozzle_then_no_force_and_a_smooth_fade_to_it() {
        // GIVEN a jet in mid-pool blowing along −x, 20 N at the nozzle, radius 2 m
        let mut pool = Pool::new(&Params::default());
        pool.jets.push(Jet {
            pos: Vector3::new(-1.0, 0.0, -1.83),
            dir: -Vector3::x(),
            strength_n: 20.0,
            radius_m: 2.0,
            gust: 0.0,
            t_start: 0.0,
            t_end: 10.0,
        });
        let fx = |x: f64| pool.jet_wrench(1.0, &Vector3::new(x, 0.0, -1.83), &Matrix3::identity(), &[1.0])[0];
        // WHEN the vehicle is 1 m upstream (behind the nozzle) THEN nothing pushes or pulls it
        assert_eq!(fx(0.0), 0.0);
        assert_eq!(fx(-1.0 + JET_BACK_FADE * 2.0 + 1e-9), 0.0);
        // WHEN it is 1 m downstream THEN the force is the unchanged exp(−d²/r²) along the jet
        assert!((fx(-2.0) + 20.0 * (-0.25f64).exp()).abs() < 1e-12, "{}", fx(-2.0));
        // AND across the fade the force is continuous and monotone, from full at the nozzle's
        // plane to zero behind it (no step for the fixed-step RK4 to meet)
        let mut last = fx(-1.0);
        assert!((last + 20.0).abs() < 1e-12);
        for k in 1..=1000 {
            let f = fx(-1.0 + k as f64 * 0.5e-3);
            assert!(f <= 0.0 && f >= last && f - last < 0.1, "step at {k}: {last} → {f}");
            last = f;
        }
        assert_eq!(last, 0.0);
    }
}

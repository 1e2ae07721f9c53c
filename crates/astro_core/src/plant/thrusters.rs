//! The eight ducted trolling-motor units (thesis §2.1, Table 2.1.1; SPEC §2 order and
//! directions): LSX USX LPX UPX push +x, LY UY push +y (port), SZ PZ push +z (up).
//!
//! A level −15…15 sets a target prop speed (level/15)^e; the prop spins up first-order;
//! thrust goes with speed², weaker in reverse. A unit whose duct is above the surface pushes
//! nothing (thesis §5.1: "at least one thruster was not thrusting against the water").
//! The X units' upper and lower heights and the Y units' x position miss the centre of mass,
//! so an x command pitches and a y command yaws (thesis §5.2).

use super::fast::{Lanes, Wrench};
use super::params::Params;
use nalgebra::{Vector3, Vector6};

/// Motor names in SPEC §2 order.
pub const NAMES: [&str; 8] = ["LSX", "USX", "LPX", "UPX", "LY", "UY", "SZ", "PZ"];

#[derive(Debug, Clone)]
pub struct Thrusters {
    /// Body positions of the units, m.
    pub pos: [Vector3<f64>; 8],
    /// Unit thrust directions for a forward command, body frame.
    pub dir: [Vector3<f64>; 8],
    /// Normalised prop speed, −1…1.
    pub speed: [f64; 8],
    /// Wrench of each unit per newton of thrust, body frame about the origin.
    unit: [Vector6<f64>; 8],
    /// Its moment part, padded to four lanes.
    arm: [[f64; 4]; 8],
    reach: f64,
    step: f64,
    alpha: f64,
    /// The previous (step, alpha): the runner alternates two sub-step lengths (actuation
    /// delay, rest of the period), so keeping both saves an exp per call.
    prev: (f64, f64),
    /// Target speed of each level −15…15 (index level + 15): the powf done once.
    level_speed: [f64; 31],
    target: [f64; 8],
    f_fwd: f64,
    f_rev: f64,
    tau: f64,
    duct_r: f64,
}

impl Thrusters {
    pub fn new(p: &Params) -> Self {
        let (xx, xy, xu, xl) = (p.x_units_x_m, p.x_units_y_m, p.x_units_upper_z_m, p.x_units_lower_z_m);
        let pos = [
            Vector3::new(xx, -xy, xl),               // LSX
            Vector3::new(xx, -xy, xu),               // USX
            Vector3::new(xx, xy, xl),                // LPX
            Vector3::new(xx, xy, xu),                // UPX
            Vector3::new(p.y_units_x_m, 0.0, -p.y_units_z_m), // LY
            Vector3::new(p.y_units_x_m, 0.0, p.y_units_z_m),  // UY
            Vector3::new(p.z_units_x_m, -p.z_units_y_m, 0.0), // SZ
            Vector3::new(p.z_units_x_m, p.z_units_y_m, 0.0),  // PZ
        ];
        let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
        let dir = [ex, ex, ex, ex, ey, ey, ez, ez];
        // Units 0–3 push along x, 4–5 along y, 6–7 along z: `wrench` relies on it.
        let unit = std::array::from_fn(|i| {
            let m = pos[i].cross(&dir[i]);
            Vector6::new(dir[i].x, dir[i].y, dir[i].z, m.x, m.y, m.z)
        });
        let level_speed = std::array::from_fn(|k| {
            let l = k as f64 - 15.0;
            (l.abs() / 15.0).powf(p.speed_exponent).copysign(l)
        });
        Thrusters {
            step: 0.0,
            alpha: 0.0,
            prev: (f64::NAN, 0.0),
            level_speed,

            reach: pos.iter().map(|p| p.norm()).fold(0.0, f64::max) + p.duct_radius_m,
            arm: unit.map(|u| [u[3], u[4], u[5], 0.0]),
            unit,
            pos,
            dir,
            speed: [0.0; 8],
            target: [0.0; 8],
            f_fwd: p.thrust_fwd_n,
            f_rev: p.thrust_fwd_n * p.reverse_ratio,
            tau: p.spinup_time_s,
            duct_r: p.duct_radius_m,
        }
    }

    /// Props stopped and commanded to 0 (a vehicle placed at rest).
    pub fn stop(&mut self) {
        self.speed = [0.0; 8];
        self.target = [0.0; 8];
    }

    /// Set the commanded levels (already checked to lie in −15…15).
    pub fn command(&mut self, levels: &[i8; 8]) {
        for (t, &l) in self.target.iter_mut().zip(levels) {
            *t = self.level_speed[(i32::from(l) + 15) as usize];
        }
    }

    /// Fix the step length for [`Thrusters::advance`] (one exp per call, not per step).
    pub fn set_step(&mut self, dt: f64) {
        if dt != self.step {
            let (s, a) = self.prev;
            self.prev = (self.step, self.alpha);
            if dt == s {
                (self.step, self.alpha) = (s, a);
            } else {
                self.step = dt;
                self.alpha = 1.0 - (-dt / self.tau).exp();
            }
        }
    }

    /// Advance the spin-up by one step (exact first-order step).
    #[inline(always)]
    pub fn advance(&mut self) {
        for (n, t) in self.speed.iter_mut().zip(&self.target) {
            *n += (t - *n) * self.alpha;
        }
    }

    /// Thrust of one unit, N, at normalised speed `n` (negative = reverse).
    #[inline(always)]
    pub fn thrust(&self, n: f64) -> f64 {
        if n >= 0.0 { self.f_fwd * n * n } else { -self.f_rev * n * n }
    }

    /// Total wrench about the body origin, body frame, with the body at `pos_z` (pool z, m)
    /// and pool vertical `up` in body axes (the third row of R); units out of the water
    /// lose their thrust over one duct radius.
    #[inline(always)]
    pub fn wrench(&self, pos_z: f64, up: &[f64; 3]) -> Vector6<f64> {
        if self.deep(pos_z) {
            self.wrench_deep()
        } else {
            self.wrench_shallow(pos_z, up)
        }
    }

    /// Is every unit well under water with the body origin at pool height `pos_z`?
    #[inline(always)]
    pub fn deep(&self, pos_z: f64) -> bool {
        pos_z + self.reach < 0.0
    }

    /// [`Thrusters::wrench_deep`] as lane groups (force, moment) for the free-flight step:
    /// the same thrusts, the force by pairs, the moment as Σ arm_i·f_i in unit order
    /// (rounding-level differences from the scalar sum).
    #[inline(always)]
    pub fn wrench_deep_lanes<S: Lanes>(&self) -> Wrench<S> {
        let (fwd, rev) = (S::splat(self.f_fwd), S::splat(-self.f_rev));
        let th = |n: S| n.select_ge0(fwd, rev).mul(n).mul(n);
        let lo = th(S::load(self.speed[0..4].try_into().unwrap()));
        let hi = th(S::load(self.speed[4..8].try_into().unwrap()));
        // (f0 + f1) + (f2 + f3), f4 + f5, f6 + f7.
        let t = lo.add(lo.perm::<0b10_11_00_01>());
        let sum_lo = t.add(t.perm::<0b01_00_11_10>());
        let pairs = hi.add(hi.perm::<0b10_11_00_01>());
        let force = pairs.blend::<0b0001>(sum_lo).blend::<0b1000>(S::splat(0.0));
        let a = |i: usize| S::load(&self.arm[i]);
        let mut m = a(0).mul(lo.perm::<0b00_00_00_00>());
        m = a(1).fma(lo.perm::<0b01_01_01_01>(), m);
        m = a(2).fma(lo.perm::<0b10_10_10_10>(), m);
        m = a(3).fma(lo.perm::<0b11_11_11_11>(), m);
        m = a(4).fma(hi.perm::<0b00_00_00_00>(), m);
        m = a(5).fma(hi.perm::<0b01_01_01_01>(), m);
        m = a(6).fma(hi.perm::<0b10_10_10_10>(), m);
        m = a(7).fma(hi.perm::<0b11_11_11_11>(), m);
        Wrench(force, m)
    }

    /// [`Thrusters::wrench`] when [`Thrusters::deep`] (the usual case): no per-unit check.
    #[inline(always)]
    pub fn wrench_deep(&self) -> Vector6<f64> {
        self.sum(&std::array::from_fn(|i| self.thrust(self.speed[i])))
    }

    #[inline(never)]
    fn wrench_shallow(&self, pos_z: f64, up: &[f64; 3]) -> Vector6<f64> {
        let up = Vector3::from(*up);
        self.sum(&std::array::from_fn(|i| {
            let z = pos_z + up.dot(&self.pos[i]);
            self.thrust(self.speed[i]) * (0.5 - z / (2.0 * self.duct_r)).clamp(0.0, 1.0)
        }))
    }

    /// Σ unit wrench · thrust. A unit along axis a has unit wrench (e_a, pos × e_a): force 1
    /// on a, exact zeros on the other force components and on the moment about a. The dense
    /// sum adds those zeros too; each component's sum starts at +0 and adding ±0 to it
    /// changes no bit, so only the three live terms of each unit are summed (1·f = f), in
    /// unit order.
    #[inline(always)]
    fn sum(&self, f: &[f64; 8]) -> Vector6<f64> {
        let u = &self.unit;
        let mut w = [0.0; 6];
        for i in 0..4 {
            w[0] += f[i];
            w[4] += u[i][4] * f[i];
            w[5] += u[i][5] * f[i];
        }
        for i in 4..6 {
            w[1] += f[i];
            w[3] += u[i][3] * f[i];
            w[5] += u[i][5] * f[i];
        }
        for i in 6..8 {
            w[2] += f[i];
            w[3] += u[i][3] * f[i];
            w[4] += u[i][4] * f[i];
        }
        Vector6::from(w)
    }

    /// [`Thrusters::wrench`] as the plain dense sum over all six components (the reference
    /// the sparse sum must equal bit for bit).
    #[cfg(test)]
    fn wrench_dense(&self, pos_z: f64, up: &[f64; 3]) -> Vector6<f64> {
        let up = Vector3::from(*up);
        let deep = pos_z + self.reach < 0.0;
        let mut w = Vector6::zeros();
        for i in 0..8 {
            let wet = if deep {
                1.0
            } else {
                let z = pos_z + up.dot(&self.pos[i]);
                (0.5 - z / (2.0 * self.duct_r)).clamp(0.0, 1.0)
            };
            w += self.unit[i] * (self.thrust(self.speed[i]) * wet);
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pool vertical of a level vehicle, body axes.
    const LEVEL: [f64; 3] = [0.0, 0.0, 1.0];

    fn spun_up(levels: [i8; 8]) -> Thrusters {
        let mut t = Thrusters::new(&Params::default());
        t.command(&levels);
        t.set_step(0.001);
        for _ in 0..10_000 {
            t.advance();
        }
        t
    }

    /// Table 2.1.1 in the SPEC frame: forward (+15) and reverse (−15) units per row, and
    /// the wrench component that must come out positive.
    #[test]
    fn given_table_2_1_1_rows_then_each_gives_its_axis_positive() {
        let rows: [(&str, [i8; 8], usize); 6] = [
            ("+X", [15, 15, 15, 15, 0, 0, 0, 0], 0),
            ("+Y", [0, 0, 0, 0, 15, 15, 0, 0], 1),
            ("+Z", [0, 0, 0, 0, 0, 0, 15, 15], 2),
            ("+Roll", [0, 0, 0, 0, 15, -15, -15, 15], 3),
            ("+Pitch", [-15, 15, -15, 15, 0, 0, 0, 0], 4),
            ("+Yaw", [15, 15, -15, -15, 0, 0, 0, 0], 5),
        ];
        for (name, cmd, axis) in rows {
            let w = spun_up(cmd).wrench(-2.0, &LEVEL);
            assert!(w[axis] > 1.0, "{name}: {w:?}");
            let neg: [i8; 8] = cmd.map(|c| -c);
            let w = spun_up(neg).wrench(-2.0, &LEVEL);
            assert!(w[axis] < -1.0, "-{name}: {w:?}");
        }
    }

    /// Pseudo-random prop speeds in −1…1 from the running value `x`, one unit stopped every
    /// `zero_every`-th call (exact zeros take their own branches).
    fn scramble(t: &mut Thrusters, x: &mut f64, n: usize, zero_every: usize) {
        for s in &mut t.speed {
            *x = (*x * 3.7 + 0.31).fract();
            *s = 2.0 * *x - 1.0;
        }
        if n % zero_every == 0 {
            t.speed[n % 8] = 0.0;
        }
    }

    #[test]
    fn given_any_speeds_and_pose_then_sparse_wrench_is_the_dense_sum_bit_for_bit() {
        use crate::plant::rigid_body::{quat_zyx, rot_of};
        let mut t = Thrusters::new(&Params::default());
        let mut x = 0.123_f64;
        for n in 0..2000 {
            scramble(&mut t, &mut x, n, 7);
            let r = rot_of(&quat_zyx(x * 6.0, x * 2.0 - 1.0, x * 3.0));
            let up = [r[(2, 0)], r[(2, 1)], r[(2, 2)]];
            for z in [-2.0, -0.3, -0.05, 0.1] {
                let (a, b) = (t.wrench(z, &up), t.wrench_dense(z, &up));
                for k in 0..6 {
                    assert_eq!(a[k].to_bits(), b[k].to_bits(), "component {k} at z {z}: {a:?} vs {b:?}");
                }
            }
        }
    }

    #[test]
    fn given_levels_then_table_speed_is_the_powf_and_steps_cache_exactly() {
        let p = Params::default();
        let mut t = Thrusters::new(&p);
        let levels: [i8; 8] = [-15, -7, -1, 0, 1, 7, 14, 15];
        t.command(&levels);
        for (s, &l) in t.target.iter().zip(&levels) {
            let l = f64::from(l);
            assert_eq!(s.to_bits(), (l.abs() / 15.0).powf(p.speed_exponent).copysign(l).to_bits());
        }
        for dt in [0.001, 0.0007, 0.001, 0.0007, 0.0005, 0.001] {
            t.set_step(dt);
            assert_eq!(t.alpha.to_bits(), (1.0 - (-dt / p.spinup_time_s).exp()).to_bits(), "dt {dt}");
        }
    }

    #[test]
    fn given_any_speeds_then_lane_wrench_is_the_scalar_one_to_rounding() {
        use crate::plant::fast::{Soft, Wrench};
        let mut t = Thrusters::new(&Params::default());
        let mut x = 0.271_f64;
        for n in 0..2000 {
            scramble(&mut t, &mut x, n, 5);
            let a: Wrench<Soft> = t.wrench_deep_lanes();
            let (a, b) = (a.to6(), t.wrench_deep());
            for k in 0..6 {
                assert!((a[k] - b[k]).abs() <= 1e-12 * (1.0 + b[k].abs()), "component {k}: {a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn given_reverse_then_weaker_and_spin_up_is_gradual() {
        let t = spun_up([0; 8]);
        assert!(t.thrust(-1.0).abs() < t.thrust(1.0));
        let mut t = Thrusters::new(&Params::default());
        t.command(&[15; 8]);
        t.set_step(0.05);
        t.advance();
        assert!(t.speed[0] > 0.0 && t.speed[0] < 0.5);
    }

    #[test]
    fn given_unit_above_surface_then_no_thrust() {
        let t = spun_up([0, 0, 0, 0, 0, 0, 15, 15]);
        let w = t.wrench(1.0, &LEVEL);
        assert_eq!(w, Vector6::zeros());
    }

    #[test]
    fn given_x_command_then_it_pitches_and_y_command_then_it_yaws() {
        // Moments about the default CG, not the origin (thesis §5.2).
        let p = Params::default();
        let cg = Vector3::new(p.cg_x_m, p.cg_y_m, p.cg_z_m);
        let about_cg = |w: Vector6<f64>| {
            let f = Vector3::new(w[0], w[1], w[2]);
            Vector3::new(w[3], w[4], w[5]) - cg.cross(&f)
        };
        let mx = about_cg(spun_up([15, 15, 15, 15, 0, 0, 0, 0]).wrench(-2.0, &LEVEL));
        assert!(mx.y.abs() > 0.5, "{mx:?}");
        let my = about_cg(spun_up([0, 0, 0, 0, 15, 15, 0, 0]).wrench(-2.0, &LEVEL));
        assert!(my.z.abs() > 0.5, "{my:?}");
    }
}

//! Divers: scheduled pushes (thesis §5.2 disturbances "applying a torque to each axis singly
//! and in combination") and holds (keeping the vehicle still at an attitude, as for zeroing
//! the gauges and gyros in §4.0).

use super::params::Params;
use super::reached;
use super::rigid_body::{add_wrench, quat_zyx, BodyState};
use nalgebra::{Matrix3, Quaternion, Vector3, Vector6};

/// A push: a constant force and torque for `duration` seconds from `t_start`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    pub t_start: f64,
    pub duration: f64,
    /// Force, N: body frame, or pool frame if `pool_frame`.
    pub force: Vector3<f64>,
    /// Torque about the body origin, N m, body frame.
    pub torque: Vector3<f64>,
    pub pool_frame: bool,
}

/// A hold: divers drive the vehicle to an attitude (and a position) and keep it there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold {
    pub t_start: f64,
    pub duration: f64,
    /// Target attitude, body → pool.
    pub quat: Quaternion<f64>,
    /// Position to keep, pool frame, m; `None` = wherever the hold begins.
    pub pos: Option<Vector3<f64>>,
    /// Hold the yaw too? If not, yaw is left free (zeroing only levels roll and pitch).
    pub hold_yaw: bool,
}

impl Hold {
    /// A hold at ZYX angles in degrees (yaw kept only if given).
    pub fn at_degrees(t_start: f64, duration: f64, roll: f64, pitch: f64, yaw: Option<f64>) -> Self {
        let d = std::f64::consts::PI / 180.0;
        Hold {
            t_start,
            duration,
            quat: quat_zyx(roll * d, pitch * d, yaw.unwrap_or(0.0) * d),
            pos: None,
            hold_yaw: yaw.is_some(),
        }
    }
}

/// Is a window of `dur` s from `t0` on at `t` ([`reached`] its start, not its end)?
fn active(t: f64, t0: f64, dur: f64) -> bool {
    reached(t, t0) && !reached(t, t0 + dur)
}

#[derive(Debug, Clone, Default)]
pub struct Divers {
    pub pushes: Vec<Push>,
    pub holds: Vec<Hold>,
    k_att: f64,
    c_att: f64,
    k_pos: f64,
    c_pos: f64,
}

impl Divers {
    pub fn new(p: &Params) -> Self {
        Divers {
            pushes: Vec::new(),
            holds: Vec::new(),
            k_att: p.hold_stiffness_att,
            c_att: p.hold_damping_att,
            k_pos: p.hold_stiffness_pos,
            c_pos: p.hold_damping_pos,
        }
    }

    /// True while any hold is active (the runner uses this for the zeroing phase).
    #[inline(always)]
    pub fn holding(&self, t: f64) -> bool {
        self.holds.iter().any(|h| active(t, h.t_start, h.duration))
    }

    /// Capture the start position of holds that begin now without one.
    pub fn latch(&mut self, t: f64, pos: &Vector3<f64>) {
        for h in &mut self.holds {
            if h.pos.is_none() && active(t, h.t_start, h.duration) {
                h.pos = Some(*pos);
            }
        }
    }

    /// Pushes active at t, body frame about the origin (constant over a physics step).
    #[inline(always)]
    pub fn push_wrench(&self, t: f64, r: &Matrix3<f64>) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for p in self.pushes.iter().filter(|p| active(t, p.t_start, p.duration)) {
            let f = if p.pool_frame { r.transpose() * p.force } else { p.force };
            add_wrench(&mut out, &f, &p.torque);
        }
        out
    }

    /// Holding wrench on state `s` (state dependent: evaluated at every RK4 stage).
    pub fn hold_wrench(&self, t: f64, s: &BodyState, r: &Matrix3<f64>) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for h in self.holds.iter().filter(|h| active(t, h.t_start, h.duration)) {
            // Attitude error as a body-frame rotation vector (small-angle: 2·vec(q_err)).
            let qe = h.quat.conjugate() * s.quat / s.quat.norm();
            let sgn = if qe.w < 0.0 { -1.0 } else { 1.0 };
            let mut e = Vector3::new(qe.i, qe.j, qe.k) * (2.0 * sgn);
            let mut wv = s.w();
            if !h.hold_yaw {
                // Leave rotation about the pool vertical free: remove its component.
                let up = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
                e -= up * up.dot(&e);
                wv -= up * up.dot(&wv);
            }
            let tq = -e * self.k_att - wv * self.c_att;
            let f_pool = match h.pos {
                Some(p) => -(s.pos - p) * self.k_pos - (r * s.v()) * self.c_pos,
                None => Vector3::zeros(),
            };
            let f = r.transpose() * f_pool;
            add_wrench(&mut out, &f, &tq);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn given_push_window_then_active_only_inside() {
        let mut d = Divers::new(&Params::default());
        d.pushes.push(Push {
            t_start: 1.0,
            duration: 2.0,
            force: Vector3::zeros(),
            torque: Vector3::new(30.0, 0.0, 0.0),
            pool_frame: false,
        });
        let i = Matrix3::identity();
        assert_eq!(d.push_wrench(0.5, &i)[3], 0.0);
        assert_eq!(d.push_wrench(1.5, &i)[3], 30.0);
        assert_eq!(d.push_wrench(3.0, &i)[3], 0.0);
    }

    #[test]
    fn given_hold_at_45_roll_when_level_then_torque_rolls_positive() {
        let mut d = Divers::new(&Params::default());
        d.holds.push(Hold::at_degrees(0.0, 10.0, 45.0, 0.0, None));
        let s = BodyState::at_rest(Vector3::new(0.0, 0.0, -2.0), Quaternion::identity());
        let w = d.hold_wrench(1.0, &s, &Matrix3::identity());
        assert!(w[3] > 100.0 && w[4].abs() < 1e-9, "{w:?}");
    }
}

//! Sensors as the flight software's A/D sees them (thesis §2.2, §5.4; SPEC §2).
//!
//! Gauges: four pressure transducers at the SPEC §2 body positions, count = offset +
//! counts/ft · depth + common-mode noise + own noise + drift (+ a rare spike), rounded and
//! clipped to 12 bits. Common-mode noise (shared regulator, waves) makes the ±5-count gauge
//! scatter of §5.4 while cancelling in the differences that give the angles.
//!
//! Gyros: three rate transducers, 12 bits, ≈22.9 counts per °/s about 2048, saturating at
//! ±90 °/s, with a zero that starts off and drifts. Signs follow what RdAtoD expects: it flips
//! roll and yaw (0xFFF − count) and FDerFdBk commands −(gyro − 2048)·gain, so to damp
//! motion the raw roll and yaw counts *fall* with positive (SPEC-frame) body rate and the
//! raw pitch count *rises*. Yaw angle is not measured, as on ASTRO.

use super::params::{Params, FT, INCH};
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// Sign of each raw gyro count against the SPEC-frame body rate (p, q, r).
pub const GYRO_SIGN: [f64; 3] = [-1.0, 1.0, -1.0];

/// Body positions of gauges 1–4, m (SPEC §2).
pub fn gauge_positions(p: &Params) -> [Vector3<f64>; 4] {
    let h = 0.5 * p.gauge_spacing_in * INCH;
    [
        Vector3::new(h, -h, 0.0),
        Vector3::new(h, h, 0.0),
        Vector3::new(-h, 0.0, h),
        Vector3::new(-h, 0.0, -h),
    ]
}

fn normal<R: Rng>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

fn to_counts(x: f64) -> u16 {
    x.round().clamp(0.0, 4095.0) as u16
}

#[derive(Debug, Clone)]
pub struct Gauges {
    pub offset: [f64; 4],
    /// Current drift of each gauge, counts.
    pub drift: [f64; 4],
    cpf: f64,
    common: f64,
    indep: f64,
    spike_p: f64,
    spike: f64,
    drift_rate: f64,
    drift_tau: f64,
}

impl Gauges {
    pub fn new(p: &Params) -> Self {
        Gauges {
            offset: [p.gauge_offset_1, p.gauge_offset_2, p.gauge_offset_3, p.gauge_offset_4],
            drift: [0.0; 4],
            cpf: p.gauge_counts_per_ft,
            common: p.gauge_noise_common,
            indep: p.gauge_noise_indep,
            spike_p: p.gauge_spike_prob,
            spike: p.gauge_spike_counts,
            drift_rate: p.gauge_drift_rate,
            drift_tau: p.gauge_drift_tau_s,
        }
    }

    /// Let the drift wander for `dt` seconds (Ornstein–Uhlenbeck, σ·√(dt/60) per step).
    pub fn drift<R: Rng>(&mut self, rng: &mut R, dt: f64) {
        let s = self.drift_rate * (dt / 60.0).sqrt();
        let keep = (-dt / self.drift_tau).exp();
        for d in &mut self.drift {
            *d = *d * keep + s * normal(rng);
        }
    }

    /// One sample: counts for gauge depths `depth_m` (m below the surface; a gauge in the air
    /// reads as at the surface).
    pub fn sample<R: Rng>(&self, rng: &mut R, depth_m: &[f64; 4]) -> [u16; 4] {
        let cm = self.common * normal(rng);
        let mut out = [0u16; 4];
        for i in 0..4 {
            let mut c = self.offset[i] + self.cpf * depth_m[i].max(0.0) / FT + cm + self.drift[i];
            c += self.indep * normal(rng);
            if self.spike_p > 0.0 && rng.random::<f64>() < self.spike_p {
                let mag = self.spike * rng.random_range(1.0 / 3.0..=1.0);
                c += if rng.random::<bool>() { mag } else { -mag };
            }
            out[i] = to_counts(c);
        }
        out
    }
}

#[derive(Debug, Clone)]
pub struct Gyros {
    /// Zero error of each gyro, counts (drifts).
    pub zero: [f64; 3],
    scale: [f64; 3],
    cpd: f64,
    zero_counts: f64,
    range: f64,
    noise: f64,
    drift_rate: f64,
}

impl Gyros {
    pub fn new<R: Rng>(p: &Params, rng: &mut R) -> Self {
        let mut zero = [0.0; 3];
        let mut scale = [1.0; 3];
        for i in 0..3 {
            zero[i] = p.gyro_zero_error * normal(rng);
            scale[i] = 1.0 + p.gyro_scale_error * normal(rng);
        }
        Gyros {
            zero,
            scale,
            cpd: p.gyro_counts_per_dps,
            zero_counts: p.gyro_zero_counts,
            range: p.gyro_range_dps,
            noise: p.gyro_noise,
            drift_rate: p.gyro_drift_rate,
        }
    }

    pub fn drift<R: Rng>(&mut self, rng: &mut R, dt: f64) {
        let s = self.drift_rate * (dt / 60.0).sqrt();
        for z in &mut self.zero {
            *z += s * normal(rng);
        }
    }

    /// One sample for body rates `w` (rad/s, SPEC frame).
    pub fn sample<R: Rng>(&self, rng: &mut R, w: &Vector3<f64>) -> [u16; 3] {
        let mut out = [0u16; 3];
        for i in 0..3 {
            let dps = (w[i].to_degrees() * self.scale[i]).clamp(-self.range, self.range);
            let c = self.zero_counts + GYRO_SIGN[i] * self.cpd * dps + self.zero[i] + self.noise * normal(rng);
            out[i] = to_counts(c);
        }
        out
    }
}

/// Leak sensors of the three sealed boxes; bits as RXSTATS (SPEC §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeakBox {
    Control,
    Camera,
    Battery,
}

impl LeakBox {
    pub fn bit(self) -> u8 {
        match self {
            LeakBox::Control => 0x04,
            LeakBox::Camera => 0x02,
            LeakBox::Battery => 0x08,
        }
    }

    /// Where the box's water collects, body frame, m (thesis §2.1: control box behind the
    /// front lid, camera on the front, battery box on the back).
    pub fn position(self) -> Vector3<f64> {
        match self {
            LeakBox::Control => Vector3::new(0.15, 0.0, -0.10),
            LeakBox::Camera => Vector3::new(0.42, 0.0, 0.15),
            LeakBox::Battery => Vector3::new(-0.32, 0.0, -0.20),
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "control" => Some(LeakBox::Control),
            "camera" => Some(LeakBox::Camera),
            "battery" => Some(LeakBox::Battery),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    #[test]
    fn given_positive_roll_rate_then_raw_roll_and_yaw_fall_and_pitch_rises() {
        let mut p = Params::default();
        p.gyro_noise = 0.0;
        p.gyro_zero_error = 0.0;
        p.gyro_scale_error = 0.0;
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let g = Gyros::new(&p, &mut rng);
        let c = g.sample(&mut rng, &Vector3::new(10f64.to_radians(), 10f64.to_radians(), 10f64.to_radians()));
        assert_eq!(c, [2048 - 229, 2048 + 229, 2048 - 229]);
        let sat = g.sample(&mut rng, &Vector3::new(-4.0, 4.0, 0.0));
        assert_eq!(sat[0], to_counts(2048.0 + 90.0 * 22.876));
        assert_eq!(sat[1], to_counts(2048.0 + 90.0 * 22.876));
    }

    #[test]
    fn given_noise_free_gauges_then_counts_grow_with_depth() {
        let mut p = Params::default();
        p.gauge_noise_common = 0.0;
        p.gauge_noise_indep = 0.0;
        p.gauge_spike_prob = 0.0;
        let g = Gauges::new(&p);
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let c = g.sample(&mut rng, &[FT, 2.0 * FT, 0.0, -1.0]);
        assert_eq!(c, [2048 + 14, 2051 + 28, 2046, 2050]);
    }
}

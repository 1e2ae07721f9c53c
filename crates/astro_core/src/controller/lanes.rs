//! The sample-only half of a cycle (RdAtoD, FPropCtl, FDerFdBk, FDepthCtl) for `N` samples
//! at once, laid out lane by lane so the compiler can use SIMD registers: the batch path of
//! [`Controller::step_many`]. Every lane performs the same IEEE operations in the same order as
//! the one-sample path (`Controller::sense` through `gauges`, `legs`, `angle_axis`, `pid`,
//! `depth`), so the results are bit-identical; a lane that needs one of the one-sample path's
//! special cases (an integer circle, a near half turn, a depth step edge) is recomputed by it.

use super::{angle_axis, depth, gauges, panel, pid, Controller, RawInput, Sensed};

/// Samples sensed together: two AVX2 registers of four f64 (8 measured faster than 4).
const LANES: usize = 8;

impl Controller {
    /// `sense` of every sample of `raws` into `out` (same length), lanes of [`LANES`].
    pub(super) fn sense_block(&self, raws: &[RawInput], out: &mut [Sensed]) {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.sense_block_avx2(raws, out) };
        }
        self.sense_block_body(raws, out)
    }

    /// The same operations with AVX2's registers: no FMA (Rust never contracts), same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sense_block_avx2(&self, raws: &[RawInput], out: &mut [Sensed]) {
        self.sense_block_body(raws, out)
    }

    #[inline(always)]
    fn sense_block_body(&self, raws: &[RawInput], out: &mut [Sensed]) {
        let mut rs = raws.chunks_exact(LANES);
        let mut os = out.chunks_exact_mut(LANES);
        for (r, o) in (&mut rs).zip(&mut os) {
            self.sense_lanes::<LANES>(r.try_into().unwrap(), o.try_into().unwrap());
        }
        for (r, o) in rs.remainder().iter().zip(os.into_remainder()) {
            *o = self.sense(r);
        }
    }

    /// `sense` of `raws[l]` into `out[l]` for every lane `l` (outside zero-reset mode).
    #[inline(always)]
    fn sense_lanes<const N: usize>(&self, raws: &[RawInput; N], out: &mut [Sensed; N]) {
        let p = &self.profile;
        let panel = self.panel;
        let mut y = [0i64; N];
        let mut x = [0i64; N];
        let mut q = [0i64; N];
        for l in 0..N {
            let pg = gauges::adjust_gauges(&raws[l].gauges, &self.zeros.pgadj);
            out[l] = Sensed { pgauge: pg, gyros: gauges::adjust_gyros(&raws[l].gyros, &self.zeros.gyroadj), ..Sensed::default() };
            y[l] = (pg[0] - pg[1]) as i64;
            x[l] = (pg[3] - pg[2]) as i64;
            q[l] = ((pg[2] + pg[3]) / 2 - (pg[0] + pg[1]) / 2) as i64;
        }
        // Eq. (5): γc's legs (legs::legs); off an integer circle q2 = floor(r) (gauges::attitude)
        let (mut sg, mut cg, mut q2) = ([0.0; N], [0.0; N], [0.0; N]);
        let mut slow = [false; N];
        for l in 0..N {
            // the legs are below 2²⁶, so the squares and their sum are exact in f64 (and the
            // lanes use f64 multiplies: AVX2 has no 64-bit integer one)
            let (a, b) = (y[l] as f64, x[l] as f64);
            let m = a * a + b * b;
            let r = m.sqrt();
            let n = r.trunc();
            slow[l] = n * n == m;
            sg[l] = a / r;
            cg[l] = b / r;
            q2[l] = n;
        }
        for l in 0..N {
            out[l].gammac = (y[l] as f64).atan2(x[l] as f64);
            out[l].betac = ((-q[l]) as f64).atan2(q2[l]);
        }
        if panel & panel::POWER == 0 {
            return self.redo_slow(raws, out, &slow);
        }
        // Eq. (6): βc's legs (−Δpq, q2)
        let (mut sb, mut cb) = ([0.0; N], [1.0; N]);
        if panel & (panel::PROP | panel::DEPTH) != 0 {
            for l in 0..N {
                let (a, b) = ((-q[l]) as f64, q2[l]);
                let m = a * a + b * b;
                let r = m.sqrt();
                let n = r.trunc();
                slow[l] |= n * n == m;
                sb[l] = a / r;
                cb[l] = b / r;
            }
        }
        if panel & panel::PROP != 0 {
            self.prop_lanes(&sg, &cg, &sb, &cb, out, &mut slow);
        }
        if panel & panel::DERIV != 0 {
            for s in out.iter_mut() {
                s.terms.deriv = pid::derivative(&s.gyros, &self.gains.d, p);
            }
        }
        if panel & panel::DEPTH != 0 {
            for l in 0..N {
                // Eq. (23) as `sense` writes it; a step edge is redone with libm's ẑ there
                let z = [-sb[l], cb[l] * sg[l], cb[l] * cg[l]];
                let dz = depth::mean_depth(&out[l].pgauge) - self.ddepth;
                for i in 0..3 {
                    let v = (self.gains.depth[i] as i64 * dz) as f64 * z[i] / p.depth_scale;
                    slow[l] |= depth::near_step(v, p.term_limit);
                    out[l].terms.depth[i] = pid::trunc_clamp(v, p.term_limit);
                }
            }
        }
        self.redo_slow(raws, out, &slow)
    }

    /// R_correction = R_desiredᵀ·R_current, θe, k and the P terms, lane by lane, in nalgebra's
    /// order (each entry Σₖ aᵢₖ·bₖⱼ summed from k = 0, as its gemv does).
    #[inline(always)]
    fn prop_lanes<const N: usize>(
        &self,
        sg: &[f64; N],
        cg: &[f64; N],
        sb: &[f64; N],
        cb: &[f64; N],
        out: &mut [Sensed; N],
        slow: &mut [bool; N],
    ) {
        let p = &self.profile;
        let d = self.r_desired.matrix();
        let mut m = [[[0.0; N]; 3]; 3];
        for l in 0..N {
            // angle_axis::rotation_from_sin_cos, row by row
            let rc = [[cb[l], sb[l] * sg[l], sb[l] * cg[l]], [0.0, cg[l], -sg[l]], [-sb[l], cb[l] * sg[l], cb[l] * cg[l]]];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j][l] = d[(0, i)] * rc[0][j] + d[(1, i)] * rc[1][j] + d[(2, i)] * rc[2][j];
                }
            }
        }
        let mut c = [0.0; N];
        for l in 0..N {
            let trace = m[1][1][l] + (m[0][0][l] + m[2][2][l]);
            c[l] = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0);
            // near 0° or 180° θe is taken by atan2 (angle_axis::theta_of): the scalar path
            slow[l] |= angle_axis::near_end(c[l]);
        }
        for l in 0..N {
            let theta_e = c[l].acos();
            let theta_ed = theta_e * 180.0 / p.pi;
            let sintemp = angle_axis::sintemp(c[l], theta_e, theta_ed, p);
            let k = [
                sintemp * (m[2][1][l] - m[1][2][l]),
                sintemp * (m[0][2][l] - m[2][0][l]),
                sintemp * (m[1][0][l] - m[0][1][l]),
            ];
            out[l].theta_e = theta_ed;
            out[l].k = k;
            out[l].terms.prop = pid::proportional(theta_ed, &k, &self.gains.p, p);
        }
    }

    #[inline(always)]
    fn redo_slow<const N: usize>(&self, raws: &[RawInput; N], out: &mut [Sensed; N], slow: &[bool; N]) {
        for l in 0..N {
            if slow[l] {
                out[l] = self.sense_special(&raws[l]);
            }
        }
    }

    /// `sense` out of line: the rare lanes on an integer circle, a half turn or a step edge.
    #[cold]
    #[inline(never)]
    fn sense_special(&self, raw: &RawInput) -> Sensed {
        self.sense(raw)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{CycleOutput, Gains};
    use super::*;

    fn xorshift(seed: u32) -> impl FnMut() -> u32 {
        let mut x = seed;
        move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        }
    }

    /// Every field, floats by their bits (Debug tells −0.0 from 0.0, and round-trips).
    fn bits(o: &CycleOutput) -> String {
        format!("{o:?}")
    }

    #[test]
    fn given_hard_samples_when_stepped_in_lanes_then_same_bits_as_one_by_one() {
        // GIVEN controllers in every mode, random gains and desired angles (half turns
        // included), gauge zeros from a zero reset, and samples that hit the one-sample
        // path's special cases: level and near-level sets (integer circles: axes, 3-4-5),
        // the full count range, depth errors near a step
        let mut next = xorshift(1990);
        let mut cycles = 0;
        for case in 0..120u32 {
            let mut c = Controller::default();
            let g = |n: &mut dyn FnMut() -> u32| (n() % 256) as u8;
            c.set_gains(Gains {
                p: [g(&mut next), g(&mut next), g(&mut next)],
                d: [g(&mut next), g(&mut next), g(&mut next)],
                i: [g(&mut next), g(&mut next)],
                depth: [g(&mut next), g(&mut next), g(&mut next)],
            });
            let angles = [0, 45, -45, 90, 180, -180, 30, 89];
            c.set_euler(angles[(next() % 8) as usize], angles[(next() % 8) as usize] / 2);
            if case % 3 == 0 {
                c.set_panel(0x18); // zero reset: level gauge 1 to 2
                c.step(&RawInput { gauges: [2000, 2000 + (next() % 40) as u16, 2048, 2048], ..RawInput::default() });
            }
            let panels = [0xEC, 0xEE, 0xC8, 0xE8, 0xCC, 0xC0, 0x88, 0x80, 0xA0, 0xFC];
            c.set_panel(panels[case as usize % panels.len()]);
            let inputs: Vec<RawInput> = (0..203)
                .map(|k| {
                    let base = 2048u16;
                    let gauges = match k % 4 {
                        0 => [0; 4].map(|_: u16| (next() % 4096) as u16),
                        1 => [0; 4].map(|_: u16| base - 3 + (next() % 7) as u16),
                        2 => {
                            let s = (next() % 40) as u16;
                            [base + 3 * s, base, base, base + 4 * s]
                        }
                        _ => [0; 4].map(|_: u16| 1500 + (next() % 1100) as u16),
                    };
                    RawInput {
                        gauges,
                        gyros: [0; 3].map(|_: u16| 1900 + (next() % 300) as u16),
                        thc: [0x80, (next() % 256) as u8, 0x80],
                        rhc: [0; 3].map(|_: u8| (next() % 256) as u8),
                    }
                })
                .collect();
            // WHEN one copy steps them through step_many (lanes) and one by step
            let (mut a, mut b) = (c.clone(), c);
            let mut got = Vec::new();
            a.step_many(&inputs, |o| got.push(bits(o)));
            let want: Vec<String> = inputs.iter().map(|r| bits(&b.step(r))).collect();
            // THEN every output is bit for bit the same, and so is the state after
            assert_eq!(got, want, "case {case}");
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {case}");
            cycles += inputs.len();
        }
        assert!(cycles > 24_000);
    }

    #[test]
    fn given_no_avx2_then_the_portable_lanes_give_the_same_bits() {
        // GIVEN samples of every kind above, a controller with all terms on
        let mut next = xorshift(7);
        let raws: Vec<RawInput> = (0..999)
            .map(|k| RawInput {
                gauges: if k % 2 == 0 {
                    [0; 4].map(|_: u16| (next() % 4096) as u16)
                } else {
                    [0; 4].map(|_: u16| 2045 + (next() % 7) as u16)
                },
                gyros: [0; 3].map(|_: u16| (next() % 4096) as u16),
                ..RawInput::default()
            })
            .collect();
        let mut c = Controller::default();
        c.set_euler(30, -20);
        c.set_panel(0xEC);
        c.step(&raws[0]);
        // WHEN sensed by the baseline lanes (what a CPU without AVX2 runs) and one by one
        let mut lanes = vec![Sensed::default(); raws.len()];
        c.sense_block_body(&raws, &mut lanes);
        // THEN identical
        for (r, s) in raws.iter().zip(&lanes) {
            assert_eq!(format!("{s:?}"), format!("{:?}", c.sense(r)));
        }
    }
}

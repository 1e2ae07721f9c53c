//! The free-flight RK4 step on a flat state, for speed (issue 4: ≥ 10 000× real time).
//!
//! Same equations as [`BodyModel::deriv`] (which stays the readable reference; a test holds
//! the two to 1e-12), written on four-wide lanes: the flat state is five groups of four,
//! [pos, 0 | q_x q_y q_z q_w | u v w, 0 | p q r, 0 | slosh, 0], and the right-hand side
//! is 3-vector algebra on those groups (cross products by lane permutations, M⁻¹ by the
//! wrapped diagonals of its 3×3 blocks, applied once per stage with the stage weight folded
//! in). Used when no contact and no hold is active; otherwise the general path runs.
//!
//! Every operation is an exactly specified IEEE one applied lane by lane (add, sub, mul,
//! fused multiply-add, abs, negation, a compare-select) or a lane move, so the result does
//! not depend on how the lanes are executed: [`Avx`] (AVX2 + FMA registers, in the
//! sub-step loop compiled for them) and [`Soft`] (plain arrays and `f64::mul_add`, the
//! library's correctly rounded `fma`, on any CPU) give the same bits; tests check it. The
//! pad lanes stay exactly zero (each op's pad lane is a product with a zero pad).
//!
//! Compared with [`BodyModel::deriv`] only the rounding differs: fused multiply-adds,
//! sums in other orders, the pool vertical as s·p + e_z, the restoring terms split by
//! linearity in B, and x_ν + a·M⁻¹·f for x_ν + a·(M⁻¹·f).

use super::rigid_body::{BodyModel, BodyState};
use nalgebra::{Quaternion, Vector3, Vector6};

/// [pos x y z, 0 | q x y z w | u v w, 0 | p q r, 0 | slosh x y z, 0].
pub type Flat = [f64; 20];

/// Four f64 lanes. `perm::<I>` takes lane (I >> 2k) & 3 into lane k; `blend::<M>` takes
/// lane k from `b` where bit k of M is set; `neg::<M>` negates the lanes set in M.
pub trait Lanes: Copy {
    fn load(a: &[f64; 4]) -> Self;
    fn store(self) -> [f64; 4];
    fn splat(x: f64) -> Self;
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    /// self·b + c, one rounding.
    fn fma(self, b: Self, c: Self) -> Self;
    /// self·b − c, one rounding.
    fn fms(self, b: Self, c: Self) -> Self;
    /// c − self·b, one rounding.
    fn fnma(self, b: Self, c: Self) -> Self;
    fn abs(self) -> Self;
    fn perm<const I: i32>(self) -> Self;
    fn blend<const M: i32>(self, b: Self) -> Self;
    fn neg<const M: i32>(self) -> Self;
    /// Lane k from `a` where self_k ≥ 0, else from `b` (NaN: from `b`).
    fn select_ge0(self, a: Self, b: Self) -> Self;
}

/// Plain arrays: any CPU.
#[derive(Clone, Copy, Debug)]
pub struct Soft([f64; 4]);

impl Lanes for Soft {
    #[inline(always)]
    fn load(a: &[f64; 4]) -> Self {
        Soft(*a)
    }
    #[inline(always)]
    fn store(self) -> [f64; 4] {
        self.0
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Soft([x; 4])
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Soft(std::array::from_fn(|k| self.0[k] + b.0[k]))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Soft(std::array::from_fn(|k| self.0[k] - b.0[k]))
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Soft(std::array::from_fn(|k| self.0[k] * b.0[k]))
    }
    #[inline(always)]
    fn fma(self, b: Self, c: Self) -> Self {
        Soft(std::array::from_fn(|k| self.0[k].mul_add(b.0[k], c.0[k])))
    }
    #[inline(always)]
    fn fms(self, b: Self, c: Self) -> Self {
        Soft(std::array::from_fn(|k| self.0[k].mul_add(b.0[k], -c.0[k])))
    }
    #[inline(always)]
    fn fnma(self, b: Self, c: Self) -> Self {
        Soft(std::array::from_fn(|k| (-self.0[k]).mul_add(b.0[k], c.0[k])))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Soft(self.0.map(f64::abs))
    }
    #[inline(always)]
    fn perm<const I: i32>(self) -> Self {
        Soft(std::array::from_fn(|k| self.0[((I >> (2 * k)) & 3) as usize]))
    }
    #[inline(always)]
    fn blend<const M: i32>(self, b: Self) -> Self {
        Soft(std::array::from_fn(|k| if (M >> k) & 1 == 1 { b.0[k] } else { self.0[k] }))
    }
    #[inline(always)]
    fn neg<const M: i32>(self) -> Self {
        Soft(std::array::from_fn(|k| if (M >> k) & 1 == 1 { -self.0[k] } else { self.0[k] }))
    }
    #[inline(always)]
    fn select_ge0(self, a: Self, b: Self) -> Self {
        Soft(std::array::from_fn(|k| if self.0[k] >= 0.0 { a.0[k] } else { b.0[k] }))
    }
}

/// AVX2 + FMA registers. Only to be used inside functions compiled with
/// `#[target_feature(enable = "avx2,fma")]`, on a CPU that has both.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub struct Avx(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Avx, Lanes};
    use std::arch::x86_64::*;

    // SAFETY (every method): `Avx` values exist only in code compiled for AVX2 + FMA and
    // run on a CPU with both (see the type's documentation); loads and stores are unaligned.
    impl Lanes for Avx {
        #[inline(always)]
        fn load(a: &[f64; 4]) -> Self {
            unsafe { Avx(_mm256_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn store(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            unsafe { Avx(_mm256_add_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            unsafe { Avx(_mm256_sub_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            unsafe { Avx(_mm256_mul_pd(self.0, b.0)) }
        }
        #[inline(always)]
        fn fma(self, b: Self, c: Self) -> Self {
            unsafe { Avx(_mm256_fmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn fms(self, b: Self, c: Self) -> Self {
            unsafe { Avx(_mm256_fmsub_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn fnma(self, b: Self, c: Self) -> Self {
            unsafe { Avx(_mm256_fnmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn perm<const I: i32>(self) -> Self {
            unsafe { Avx(_mm256_permute4x64_pd::<I>(self.0)) }
        }
        #[inline(always)]
        fn blend<const M: i32>(self, b: Self) -> Self {
            unsafe { Avx(_mm256_blend_pd::<M>(self.0, b.0)) }
        }
        #[inline(always)]
        fn neg<const M: i32>(self) -> Self {
            let s = |k: i32| if (M >> k) & 1 == 1 { -0.0 } else { 0.0 };
            unsafe { Avx(_mm256_xor_pd(self.0, _mm256_setr_pd(s(0), s(1), s(2), s(3)))) }
        }
        #[inline(always)]
        fn select_ge0(self, a: Self, b: Self) -> Self {
            unsafe {
                let ge = _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, _mm256_setzero_pd());
                Avx(_mm256_blendv_pd(b.0, a.0, ge))
            }
        }
    }
}

/// Lane permutations: (a₁, a₂, a₀, ·), (a₂, a₀, a₁, ·) keep lane 3; lane 3 everywhere.
const YZX: i32 = 0b11_00_10_01;
const ZXY: i32 = 0b11_01_00_10;
const B3: i32 = 0b11_11_11_11;

/// Sum of the four lanes, in every lane: (a₀ + a₁) + (a₂ + a₃) (the same f64 in each).
#[inline(always)]
fn hsum<S: Lanes>(a: S) -> S {
    let t = a.add(a.perm::<0b10_11_00_01>());
    t.add(t.perm::<0b01_00_11_10>())
}

/// a × b on lanes 0–2 (lane 3: a₃b₃ − a₃b₃, zero when either pad is zero), from the
/// permuted copies: a_yzx·b_zxy − a_zxy·b_yzx.
#[inline(always)]
fn cross<S: Lanes>(a_yzx: S, a_zxy: S, b_yzx: S, b_zxy: S) -> S {
    a_yzx.fms(b_zxy, a_zxy.mul(b_yzx))
}

/// The state as five lane groups.
#[derive(Clone, Copy)]
pub struct St<S> {
    p: S,
    q: S,
    v: S,
    w: S,
    s: S,
}

impl<S: Lanes> St<S> {
    #[inline(always)]
    pub fn load(x: &Flat) -> Self {
        let g = |k: usize| S::load(x[4 * k..4 * k + 4].try_into().unwrap());
        St { p: g(0), q: g(1), v: g(2), w: g(3), s: g(4) }
    }
    #[inline(always)]
    pub fn store(&self) -> Flat {
        let mut x = [0.0; 20];
        for (k, g) in [self.p, self.q, self.v, self.w, self.s].iter().enumerate() {
            x[4 * k..4 * k + 4].copy_from_slice(&g.store());
        }
        x
    }
    /// The RK4 stage self + a·d: position, attitude and slosh from their derivatives in
    /// `d`, ν from the force and moment (ft, fr) through M⁻¹ scaled by a (`ma`).
    #[inline(always)]
    fn stage(&self, d: &Self, a: S, ma: &[[S; 3]; 4], ft: S, fr: S) -> Self {
        let (v, w) = FastBody::apply(ma, ft, fr, self.v, self.w);
        St { p: a.fma(d.p, self.p), q: a.fma(d.q, self.q), v, w, s: a.fma(d.s, self.s) }
    }
}

/// Constants of [`BodyModel`] laid out for the flat right-hand side (pad lanes zero).
#[derive(Debug, Clone)]
pub struct FastBody {
    /// M⁻¹ in 3×3 blocks (ν̇_t ← f_t, ν̇_t ← f_r, ν̇_r ← f_t, ν̇_r ← f_r), each by its
    /// wrapped diagonals: `[blk][k][i]` = block(i, (i + k) mod 3), so that block·f =
    /// d₀∘f + d₁∘f_yzx + d₂∘f_zxy.
    minv: [[[f64; 4]; 3]; 4],
    /// Diagonals of M's blocks and m·r_m, each with its permutations (yzx, zxy).
    mt: [[f64; 4]; 3],
    mr: [[f64; 4]; 3],
    mrm: [[f64; 4]; 3],
    /// r_b and W·r_g (N m), each with its permutations (yzx, zxy); r_b × e_z.
    r_b: [[f64; 4]; 3],
    w_rg: [[f64; 4]; 3],
    rb_ez: [f64; 4],
    weight: f64,
    dl_t: [f64; 4],
    dl_r: [f64; 4],
    dq_t: [f64; 4],
    dq_r: [f64; 4],
    slosh_k: f64,
    slosh_rate: f64,
}

/// A body wrench as lane groups: (force, moment), pad lanes zero.
#[derive(Clone, Copy)]
pub struct Wrench<S>(pub S, pub S);

impl<S: Lanes> Wrench<S> {
    #[inline(always)]
    pub fn from6(c: &[f64; 6]) -> Self {
        Wrench(S::load(&[c[0], c[1], c[2], 0.0]), S::load(&[c[3], c[4], c[5], 0.0]))
    }
    #[inline(always)]
    pub fn to6(&self) -> [f64; 6] {
        let (f, m) = (self.0.store(), self.1.store());
        [f[0], f[1], f[2], m[0], m[1], m[2]]
    }
    #[inline(always)]
    pub fn add(&self, o: &Self) -> Self {
        Wrench(self.0.add(o.0), self.1.add(o.1))
    }
}

/// What the four stages of one step share: the wrench and the buoyancy B.
#[derive(Clone, Copy)]
struct StepConst<S> {
    /// Force c; moment c − (W·r_g) × e_z.
    ct: S,
    cr: S,
    /// B and B − W in every lane.
    b: S,
    bw: S,
}

fn pad3(a: [f64; 3]) -> [f64; 4] {
    [a[0], a[1], a[2], 0.0]
}

/// a, a_yzx, a_zxy, padded.
fn perms(a: [f64; 3]) -> [[f64; 4]; 3] {
    [pad3(a), pad3([a[1], a[2], a[0]]), pad3([a[2], a[0], a[1]])]
}

impl FastBody {
    pub fn new(b: &BodyModel) -> Self {
        let (mt, mr, mrm, dl, dq, sk, sr) = b.parts();
        let mut minv = [[[0.0; 4]; 3]; 4];
        for (blk, cols) in minv.iter_mut().enumerate() {
            let (r0, c0) = ((blk / 2) * 3, (blk % 2) * 3);
            for (k, diag) in cols.iter_mut().enumerate() {
                for (i, d) in diag.iter_mut().take(3).enumerate() {
                    *d = b.minv[(r0 + i, c0 + (i + k) % 3)];
                }
            }
        }
        FastBody {
            minv,
            mt: perms(mt),
            mr: perms(mr),
            mrm: perms(mrm),
            r_b: perms(b.r_b.into()),
            w_rg: perms((b.r_g * b.weight).into()),
            rb_ez: [b.r_b.y, -b.r_b.x, 0.0, 0.0],
            weight: b.weight,
            dl_t: pad3([dl[0], dl[1], dl[2]]),
            dl_r: pad3([dl[3], dl[4], dl[5]]),
            dq_t: pad3([dq[0], dq[1], dq[2]]),
            dq_r: pad3([dq[3], dq[4], dq[5]]),
            slosh_k: sk,
            slosh_rate: sr,
        }
    }

    #[inline(always)]
    fn step_const<S: Lanes>(&self, c: &Wrench<S>, b: f64) -> StepConst<S> {
        let wrg = &self.w_rg[0];
        StepConst {
            ct: c.0,
            cr: c.1.sub(S::load(&[wrg[1], -wrg[0], 0.0, 0.0])),
            b: S::splat(b),
            bw: S::splat(b - self.weight),
        }
    }

    /// d/dt of the state under the step's wrench and buoyancy, except ν̇ = M⁻¹·f: the
    /// force and moment f = (ft, fr) come back instead (the caller applies M⁻¹ scaled
    /// by the stage's weight).
    ///
    /// The equations of [`BodyModel::deriv`] with fused multiply-adds, and the pool
    /// vertical as up = s·p + e_z (s ≈ 2/|q|², p from products of q): rounding-level
    /// differences only.
    #[inline(always)]
    fn rhs<S: Lanes>(&self, y: &St<S>, k: &StepConst<S>) -> (St<S>, S, S) {
        let (q, v, w) = (y.q, y.v, y.w);
        let zero = S::splat(0.0);
        // 2/|q|² by one Newton step about |q|² = 1 (see rigid_body::rot_of).
        let s = S::splat(-2.0).fma(hsum(q.mul(q)), S::splat(4.0));
        // p = (q_x q_z − q_w q_y, q_y q_z + q_w q_x, −(q_x² + q_y²)).
        let p = q
            .perm::<0b11_00_01_00>()
            .neg::<0b0100>()
            .fma(q.perm::<0b11_00_10_10>(), q.perm::<0b11_01_11_11>().neg::<0b0101>().mul(q.perm::<0b11_01_00_01>()))
            .blend::<0b1000>(zero);
        let (q_yzx, q_zxy, qw) = (q.perm::<YZX>(), q.perm::<ZXY>(), q.perm::<B3>());
        let (v_yzx, v_zxy) = (v.perm::<YZX>(), v.perm::<ZXY>());
        let (w_yzx, w_zxy) = (w.perm::<YZX>(), w.perm::<ZXY>());
        // Pool-frame velocity R·v = v + s·(q_w·(u × v) + u × (u × v)), u = vector part of q.
        let t = cross(q_yzx, q_zxy, v_yzx, v_zxy);
        let t2 = qw.fma(t, cross(q_yzx, q_zxy, t.perm::<YZX>(), t.perm::<ZXY>()));
        let pos_dot = s.fma(t2, v);
        // Kirchhoff terms with h = M·ν: h₁ = m_t∘v + ω × m r_m, h₂ = m_r∘ω + m r_m × v, each
        // straight in the two permutations the cross products below take (each product
        // with a permuted state enters last).
        let (m, m_yzx, m_zxy) = (S::load(&self.mrm[0]), S::load(&self.mrm[1]), S::load(&self.mrm[2]));
        let (mt_yzx, mt_zxy) = (S::load(&self.mt[1]), S::load(&self.mt[2]));
        let (mr_yzx, mr_zxy) = (S::load(&self.mr[1]), S::load(&self.mr[2]));
        let h1_yzx = mt_yzx.fma(v_yzx, w_zxy.fms(m, w.mul(m_zxy)));
        let h1_zxy = mt_zxy.fma(v_zxy, w_yzx.fnma(m, w.mul(m_yzx)));
        let h2_yzx = mr_yzx.fma(w_yzx, v_zxy.fnma(m, v.mul(m_zxy)));
        let h2_zxy = mr_zxy.fma(w_zxy, v_yzx.fms(m, v.mul(m_yzx)));
        // Forces: c − D(v)·v − ω × h₁ + (B − W)·up: B, the last value of the step to be
        // ready (it waits for the new depth), enters last.
        let dv = S::load(&self.dq_t).fma(v.abs(), S::load(&self.dl_t));
        let up = s.fma(p, S::load(&[0.0, 0.0, 1.0, 0.0]));
        let ft = k.bw.fma(up, w_zxy.fma(h1_yzx, w_yzx.fnma(h1_zxy, dv.fnma(v, k.ct))));
        // Moments: c + slosh coupling − D(ω)·ω − v × h₁ − ω × h₂ + (B·r_b − W·r_g) × up,
        // with r × up = s·(r × p) + r × e_z.
        let dw = S::load(&self.dq_r).fma(w.abs(), S::load(&self.dl_r));
        let (p_yzx, p_zxy) = (p.perm::<YZX>(), p.perm::<ZXY>());
        let (rb_yzx, rb_zxy) = (S::load(&self.r_b[1]), S::load(&self.r_b[2]));
        let (wg_yzx, wg_zxy) = (S::load(&self.w_rg[1]), S::load(&self.w_rg[2]));
        let rb_up = s.fma(cross(rb_yzx, rb_zxy, p_yzx, p_zxy), S::load(&self.rb_ez));
        // The slosh coupling k_s·(s − ω) as −k_s·(ω − s) (the same f64), ω − s shared with ṡ.
        let ws = w.sub(y.s);
        let er = s.fnma(cross(wg_yzx, wg_zxy, p_yzx, p_zxy), dw.fnma(w, S::splat(self.slosh_k).fnma(ws, k.cr)));
        let a = v_zxy.fma(h1_yzx, v_yzx.fnma(h1_zxy, er));
        let bb = w_zxy.fms(h2_yzx, w_yzx.mul(h2_zxy));
        let fr = k.b.fma(rb_up, a.add(bb));
        // q̇ = ½ q ⊗ (0, ω): vector part ½(q_w ω + u × ω), scalar part −½ u·ω.
        let qv = qw.fma(w, cross(q_yzx, q_zxy, w_yzx, w_zxy));
        let dot = hsum(q.mul(w));
        let q_dot = qv.blend::<0b1000>(dot).mul(S::load(&[0.5, 0.5, 0.5, -0.5]));
        let s_dot = ws.mul(S::splat(self.slosh_rate));
        (St { p: pos_dot, q: q_dot, v: zero, w: zero, s: s_dot }, ft, fr)
    }

    /// (x_v + m·f, x_w + m·f) for M⁻¹ scaled into `m` ([`Scaled`]), f = (ft, fr); each block
    /// by its wrapped diagonals, so the unpermuted f enters first.
    #[inline(always)]
    fn apply<S: Lanes>(m: &[[S; 3]; 4], ft: S, fr: S, xv: S, xw: S) -> (S, S) {
        let (ft_yzx, ft_zxy) = (ft.perm::<YZX>(), ft.perm::<ZXY>());
        let (fr_yzx, fr_zxy) = (fr.perm::<YZX>(), fr.perm::<ZXY>());
        let v = m[0][2]
            .fma(ft_zxy, m[0][1].fma(ft_yzx, m[0][0].fma(ft, xv)))
            .add(m[1][2].fma(fr_zxy, m[1][1].fma(fr_yzx, m[1][0].mul(fr))));
        let w = m[2][2]
            .fma(ft_zxy, m[2][1].fma(ft_yzx, m[2][0].fma(ft, xw)))
            .add(m[3][2].fma(fr_zxy, m[3][1].fma(fr_yzx, m[3][0].mul(fr))));
        (v, w)
    }

    /// M⁻¹ scaled by h/2, h and h/6 (the RK4 stage and final weights), for steps of h.
    #[inline(always)]
    pub fn scaled<S: Lanes>(&self, h: f64) -> Scaled<S> {
        let mut sc = Scaled { h, half: [[S::splat(0.0); 3]; 4], full: [[S::splat(0.0); 3]; 4], sixth: [[S::splat(0.0); 3]; 4] };
        for blk in 0..4 {
            for k in 0..3 {
                let d = S::load(&self.minv[blk][k]);
                sc.half[blk][k] = S::splat(0.5 * h).mul(d);
                sc.full[blk][k] = S::splat(h).mul(d);
                sc.sixth[blk][k] = S::splat(h / 6.0).mul(d);
            }
        }
        sc
    }

    /// d/dt of the flat state under body wrench `c` with buoyancy `b` N (the [`Soft`]
    /// lanes; for tests and callers outside the sub-step loop).
    pub fn deriv(&self, x: &Flat, c: &[f64; 6], b: f64) -> Flat {
        let (mut d, ft, fr) = self.rhs::<Soft>(&St::load(x), &self.step_const(&Wrench::from6(c), b));
        let one = self.scaled::<Soft>(2.0);
        let zero = Soft::splat(0.0);
        (d.v, d.w) = Self::apply(&one.half, ft, fr, zero, zero);
        d.store()
    }

    /// One classical RK4 step of length `m.h`, then the quaternion renormalised by one
    /// Newton step for 1/√|q|² (|q|² is within ~1e-7 of 1 after a step).
    ///
    /// ν enters the stages as x_ν + (a·M⁻¹)·f and leaves as x_ν + (h/6·M⁻¹)·(f₁ + 2f₂ +
    /// 2f₃ + f₄): M⁻¹ is linear, so this is x_ν + a·ν̇ and the RK4 sum, rearranged.
    #[inline(always)]
    pub fn step<S: Lanes>(&self, x: &Flat, c: &[f64; 6], b: f64, m: &Scaled<S>) -> Flat {
        self.step_st(&St::<S>::load(x), &Wrench::from6(c), b, m).0.store()
    }

    /// [`FastBody::step`] on the lane groups (the sub-step loop keeps them), and the CB depth
    /// of the new state (for the next step's buoyancy).
    #[inline(always)]
    pub fn step_st<S: Lanes>(&self, x: &St<S>, c: &Wrench<S>, b: f64, m: &Scaled<S>) -> (St<S>, f64) {
        let k = self.step_const::<S>(c, b);
        let x = *x;
        let h = m.h;
        let (hh, hf) = (S::splat(0.5 * h), S::splat(h));
        let two = S::splat(2.0);
        let (d1, ft1, fr1) = self.rhs(&x, &k);
        let (d2, ft2, fr2) = self.rhs(&x.stage(&d1, hh, &m.half, ft1, fr1), &k);
        let (d3, ft3, fr3) = self.rhs(&x.stage(&d2, hh, &m.half, ft2, fr2), &k);
        let (d4, ft4, fr4) = self.rhs(&x.stage(&d3, hf, &m.full, ft3, fr3), &k);
        // x + h/6·(k₁ + 2(k₂ + k₃) + k₄)
        let w4 = |a: S, b: S, c: S, d: S| two.fma(b.add(c), a).add(d);
        let sum = St {
            p: w4(d1.p, d2.p, d3.p, d4.p),
            q: w4(d1.q, d2.q, d3.q, d4.q),
            v: d1.v,
            w: d1.w,
            s: w4(d1.s, d2.s, d3.s, d4.s),
        };
        let mut y = x.stage(&sum, S::splat(h / 6.0), &m.sixth, w4(ft1, ft2, ft3, ft4), w4(fr1, fr2, fr3, fr4));
        // The new CB depth from the quaternion before its renormalisation: s ≈ 2/|q|²
        // takes care of the norm (|q|² − 1 ~ 1e-10 here, the error of s its square), and the
        // next step's buoyancy, which its stages wait for, is ready sooner.
        let depth = self.cb_depth(&y.store());
        let n = S::splat(-0.5).fma(hsum(y.q.mul(y.q)), S::splat(1.5));
        y.q = y.q.mul(n);
        (y, depth)
    }
}

/// M⁻¹ scaled for steps of `h` ([`FastBody::scaled`]).
#[derive(Clone, Copy)]
pub struct Scaled<S> {
    h: f64,
    half: [[S; 3]; 4],
    full: [[S; 3]; 4],
    sixth: [[S; 3]; 4],
}

impl<S> Scaled<S> {
    /// The step length, s.
    #[inline(always)]
    pub fn h(&self) -> f64 {
        self.h
    }
}

/// a·b + c with one rounding (`f64::mul_add`: the FMA instruction where the caller is
/// compiled for it, else the library's correctly rounded `fma`).
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// Pool vertical in body axes (third row of R) of the flat state `x`, for the step's loads
/// (scalar; the same f64 on every path).
#[inline(always)]
pub fn up(x: &Flat) -> [f64; 3] {
    let (qx, qy, qz, qw) = (x[4], x[5], x[6], x[7]);
    let n2 = (qx * qx + qy * qy) + (qz * qz + qw * qw);
    let s = fma(-2.0, n2, 4.0);
    [s * fma(qx, qz, -(qw * qy)), s * fma(qy, qz, qw * qx), fma(s, -fma(qx, qx, qy * qy), 1.0)]
}

impl FastBody {
    /// Depth of the CB, m, of the flat state `x`: −(z + up·r_b) with up = s·p + e_z as in
    /// the right-hand side (scalar; the same f64 on every path).
    #[inline(always)]
    pub fn cb_depth(&self, x: &Flat) -> f64 {
        let (qx, qy, qz, qw) = (x[4], x[5], x[6], x[7]);
        let s = fma(-2.0, (qx * qx + qy * qy) + (qz * qz + qw * qw), 4.0);
        let r = &self.r_b[0];
        let pr = fma(fma(qx, qz, -(qw * qy)), r[0], fma(fma(qy, qz, qw * qx), r[1], -fma(qx, qx, qy * qy) * r[2]));
        -fma(s, pr, x[2] + r[2])
    }
}

pub fn to_flat(s: &BodyState) -> Flat {
    let mut x = [0.0; 20];
    x[0..3].copy_from_slice(s.pos.as_slice());
    x[4] = s.quat.i;
    x[5] = s.quat.j;
    x[6] = s.quat.k;
    x[7] = s.quat.w;
    x[8..11].copy_from_slice(&s.nu.as_slice()[0..3]);
    x[12..15].copy_from_slice(&s.nu.as_slice()[3..6]);
    x[16..19].copy_from_slice(s.slosh.as_slice());
    x
}

pub fn from_flat(x: &Flat) -> BodyState {
    BodyState {
        pos: Vector3::new(x[0], x[1], x[2]),
        quat: Quaternion::new(x[7], x[4], x[5], x[6]),
        nu: Vector6::new(x[8], x[9], x[10], x[12], x[13], x[14]),
        slosh: Vector3::new(x[16], x[17], x[18]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::params::Params;
    use crate::plant::rigid_body::quat_zyx;

    fn state() -> BodyState {
        let mut s = BodyState::at_rest(Vector3::new(0.3, -0.2, -2.0), quat_zyx(0.4, -0.7, 1.1));
        s.nu = Vector6::new(0.3, -0.2, 0.1, 0.4, -0.5, 0.2);
        s.slosh = Vector3::new(0.1, 0.2, -0.3);
        s
    }

    #[test]
    fn given_any_state_then_flat_derivative_matches_the_reference() {
        let m = BodyModel::new(&Params::default());
        let fb = FastBody::new(&m);
        let s = state();
        let tau = Vector6::new(3.0, -2.0, 5.0, 1.0, -4.0, 2.5);
        let b = 1770.0;
        let d_ref = m.deriv(&s, &s.rot(), &tau, b);
        let d = fb.deriv(&to_flat(&s), &tau.into(), b);
        let r = to_flat(&s.add(&d_ref, 1.0));
        let x0 = to_flat(&s);
        for i in 0..20 {
            assert!((d[i] - (r[i] - x0[i])).abs() < 1e-12, "component {i}: {} vs {}", d[i], r[i] - x0[i]);
        }
        // Pad lanes stay exactly zero.
        for i in [3, 11, 15, 19] {
            assert_eq!(d[i], 0.0, "pad {i}");
        }
    }

    #[test]
    fn given_any_state_then_scalar_up_is_the_rotation_row() {
        let s = state();
        let r = s.rot();
        let u = up(&to_flat(&s));
        for k in 0..3 {
            assert!((u[k] - r[(2, k)]).abs() < 1e-15);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn steps_avx(fb: &FastBody, x: &Flat, c: &[f64; 6], b: f64, n: usize) -> Flat {
        let mut x = *x;
        let m = fb.scaled::<Avx>(0.001);
        for _ in 0..n {
            x = fb.step::<Avx>(&x, c, b, &m);
        }
        x
    }

    #[test]
    fn given_avx_lanes_then_same_bits_as_soft_lanes() {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            let m = BodyModel::new(&Params::default());
            let fb = FastBody::new(&m);
            let mut x = to_flat(&state());
            let c = [3.0, -2.0, 5.0, 1.0, -4.0, 2.5];
            for round in 0..50 {
                let b = m.b_trim + round as f64 * 0.37 - 9.0;
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                let a = unsafe { steps_avx(&fb, &x, &c, b, 20) };
                let mut s = x;
                let m = fb.scaled::<Soft>(0.001);
                for _ in 0..20 {
                    s = fb.step::<Soft>(&s, &c, b, &m);
                }
                for i in 0..20 {
                    assert_eq!(a[i].to_bits(), s[i].to_bits(), "round {round} component {i}");
                }
                x = a;
            }
        }
    }
}

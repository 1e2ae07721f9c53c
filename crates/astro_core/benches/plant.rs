//! Plant benchmarks (issue 4): a 120 s closed-loop scenario, 1 kHz RK4 physics, control at
//! 2.5 Hz (the thesis loop) and 50 Hz; target ≥ 10,000× real time (≤ 12 ms per run).
//! Figures and the command: benches/README.md, section "Plant simulator".
//!
//! Without criterion, for quick side-by-side timing of two builds:
//! - `ASTRO_PLANT_ONCE=<control period s>` runs that 120 s scenario once and exits;
//!   with `ASTRO_PLANT_REPS=<n>` it runs it n times and prints the fastest and the median;
//! - `ASTRO_PLANT_KERNEL=<n>` times the bare free-flight RK4 kernel (120 000 steps, fixed
//!   wrench and buoyancy, AVX2 + FMA) n times, the same way.

use astro_core::plant::runner::{run, Scenario};
#[cfg(target_arch = "x86_64")]
use astro_core::plant::fast::{to_flat, Avx, FastBody, Flat};
use astro_core::plant::{Params, Plant};
use criterion::{criterion_group, Criterion};
use std::hint::black_box;

mod common;

fn scenario(period: f64) -> Scenario {
    Scenario {
        duration_s: 120.0,
        control_period_s: period,
        euler: vec![(0.0, 45, 0), (60.0, 0, 45)],
        zero_first: false,
        ..Scenario::default()
    }
}

fn closed_loop(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_closed_loop_120s");
    g.sample_size(10);
    for (name, period) in [("control_2.5Hz", 0.40), ("control_50Hz", 0.02)] {
        let s = scenario(period);
        g.bench_function(name, |b| b.iter(|| black_box(run(black_box(&s), 1).unwrap().n)));
    }
    g.finish();
}

fn open_loop(c: &mut Criterion) {
    c.bench_function("plant_step_0.4s_1kHz", |b| {
        let mut p = Plant::new(Params::default(), 1);
        b.iter(|| black_box(p.step(black_box(&[3, -2, 1, 0, 5, -5, 4, -4]), 0.4).unwrap()))
    });
}

criterion_group!(benches, closed_loop, open_loop);

/// The bare free-flight RK4 kernel (plant/fast.rs), 120 000 steps with a fixed wrench and
/// buoyancy, compiled for AVX2 + FMA like the plant's sub-step loop: what the rest of a run
/// costs on top of it is the difference. `ASTRO_PLANT_KERNEL=<runs>`; prints ms per 120 000.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn kernel_120k(fb: &FastBody, x: &mut Flat, c: &[f64; 6], b: f64) {
    let m = fb.scaled::<Avx>(0.001);
    for _ in 0..120_000 {
        *x = fb.step::<Avx>(black_box(x), c, b, &m);
    }
}

#[cfg(target_arch = "x86_64")]
fn kernel(reps: usize) {
    use astro_core::plant::rigid_body::{quat_zyx, BodyModel, BodyState};
    let p = Params::default();
    let body = BodyModel::new(&p);
    let fb = FastBody::new(&body);
    let mut s = BodyState::at_rest(nalgebra::Vector3::new(0.0, 0.0, -1.8), quat_zyx(0.3, -0.2, 0.1));
    s.nu = nalgebra::Vector6::new(0.05, -0.02, 0.01, 0.3, -0.2, 0.1);
    let c = [3.0, -2.0, 1.0, 2.0, -1.0, 0.5];
    let b = body.b_trim;
    let mut ms: Vec<f64> = (0..reps)
        .map(|_| {
            let mut x = to_flat(&s);
            let t0 = std::time::Instant::now();
            // SAFETY: only run on a CPU with AVX2 and FMA (checked in `main`).
            unsafe { kernel_120k(&fb, &mut x, &c, b) };
            black_box(x);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!("kernel: min {:.3} ms  median {:.3} ms", ms[0], ms[reps / 2]);
}

fn main() {
    #[cfg(target_arch = "x86_64")]
    if let Some(r) = common::env_count("ASTRO_PLANT_KERNEL", 1) {
        assert!(
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma"),
            "ASTRO_PLANT_KERNEL needs a CPU with AVX2 and FMA"
        );
        kernel(r);
        return;
    }
    if let Ok(p) = std::env::var("ASTRO_PLANT_ONCE") {
        let period: f64 = p.parse().expect("ASTRO_PLANT_ONCE must be a control period in s");
        // ASTRO_PLANT_REPS=n: n runs, then the fastest and the median wall time (ms) on stdout.
        let reps = common::env_count("ASTRO_PLANT_REPS", 1).unwrap_or(1);
        let mut ms: Vec<f64> = (0..reps)
            .map(|_| {
                let t0 = std::time::Instant::now();
                black_box(run(black_box(&scenario(period)), 1).unwrap().n);
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        if reps > 1 {
            ms.sort_by(f64::total_cmp);
            println!("min {:.3} ms  median {:.3} ms", ms[0], ms[reps / 2]);
        }
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

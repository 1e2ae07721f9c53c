//! Plant benchmarks (issue 4): a 120 s closed-loop scenario, 1 kHz RK4 physics, control at
//! 2.5 Hz (the thesis loop) and 50 Hz; target ≥ 10,000× real time (≤ 12 ms per run).
//! Figures and the command: benches/README.md, section "Plant simulator".
//!
//! `ASTRO_PLANT_ONCE=<control period s>` runs that 120 s scenario once and exits, without
//! criterion, for instruction counts that do not depend on the load of the box:
//! `ASTRO_PLANT_ONCE=0.4 valgrind --tool=callgrind <bench binary>`.

use astro_core::plant::runner::{run, Scenario};
use astro_core::plant::{Params, Plant};
use criterion::{criterion_group, Criterion};
use std::hint::black_box;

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

fn main() {
    if let Ok(p) = std::env::var("ASTRO_PLANT_ONCE") {
        let period: f64 = p.parse().expect("ASTRO_PLANT_ONCE must be a control period in s");
        black_box(run(black_box(&scenario(period)), 1).unwrap().n);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}

//! One full thesis-profile controller cycle (all terms on, reversal bookkeeping, port words),
//! on 64 fixed samples and on 4096 random ones.
//!
//! `cargo bench -p astro_core --bench controller`; instruction counts: see [`fixed_cycles`].

use std::hint::black_box;

mod common;

use astro_core::controller::{Controller, Profile, RawInput};
use criterion::{criterion_group, Criterion};

fn samples() -> Vec<RawInput> {
    // A small deterministic spread of attitudes so branches and libm arguments vary.
    (0..64u16)
        .map(|i| RawInput {
            gauges: [1800 + 7 * i, 2000 - 3 * i, 1900 + (i * 13) % 200, 2300 - (i * 11) % 300],
            gyros: [2048 + 9 * i, 2000 + (i * 17) % 100, 2100 - 5 * i],
            thc: [0x80, 0x80 + (i as u8 % 16), 0x80],
            rhc: [0x80, 0x80, 0x70 + (i as u8 % 32)],
        })
        .collect()
}

fn random_samples() -> Vec<RawInput> {
    // 4096 xorshift samples in the Python benchmark's ranges: too many for the branch
    // predictors to learn (libm's atan2/acos branch on their arguments), as in a long batch.
    let mut x = 1990u32;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    };
    (0..4096)
        .map(|_| RawInput {
            gauges: [0; 4].map(|_: u16| (1500 + next() % 1100) as u16),
            gyros: [0; 3].map(|_: u16| (1900 + next() % 300) as u16),
            thc: [0x80; 3],
            rhc: [0; 3].map(|_: u8| (100 + next() % 60) as u8),
        })
        .collect()
}

fn bench_cycle(c: &mut Criterion) {
    let inputs = samples();
    let mut ctl = Controller::new(Profile::thesis());
    ctl.set_euler(45, 10);
    ctl.step(&inputs[0]);
    ctl.set_panel(0xEC); // power, P, D, depth, integral
    let mut i = 0usize;
    c.bench_function("controller_cycle_all_terms", |b| {
        b.iter(|| {
            i = (i + 1) & 63;
            // by reference: the output is kept, without timing a 170-byte copy of it
            black_box(&ctl.step(black_box(&inputs[i])));
        })
    });
}

fn bench_cycle_random(c: &mut Criterion) {
    let inputs = random_samples();
    let mut ctl = Controller::new(Profile::thesis());
    ctl.set_euler(45, 10);
    ctl.step(&inputs[0]);
    ctl.set_panel(0xEC);
    let mut i = 0usize;
    c.bench_function("controller_cycle_all_terms_random", |b| {
        b.iter(|| {
            i = (i + 1) & 4095;
            black_box(&ctl.step(black_box(&inputs[i])));
        })
    });
}

fn bench_modes(c: &mut Criterion) {
    // Context for the full cycle: power off (RdAtoD alone) and power + P only.
    let inputs = samples();
    for (name, panel) in [("controller_cycle_power_off", 0x00u8), ("controller_cycle_p_only", 0xC0)] {
        let mut ctl = Controller::new(Profile::thesis());
        ctl.set_euler(45, 10);
        ctl.set_panel(panel);
        let mut i = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) & 63;
                black_box(&ctl.step(black_box(&inputs[i])));
            })
        });
    }
}

fn bench_blocked(c: &mut Criterion) {
    // 4096 cycles of one controller through step_many (the path step_batch uses), per cycle:
    // the 64 fixed samples repeated, and 4096 random ones (the Python benchmark's workload)
    let inputs: Vec<RawInput> = samples().into_iter().cycle().take(4096).collect();
    let mut ctl = Controller::new(Profile::thesis());
    ctl.set_euler(45, 10);
    ctl.step(&inputs[0]);
    ctl.set_panel(0xEC);
    let mut g = c.benchmark_group("controller_step_many_4096");
    g.throughput(criterion::Throughput::Elements(inputs.len() as u64));
    g.bench_function("all_terms", |b| {
        b.iter(|| {
            let mut acc = 0i32;
            ctl.step_many(black_box(&inputs), |o| acc += o.motors[0] as i32);
            black_box(acc)
        })
    });
    let random = random_samples();
    g.bench_function("all_terms_random", |b| {
        b.iter(|| {
            let mut acc = 0i32;
            ctl.step_many(black_box(&random), |o| acc += o.motors[0] as i32);
            black_box(acc)
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench_cycle, bench_cycle_random, bench_modes, bench_blocked
}

/// `ASTRO_BENCH_CYCLES=N` runs exactly N all-terms cycles on the fixed samples and exits, for
/// instruction counts that do not depend on the load of the box (criterion's iteration counts
/// do): `valgrind --tool=callgrind <bench binary>` at two values of N, per-cycle = difference / ΔN.
fn fixed_cycles(n: usize) {
    let inputs = samples();
    let mut ctl = Controller::new(Profile::thesis());
    ctl.set_euler(45, 10);
    ctl.step(&inputs[0]);
    ctl.set_panel(0xEC);
    let mut acc = 0i64;
    for i in 0..n {
        acc += black_box(&ctl.step(black_box(&inputs[i & 63]))).motors[0] as i64;
    }
    println!("{n} cycles, checksum {acc}");
}

fn main() {
    if let Some(n) = common::env_count("ASTRO_BENCH_CYCLES", 0) {
        fixed_cycles(n);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
